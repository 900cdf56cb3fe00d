/*
 * hw.c - motor outputs, software PWM, lease timers, link watchdog and UART of the jacket.
 *
 * PWM: Timer1 in CTC mode counts 0.5 us ticks over a 255-step period (2.04 ms, 490 Hz with the
 * default 16-tick step). At the period start (COMPA) every motor pin with a duty > 0 goes high;
 * COMPB then walks a sorted list of switch-off edges, one per distinct duty, so the CPU takes at
 * most 13 interrupts per period instead of 255. Duty d (0..255) is high for d/255 of the period.
 * The main loop builds a new schedule in the spare buffer and the COMPA interrupt swaps it in, so
 * an intensity change lands at the next period start (<= 2.04 ms).
 *
 * Time: Timer0 ticks every 1 ms and runs device_tick() (leases, link watchdog); a motor that
 * stops there has its pin forced low in that same interrupt, not at the next PWM period. The
 * `live` masks gate the period-start switch-on, so a stopped motor stays off even if a schedule
 * built before its stop is still waiting to be swapped in.
 */
#include "hw.h"

#include "device.h"

#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <util/atomic.h>

/* ---- pin map (from config.h) ---------------------------------------------------------- */

enum { PIDX_B = 0, PIDX_C = 1, PIDX_D = 2, NPORTS = 3 };

#define X_COUNT(i, port, bit) +1
#define X_PORT(i, port, bit) [i] = PIDX_##port,
#define X_BIT(i, port, bit) [i] = (uint8_t)(1u << (bit)),
/* only the first JK_MOTOR_COUNT entries of the map are driven */
#define X_MASK_B(i, port, bit) | ((i) < JK_MOTOR_COUNT && PIDX_##port == PIDX_B ? (1u << (bit)) : 0u)
#define X_MASK_C(i, port, bit) | ((i) < JK_MOTOR_COUNT && PIDX_##port == PIDX_C ? (1u << (bit)) : 0u)
#define X_MASK_D(i, port, bit) | ((i) < JK_MOTOR_COUNT && PIDX_##port == PIDX_D ? (1u << (bit)) : 0u)

_Static_assert(JK_MOTOR_COUNT >= 1 && JK_MOTOR_COUNT <= (0 JK_MOTOR_MAP(X_COUNT)),
               "JK_MOTOR_COUNT must be 1..the entries of JK_MOTOR_MAP");
_Static_assert(((0 JK_MOTOR_MAP(X_MASK_D)) & 0x03u) == 0, "PD0/PD1 are the UART");
_Static_assert(((0 JK_MOTOR_MAP(X_MASK_C)) & 0xC0u) == 0, "PC6 is RESET, PC7 does not exist");
_Static_assert(((0 JK_MOTOR_MAP(X_MASK_B)) & 0xC0u) == 0, "PB6/PB7 are the crystal");

static const uint8_t motor_port[] = {JK_MOTOR_MAP(X_PORT)};
static const uint8_t motor_bit[] = {JK_MOTOR_MAP(X_BIT)};
#define MASK_B ((uint8_t)(0 JK_MOTOR_MAP(X_MASK_B)))
#define MASK_C ((uint8_t)(0 JK_MOTOR_MAP(X_MASK_C)))
#define MASK_D ((uint8_t)(0 JK_MOTOR_MAP(X_MASK_D)))

/* ---- output state (shared with the interrupts) ------------------------------------------ */

static volatile uint8_t live[NPORTS]; /* pins allowed on at the period start */
static volatile uint8_t pwm_dirty;
static volatile uint32_t uptime_ms;

/* ---- PWM schedule ------------------------------------------------------------------------ */

#define PWM_TOP ((uint16_t)(255u * JK_PWM_STEP_TICKS - 1u))
_Static_assert(255ul * JK_PWM_STEP_TICKS <= 65535ul, "PWM period must fit Timer1");

typedef struct {
    uint8_t on[NPORTS];
    uint8_t n;
    uint16_t t[JK_MOTOR_COUNT];
    uint8_t clr[JK_MOTOR_COUNT][NPORTS];
} pwm_sched_t;

static pwm_sched_t sched[2];
static volatile uint8_t sched_cur;
static volatile uint8_t sched_pending;
static uint8_t edge_idx; /* interrupt-only */

/* device.c's hook: motor m changed intensity. Interrupt or main context. */
void plat_motor_set(uint8_t m, uint8_t value)
{
    uint8_t bit = motor_bit[m];
    uint8_t port = motor_port[m];
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE)
    {
        if (value == 0) {
            /* off now, not at the next PWM period */
            switch (port) {
            case PIDX_B: PORTB &= (uint8_t)~bit; break;
            case PIDX_C: PORTC &= (uint8_t)~bit; break;
            default: PORTD &= (uint8_t)~bit; break;
            }
            live[port] &= (uint8_t)~bit;
        } else {
            live[port] |= bit;
        }
        pwm_dirty = 1;
    }
}

/* Switch off every edge that is due; arm COMPB for the next one. Interrupt context. */
static inline void run_edges(const pwm_sched_t *s)
{
    while (edge_idx < s->n) {
        uint16_t t = s->t[edge_idx];
        OCR1B = t;
        if (TCNT1 < t) {
            return; /* the compare match is still ahead */
        }
        PORTB &= (uint8_t)~s->clr[edge_idx][PIDX_B];
        PORTC &= (uint8_t)~s->clr[edge_idx][PIDX_C];
        PORTD &= (uint8_t)~s->clr[edge_idx][PIDX_D];
        edge_idx++;
    }
    OCR1B = 0xFFFFu; /* above TOP: no more matches this period */
}

ISR(TIMER1_COMPA_vect)
{
    if (sched_pending) {
        sched_cur ^= 1u;
        sched_pending = 0;
    }
    const pwm_sched_t *s = &sched[sched_cur];
    PORTB = (uint8_t)((PORTB & (uint8_t)~MASK_B) | (s->on[PIDX_B] & live[PIDX_B]));
    PORTC = (uint8_t)((PORTC & (uint8_t)~MASK_C) | (s->on[PIDX_C] & live[PIDX_C]));
    PORTD = (uint8_t)((PORTD & (uint8_t)~MASK_D) | (s->on[PIDX_D] & live[PIDX_D]));
    edge_idx = 0;
    run_edges(s);
}

ISR(TIMER1_COMPB_vect)
{
    run_edges(&sched[sched_cur]);
}

void hw_pwm_update(void)
{
    if (!pwm_dirty || sched_pending) {
        return; /* nothing changed, or the last schedule is not swapped in yet */
    }
    uint8_t duty[JK_MOTOR_COUNT];
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE)
    {
        pwm_dirty = 0;
        for (uint8_t m = 0; m < JK_MOTOR_COUNT; m++) {
            duty[m] = device_intensity(m);
        }
    }
    pwm_sched_t *s = &sched[sched_cur ^ 1u];
    s->n = 0;
    for (uint8_t p = 0; p < NPORTS; p++) {
        s->on[p] = 0;
    }
    for (uint8_t m = 0; m < JK_MOTOR_COUNT; m++) {
        uint8_t d = duty[m];
        if (d == 0) {
            continue;
        }
        s->on[motor_port[m]] |= motor_bit[m];
        if (d == 255) {
            continue; /* on for the whole period: no edge */
        }
        /* high from the period start (TOP) for d steps: edge at d*step - 1 */
        uint16_t t = (uint16_t)((uint16_t)d * JK_PWM_STEP_TICKS - 1u);
        uint8_t i = 0;
        while (i < s->n && s->t[i] < t) {
            i++;
        }
        if (i == s->n || s->t[i] != t) { /* insert a new edge at i */
            for (uint8_t k = s->n; k > i; k--) {
                s->t[k] = s->t[k - 1];
                for (uint8_t p = 0; p < NPORTS; p++) {
                    s->clr[k][p] = s->clr[k - 1][p];
                }
            }
            s->t[i] = t;
            for (uint8_t p = 0; p < NPORTS; p++) {
                s->clr[i][p] = 0;
            }
            s->n++;
        }
        s->clr[i][motor_port[m]] |= motor_bit[m];
    }
    sched_pending = 1; /* atomic byte store; COMPA swaps at the next period start */
}

/* ---- outputs and the 1 ms tick -------------------------------------------------------------- */

void hw_outputs_off(void)
{
    PORTB &= (uint8_t)~MASK_B;
    PORTC &= (uint8_t)~MASK_C;
    PORTD &= (uint8_t)~MASK_D;
    DDRB |= MASK_B;
    DDRC |= MASK_C;
    DDRD |= MASK_D;
}

static volatile uint8_t tick_locked;
static volatile uint8_t ticks_owed; /* ticks that fell due while locked */

ISR(TIMER0_COMPA_vect)
{
    uint32_t now = uptime_ms + 1u;
    uptime_ms = now;
    if (tick_locked) {
        ticks_owed++;
        return;
    }
    device_tick(now); /* leases ending now, the link watchdog */
}

/* The lock never masks the timer interrupt (a masked interrupt whose flag rises is lost in
 * simavr, and a second tick would be lost on silicon): a locked tick is counted and run at the
 * unlock, in order, each with its own time. PWM and UART are never held off. */
void plat_tick_lock(void)
{
    tick_locked = 1;
}

void plat_tick_unlock(void)
{
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE)
    {
        while (ticks_owed != 0) {
            ticks_owed--;
            device_tick(uptime_ms - ticks_owed);
        }
        tick_locked = 0;
    }
}

/* The last millisecond device_tick has run for (ticks owed under the lock are not yet). */
uint32_t plat_now_ms(void)
{
    uint32_t v;
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { v = uptime_ms - ticks_owed; }
    return v;
}

void plat_tx(const uint8_t *buf, uint8_t len)
{
    hw_tx(buf, len);
}

/* ---- UART: 115200 8N1, receive and transmit rings ------------------------------------------ */

#define RX_SIZE 64u
#define TX_SIZE 64u
static volatile uint8_t rx_buf[RX_SIZE];
static volatile uint8_t rx_lost_before[RX_SIZE / 8]; /* bit i: bytes were lost before rx_buf[i] */
static volatile uint8_t rx_head, rx_tail;            /* head: ISR writes; tail: main reads */
static volatile uint8_t rx_discarding;               /* lost bytes; waiting for a 0x00 */
static volatile uint8_t tx_buf[TX_SIZE];
static volatile uint8_t tx_head, tx_tail;

ISR(USART_RX_vect)
{
    uint8_t status = UCSR0A;
    uint8_t byte = UDR0;
    uint8_t next = (uint8_t)((rx_head + 1u) & (RX_SIZE - 1u));
    if (status & (_BV(FE0) | _BV(DOR0))) {
        rx_discarding = 1; /* a broken or missed byte: the frame around it is lost */
        if (byte != 0) {
            return;
        }
    }
    if (next == rx_tail) {
        rx_discarding = 1; /* ring full: drop */
        return;
    }
    if (rx_discarding) {
        if (byte != 0) {
            return; /* drop the rest of the broken frame */
        }
        rx_discarding = 0; /* this delimiter ends the broken frame: mark it */
        rx_lost_before[rx_head >> 3] |= (uint8_t)(1u << (rx_head & 7u));
    } else {
        rx_lost_before[rx_head >> 3] &= (uint8_t)~(1u << (rx_head & 7u));
    }
    rx_buf[rx_head] = byte;
    rx_head = next;
}

int16_t hw_rx_pop(void)
{
    uint8_t tail = rx_tail;
    if (tail == rx_head) {
        return -1;
    }
    int16_t v = rx_buf[tail];
    if (rx_lost_before[tail >> 3] & (uint8_t)(1u << (tail & 7u))) {
        v |= 0x100;
    }
    rx_tail = (uint8_t)((tail + 1u) & (RX_SIZE - 1u));
    return v;
}

ISR(USART_UDRE_vect)
{
    if (tx_tail == tx_head) {
        UCSR0B &= (uint8_t)~_BV(UDRIE0);
        return;
    }
    UDR0 = tx_buf[tx_tail];
    tx_tail = (uint8_t)((tx_tail + 1u) & (TX_SIZE - 1u));
}

void hw_tx(const uint8_t *buf, uint8_t len)
{
    for (uint8_t i = 0; i < len; i++) {
        uint8_t next = (uint8_t)((tx_head + 1u) & (TX_SIZE - 1u));
        while (next == tx_tail) {
            /* ring full: the UDRE interrupt drains it (a byte per 87 us) */
        }
        tx_buf[tx_head] = buf[i];
        tx_head = next;
        UCSR0B |= _BV(UDRIE0); /* main-loop only writer of UCSR0B besides the ISR clearing */
    }
}

/* ---- init and idle ------------------------------------------------------------------------ */

void hw_init(void)
{
    /* Timer1: CTC on OCR1A, clk/8 = 2 MHz (0.5 us ticks). */
    TCCR1A = 0;
    TCCR1B = _BV(WGM12) | _BV(CS11);
    OCR1A = PWM_TOP;
    OCR1B = 0xFFFFu;
    TIMSK1 = _BV(OCIE1A) | _BV(OCIE1B);

    /* Timer0: CTC, clk/64 = 250 kHz, 250 counts = 1 ms. */
    TCCR0A = _BV(WGM01);
    TCCR0B = _BV(CS01) | _BV(CS00);
    OCR0A = 249;
    TIMSK0 = _BV(OCIE0A);

    /* UART0: 115200 baud with U2X (UBRR 16: 2.1 % off, as on every Arduino at 16 MHz), 8N1. */
    UCSR0A = _BV(U2X0);
    UBRR0 = 16;
    UCSR0C = _BV(UCSZ01) | _BV(UCSZ00);
    UCSR0B = _BV(RXEN0) | _BV(TXEN0) | _BV(RXCIE0);

    sei();
}

void hw_idle(void)
{
    set_sleep_mode(SLEEP_MODE_IDLE);
    cli();
    if (rx_tail == rx_head && !(pwm_dirty && !sched_pending)) {
        sleep_enable();
        sei(); /* the instruction after sei runs before any interrupt: no lost wake-up */
        sleep_cpu();
        sleep_disable();
    }
    sei();
}
