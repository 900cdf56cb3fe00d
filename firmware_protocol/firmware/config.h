/*
 * config.h - the jacket's build-time configuration: motor pin map, limits, versions.
 *
 * Everything a builder may want to change lives here; each value can also be overridden from
 * the make command line (make CONFIG="-DJK_MAX_ACTIVE=6"). The simavr harness includes this
 * same file, so its pin-change log names motors by the same map the firmware drives.
 * This header is plain C (no avr-libc) so the host harness can include it.
 */
#ifndef JK_CONFIG_H
#define JK_CONFIG_H

#define JK_FW_MAJOR 1
#define JK_FW_MINOR 0

/*
 * Motor pin map: JK_MOTOR(index, port letter, bit). Up to 12 motors, on ports B, C and D.
 * PD0/PD1 are the UART (USB serial on an Uno) and must not be used.
 * Default: Arduino Uno/Nano digital pins D2..D13 = PD2..PD7, PB0..PB5 (D13 also lights the LED).
 */
#ifndef JK_MOTOR_MAP
#define JK_MOTOR_MAP(JK_MOTOR) \
    JK_MOTOR(0, D, 2)  /* Arduino D2  */ \
    JK_MOTOR(1, D, 3)  /* Arduino D3  */ \
    JK_MOTOR(2, D, 4)  /* Arduino D4  */ \
    JK_MOTOR(3, D, 5)  /* Arduino D5  */ \
    JK_MOTOR(4, D, 6)  /* Arduino D6  */ \
    JK_MOTOR(5, D, 7)  /* Arduino D7  */ \
    JK_MOTOR(6, B, 0)  /* Arduino D8  */ \
    JK_MOTOR(7, B, 1)  /* Arduino D9  */ \
    JK_MOTOR(8, B, 2)  /* Arduino D10 */ \
    JK_MOTOR(9, B, 3)  /* Arduino D11 */ \
    JK_MOTOR(10, B, 4) /* Arduino D12 */ \
    JK_MOTOR(11, B, 5) /* Arduino D13 */
#endif

/* Motors driven: the first JK_MOTOR_COUNT entries of the map (1..12). 10 is the reference
 * build of PROTOCOL.md, the one vectors/device.json is recorded with. */
#ifndef JK_MOTOR_COUNT
#define JK_MOTOR_COUNT 10
#endif

/* Longest lease one PLAY may ask for; longer ones are clamped (ACK status 2). */
#ifndef JK_MAX_LEASE_MS
#define JK_MAX_LEASE_MS 2000u
#endif

/* No valid frame for this long -> every motor stops. */
#ifndef JK_LINK_WATCHDOG_MS
#define JK_LINK_WATCHDOG_MS 500u
#endif

/* Supply budget: at most this many motors running at once (NAK too_many_active). */
#ifndef JK_MAX_ACTIVE
#define JK_MAX_ACTIVE 4u
#endif

/* max_on_ms: a motor may not run continuously (renewed back to back) longer (NAK on_time_limit). */
#ifndef JK_ON_TIME_CAP_MS
#define JK_ON_TIME_CAP_MS 10000u
#endif

/* Software PWM: 255 steps of JK_PWM_STEP_TICKS timer1 ticks (0.5 us) = 2.04 ms, i.e. 490 Hz. */
#ifndef JK_PWM_STEP_TICKS
#define JK_PWM_STEP_TICKS 16u
#endif

#endif /* JK_CONFIG_H */
