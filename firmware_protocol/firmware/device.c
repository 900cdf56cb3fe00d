/*
 * device.c - protocol semantics of the jacket: validates each frame, answers HELLO/PING/STATUS,
 * executes PLAY/STOP exactly once (newest wins, atomic, caps checked before anything changes)
 * and keeps the counters STATUS reports. Timing (leases, link watchdog) runs in hw.c's tick.
 */
#include "device.h"

#include "hw.h"
#include "protocol.h"

static jp_rx_t rx;
static uint8_t frame[JP_MAX_DECODED];
static uint8_t tx_seq;      /* sequence number of the frames this device sends */
static uint8_t last_seq;    /* seq of the last executed command ... */
static uint8_t have_last;   /* ... valid once one was executed since boot */
static uint8_t reset_cause;
static uint16_t rx_ok, rx_bad;

#ifdef JACKET_TEST_HANG
/* Test builds only: a valid frame of this type hangs the main loop (interrupts keep running),
 * so the tests can prove the hardware watchdog is fed from the main loop alone. */
#define JP_TEST_HANG 0xF
#endif

static void send(uint8_t type, uint8_t seq, const uint8_t *payload, uint8_t len)
{
    uint8_t out[JP_MAX_ENCODED];
    uint8_t n = (uint8_t)jp_frame_build(type, seq, payload, len, out);
    hw_tx(out, n);
}

static void send_hello(void)
{
    uint8_t p[10];
    p[0] = JK_FW_MAJOR;
    p[1] = JK_FW_MINOR;
    p[2] = JP_VERSION;
    p[3] = JK_MOTOR_COUNT;
    jp_put_u16(p + 4, JK_MAX_LEASE_MS);
    jp_put_u16(p + 6, JK_LINK_WATCHDOG_MS);
    p[8] = JK_MAX_ACTIVE;
    p[9] = reset_cause;
    send(JP_HELLO, tx_seq++, p, sizeof p);
}

static void send_ack(uint8_t seq, uint8_t status)
{
    uint8_t p[2] = {seq, status};
    send(JP_ACK, tx_seq++, p, sizeof p);
}

static void send_nak(uint8_t seq, uint8_t error)
{
    uint8_t p[2] = {seq, error};
    send(JP_NAK, tx_seq++, p, sizeof p);
}

static void send_status(void)
{
    uint8_t p[11];
    uint32_t up = hw_uptime_ms();
    p[0] = (uint8_t)up;
    p[1] = (uint8_t)(up >> 8);
    p[2] = (uint8_t)(up >> 16);
    p[3] = (uint8_t)(up >> 24);
    jp_put_u16(p + 4, hw_active_mask());
    jp_put_u16(p + 6, rx_ok);
    jp_put_u16(p + 8, rx_bad);
    p[10] = last_seq;
    send(JP_STATUS, tx_seq++, p, sizeof p);
}

/* PLAY: validate everything first (a refused command changes nothing), then apply. */
static uint8_t play(const uint8_t *p, uint8_t n, uint8_t *status)
{
    uint16_t lease = jp_get_u16(p);
    uint8_t pairs = (uint8_t)((n - 2u) / 2u);
    const uint8_t *pair = p + 2;
    *status = JP_ACK_EXECUTED;
    if (lease > JK_MAX_LEASE_MS) {
        lease = JK_MAX_LEASE_MS;
        *status = JP_ACK_CLAMPED;
    }
    uint16_t active = hw_active_mask();
    for (uint8_t i = 0; i < pairs; i++) {
        uint8_t m = pair[2 * i];
        if (m >= JK_MOTOR_COUNT) {
            return JP_NAK_BAD_MOTOR;
        }
        /* newest pair wins within the command too */
        if (pair[2 * i + 1] != 0) {
            active |= (uint16_t)(1u << m);
        } else {
            active &= (uint16_t)~(1u << m);
        }
    }
    uint8_t count = 0;
    for (uint16_t a = active; a != 0; a &= (uint16_t)(a - 1u)) {
        count++;
    }
    if (count > JK_MAX_ACTIVE) {
        return JP_NAK_TOO_MANY_ACTIVE;
    }
    for (uint8_t i = 0; i < pairs; i++) {
        uint8_t m = pair[2 * i];
        if (pair[2 * i + 1] != 0 && (uint32_t)hw_on_ms(m) + lease > JK_ON_TIME_CAP_MS) {
            return JP_NAK_ON_TIME_LIMIT;
        }
    }
    for (uint8_t i = 0; i < pairs; i++) {
        hw_motor_set(pair[2 * i], pair[2 * i + 1], lease);
    }
    return 0;
}

static uint8_t stop(uint8_t m)
{
    if (m == JP_STOP_ALL) {
        hw_motor_stop_all();
        return 0;
    }
    if (m >= JK_MOTOR_COUNT) {
        return JP_NAK_BAD_MOTOR;
    }
    hw_motor_set(m, 0, 0);
    return 0;
}

static void handle(uint8_t len)
{
    uint8_t type = frame[0] & 0x0Fu;
    uint8_t seq = frame[1];
    const uint8_t *p = frame + 2;
    uint8_t n = (uint8_t)(len - JP_MIN_DECODED);
#ifdef JP_TEST_HANG
    if ((frame[0] >> 4) == JP_VERSION && type == JP_TEST_HANG) {
        for (;;) {
        }
    }
#endif
    uint8_t error = jp_check_command(frame, len);
    if (error != 0) {
        send_nak(seq, error);
        return;
    }
    switch (type) {
    case JP_HELLO:
        send_hello();
        return;
    case JP_PING:
        send(JP_PONG, seq, p, n);
        return;
    case JP_STATUS_REQ:
        send_status();
        return;
    default: /* PLAY, STOP: commands, executed exactly once */
        break;
    }
    if (have_last && seq == last_seq) {
        send_ack(seq, JP_ACK_DUPLICATE);
        return;
    }
    uint8_t status = JP_ACK_EXECUTED;
    error = (type == JP_PLAY) ? play(p, n, &status) : stop(p[0]);
    if (error != 0) {
        send_nak(seq, error);
        return;
    }
    last_seq = seq;
    have_last = 1;
    send_ack(seq, status);
}

void device_boot(uint8_t cause)
{
    jp_rx_init(&rx);
    reset_cause = cause;
    send_hello();
}

void device_rx(int16_t byte)
{
    if (byte & 0x100) {
        jp_rx_abort(&rx); /* bytes were lost: the frame in progress is broken */
    }
    int r = jp_rx_feed(&rx, (uint8_t)byte, frame);
    if (r > 0) {
        rx_ok++;
        hw_link_feed();
        handle((uint8_t)r);
    } else if (r < 0) {
        rx_bad++;
    }
}
