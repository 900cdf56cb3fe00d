/*
 * jacket_sim.c - runs the jacket firmware ELF on a simulated ATmega328P (libsimavr), in real time.
 *
 * UART0 is bridged to a pseudo-terminal, so the host driver talks to the real firmware exactly as
 * to a board on /dev/ttyACM0. The bridge is our own, single-threaded one: libsimavrparts'
 * uart_pty (1.6) stops feeding the AVR for good when the host writes more than its 512-byte FIFO
 * holds while the AVR sends nothing (a flood or garbage test wedges it). Bytes enter the
 * simulated UART as fast as its XON/XOFF IRQs allow; the UART clocks them in at the baud rate. Every change of a motor pin (driven
 * high = PORT and DDR bit set) is written as one JSON line with the simulated time in us, and so
 * are the moments the firmware reads a frame delimiter (0x00) from UDR0 ("rx_end": the frame's
 * last byte has arrived) and writes one ("tx_end"). The simulation is throttled to the wall
 * clock; when it cannot keep up it says so ("behind" lines, and max_lag_us at exit).
 *
 * Output (stdout, or --events FILE), one JSON object per line:
 *   {"event":"start","pty":"/dev/pts/7","mcu":"atmega328p","f_cpu":16000000,"motors":[...]}
 *   {"t_us":1234,"motor":0,"pin":"PD2","level":1}
 *   {"t_us":1300,"event":"rx_end"}   {"t_us":1400,"event":"tx_end"}
 *   {"t_us":100000,"event":"time"}   every --heartbeat-ms of simulated time (default 20)
 *   {"t_us":..,"event":"behind","lag_us":25000}
 *   {"t_us":..,"event":"sync","id":7}   answers a line "7" on stdin: every event before it is out
 *   {"t_us":..,"event":"unplug"}  {"t_us":..,"event":"replug","pty":"/dev/pts/9"}
 *                  (SIGUSR1 pulls the USB cable of a bus-powered board: the chip is reset and
 *                  held, its pins go low and the pty hangs up; SIGUSR2 plugs it back: a new pty
 *                  behind the --link path, a power-on reset, HELLO)
 *   {"t_us":..,"event":"exit","reason":"signal","max_lag_us":1200,"tx_dropped":0,
 *    "stack_peak_bytes":96}   (with --stack-from ADDR: the firmware paints free RAM from ADDR
 *                              with 0xC5 at boot; the peak is how deep the stack reached)
 * Library chatter goes to stderr. The pty path is the one printed (no /tmp/simavr-uart0 link,
 * which every simulation on a machine would share).
 */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "avr_extint.h"
#include "avr_ioport.h"
#include "avr_uart.h"
#include "sim_avr.h"
#include "sim_elf.h"
#include "sim_io.h"
#include "sim_irq.h"

#include "config.h"

/* ATmega328P data-space addresses (datasheet, register summary). */
enum { ADDR_DDRB = 0x24, ADDR_PORTB = 0x25, ADDR_DDRC = 0x27, ADDR_PORTC = 0x28,
       ADDR_DDRD = 0x2A, ADDR_PORTD = 0x2B, ADDR_MCUSR = 0x54, ADDR_UDR0 = 0xC6 };

typedef struct {
    int motor;
    char port;
    int bit;
    int level;
} motor_pin_t;

#define X_PIN(i, port, bit) {i, #port[0], bit, 0},
static motor_pin_t pins[] = {JK_MOTOR_MAP(X_PIN)};
#define NPINS ((int)(sizeof pins / sizeof pins[0]))

static avr_t *avr;
static FILE *events;
static avr_irq_t *uart_in;
static int uart_xoff;
static int pty_master = -1, pty_slave = -1;
static char pty_name[64];
/* host -> AVR bytes read from the pty, not yet taken by the UART */
static uint8_t to_avr[4096];
static size_t to_avr_head, to_avr_len;
/* AVR -> host bytes the pty did not take yet (host not reading) */
static uint8_t to_host[1 << 16];
static size_t to_host_len;
static unsigned long long to_host_dropped;
static volatile sig_atomic_t stop_signal, unplug_request, replug_request;
static const char *link_path; /* --link: a stable path to the current pty */
static avr_io_read_t udr_read_orig;
static void *udr_read_param;

static unsigned long long now_us(void)
{
    return avr->cycle * 1000000ull / avr->frequency;
}

static int port_addr(char port, int ddr)
{
    switch (port) {
    case 'B': return ddr ? ADDR_DDRB : ADDR_PORTB;
    case 'C': return ddr ? ADDR_DDRC : ADDR_PORTC;
    default: return ddr ? ADDR_DDRD : ADDR_PORTD;
    }
}

/* Log every motor pin whose driven level differs from the last one logged. */
static void scan_pins(void)
{
    for (int i = 0; i < NPINS; i++) {
        motor_pin_t *p = &pins[i];
        int level = (avr->data[port_addr(p->port, 0)] >> p->bit) & (avr->data[port_addr(p->port, 1)] >> p->bit) & 1;
        if (level != p->level) {
            p->level = level;
            fprintf(events, "{\"t_us\":%llu,\"motor\":%d,\"pin\":\"P%c%d\",\"level\":%d}\n",
                    now_us(), p->motor, p->port, p->bit, level);
        }
    }
}

static void on_port_write(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq; (void)value; (void)param;
    scan_pins();
}

static uint8_t on_udr_read(struct avr_t *a, avr_io_addr_t addr, void *param)
{
    (void)param;
    uint8_t v = udr_read_orig(a, addr, udr_read_param);
    if (v == 0) {
        fprintf(events, "{\"t_us\":%llu,\"event\":\"rx_end\"}\n", now_us());
    }
    return v;
}

static void on_uart_out(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq; (void)param;
    if ((value & 0xFF) == 0) {
        fprintf(events, "{\"t_us\":%llu,\"event\":\"tx_end\"}\n", now_us());
    }
    if (to_host_len < sizeof to_host) {
        to_host[to_host_len++] = (uint8_t)value;
    } else {
        to_host_dropped++; /* the host has not read for 64 KB: like a real board, drop */
    }
}

static void on_uart_xon(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq; (void)value; (void)param;
    uart_xoff = 0;
}

static void on_uart_xoff(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq; (void)value; (void)param;
    uart_xoff = 1;
}

static int pty_open(void)
{
    if (openpty(&pty_master, &pty_slave, pty_name, NULL, NULL) < 0) {
        return -1;
    }
    struct termios tio;
    tcgetattr(pty_slave, &tio);
    cfmakeraw(&tio);
    cfsetispeed(&tio, B115200);
    cfsetospeed(&tio, B115200);
    tcsetattr(pty_slave, TCSANOW, &tio);
    fcntl(pty_master, F_SETFL, fcntl(pty_master, F_GETFL) | O_NONBLOCK);
    /* pty_slave stays open: a host closing and reopening the port (a reconnect) then finds it
     * as before, instead of the master reading EIO. */
    return 0;
}

/* Move bytes between the pty and the UART; called from the simulation loop (one thread). */
static void pty_pump(void)
{
    if (to_avr_len == 0) {
        to_avr_head = 0;
        ssize_t r = read(pty_master, to_avr, sizeof to_avr);
        if (r > 0) {
            to_avr_len = (size_t)r;
        }
    }
    while (to_avr_len > 0 && !uart_xoff) {
        uint8_t byte = to_avr[to_avr_head++];
        to_avr_len--;
        avr_raise_irq(uart_in, byte);
    }
    if (to_host_len > 0) {
        /* the log first: whatever the host reads from the pty, its events are already out */
        fflush(events);
        ssize_t w = write(pty_master, to_host, to_host_len);
        if (w > 0) {
            memmove(to_host, to_host + w, to_host_len - (size_t)w);
            to_host_len -= (size_t)w;
        }
    }
}

/* The library's default sleep callback also sleeps in wall time; we throttle ourselves. */
static void no_sleep(avr_t *a, avr_cycle_count_t how_long) { (void)a; (void)how_long; }

/* Lines on stdin ask for a sync marker: the reader then knows it has seen every earlier event. */
static int exit_on_eof; /* --exit-on-eof: stdin closing means the controlling process is gone */

static void serve_sync(void)
{
    static char line[64];
    static size_t len;
    char c;
    ssize_t r;
    while ((r = read(STDIN_FILENO, &c, 1)) == 1) {
        if (c != '\n') {
            if (len < sizeof line - 1) line[len++] = c;
            continue;
        }
        line[len] = 0;
        fprintf(events, "{\"t_us\":%llu,\"event\":\"sync\",\"id\":%ld}\n", now_us(), strtol(line, NULL, 10));
        fflush(events);
        len = 0;
    }
    if (r == 0 && exit_on_eof) {
        stop_signal = SIGTERM;
    }
}

static void on_signal(int sig) { stop_signal = sig; }
static void on_usr1(int sig) { (void)sig; unplug_request = 1; }
static void on_usr2(int sig) { (void)sig; replug_request = 1; }

static int point_link(void)
{
    if (!link_path) {
        return 0;
    }
    char tmp[4096];
    snprintf(tmp, sizeof tmp, "%s.new", link_path);
    unlink(tmp);
    if (symlink(pty_name, tmp) != 0 || rename(tmp, link_path) != 0) {
        fprintf(stderr, "jacket_sim: cannot link %s to %s: %s\n", link_path, pty_name, strerror(errno));
        return -1;
    }
    return 0;
}

static unsigned long long wall_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (unsigned long long)ts.tv_sec * 1000000ull + (unsigned long long)ts.tv_nsec / 1000ull;
}

static void usage(void)
{
    fprintf(stderr, "usage: jacket_sim [--events FILE] [--max-lag-ms N] [--mcusr HEX] "
                    "[--duration-ms N] [--heartbeat-ms N] [--stack-from HEXADDR] [--link PATH] "
                    "[--exit-on-eof] firmware.elf\n");
    exit(2);
}

int main(int argc, char **argv)
{
    const char *elf = NULL, *events_path = NULL;
    unsigned long long max_lag_us = 20000, duration_us = 0, heartbeat_us = 20000;
    unsigned mcusr = 0x01; /* power-on reset, as a board that was just plugged in */
    unsigned long stack_from = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--events") && i + 1 < argc) events_path = argv[++i];
        else if (!strcmp(argv[i], "--max-lag-ms") && i + 1 < argc) max_lag_us = strtoull(argv[++i], NULL, 10) * 1000ull;
        else if (!strcmp(argv[i], "--duration-ms") && i + 1 < argc) duration_us = strtoull(argv[++i], NULL, 10) * 1000ull;
        else if (!strcmp(argv[i], "--heartbeat-ms") && i + 1 < argc) heartbeat_us = strtoull(argv[++i], NULL, 10) * 1000ull;
        else if (!strcmp(argv[i], "--link") && i + 1 < argc) link_path = argv[++i];
        else if (!strcmp(argv[i], "--exit-on-eof")) exit_on_eof = 1;
        else if (!strcmp(argv[i], "--stack-from") && i + 1 < argc) stack_from = strtoul(argv[++i], NULL, 16) & 0xFFFFul;
        else if (!strcmp(argv[i], "--mcusr") && i + 1 < argc) mcusr = (unsigned)strtoul(argv[++i], NULL, 16);
        else if (argv[i][0] == '-') usage();
        else elf = argv[i];
    }
    if (!elf) usage();

    /* JSON goes to the real stdout (or the file); everything the libraries print goes to stderr. */
    int json_fd = dup(STDOUT_FILENO);
    dup2(STDERR_FILENO, STDOUT_FILENO);
    events = events_path ? fopen(events_path, "w") : fdopen(json_fd, "w");
    if (!events) {
        fprintf(stderr, "jacket_sim: cannot write events to %s: %s\n", events_path ? events_path : "stdout", strerror(errno));
        return 1;
    }
    setvbuf(events, NULL, _IOFBF, 1 << 16);

    elf_firmware_t fw;
    memset(&fw, 0, sizeof fw);
    if (elf_read_firmware(elf, &fw) != 0) {
        fprintf(stderr, "jacket_sim: cannot read firmware %s (build it with make)\n", elf);
        return 1;
    }
    if (!fw.mmcu[0]) strcpy(fw.mmcu, "atmega328p");
    if (!fw.frequency) fw.frequency = 16000000;
    avr = avr_make_mcu_by_name(fw.mmcu);
    if (!avr) {
        fprintf(stderr, "jacket_sim: simavr does not know the MCU %s\n", fw.mmcu);
        return 1;
    }
    avr_init(avr);
    avr_load_firmware(avr, &fw);
    avr->sleep = no_sleep;
    /* simavr polls INT0/INT1 (PD2/PD3, motors 0 and 1) every cycle for "strict" level
     * triggering, even with the interrupts masked; that made a sleeping AVR cost as much host
     * CPU as a busy one. The firmware uses no external interrupts. */
    avr_extint_set_strict_lvl_trig(avr, 0, 0);
    avr_extint_set_strict_lvl_trig(avr, 1, 0);
    avr->data[ADDR_MCUSR] = (uint8_t)mcusr;

    if (pty_open() != 0) {
        fprintf(stderr, "jacket_sim: cannot create a pty: %s\n", strerror(errno));
        return 1;
    }
    if (point_link() != 0) {
        return 1;
    }
    uint32_t uart_flags = 0; /* no stdio dump of the binary stream */
    avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &uart_flags);
    uart_flags &= ~(uint32_t)AVR_UART_FLAG_STDIO;
    avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &uart_flags);
    uart_in = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT), on_uart_out, NULL);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON), on_uart_xon, NULL);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF), on_uart_xoff, NULL);

    avr_io_addr_t udr = AVR_DATA_TO_IO(ADDR_UDR0);
    udr_read_orig = avr->io[udr].r.c;
    udr_read_param = avr->io[udr].r.param;
    if (!udr_read_orig) {
        fprintf(stderr, "jacket_sim: UDR0 has no read handler (simavr UART missing?)\n");
        return 1;
    }
    avr->io[udr].r.c = on_udr_read;

    static const int port_regs[] = {ADDR_DDRB, ADDR_PORTB, ADDR_DDRC, ADDR_PORTC, ADDR_DDRD, ADDR_PORTD};
    for (size_t i = 0; i < sizeof port_regs / sizeof port_regs[0]; i++) {
        avr_irq_register_notify(avr_iomem_getirq(avr, (avr_io_addr_t)port_regs[i], NULL, AVR_IOMEM_IRQ_ALL),
                                on_port_write, NULL);
    }

    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sa.sa_handler = on_usr1;
    sigaction(SIGUSR1, &sa, NULL);
    sa.sa_handler = on_usr2;
    sigaction(SIGUSR2, &sa, NULL);
    signal(SIGPIPE, SIG_IGN);
    fcntl(STDIN_FILENO, F_SETFL, fcntl(STDIN_FILENO, F_GETFL) | O_NONBLOCK);

    fprintf(events, "{\"event\":\"start\",\"pty\":\"%s\",\"link\":\"%s\",\"mcu\":\"%s\",\"f_cpu\":%u,\"elf\":\"%s\",\"motors\":[",
            pty_name, link_path ? link_path : "", fw.mmcu, fw.frequency, elf);
    for (int i = 0; i < NPINS; i++) {
        fprintf(events, "%s{\"motor\":%d,\"pin\":\"P%c%d\"}", i ? "," : "", pins[i].motor, pins[i].port, pins[i].bit);
    }
    fprintf(events, "]}\n");
    fflush(events);
    fprintf(stderr, "jacket_sim: %s on %s\n", elf, pty_name);

    const avr_cycle_count_t batch = avr->frequency / 10000; /* 100 us of simulated time */
    const unsigned long long t0_wall = wall_us();
    const avr_cycle_count_t c0 = avr->cycle;
    int unplugged = 0;
    unsigned long long last_flush = 0, worst_lag = 0, next_beat = heartbeat_us;
    long long last_behind = -1000000; /* wall us of the last "behind" report */
    const char *reason = "signal";
    int state = cpu_Running;
    while (!stop_signal) {
        if (unplug_request) {
            unplug_request = 0;
            if (!unplugged) {
                unplugged = 1;
                avr_reset(avr); /* bus power gone: the chip stops, its pins float (low) */
                scan_pins();
                close(pty_master);
                close(pty_slave); /* the host's port hangs up */
                to_avr_len = to_host_len = 0;
                fprintf(events, "{\"t_us\":%llu,\"event\":\"unplug\"}\n", now_us());
                fflush(events);
            }
        }
        if (replug_request) {
            replug_request = 0;
            if (unplugged && pty_open() == 0 && point_link() == 0) {
                /* the board was off meanwhile: move its clock on with the wall clock */
                unsigned long long wall = wall_us() - t0_wall;
                avr->cycle = c0 + wall * (avr->frequency / 1000000ull);
                avr_reset(avr);
                avr->data[ADDR_MCUSR] = 0x01; /* power-on */
                unplugged = 0;
                fprintf(events, "{\"t_us\":%llu,\"event\":\"replug\",\"pty\":\"%s\"}\n",
                        now_us(), pty_name);
                fflush(events);
            }
        }
        if (unplugged) {
            serve_sync();
            usleep(1000);
            continue;
        }
        avr_cycle_count_t target = avr->cycle + batch;
        while (avr->cycle < target) {
            state = avr_run(avr);
            if (state == cpu_Done || state == cpu_Crashed) break;
        }
        if (state == cpu_Done || state == cpu_Crashed) {
            reason = state == cpu_Done ? "done" : "crashed";
            break;
        }
        scan_pins(); /* catches a reset, which clears the port registers without a write */
        pty_pump();
        serve_sync();
        unsigned long long sim = (avr->cycle - c0) * 1000000ull / avr->frequency;
        unsigned long long wall = wall_us() - t0_wall;
        if (heartbeat_us && sim >= next_beat) {
            fprintf(events, "{\"t_us\":%llu,\"event\":\"time\"}\n", now_us());
            next_beat = sim + heartbeat_us;
        }
        if (sim > wall + 500) {
            fflush(events);
            last_flush = wall;
            usleep((useconds_t)(sim - wall));
        } else {
            unsigned long long lag = wall > sim ? wall - sim : 0;
            if (lag > worst_lag) worst_lag = lag;
            if (lag > max_lag_us && (long long)wall - last_behind > 1000000) {
                fprintf(events, "{\"t_us\":%llu,\"event\":\"behind\",\"lag_us\":%llu}\n", now_us(), lag);
                fprintf(stderr, "jacket_sim: %llu ms behind real time\n", lag / 1000ull);
                last_behind = (long long)wall;
            }
            if (wall - last_flush > 5000) {
                fflush(events);
                last_flush = wall;
            }
        }
        if (duration_us && sim >= duration_us) {
            reason = "duration";
            break;
        }
    }
    long stack_peak = -1;
    if (stack_from && stack_from <= avr->ramend) {
        unsigned long a = stack_from;
        while (a <= avr->ramend && avr->data[a] == 0xC5) a++;
        stack_peak = (long)(avr->ramend + 1 - a);
    }
    fprintf(events, "{\"t_us\":%llu,\"event\":\"exit\",\"reason\":\"%s\",\"max_lag_us\":%llu,\"tx_dropped\":%llu,\"stack_peak_bytes\":%ld}\n",
            now_us(), reason, worst_lag, to_host_dropped, stack_peak);
    fflush(events);
    fprintf(stderr, "jacket_sim: exit (%s), worst lag %llu us\n", reason, worst_lag);
    _exit(state == cpu_Crashed ? 3 : 0);
}
