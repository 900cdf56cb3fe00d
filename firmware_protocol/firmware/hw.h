/*
 * hw.h - the ATmega328P side of the jacket: motor outputs with software PWM and lease timers,
 * the 1 ms tick with the link watchdog, and the interrupt-driven UART.
 *
 * Interrupt-side state (leases, on-time, PWM schedule) lives in hw.c; the main loop reaches it
 * only through these calls, each of which is atomic with respect to the interrupts.
 */
#ifndef JK_HW_H
#define JK_HW_H

#include <stdint.h>

#include "config.h"

/* Outputs low and configured as outputs; call first, with interrupts still off. */
void hw_outputs_off(void);
/* Timers (PWM, 1 ms tick) and UART; enables interrupts. */
void hw_init(void);

/* Start (intensity > 0) or stop (0) one motor with a new lease; caller validated m. */
void hw_motor_set(uint8_t m, uint8_t intensity, uint16_t lease_ms);
void hw_motor_stop_all(void);
/* Bit m set = motor m running. */
uint16_t hw_active_mask(void);
/* How long motor m has been running without a break, ms (0 when off). */
uint16_t hw_on_ms(uint8_t m);

/* A valid frame arrived: restart the link watchdog. */
void hw_link_feed(void);
uint32_t hw_uptime_ms(void);

/* Next received byte, or -1 when none; bit 8 (0x100) set when bytes were lost before it. */
int16_t hw_rx_pop(void);
/* Queue bytes for sending (waits while the transmit ring is full). */
void hw_tx(const uint8_t *buf, uint8_t len);

/* Rebuild the PWM schedule when intensities changed; cheap when nothing did. */
void hw_pwm_update(void);
/* Sleep until the next interrupt unless received bytes or a PWM change are waiting. */
void hw_idle(void);

#endif /* JK_HW_H */
