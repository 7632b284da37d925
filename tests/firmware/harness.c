/* harness.c: runs snakec firmware on a simulated ATmega2560 (simavr) against a
 * first-order pneumatic plant, for the firmware tests (tests/firmware.rs).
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
 * stdout: "U <us> <line>" for every UART0 line (CR/LF stripped), and events
 *         "E <us> <what>" (fault injected, all duties zero, a duty non-zero again). */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>
#include <simavr/avr_uart.h>
#include <simavr/avr_adc.h>
#include <simavr/avr_ioport.h>
#include <stdint.h>

#define MAXCH 16
#define MAXCMD 1024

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

static void uart_out(struct avr_irq_t *irq, uint32_t value, void *param) {
    (void)irq; (void)param;
    char c = (char)(value & 0xff);
    if (c == '\n') {
        line[line_len] = 0;
        printf("U %.0f %s\n", now_us(), line);
        line_len = 0;
    } else if (c != '\r' && line_len < (int)sizeof(line) - 1) {
        line[line_len++] = c;
    }
}

int main(int argc, char **argv) {
    if (argc < 2) { fprintf(stderr, "usage: see harness.c\n"); return 2; }
    double max_ms = 1000, fs_kpa = 689.475729, supply_kpa = 344.7, tau_ms = 50;
    unsigned duty_addr = 0, busy_addr = 0;
    int adc[MAXCH], nch = 0;
    double cmd_ms[MAXCMD]; char *cmd_text[MAXCMD]; int ncmd = 0;
    double fault_ms = -1; int fault_ch = -1; int fault_mv = 0;
    char *step_spec = NULL;
    for (int i = 2; i + 1 < argc; i += 2) {
        const char *k = argv[i], *v = argv[i + 1];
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
        } else { fprintf(stderr, "unknown option %s\n", k); return 2; }
    }
    if (nch && duty_addr < 0x800000) { fprintf(stderr, "--duty-addr must be the ELF address of g_duty\n"); return 2; }
    duty_addr -= 0x800000; /* data space offset */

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

    uint32_t flags = 0; /* stop simavr echoing the UART itself */
    avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
    flags &= ~AVR_UART_FLAG_STDIO;
    avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT), uart_out, NULL);
    avr_irq_t *uart_in = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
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

    double p[MAXCH] = {0};
    const double dt_us = 100.0; /* plant step */
    const double decay = 1.0 - exp(-dt_us / (tau_ms * 1000.0));
    avr_cycle_count_t limit = (avr_cycle_count_t)(max_ms * 16000.0);
    avr_cycle_count_t next = 0;
    int state = cpu_Running, injected = 0, zero_seen = 0, relit = 0, opened = 0;
    int next_cmd = 0;
    while (state != cpu_Done && state != cpu_Crashed && avr->cycle < limit) {
        if (avr->cycle >= next) {
            double t_ms = now_us() / 1000.0;
            while (next_cmd < ncmd && cmd_ms[next_cmd] <= t_ms) {
                for (const char *c = cmd_text[next_cmd]; *c; c++) avr_raise_irq(uart_in, (uint8_t)*c);
                avr_raise_irq(uart_in, '\n');
                printf("E %.0f sent %s\n", now_us(), cmd_text[next_cmd]);
                next_cmd++;
            }
            if (fault_ms >= 0 && !injected && t_ms >= fault_ms) {
                injected = 1;
                printf("E %.0f fault_injected ch=%d mv=%d\n", now_us(), fault_ch, fault_mv);
            }
            int all_zero = 1;
            for (int ch = 0; ch < nch; ch++) {
                uint8_t duty = avr->data[duty_addr + ch];
                if (duty) all_zero = 0;
                p[ch] += ((duty / 255.0) * supply_kpa - p[ch]) * decay;
                int mv = (int)lround(5000.0 * (0.8 * p[ch] / fs_kpa + 0.1));
                if (injected && ch == fault_ch) mv = fault_mv;
                avr_raise_irq(avr_io_getirq(avr, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_ADC0 + adc[ch]), mv);
            }
            if (!all_zero && !opened) {
                /* The first valve to open at all: a robot told nothing must show none. */
                opened = 1;
                printf("E %.0f first_duty_nonzero\n", now_us());
            }
            if (injected && all_zero && !zero_seen) {
                zero_seen = 1;
                printf("E %.0f all_duties_zero\n", now_us());
            }
            if (zero_seen && !all_zero && !relit) {
                relit = 1;
                printf("E %.0f duty_nonzero_after_fault\n", now_us());
            }
            next += (avr_cycle_count_t)(dt_us * 16.0);
        }
        if (nstep && avr->cycle >= next_count) {
            print_counts();
            next_count += 10 * 16000; /* every 10 ms */
        }
        state = avr_run(avr);
    }
    if (nstep) print_counts();
    if (busy_addr >= 0x800000) { /* a little-endian uint32 in the data space */
        unsigned a = busy_addr - 0x800000;
        unsigned long v = avr->data[a] | (avr->data[a + 1] << 8) | ((unsigned long)avr->data[a + 2] << 16) |
                          ((unsigned long)avr->data[a + 3] << 24);
        printf("E %.0f busy_max_us=%lu\n", now_us(), v);
    }
    fflush(stdout);
    fprintf(stderr, "[harness] state=%d cycles=%llu\n", state, (unsigned long long)avr->cycle);
    return state == cpu_Crashed ? 1 : 0;
}
