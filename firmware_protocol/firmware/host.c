/*
 * host.c - the firmware's portable parts (protocol.c, device.c) as a host library for the tests.
 *
 * Implements device.h's platform hooks on a simulated millisecond clock and exposes a small
 * C API that pytest drives through ctypes: the codec against vectors/frames.json and broken.json,
 * and the device against the sessions of vectors/device.json (bytes in at a time, exact bytes
 * out, motor states and every intensity change at its millisecond). Not linked into the AVR image.
 */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "device.h"
#include "protocol.h"

static uint32_t now_ms;
static uint8_t tx[4096];
static size_t tx_len;
#define MAX_CHANGES 1024
static uint32_t change_t[MAX_CHANGES];
static uint8_t change_m[MAX_CHANGES], change_v[MAX_CHANGES];
static size_t n_changes;

void plat_motor_set(uint8_t m, uint8_t intensity)
{
    if (n_changes < MAX_CHANGES) {
        change_t[n_changes] = now_ms;
        change_m[n_changes] = m;
        change_v[n_changes] = intensity;
        n_changes++;
    }
}

void plat_tx(const uint8_t *buf, uint8_t len)
{
    if (tx_len + len <= sizeof tx) {
        memcpy(tx + tx_len, buf, len);
        tx_len += len;
    }
}

void plat_tick_lock(void) {}
void plat_tick_unlock(void) {}
uint32_t plat_now_ms(void) { return now_ms; }

/* ---- device ---- */

int jkh_motor_count(void) { return JK_MOTOR_COUNT; }

/* The build's limits, in HELLO order: max_lease_ms, link_watchdog_ms, max_active, max_on_ms. */
void jkh_limits(uint32_t *out)
{
    out[0] = JK_MAX_LEASE_MS;
    out[1] = JK_LINK_WATCHDOG_MS;
    out[2] = JK_MAX_ACTIVE;
    out[3] = JK_ON_TIME_CAP_MS;
}

void jkh_boot(uint32_t t_ms, uint8_t reset_cause)
{
    now_ms = t_ms;
    tx_len = 0;
    n_changes = 0;
    device_boot(t_ms, reset_cause);
}

/* Run the 1 ms tick for every millisecond up to and including t_ms (as the AVR timer does). */
void jkh_advance(uint32_t t_ms)
{
    while ((int32_t)(t_ms - now_ms) > 0) {
        now_ms++;
        device_tick(now_ms);
    }
}

void jkh_feed(const uint8_t *data, size_t len)
{
    for (size_t i = 0; i < len; i++) {
        device_rx(data[i]);
    }
}

size_t jkh_take_tx(uint8_t *out, size_t cap)
{
    size_t n = tx_len < cap ? tx_len : cap;
    memcpy(out, tx, n);
    tx_len = 0;
    return n;
}

size_t jkh_take_changes(uint32_t *t, uint8_t *m, uint8_t *v, size_t cap)
{
    size_t n = n_changes < cap ? n_changes : cap;
    for (size_t i = 0; i < n; i++) {
        t[i] = change_t[i];
        m[i] = change_m[i];
        v[i] = change_v[i];
    }
    n_changes = 0;
    return n;
}

/* Motor m: returns its intensity; *lease_end_ms is set when it runs. */
int jkh_motor(uint8_t m, uint32_t *lease_end_ms)
{
    if (!device_lease_end(m, lease_end_ms)) {
        return 0;
    }
    return device_intensity(m);
}

/* ---- codec: a fresh receiver over a whole byte stream ---- */

/* Feeds data to a new jp_rx_t; for each segment that completes, results[k] is the decoded
 * length (> 0, frame copied to frames + 32 k) or a negative enum jp_drop. Returns k. */
size_t jkh_rx_stream(const uint8_t *data, size_t len, int *results, uint8_t *frames, size_t cap)
{
    jp_rx_t rx;
    jp_rx_init(&rx);
    size_t k = 0;
    uint8_t out[JP_MAX_DECODED];
    for (size_t i = 0; i < len && k < cap; i++) {
        int r = jp_rx_feed(&rx, data[i], out);
        if (r != 0) {
            results[k] = r;
            if (r > 0) {
                memcpy(frames + JP_MAX_DECODED * k, out, (size_t)r);
            }
            k++;
        }
    }
    return k;
}
