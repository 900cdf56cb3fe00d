/*
 * device.h - the jacket's protocol behaviour (PROTOCOL.md "Messages", "Sequence numbers",
 * "Semantics") in portable C: what each received frame does and answers, and what time does to
 * the motors (leases ending at their millisecond, the link watchdog).
 *
 * Time is a millisecond counter. device_tick(t) runs once for every millisecond t, in order (on
 * the AVR from the 1 ms timer interrupt); a frame completed at time t is handled after the tick
 * of t, so leases ending at t and a watchdog due at t act first, as in device.py. The platform
 * (hw.c on the AVR, host.c for the tests against vectors/device.json) supplies the hooks below.
 */
#ifndef JK_DEVICE_H
#define JK_DEVICE_H

#include <stdint.h>

#include "config.h"

/* ---- platform hooks ---- */
/* Motor m's intensity changed to `intensity` (0 = off: the pin must go low now). May be called
 * from device_tick, i.e. interrupt context on the AVR. */
void plat_motor_set(uint8_t m, uint8_t intensity);
/* Send bytes (a whole frame with its delimiter); never called with the tick locked, except
 * for the boot HELLO. May wait for room. */
void plat_tx(const uint8_t *buf, uint8_t len);
/* Keep device_tick from running between lock and unlock; plat_now_ms() is the current tick. */
void plat_tick_lock(void);
void plat_tick_unlock(void);
uint32_t plat_now_ms(void);

/* ---- device ---- */
/* Boot at time now_ms: everything off, nothing remembered, counters 0; sends HELLO (seq 0). */
void device_boot(uint32_t now_ms, uint8_t reset_cause);
/* One millisecond passed; now_ms is the new time. */
void device_tick(uint32_t now_ms);
/* One received byte; bit 8 (0x100) set = the UART lost bytes before it. Main-loop context. */
void device_rx(int16_t byte);

uint8_t device_intensity(uint8_t m);
/* 1 and the lease end when motor m runs, else 0. */
uint8_t device_lease_end(uint8_t m, uint32_t *end_ms);

#endif /* JK_DEVICE_H */
