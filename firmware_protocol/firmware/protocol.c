/*
 * protocol.c - CRC, COBS, frame receiver and builder of the jacket wire protocol (PROTOCOL.md).
 * Portable C99: compiled into the AVR firmware and, for the vector tests, into a host library.
 */
#include "protocol.h"

uint16_t jp_crc16_update(uint16_t crc, const uint8_t *data, size_t len)
{
    /* MCRF4XX: reflected polynomial 0x8408, no final XOR. Bitwise: 8 shifts per byte is
     * small enough for 32-byte frames and saves the 512-byte table on the AVR. */
    for (size_t i = 0; i < len; i++) {
        crc ^= data[i];
        for (uint8_t bit = 0; bit < 8; bit++) {
            crc = (crc & 1u) ? (uint16_t)((crc >> 1) ^ 0x8408u) : (uint16_t)(crc >> 1);
        }
    }
    return crc;
}

uint16_t jp_frame_crc(const uint8_t *data, size_t len)
{
    static const uint8_t seed = JP_CRC_SEED;
    return jp_crc16_update(jp_crc16_update(0xFFFFu, data, len), &seed, 1);
}

size_t jp_cobs_encode(const uint8_t *in, size_t len, uint8_t *out)
{
    size_t code_at = 0; /* where the current block's code byte goes */
    size_t o = 1;
    uint8_t code = 1;
    for (size_t i = 0; i < len; i++) {
        if (in[i] == 0) {
            out[code_at] = code;
            code_at = o++;
            code = 1;
        } else {
            out[o++] = in[i];
            code++;
            if (code == 0xFF) { /* a full block of 254 data bytes */
                out[code_at] = code;
                code_at = o++;
                code = 1;
            }
        }
    }
    out[code_at] = code;
    return o;
}

int jp_cobs_decode(const uint8_t *in, size_t len, uint8_t *out, size_t cap)
{
    size_t i = 0;
    size_t o = 0;
    while (i < len) {
        uint8_t code = in[i++];
        if (code == 0) {
            return JP_DROP_COBS;
        }
        for (uint8_t k = 1; k < code; k++) {
            if (i >= len || in[i] == 0) {
                return JP_DROP_COBS; /* block runs past the frame */
            }
            if (o >= cap) {
                return JP_DROP_TOO_LONG;
            }
            out[o++] = in[i++];
        }
        /* a block shorter than 254 data bytes implies a zero, except at the very end */
        if (code != 0xFF && i < len) {
            if (o >= cap) {
                return JP_DROP_TOO_LONG;
            }
            out[o++] = 0;
        }
    }
    return (int)o;
}

int jp_frame_decode(const uint8_t *enc, size_t len, uint8_t *out)
{
    if (len > JP_MAX_COBS) {
        return JP_DROP_TOO_LONG;
    }
    int n = jp_cobs_decode(enc, len, out, JP_MAX_DECODED);
    if (n < 0) {
        return n;
    }
    if ((size_t)n < JP_MIN_DECODED) {
        return JP_DROP_TOO_SHORT;
    }
    uint16_t want = jp_frame_crc(out, (size_t)n - 2);
    if (jp_get_u16(out + n - 2) != want) {
        return JP_DROP_CRC;
    }
    return n;
}

size_t jp_frame_build(uint8_t type, uint8_t seq, const uint8_t *payload, size_t payload_len,
                      uint8_t *out)
{
    uint8_t raw[JP_MAX_DECODED];
    raw[0] = (uint8_t)((JP_VERSION << 4) | (type & 0x0Fu));
    raw[1] = seq;
    for (size_t i = 0; i < payload_len; i++) {
        raw[2 + i] = payload[i];
    }
    size_t n = 2 + payload_len;
    jp_put_u16(raw + n, jp_frame_crc(raw, n));
    n += 2;
    size_t m = jp_cobs_encode(raw, n, out);
    out[m++] = 0x00;
    return m;
}

uint8_t jp_check_command(const uint8_t *frame, size_t len)
{
    if ((frame[0] >> 4) != JP_VERSION) {
        return JP_NAK_BAD_VERSION;
    }
    size_t n = len - JP_MIN_DECODED; /* payload length */
    switch (frame[0] & 0x0Fu) {
    case JP_HELLO:
    case JP_STATUS_REQ:
        return n == 0 ? 0 : JP_NAK_BAD_LENGTH;
    case JP_PING:
        return n <= 4 ? 0 : JP_NAK_BAD_LENGTH;
    case JP_PLAY:
        /* lease u16 then 1..12 (motor, intensity) pairs */
        return (n >= 4 && n <= 2 + 2 * 12 && (n % 2) == 0) ? 0 : JP_NAK_BAD_LENGTH;
    case JP_STOP:
        return n == 1 ? 0 : JP_NAK_BAD_LENGTH;
    default:
        return JP_NAK_UNKNOWN_TYPE;
    }
}

void jp_rx_init(jp_rx_t *rx)
{
    rx->len = 0;
    rx->drop = 0;
}

void jp_rx_abort(jp_rx_t *rx)
{
    rx->len = 0;
    rx->drop = JP_DROP_LOST;
}

int jp_rx_feed(jp_rx_t *rx, uint8_t byte, uint8_t *out)
{
    if (byte != 0x00) {
        if (rx->len < JP_MAX_COBS) {
            rx->buf[rx->len++] = byte;
        } else if (rx->drop == 0) {
            rx->drop = JP_DROP_TOO_LONG; /* keep dropping until the delimiter */
        }
        return 0;
    }
    uint8_t len = rx->len;
    int8_t drop = rx->drop;
    rx->len = 0;
    rx->drop = 0;
    if (drop != 0) {
        return drop;
    }
    if (len == 0) {
        return 0; /* flush delimiter / empty frame */
    }
    return jp_frame_decode(rx->buf, len, out);
}
