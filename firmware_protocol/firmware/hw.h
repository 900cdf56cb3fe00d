/*
 * hw.h - the ATmega328P side of the jacket: motor outputs with software PWM and lease timers,
 * the 1 ms tick with the link watchdog, and the interrupt-driven UART.
 *
 * It also implements device.h's platform hooks (plat_motor_set, plat_tx, the tick lock).
 */
#ifndef JK_HW_H
#define JK_HW_H

#include <stdint.h>

#include "config.h"

/* Outputs low and configured as outputs; call first, with interrupts still off. */
void hw_outputs_off(void);
/* Timers (PWM, 1 ms tick) and UART; enables interrupts. */
void hw_init(void);

/* Next received byte, or -1 when none; bit 8 (0x100) set when bytes were lost before it. */
int16_t hw_rx_pop(void);
/* Queue bytes for sending (waits while the transmit ring is full). */
void hw_tx(const uint8_t *buf, uint8_t len);

/* Rebuild the PWM schedule when intensities changed; cheap when nothing did. */
void hw_pwm_update(void);
/* Sleep until the next interrupt unless received bytes or a PWM change are waiting. */
void hw_idle(void);

#endif /* JK_HW_H */
