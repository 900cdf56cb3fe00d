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

/* Survives the C runtime's start-up (.noinit is not cleared). */
static uint8_t mcusr_at_boot __attribute__((section(".noinit")));

void early_boot(void) __attribute__((naked, used, section(".init3")));
void early_boot(void)
{
    mcusr_at_boot = MCUSR;
    MCUSR = 0;
    wdt_disable();
}

int main(void)
{
    hw_outputs_off();
    hw_init();
    device_boot(mcusr_at_boot & 0x0Fu);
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
