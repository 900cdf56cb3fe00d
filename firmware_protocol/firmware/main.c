/*
 * main.c - boot and main loop of the hapticchat jacket firmware (ATmega328P, 16 MHz).
 *
 * Boot order matters on a body-worn actuator: the reset cause is captured and the watchdog is
 * disabled in .init3, before the C runtime even clears RAM (after a watchdog reset the watchdog
 * stays armed at 16 ms), then every motor pin is driven low, then HELLO reports the cause. The
 * hardware watchdog (250 ms) is fed only here in the main loop, never from an interrupt, so a
 * hung loop resets the chip even while the timer interrupts keep running.
 */
#include <avr/io.h>
#include <avr/wdt.h>

#include "device.h"
#include "hw.h"

/* Survive the C runtime's start-up (.noinit is not cleared). */
static uint8_t mcusr_at_boot __attribute__((section(".noinit")));
static uint8_t r2_at_boot __attribute__((section(".noinit")));

/* First bytes past .bss/.noinit (linker symbol): the free RAM the stack grows down into. */
extern uint8_t __heap_start;

void early_boot(void) __attribute__((naked, used, section(".init3")));
void early_boot(void)
{
    /* optiboot (v4.4+ on the Uno) clears MCUSR and hands its copy over in r2 */
    __asm__ __volatile__("sts %0, r2" : "=m"(r2_at_boot));
    mcusr_at_boot = MCUSR;
    MCUSR = 0;
    wdt_disable();
    /* Paint the free RAM so its high-water mark can be read later (the simavr harness reports
     * it as stack_peak_bytes). SP is still RAMEND here: nothing has been pushed yet. */
    for (uint8_t *p = &__heap_start; p < (uint8_t *)RAMEND - 8; p++) {
        *p = 0xC5;
    }
}

int main(void)
{
    hw_outputs_off();
    uint8_t cause = mcusr_at_boot ? mcusr_at_boot : r2_at_boot;
    hw_init();
    plat_tick_lock();
    device_boot(plat_now_ms(), (uint8_t)(cause & 0x0Fu));
    plat_tick_unlock();
    wdt_enable(WDTO_250MS);
    for (;;) {
        wdt_reset();
        /* bounded, so a flood of bytes cannot keep the loop from feeding the watchdog */
        for (uint8_t i = 0; i < 64; i++) {
            int16_t byte = hw_rx_pop();
            if (byte < 0) {
                break;
            }
            device_rx(byte);
        }
        hw_pwm_update();
        hw_idle();
    }
}
