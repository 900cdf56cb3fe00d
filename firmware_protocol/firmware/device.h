/*
 * device.h - the jacket's protocol behaviour: what each received frame does and answers
 * (PROTOCOL.md "Messages" and "Semantics"), on top of hw.h.
 */
#ifndef JK_DEVICE_H
#define JK_DEVICE_H

#include <stdint.h>

/* Boot: remember the reset cause (MCUSR bits) and send HELLO. */
void device_boot(uint8_t reset_cause);
/* Feed one received byte (from hw_rx_pop, with its lost-bytes flag). */
void device_rx(int16_t byte);

#endif /* JK_DEVICE_H */
