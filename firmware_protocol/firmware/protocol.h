/*
 * protocol.h - the jacket wire protocol codec (PROTOCOL.md, version 1) in portable C.
 *
 * Owns CRC-16/MCRF4XX with the protocol seed, COBS encoding/decoding, the byte-at-a-time frame
 * receiver and the frame builder. No hardware, no allocation, no libc beyond <stdint.h>/<stddef.h>:
 * the same file is built for the ATmega328P and for the host, where pytest checks it against
 * firmware_protocol/vectors/ through ctypes.
 */
#ifndef JP_PROTOCOL_H
#define JP_PROTOCOL_H

#include <stddef.h>
#include <stdint.h>

#define JP_VERSION 1u
#define JP_CRC_SEED 0xA7u
#define JP_MIN_DECODED 4u  /* ver_type, seq, crc16 */
#define JP_MAX_DECODED 32u
#define JP_MAX_PAYLOAD (JP_MAX_DECODED - JP_MIN_DECODED)
#define JP_MAX_COBS (JP_MAX_DECODED + 1u)   /* COBS adds one byte per 254 */
#define JP_MAX_ENCODED (JP_MAX_COBS + 1u)   /* plus the 0x00 delimiter: 34 */

enum jp_type {
    JP_HELLO = 0x1,
    JP_PING = 0x2,
    JP_PONG = 0x3,
    JP_PLAY = 0x4,
    JP_STOP = 0x5,
    JP_ACK = 0x6,
    JP_NAK = 0x7,
    JP_STATUS_REQ = 0x8,
    JP_STATUS = 0x9
};

enum jp_ack_status { JP_ACK_EXECUTED = 0, JP_ACK_DUPLICATE = 1, JP_ACK_CLAMPED = 2 };

enum jp_nak_error {
    JP_NAK_UNKNOWN_TYPE = 1,
    JP_NAK_BAD_LENGTH = 2,
    JP_NAK_BAD_MOTOR = 3,
    JP_NAK_TOO_MANY_ACTIVE = 4,
    JP_NAK_ON_TIME_LIMIT = 5,
    JP_NAK_BAD_VERSION = 6
};

/* Why a frame was dropped silently (negative results of jp_frame_decode / jp_rx_feed). */
enum jp_drop {
    JP_DROP_COBS = -1,      /* COBS structure broken */
    JP_DROP_TOO_SHORT = -2, /* decoded frame under 4 bytes */
    JP_DROP_TOO_LONG = -3,  /* over 32 decoded bytes (or 33 encoded) */
    JP_DROP_CRC = -4,       /* CRC mismatch */
    JP_DROP_LOST = -5       /* the UART lost bytes of this frame (overrun, ring full) */
};

#define JP_STOP_ALL 0xFFu

/* CRC-16/MCRF4XX of data, continued from crc (start with 0xFFFF). */
uint16_t jp_crc16_update(uint16_t crc, const uint8_t *data, size_t len);
/* The frame CRC: MCRF4XX over data and then the seed byte 0xA7. */
uint16_t jp_frame_crc(const uint8_t *data, size_t len);

/* COBS-encode len bytes (len <= 254) into out (room for len + 1); returns the encoded length. */
size_t jp_cobs_encode(const uint8_t *in, size_t len, uint8_t *out);
/* COBS-decode len bytes (no delimiter) into out (cap bytes); returns the decoded length or
 * JP_DROP_COBS / JP_DROP_TOO_LONG. */
int jp_cobs_decode(const uint8_t *in, size_t len, uint8_t *out, size_t cap);

/* Decode one encoded frame (without its 0x00 delimiter) into out (JP_MAX_DECODED bytes): returns
 * the decoded length (4..32, CRC checked) or a negative enum jp_drop. */
int jp_frame_decode(const uint8_t *enc, size_t len, uint8_t *out);

/* Build a frame: ver_type = (JP_VERSION << 4) | type, seq, payload, CRC, COBS, 0x00 delimiter.
 * out needs JP_MAX_ENCODED bytes; payload_len <= JP_MAX_PAYLOAD. Returns the bytes to send. */
size_t jp_frame_build(uint8_t type, uint8_t seq, const uint8_t *payload, size_t payload_len,
                      uint8_t *out);

/* Check a decoded frame the device received (CRC already verified): returns 0 when the
 * device takes it, else the NAK error (bad_version, unknown_type, bad_length). */
uint8_t jp_check_command(const uint8_t *frame, size_t len);

/* Byte-at-a-time receiver: collects encoded bytes up to each 0x00. */
typedef struct {
    uint8_t buf[JP_MAX_COBS];
    uint8_t len;
    int8_t drop; /* 0, or the enum jp_drop the frame being received will give at its 0x00 */
} jp_rx_t;

void jp_rx_init(jp_rx_t *rx);
/* Drop the frame being received (used when the UART lost bytes); resync at the next 0x00. */
void jp_rx_abort(jp_rx_t *rx);
/* Feed one byte. Returns 0 (nothing yet, or an empty frame between two delimiters), the decoded
 * length of a complete valid frame (written to out, JP_MAX_DECODED bytes), or a negative
 * enum jp_drop for a frame that must be dropped silently. */
int jp_rx_feed(jp_rx_t *rx, uint8_t byte, uint8_t *out);

/* Little-endian helpers. */
static inline uint16_t jp_get_u16(const uint8_t *p) { return (uint16_t)(p[0] | (p[1] << 8)); }
static inline void jp_put_u16(uint8_t *p, uint16_t v) { p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); }

#endif /* JP_PROTOCOL_H */
