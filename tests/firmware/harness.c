/* harness.c: runs snakec firmware on a simulated ATmega2560 (simavr) against a
 * first-order pneumatic plant, for the firmware tests (tests/firmware.rs) and for a
 * host program talking to the simulated board over a pseudo-terminal.
 *
 * Each channel's chamber pressure follows dP/dt = (u·Ps − P)/tau, u = duty/255, where
 * the duty is the firmware's commanded duty read from its RAM array g_duty (simavr
 * 1.6 does not drive the pins of phase-correct PWM on timers 3/4/5). The pressure is
 * turned into the sensor voltage Vout = 5 V·(0.8·P/Pmax + 0.1) on the channel's ADC
 * input. Commands are typed into UART0 at given times; a fault injection forces one
 * ADC input to a fixed voltage from a given time on.
 *
 * usage: harness fw.elf --ms N --duty-addr HEX --adc 0,1,2,3 --fs-kpa F
 *                [--supply-kpa S] [--tau-ms T] [--cmd MS:TEXT]... [--fault MS:CH:MV]
 *                [--busy-addr HEX]   (prints the firmware's longest tick at the end)
 *                [--step A0:A1,A2:A3,...]   (stepper STEP:DIR pins as port letter + bit:
 *                 rising STEP edges are counted, +1 with DIR high, -1 with DIR low, and
 *                 "E <us> counted n0,n1,..." is printed every 10 ms and at the end)
 *                [--baud N]   (the receive wire's rate, default 115200)
 *                [--noise MS:COUNT:SEED]...   (from MS, COUNT random bytes 1-255)
 *                [--leak MS:CH:TAU_MS]...   (from MS, channel CH also leaks:
 *                 dP/dt = (u·Ps − P)/tau − P/TAU_MS)
 *                [--supply-loss MS]   (from MS, Ps = 0 on every channel)
 *                [--pty LINK]   (UART0 as a pseudo-terminal, LINK a symlink to it)
 *                [--realtime]   (pace simulated time to the wall clock; --pty implies it)
 *                [--flip K]   (flip bit 0 of every K-th byte the host writes to the pty,
 *                 printing "E <us> flipped byte <n>": a corrupting cable)
 * stdout (line-buffered): "U <us> <line>" for every UART0 line (CR/LF stripped), and
 *         events "E <us> <what>": sent <text>, fault_injected, first_duty_nonzero,
 *         all_duties_zero and duty_nonzero_after_fault (after a --fault, --leak or
 *         --supply-loss is injected), counted, busy_max_us=, and
 *         noise_done, leak_injected ch=<CH> tau_ms=<TAU>, supply_lost,
 *         reset mcusr=0x<MCUSR after the reset> (any reset after the start, e.g. the
 *         watchdog's: simavr sets WDRF, 0x08, then), pty <slave path>,
 *         warning realtime_behind lag_ms=<ms> (once), pty_output_dropped (once),
 *         signal <n> (stopped by SIGTERM/SIGINT: stdout is flushed, exit code 0).
 *
 * The receive wire: every byte into UART0 (a --cmd line plus '\n', --noise, the pty)
 * goes through one queue and is raised one byte per 10 bit times at --baud, and only
 * while simavr's UART has room (its 64-entry FIFO drops bytes while full: we hold them
 * from UART_IRQ_OUT_XOFF to UART_IRQ_OUT_XON; simavr 1.6 empties it at 11 bit times a
 * byte, so a long stream pauses once it fills). Sources are typed whole, in the order
 * they start: a --cmd due during noise is typed after the noise. "sent" is printed
 * when a line's first byte is raised.
 *
 * --noise's generator is xorshift64 (x ^= x<<13; x ^= x>>7; x ^= x<<17) from
 * state SEED (decimal or 0x hex; 0 is taken as 0x9E3779B97F4A7C15), each byte
 * x % 255 + 1 of the new state, the same as tests/firmware.rs's noise.
 *
 * --pty: the harness holds the slave open in raw mode all run (no echo of the
 * firmware's output into its own input; no hangup when the host closes and reopens),
 * prints "E 0 pty <slave>" at once, and removes LINK at the end. Firmware output goes
 * to the master as well as to stdout; output nobody reads is dropped beyond ~3 KiB
 * (as a closed port loses it), so a host that opens late gets the banner of a quiet
 * board but not seconds of stale telemetry. Host bytes take the receive wire. The
 * run is paced to real time (never ahead of the wall clock by more than a plant step,
 * 0.1 ms) and still ends at --ms.
 *
 * simavr's per-cycle polling of low INTn pins is turned off (edge_only_extint): it
 * cost ~6x in speed and the firmware uses no external interrupt. */
#define _GNU_SOURCE /* posix_openpt, ptsname_r, cfmakeraw */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>
#include <sys/ioctl.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>
#include <simavr/avr_uart.h>
#include <simavr/avr_adc.h>
#include <simavr/avr_ioport.h>
#include <simavr/avr_extint.h>
#include <stdint.h>

#define MAXCH 16
#define MAXCMD 1024
#define MAXNOISE 64

static avr_t *avr;

/* Stepper pulse counting. */
#define MAXSTEP 32
static int nstep;
static int step_count[MAXSTEP];
static int dir_level[MAXSTEP];

static void dir_changed(struct avr_irq_t *irq, uint32_t value, void *param) {
    (void)irq;
    dir_level[(intptr_t)param] = value != 0;
}

static void step_changed(struct avr_irq_t *irq, uint32_t value, void *param) {
    (void)irq;
    int i = (int)(intptr_t)param;
    if (value) step_count[i] += dir_level[i] ? 1 : -1;
}

static void print_counts(void) {
    printf("E %.0f counted ", (double)avr->cycle / 16.0);
    for (int i = 0; i < nstep; i++) printf(i ? ",%d" : "%d", step_count[i]);
    printf("\n");
}
static char line[512];
static int line_len;

/* simavr logs "Loaded ..." to stdout by default: keep stdout for the UART. */
static void to_stderr(avr_t *a, const int level, const char *fmt, va_list ap) {
    (void)a;
    /* Only errors: simavr warns on every PWM register write of timers 3/4/5. */
    if (level <= LOG_ERROR) vfprintf(stderr, fmt, ap);
}

static double now_us(void) { return (double)avr->cycle / 16.0; }

/* The pty: master for the host's bytes, our own slave fd held open in raw mode. */
static int pty_master = -1, pty_slave = -1;
static int pty_dropped;

static void uart_out(struct avr_irq_t *irq, uint32_t value, void *param) {
    (void)irq; (void)param;
    char c = (char)(value & 0xff);
    if (pty_master >= 0 && write(pty_master, &c, 1) != 1 && !pty_dropped++)
        printf("E %.0f pty_output_dropped\n", now_us()); /* the kernel's buffers are full */
    if (c == '\n') {
        line[line_len] = 0;
        printf("U %.0f %s\n", now_us(), line);
        line_len = 0;
    } else if (c != '\r' && line_len < (int)sizeof(line) - 1) {
        line[line_len++] = c;
    }
}

/* The receive wire: a queue of segments typed one byte at a time. */
enum { SEG_CMD, SEG_NOISE, SEG_PTY };
typedef struct {
    int kind;
    const char *text; /* SEG_CMD: the line; '\n' follows it */
    size_t pos;
    uint64_t left; /* SEG_NOISE, SEG_PTY: bytes still to type */
    uint64_t x;    /* SEG_NOISE: xorshift64 state */
} seg_t;
#define MAXSEG 4096
static seg_t segq[MAXSEG];
static int seg_head, seg_n;
static uint8_t pty_in[4096]; /* host bytes read from the master, not yet typed */
static int pin_head, pin_n;
static int xoff;              /* simavr's receive FIFO is full */
static double rx_next;        /* cycle from which the wire is free */
static double byte_cycles;    /* 10 bit times at the baud */
static avr_irq_t *uart_in;
static long flip_every, pty_bytes; /* --flip: corrupt every K-th host byte */

static void uart_xoff(struct avr_irq_t *irq, uint32_t value, void *param) {
    (void)irq; (void)param;
    xoff = value != 0;
}
static void uart_xon(struct avr_irq_t *irq, uint32_t value, void *param) {
    (void)irq; (void)param; (void)value;
    xoff = 0;
}

static seg_t *seg_push(int kind) {
    if (seg_n == MAXSEG) return NULL;
    seg_t *s = &segq[(seg_head + seg_n++) % MAXSEG];
    memset(s, 0, sizeof *s);
    s->kind = kind;
    return s;
}

/* Types the next byte if the wire is free and the UART has room. */
static void wire_pump(void) {
    if (!seg_n || xoff || (double)avr->cycle < rx_next) return;
    seg_t *s = &segq[seg_head];
    uint8_t b;
    int done;
    if (s->kind == SEG_CMD) {
        if (s->pos == 0) printf("E %.0f sent %s\n", now_us(), s->text);
        b = s->text[s->pos] ? (uint8_t)s->text[s->pos] : '\n';
        done = !s->text[s->pos++];
    } else if (s->kind == SEG_NOISE) {
        s->x ^= s->x << 13;
        s->x ^= s->x >> 7;
        s->x ^= s->x << 17;
        b = (uint8_t)(s->x % 255 + 1);
        done = --s->left == 0;
        if (done) printf("E %.0f noise_done\n", now_us());
    } else {
        b = pty_in[pin_head];
        pin_head = (pin_head + 1) % (int)sizeof pty_in;
        pin_n--;
        if (flip_every > 0 && ++pty_bytes % flip_every == 0) {
            b ^= 0x01; /* one bit, as line noise would: a CRC-8 always catches it */
            printf("E %.0f flipped byte %ld\n", now_us(), pty_bytes);
        }
        done = --s->left == 0;
    }
    if (done) {
        seg_head = (seg_head + 1) % MAXSEG;
        seg_n--;
    }
    if (rx_next < (double)avr->cycle) rx_next = (double)avr->cycle;
    rx_next += byte_cycles;
    avr_raise_irq(uart_in, b); /* may call uart_xoff: this byte was still taken */
}

/* Moves what the host wrote into the wire's queue, as far as there is room. */
static void pty_service(void) {
    while (pin_n < (int)sizeof pty_in) {
        int tail = (pin_head + pin_n) % (int)sizeof pty_in;
        int room = tail < pin_head ? pin_head - tail : (int)sizeof pty_in - tail; /* contiguous */
        seg_t *last = seg_n ? &segq[(seg_head + seg_n - 1) % MAXSEG] : NULL;
        if (!(last && last->kind == SEG_PTY) && seg_n == MAXSEG) return;
        ssize_t n = read(pty_master, pty_in + tail, (size_t)room);
        if (n <= 0) return; /* EAGAIN: nothing more now */
        if (!(last && last->kind == SEG_PTY)) last = seg_push(SEG_PTY);
        last->left += (uint64_t)n;
        pin_n += (int)n;
    }
}

/* Output that waits unread in the slave (no host, or a host that stopped reading) is
 * dropped down to 1 KiB once it passes 3 KiB, the oldest first. */
static void pty_drain(void) {
    int n = 0;
    char junk[4096];
    if (ioctl(pty_slave, FIONREAD, &n) == 0 && n > 3072) {
        ssize_t r = read(pty_slave, junk, (size_t)(n - 1024));
        (void)r;
    }
}

static int pty_open(const char *link, char *slave_name, size_t size) {
    pty_master = posix_openpt(O_RDWR | O_NOCTTY);
    if (pty_master < 0 || grantpt(pty_master) || unlockpt(pty_master) ||
        ptsname_r(pty_master, slave_name, size)) return -1;
    pty_slave = open(slave_name, O_RDWR | O_NOCTTY);
    if (pty_slave < 0) return -1;
    struct termios t;
    if (tcgetattr(pty_slave, &t)) return -1;
    cfmakeraw(&t); /* cooked mode's ECHO would feed the firmware its own output */
    cfsetspeed(&t, B115200);
    if (tcsetattr(pty_slave, TCSANOW, &t)) return -1;
    fcntl(pty_master, F_SETFL, fcntl(pty_master, F_GETFL) | O_NONBLOCK);
    fcntl(pty_slave, F_SETFL, fcntl(pty_slave, F_GETFL) | O_NONBLOCK);
    if (unlink(link) && errno != ENOENT) return -1;
    return symlink(slave_name, link);
}

/* Real time. */
static struct timespec wall0;
static double wall_us(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (t.tv_sec - wall0.tv_sec) * 1e6 + (t.tv_nsec - wall0.tv_nsec) / 1e3;
}

/* Sleeps until the wall clock reaches simulated time (called every plant step). */
static void pace(void) {
    static int warned;
    double sim = now_us(), ahead = sim - wall_us();
    if (ahead > 0) {
        long long ns = (long long)(sim * 1e3) + wall0.tv_nsec;
        struct timespec at = {wall0.tv_sec + (time_t)(ns / 1000000000), (long)(ns % 1000000000)};
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &at, NULL); /* a signal ends it */
    } else if (-ahead > 100e3 && !warned) {
        warned = 1;
        printf("E %.0f warning realtime_behind lag_ms=%.0f\n", sim, -ahead / 1e3);
        fprintf(stderr, "[harness] simulation is %.0f ms behind real time\n", -ahead / 1e3);
    }
}

/* Resets after the start: simavr calls the core's reset hook from avr_reset(). */
static void (*mcu_reset)(avr_t *);
static int resets;
static void on_reset(avr_t *a) {
    if (mcu_reset) mcu_reset(a);
    resets++;
    xoff = 0; /* the UART's FIFO is emptied by the same reset */
}

/* simavr polls an INTn pin every cycle while it is low and its ISC is 00 (the reset
 * value), interrupt enabled or not: valve pins 2 and 3 (PE4, PE5 = INT4, INT5) at low
 * made the simulation ~6x slower. A level INTn then acts as an edge; the firmware uses
 * none. Every reset turns the polling back on. */
static void edge_only_extint(void) {
    for (int i = 0; i < EXTINT_COUNT; i++) avr_extint_set_strict_lvl_trig(avr, i, 0);
}

static volatile sig_atomic_t stop_signal;
static void on_signal(int s) { stop_signal = s; }

int main(int argc, char **argv) {
    if (argc < 2) { fprintf(stderr, "usage: see harness.c\n"); return 2; }
    setvbuf(stdout, NULL, _IOLBF, 0); /* events can be read live */
    double max_ms = 1000, fs_kpa = 689.475729, supply_kpa = 344.7, tau_ms = 50;
    unsigned duty_addr = 0, busy_addr = 0;
    int adc[MAXCH], nch = 0;
    double cmd_ms[MAXCMD]; char *cmd_text[MAXCMD]; int ncmd = 0;
    double fault_ms = -1; int fault_ch = -1; int fault_mv = 0;
    double noise_ms[MAXNOISE]; uint64_t noise_count[MAXNOISE], noise_seed[MAXNOISE]; int nnoise = 0;
    double leak_ms[MAXCH]; int leak_ch[MAXCH]; double leak_tau[MAXCH]; int nleak = 0;
    double supply_loss_ms = -1;
    double baud = 115200;
    const char *pty_link = NULL;
    int realtime = 0;
    char *step_spec = NULL;
    for (int i = 2; i < argc; i += 2) {
        const char *k = argv[i];
        if (!strcmp(k, "--realtime")) { realtime = 1; i--; continue; } /* takes no value */
        if (i + 1 >= argc) break;
        const char *v = argv[i + 1];
        if (!strcmp(k, "--ms")) max_ms = atof(v);
        else if (!strcmp(k, "--duty-addr")) duty_addr = (unsigned)strtoul(v, NULL, 16);
        else if (!strcmp(k, "--step")) step_spec = strdup(v);
        else if (!strcmp(k, "--busy-addr")) busy_addr = (unsigned)strtoul(v, NULL, 16);
        else if (!strcmp(k, "--fs-kpa")) fs_kpa = atof(v);
        else if (!strcmp(k, "--supply-kpa")) supply_kpa = atof(v);
        else if (!strcmp(k, "--tau-ms")) tau_ms = atof(v);
        else if (!strcmp(k, "--adc")) {
            char *s = strdup(v);
            for (char *t = strtok(s, ","); t && nch < MAXCH; t = strtok(NULL, ",")) adc[nch++] = atoi(t);
        } else if (!strcmp(k, "--cmd") && ncmd < MAXCMD) {
            char *colon = strchr(v, ':');
            if (!colon) { fprintf(stderr, "bad --cmd %s\n", v); return 2; }
            cmd_ms[ncmd] = atof(v);
            cmd_text[ncmd++] = colon + 1;
        } else if (!strcmp(k, "--fault")) {
            if (sscanf(v, "%lf:%d:%d", &fault_ms, &fault_ch, &fault_mv) != 3) { fprintf(stderr, "bad --fault\n"); return 2; }
        } else if (!strcmp(k, "--baud")) {
            baud = atof(v);
            if (baud <= 0) { fprintf(stderr, "bad --baud %s\n", v); return 2; }
        } else if (!strcmp(k, "--noise") && nnoise < MAXNOISE) {
            char *end;
            noise_ms[nnoise] = strtod(v, &end);
            if (*end != ':') { fprintf(stderr, "bad --noise %s\n", v); return 2; }
            noise_count[nnoise] = strtoull(end + 1, &end, 10);
            if (*end != ':') { fprintf(stderr, "bad --noise %s\n", v); return 2; }
            noise_seed[nnoise] = strtoull(end + 1, &end, 0);
            if (*end) { fprintf(stderr, "bad --noise %s\n", v); return 2; }
            if (!noise_seed[nnoise]) noise_seed[nnoise] = 0x9E3779B97F4A7C15ull; /* xorshift needs a state != 0 */
            nnoise++;
        } else if (!strcmp(k, "--leak") && nleak < MAXCH) {
            if (sscanf(v, "%lf:%d:%lf", &leak_ms[nleak], &leak_ch[nleak], &leak_tau[nleak]) != 3 || leak_tau[nleak] <= 0) {
                fprintf(stderr, "bad --leak %s\n", v); return 2;
            }
            nleak++;
        } else if (!strcmp(k, "--supply-loss")) supply_loss_ms = atof(v);
        else if (!strcmp(k, "--flip")) flip_every = atol(v);
        else if (!strcmp(k, "--pty")) { pty_link = v; realtime = 1; }
        else { fprintf(stderr, "unknown option %s\n", k); return 2; }
    }
    if (nch && duty_addr < 0x800000) { fprintf(stderr, "--duty-addr must be the ELF address of g_duty\n"); return 2; }
    duty_addr -= 0x800000; /* data space offset */
    byte_cycles = 16e6 * 10.0 / baud;

    avr_global_logger_set(to_stderr);
    elf_firmware_t fw;
    memset(&fw, 0, sizeof fw);
    if (elf_read_firmware(argv[1], &fw) != 0) { fprintf(stderr, "cannot read %s\n", argv[1]); return 2; }
    avr = avr_make_mcu_by_name("atmega2560");
    if (!avr) { fprintf(stderr, "no atmega2560 core\n"); return 2; }
    avr_init(avr);
    avr->frequency = 16000000;
    avr->vcc = avr->avcc = avr->aref = 5000; /* millivolts */
    avr_load_firmware(avr, &fw);
    mcu_reset = avr->reset; /* after avr_init: its own power-on reset is not reported */
    avr->reset = on_reset;

    edge_only_extint();
    uint32_t flags = 0; /* stop simavr echoing the UART itself */
    avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
    flags &= ~AVR_UART_FLAG_STDIO;
    avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT), uart_out, NULL);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF), uart_xoff, NULL);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON), uart_xon, NULL);
    uart_in = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
    for (char *t = step_spec ? strtok(step_spec, ",") : NULL; t && nstep < MAXSTEP; t = strtok(NULL, ",")) {
        char sp, dp; int sb, db;
        if (sscanf(t, "%c%d:%c%d", &sp, &sb, &dp, &db) != 4) { fprintf(stderr, "bad --step %s\n", t); return 2; }
        avr_irq_t *si = avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ(sp), sb);
        avr_irq_t *di = avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ(dp), db);
        if (!si || !di) { fprintf(stderr, "no port for --step %s\n", t); return 2; }
        avr_irq_register_notify(si, step_changed, (void *)(intptr_t)nstep);
        avr_irq_register_notify(di, dir_changed, (void *)(intptr_t)nstep);
        nstep++;
    }
    avr_cycle_count_t next_count = 0;

    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal; /* no SA_RESTART: a signal ends a sleep at once */
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGINT, &sa, NULL);
    char slave_name[256];
    if (pty_link) {
        if (pty_open(pty_link, slave_name, sizeof slave_name)) { perror("[harness] --pty"); return 2; }
        printf("E %.0f pty %s\n", now_us(), slave_name);
        fflush(stdout);
    }
    clock_gettime(CLOCK_MONOTONIC, &wall0);

    double p[MAXCH] = {0};
    const double dt_us = 100.0; /* plant step */
    const double decay = 1.0 - exp(-dt_us / (tau_ms * 1000.0));
    /* A leaking chamber: dP/dt = u·Ps/tau − P/tau_e with 1/tau_e = 1/tau + 1/tau_leak. */
    double leak_tau_ms[MAXCH] = {0}; /* 0: no leak (yet) */
    int noise_started[MAXNOISE] = {0}, leak_started[MAXCH] = {0}, supply_lost = 0;
    avr_cycle_count_t limit = (avr_cycle_count_t)(max_ms * 16000.0);
    avr_cycle_count_t next = 0;
    int state = cpu_Running, injected = 0, zero_seen = 0, relit = 0, opened = 0;
    int disturbed = 0; /* a sensor fault, a leak or a supply loss was injected */
    int next_cmd = 0;
    while (state != cpu_Done && state != cpu_Crashed && avr->cycle < limit && !stop_signal) {
        if (avr->cycle >= next) {
            double t_ms = now_us() / 1000.0;
            while (next_cmd < ncmd && cmd_ms[next_cmd] <= t_ms) {
                seg_t *s = seg_push(SEG_CMD);
                if (s) s->text = cmd_text[next_cmd];
                next_cmd++;
            }
            for (int i = 0; i < nnoise; i++) {
                if (noise_started[i] || noise_ms[i] > t_ms) continue;
                noise_started[i] = 1;
                seg_t *s = noise_count[i] ? seg_push(SEG_NOISE) : NULL;
                if (s) {
                    s->left = noise_count[i];
                    s->x = noise_seed[i];
                } else if (!noise_count[i]) {
                    printf("E %.0f noise_done\n", now_us());
                }
            }
            if (pty_master >= 0) pty_service();
            wire_pump(); /* a line due now starts now, as before the wire was paced */
            if (fault_ms >= 0 && !injected && t_ms >= fault_ms) {
                injected = disturbed = 1;
                printf("E %.0f fault_injected ch=%d mv=%d\n", now_us(), fault_ch, fault_mv);
            }
            for (int i = 0; i < nleak; i++) {
                if (leak_started[i] || leak_ms[i] > t_ms) continue;
                leak_started[i] = disturbed = 1;
                if (leak_ch[i] >= 0 && leak_ch[i] < MAXCH) leak_tau_ms[leak_ch[i]] = leak_tau[i];
                printf("E %.0f leak_injected ch=%d tau_ms=%g\n", now_us(), leak_ch[i], leak_tau[i]);
            }
            if (supply_loss_ms >= 0 && !supply_lost && t_ms >= supply_loss_ms) {
                supply_lost = disturbed = 1;
                printf("E %.0f supply_lost\n", now_us());
            }
            const double ps = supply_lost ? 0.0 : supply_kpa;
            int all_zero = 1;
            for (int ch = 0; ch < nch; ch++) {
                uint8_t duty = avr->data[duty_addr + ch];
                if (duty) all_zero = 0;
                if (leak_tau_ms[ch] > 0) {
                    double tau_e = 1.0 / (1.0 / tau_ms + 1.0 / leak_tau_ms[ch]);
                    double target = (duty / 255.0) * ps * tau_e / tau_ms;
                    p[ch] += (target - p[ch]) * (1.0 - exp(-dt_us / (tau_e * 1000.0)));
                } else {
                    p[ch] += ((duty / 255.0) * ps - p[ch]) * decay;
                }
                int mv = (int)lround(5000.0 * (0.8 * p[ch] / fs_kpa + 0.1));
                if (injected && ch == fault_ch) mv = fault_mv;
                avr_raise_irq(avr_io_getirq(avr, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_ADC0 + adc[ch]), mv);
            }
            if (!all_zero && !opened) {
                /* The first valve to open at all: a robot told nothing must show none. */
                opened = 1;
                printf("E %.0f first_duty_nonzero\n", now_us());
            }
            if (disturbed && all_zero && !zero_seen) {
                zero_seen = 1;
                printf("E %.0f all_duties_zero\n", now_us());
            }
            if (zero_seen && !all_zero && !relit) {
                relit = 1;
                printf("E %.0f duty_nonzero_after_fault\n", now_us());
            }
            if (pty_master >= 0 && next % (100000 * 16) == 0) pty_drain(); /* every 100 ms */
            if (realtime) pace();
            next += (avr_cycle_count_t)(dt_us * 16.0);
        }
        if (nstep && avr->cycle >= next_count) {
            print_counts();
            next_count += 10 * 16000; /* every 10 ms */
        }
        wire_pump();
        /* Run up to the next thing to do here, or until a reset or XON/XOFF. */
        avr_cycle_count_t until = next < limit ? next : limit;
        if (nstep && next_count < until) until = next_count;
        if (seg_n && !xoff && rx_next < (double)until) until = (avr_cycle_count_t)ceil(rx_next);
        int was_xoff = xoff;
        do state = avr_run(avr);
        while (avr->cycle < until && !resets && xoff == was_xoff && !stop_signal && state != cpu_Done &&
               state != cpu_Crashed);
        if (resets) { /* after avr_run: the watchdog sets WDRF after the core's hook */
            resets = 0;
            edge_only_extint();
            printf("E %.0f reset mcusr=0x%02x\n", now_us(), avr->data[avr->reset_flags.wdrf.reg]);
        }
    }
    if (nstep) print_counts();
    if (busy_addr >= 0x800000) { /* a little-endian uint32 in the data space */
        unsigned a = busy_addr - 0x800000;
        unsigned long v = avr->data[a] | (avr->data[a + 1] << 8) | ((unsigned long)avr->data[a + 2] << 16) |
                          ((unsigned long)avr->data[a + 3] << 24);
        printf("E %.0f busy_max_us=%lu\n", now_us(), v);
    }
    if (stop_signal) printf("E %.0f signal %d\n", now_us(), (int)stop_signal);
    fflush(stdout);
    if (pty_link) {
        char target[256];
        ssize_t n = readlink(pty_link, target, sizeof target - 1);
        if (n > 0 && (target[n] = 0, !strcmp(target, slave_name))) unlink(pty_link); /* still ours */
    }
    if (pty_dropped) fprintf(stderr, "[harness] %d bytes of output dropped by the pty\n", pty_dropped);
    fprintf(stderr, "[harness] state=%d cycles=%llu\n", state, (unsigned long long)avr->cycle);
    if (stop_signal) return 0;
    return state == cpu_Crashed ? 1 : 0;
}
