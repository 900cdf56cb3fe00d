/*
 * device.c - protocol semantics of the jacket, a line-by-line match of firmware_protocol/device.py:
 * frame checks in the spec's order, HELLO/PING/STATUS answers carrying the request's seq,
 * PLAY/STOP executed exactly once (newest wins, atomic: every check before any change), leases
 * and the on-time cap in absolute milliseconds, the link watchdog, and the STATUS counters.
 * Times are wrapping u32 compared by signed difference (fine for spans under 24 days).
 */
#include "device.h"

#include "protocol.h"

_Static_assert(JK_MOTOR_COUNT >= 1 && JK_MOTOR_COUNT <= 16, "motor_count is 1..16");
_Static_assert(JK_MAX_ACTIVE >= 1 && JK_MAX_ACTIVE <= JK_MOTOR_COUNT, "max_active is 1..motor_count");
_Static_assert(JK_MAX_LEASE_MS >= 1 && JK_MAX_LEASE_MS <= 0xFFFFu, "max_lease_ms is 1..65535");
_Static_assert(JK_ON_TIME_CAP_MS >= JK_MAX_LEASE_MS && JK_ON_TIME_CAP_MS <= 0xFFFFu,
               "max_on_ms is max_lease_ms..65535");

/* Motor state: written by device_tick (interrupt) and by commands under plat_tick_lock. */
static volatile uint8_t intensity[JK_MOTOR_COUNT]; /* 0 = off */
static uint32_t lease_end[JK_MOTOR_COUNT];         /* valid while intensity > 0 */
static uint32_t on_since[JK_MOTOR_COUNT];          /* valid while intensity > 0 */
static uint32_t last_rx_ms;                        /* last intact frame (or boot) */
static uint32_t boot_ms;

static jp_rx_t rx;
static uint8_t frame[JP_MAX_DECODED];
static uint8_t last_seq;  /* seq of the last executed command ... */
static uint8_t have_last; /* ... valid since boot / the last HELLO request */
static uint8_t reset_cause;
static uint16_t rx_ok, rx_bad;

#ifdef JACKET_TEST_HANG
/* Test builds only: an intact frame of this type hangs the main loop (interrupts keep running),
 * so the tests can prove the hardware watchdog is fed from the main loop alone. */
#define JP_TEST_HANG 0xF
#endif

static inline uint8_t due(uint32_t t, uint32_t now) { return (int32_t)(now - t) >= 0; }

static void set_motor(uint8_t m, uint8_t value)
{
    if (intensity[m] != value) {
        intensity[m] = value;
        plat_motor_set(m, value);
    }
}

/* The answer to the frame being handled. It is built while the tick is locked and sent after
 * the unlock: plat_tx may wait for room in the transmit ring, and a tick held off for longer
 * than 1 ms would be lost (leases and the watchdog would run late). */
static uint8_t reply[JP_MAX_ENCODED];
static uint8_t reply_len;

static void send(uint8_t type, uint8_t seq, const uint8_t *payload, uint8_t len)
{
    reply_len = (uint8_t)jp_frame_build(type, seq, payload, len, reply);
}

static void flush_reply(void)
{
    if (reply_len != 0) {
        uint8_t n = reply_len;
        reply_len = 0;
        plat_tx(reply, n);
    }
}

static void send_hello(uint8_t seq)
{
    uint8_t p[12];
    p[0] = JK_FW_MAJOR;
    p[1] = JK_FW_MINOR;
    p[2] = JP_VERSION;
    p[3] = JK_MOTOR_COUNT;
    jp_put_u16(p + 4, JK_MAX_LEASE_MS);
    jp_put_u16(p + 6, JK_LINK_WATCHDOG_MS);
    p[8] = JK_MAX_ACTIVE;
    p[9] = reset_cause;
    jp_put_u16(p + 10, JK_ON_TIME_CAP_MS);
    send(JP_HELLO, seq, p, sizeof p);
}

static void send_two(uint8_t type, uint8_t seq, uint8_t b)
{
    uint8_t p[2] = {seq, b};
    send(type, seq, p, sizeof p);
}

static uint16_t active_mask(void)
{
    uint16_t mask = 0;
    for (uint8_t m = 0; m < JK_MOTOR_COUNT; m++) {
        if (intensity[m] != 0) {
            mask |= (uint16_t)(1u << m);
        }
    }
    return mask;
}

static void send_status(uint8_t seq, uint32_t now)
{
    uint8_t p[11];
    uint32_t up = now - boot_ms;
    p[0] = (uint8_t)up;
    p[1] = (uint8_t)(up >> 8);
    p[2] = (uint8_t)(up >> 16);
    p[3] = (uint8_t)(up >> 24);
    jp_put_u16(p + 4, active_mask());
    jp_put_u16(p + 6, rx_ok);
    jp_put_u16(p + 8, rx_bad);
    p[10] = have_last ? last_seq : 0;
    send(JP_STATUS, seq, p, sizeof p);
}

/* PLAY (after the duplicate check): returns an ACK status (0, 2) or a NAK code + 0x80. */
static uint8_t play(const uint8_t *p, uint8_t n, uint32_t now)
{
    uint16_t lease_field = jp_get_u16(p);
    uint16_t lease = lease_field > JK_MAX_LEASE_MS ? (uint16_t)JK_MAX_LEASE_MS : lease_field;
    uint8_t pairs = (uint8_t)((n - 2u) / 2u);
    const uint8_t *pair = p + 2;

    /* (b) every motor exists, none listed twice */
    uint16_t listed = 0;
    for (uint8_t i = 0; i < pairs; i++) {
        uint8_t m = pair[2 * i];
        if (m >= JK_MOTOR_COUNT || (listed & (uint16_t)(1u << m))) {
            return 0x80 | JP_NAK_BAD_MOTOR;
        }
        listed |= (uint16_t)(1u << m);
    }
    /* (c) motors running right after, (d) each new lease end within max_on_ms of coming on */
    uint16_t after = active_mask();
    uint8_t over_cap = 0;
    for (uint8_t i = 0; i < pairs; i++) {
        uint8_t m = pair[2 * i];
        if (pair[2 * i + 1] == 0 || lease == 0) {
            after &= (uint16_t)~(1u << m);
            continue;
        }
        uint32_t since = intensity[m] != 0 ? on_since[m] : now;
        if ((uint32_t)(now - since) + lease > JK_ON_TIME_CAP_MS) {
            over_cap = 1;
        }
        after |= (uint16_t)(1u << m);
    }
    uint8_t count = 0;
    for (uint16_t a = after; a != 0; a &= (uint16_t)(a - 1u)) {
        count++;
    }
    if (count > JK_MAX_ACTIVE) {
        return 0x80 | JP_NAK_TOO_MANY_ACTIVE;
    }
    if (over_cap) {
        return 0x80 | JP_NAK_ON_TIME_LIMIT;
    }
    /* commit */
    for (uint8_t i = 0; i < pairs; i++) {
        uint8_t m = pair[2 * i];
        uint8_t value = pair[2 * i + 1];
        if (value == 0 || lease == 0) {
            set_motor(m, 0);
            continue;
        }
        if (intensity[m] == 0) {
            on_since[m] = now; /* comes on: a new continuous run */
        }
        lease_end[m] = now + lease;
        set_motor(m, value);
    }
    return lease_field > JK_MAX_LEASE_MS ? JP_ACK_CLAMPED : JP_ACK_EXECUTED;
}

static uint8_t stop(uint8_t motor)
{
    if (motor != JP_STOP_ALL && motor >= JK_MOTOR_COUNT) {
        return 0x80 | JP_NAK_BAD_MOTOR;
    }
    for (uint8_t m = 0; m < JK_MOTOR_COUNT; m++) {
        if (motor == JP_STOP_ALL || motor == m) {
            set_motor(m, 0);
        }
    }
    return JP_ACK_EXECUTED;
}

/* An intact frame (checks 1-4 passed) at time now. */
static void handle(uint8_t len, uint32_t now)
{
    uint8_t type = frame[0] & 0x0Fu;
    uint8_t seq = frame[1];
    const uint8_t *p = frame + 2;
    uint8_t n = (uint8_t)(len - JP_MIN_DECODED);
    rx_ok++;
    last_rx_ms = now;
#ifdef JP_TEST_HANG
    if ((frame[0] >> 4) == JP_VERSION && type == JP_TEST_HANG) {
        for (;;) {
        }
    }
#endif
    uint8_t error = jp_check_command(frame, len); /* checks 5-7 */
    if (error != 0) {
        send_two(JP_NAK, seq, error);
        return;
    }
    switch (type) {
    case JP_HELLO:
        have_last = 0; /* a new session: the host restarts its numbering */
        send_hello(seq);
        return;
    case JP_PING:
        send(JP_PONG, seq, p, n);
        return;
    case JP_STATUS_REQ:
        send_status(seq, now);
        return;
    default: /* PLAY, STOP */
        break;
    }
    if (have_last && seq == last_seq) {
        send_two(JP_ACK, seq, JP_ACK_DUPLICATE);
        return;
    }
    uint8_t result = type == JP_PLAY ? play(p, n, now) : stop(p[0]);
    if (result & 0x80) {
        send_two(JP_NAK, seq, (uint8_t)(result & 0x7Fu));
        return;
    }
    last_seq = seq;
    have_last = 1;
    send_two(JP_ACK, seq, result);
}

void device_boot(uint32_t now_ms, uint8_t cause)
{
    for (uint8_t m = 0; m < JK_MOTOR_COUNT; m++) {
        set_motor(m, 0);
    }
    jp_rx_init(&rx);
    boot_ms = last_rx_ms = now_ms;
    have_last = 0;
    last_seq = 0;
    rx_ok = rx_bad = 0;
    reset_cause = cause;
    send_hello(0);
    flush_reply();
}

void device_tick(uint32_t now)
{
    uint32_t deadline = last_rx_ms + JK_LINK_WATCHDOG_MS;
    uint8_t starved = due(deadline, now);
    for (uint8_t m = 0; m < JK_MOTOR_COUNT; m++) {
        if (intensity[m] != 0 && (starved || due(lease_end[m], now))) {
            set_motor(m, 0);
        }
    }
}

void device_rx(int16_t byte)
{
    if (byte & 0x100) {
        jp_rx_abort(&rx); /* bytes were lost: the frame in progress is broken */
    }
    int r = jp_rx_feed(&rx, (uint8_t)byte, frame);
    if (r == 0) {
        return;
    }
    plat_tick_lock();
    if (r > 0) {
        handle((uint8_t)r, plat_now_ms());
    } else {
        rx_bad++;
    }
    plat_tick_unlock();
    flush_reply();
}

uint8_t device_intensity(uint8_t m)
{
    return intensity[m];
}

uint8_t device_lease_end(uint8_t m, uint32_t *end_ms)
{
    if (intensity[m] == 0) {
        return 0;
    }
    *end_ms = lease_end[m];
    return 1;
}
