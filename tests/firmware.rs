//! The generated Arduino Mega 2560 firmware, checked with the real toolchain: it
//! compiles with avr-g++ against Debian's Arduino core, keeps its tables in flash
//! (avr-nm), fits the Mega's flash and RAM (avr-size), and runs in simavr
//! (tests/firmware/harness.c) against a first-order pneumatic plant. Over simulated
//! time the telemetry must match the waveform within one ADC count, keep the designed
//! phase relation, track with the PID, and drop every duty on a sensor fault. The arm's
//! stepper firmware must follow its step tables, counted as pulses on the STEP pins.
//!
//! The plant: dP/dt = (u·Ps − P)/τ with u = duty/255, Ps = 50 psi (344.7 kPa) and
//! τ = 50 ms, a 3/2 valve filling a few-millilitre chamber. Tracking tolerances are
//! stated per test and follow from that plant and the design's gains.

#[path = "firmware/avr.rs"]
mod avr;
mod common;

use avr::*;
use common::{build, root};
use snakec_core::design::checks::loop_rate::TICK_PER_CHANNEL;
use snakec_core::diag::Sources;
use snakec_core::model::waveform::Drive;
use std::process::Command;

/// Mega 2560: 256 KiB flash less the 8 KiB bootloader, 8 KiB SRAM.
const FLASH_LIMIT: u64 = 256 * 1024 - 8 * 1024;
const RAM_LIMIT: u64 = 8 * 1024;
fn check_static(fw: &Firmware) {
    for t in ["WAVE_FWD", "WAVE_BWD"] {
        let (addr, size, ty) = symbol(&fw.elf, t).unwrap_or_else(|| panic!("{t} not in the ELF"));
        // Flash symbols live in .text below 0x800000 (where the data space starts).
        assert!(addr < 0x80_0000 && (ty == 't' || ty == 'T'), "{t} is not in flash: {addr:x} {ty}");
        assert_eq!(size as usize, 2 * fw.channels * fw.samples, "{t} size");
    }
    let (flash, ram) = sizes(&fw.elf);
    eprintln!("flash {flash} B of {FLASH_LIMIT}, static RAM {ram} B of {RAM_LIMIT}");
    assert!(flash < FLASH_LIMIT, "flash {flash}");
    // Leave at least half of the SRAM for the stack and the Serial buffers' growth.
    assert!(ram < RAM_LIMIT / 2, "RAM {ram}");
}

#[derive(Debug, Default)]
struct Run {
    /// (arrival µs, line) of every UART line.
    lines: Vec<(f64, String)>,
    /// (µs, event) from the harness.
    events: Vec<(f64, String)>,
}

impl Run {
    fn telemetry(&self, channels: usize) -> Vec<(f64, Vec<f64>)> {
        self.lines
            .iter()
            .filter_map(|(_, l)| {
                let v: Vec<f64> = l.split(',').map(|x| x.parse::<f64>()).collect::<Result<_, _>>().ok()?;
                assert_eq!(v.len(), 1 + 3 * channels, "bad telemetry line {l:?}");
                Some((v[0], v[1..].to_vec()))
            })
            .collect()
    }
    /// (arrival µs, t_ms) of every telemetry line.
    fn arrivals(&self) -> Vec<(f64, f64)> {
        self.lines
            .iter()
            .filter(|(_, l)| l.contains(',') && l.split(',').all(|x| x.parse::<f64>().is_ok()))
            .map(|(us, l)| (*us, l.split(',').next().unwrap().parse().unwrap()))
            .collect()
    }
    /// The firmware's longest control tick, µs, read from its RAM at the end.
    fn busy_max_us(&self) -> f64 {
        let (_, e) = self.events.iter().find(|(_, e)| e.starts_with("busy_max_us=")).expect("busy_max_us");
        e["busy_max_us=".len()..].parse().unwrap()
    }
    fn event(&self, what: &str) -> Option<f64> {
        self.events.iter().find(|(_, e)| e.starts_with(what)).map(|(t, _)| *t)
    }
    fn line_at(&self, prefix: &str) -> Option<(f64, &str)> {
        self.lines.iter().find(|(_, l)| l.starts_with(prefix)).map(|(t, l)| (*t, l.as_str()))
    }
    /// t_ms announced by an "OK <what> ... at t_ms=N" reply.
    fn ok_at(&self, what: &str) -> f64 {
        let (_, l) =
            self.line_at(&format!("OK {what}")).unwrap_or_else(|| panic!("no `OK {what}` reply in {:#?}", self.lines));
        l.rsplit("t_ms=").next().unwrap().parse().unwrap()
    }
}

fn simulate(fw: &Firmware, ms: f64, cmds: &[(f64, &str)], fault: Option<(f64, usize, u32)>) -> Run {
    let raw: Vec<(f64, Vec<u8>)> = cmds.iter().map(|(t, c)| (*t, c.as_bytes().to_vec())).collect();
    simulate_raw(fw, ms, &raw, fault)
}

/// [`simulate`] with commands as raw bytes (any but NUL), each followed by '\n'.
fn simulate_raw(fw: &Firmware, ms: f64, cmds: &[(f64, Vec<u8>)], fault: Option<(f64, usize, u32)>) -> Run {
    simulate_with(fw, ms, cmds, fault, &[])
}

/// [`simulate_raw`] with more harness options (`--leak`, `--supply-loss`, ...).
fn simulate_with(
    fw: &Firmware,
    ms: f64,
    cmds: &[(f64, Vec<u8>)],
    fault: Option<(f64, usize, u32)>,
    extra: &[&str],
) -> Run {
    use std::os::unix::ffi::OsStringExt;
    let mut c = harness_cmd(fw, ms);
    for (t, bytes) in cmds {
        assert!(!bytes.contains(&0), "a command line cannot carry NUL through argv");
        let mut arg = format!("{t}:").into_bytes();
        arg.extend_from_slice(bytes);
        c.arg("--cmd").arg(std::ffi::OsString::from_vec(arg));
    }
    if let Some((t, ch, mv)) = fault {
        c.args(["--fault", &format!("{t}:{ch}:{mv}")]);
    }
    c.args(extra);
    let out = run(&mut c);
    let mut r = Run::default();
    for l in out.lines() {
        let mut it = l.splitn(3, ' ');
        let (kind, us, rest) = (it.next().unwrap_or(""), it.next().unwrap_or("0"), it.next().unwrap_or(""));
        let us: f64 = us.parse().unwrap_or(0.0);
        match kind {
            "U" => r.lines.push((us, rest.to_string())),
            "E" => r.events.push((us, rest.to_string())),
            _ => {}
        }
    }
    r
}

/// One ADC count in kPa: Pmax/(0.8·1024).
fn count_kpa(fw: &Firmware) -> f64 {
    fw.fs_kpa / (0.8 * 1024.0)
}

/// Fig 2.9, written out independently of the crate: path 1 is at p_m at t = 0 and
/// T/4, at 0 at T/2 and 3T/4, linear in between; path k lags path 1 by (k−1)·T/4
/// (`lag`) or leads it (`lead`).
fn fig_2_9(pm: f64, k: usize, t: f64, lead: bool) -> f64 {
    let shift = if lead { -(k as f64 - 1.0) * 0.25 } else { (k as f64 - 1.0) * 0.25 };
    let u = (t - shift).rem_euclid(1.0) * 4.0;
    let knots = [pm, pm, 0.0, 0.0, pm];
    let q = (u.floor() as usize).min(3);
    knots[q] + (knots[q + 1] - knots[q]) * (u - q as f64)
}

/// Amplitude-weighted phase (rad) of the first harmonic of samples over one period.
fn phase(samples: &[(f64, f64)], period: f64) -> f64 {
    let (mut re, mut im) = (0.0, 0.0);
    for &(t, x) in samples {
        re += x * (std::f64::consts::TAU * t / period).cos();
        im += x * (std::f64::consts::TAU * t / period).sin();
    }
    im.atan2(re)
}

fn wrap(a: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    (a + std::f64::consts::PI).rem_euclid(tau) - std::f64::consts::PI
}

#[test]
fn the_reports_flash_estimate_matches_avr_size() {
    if !toolchain() {
        return;
    }
    for design in ["snake6", "spiral6", "arm2"] {
        let (elf, inst) = compile_design(design, &[]);
        let (flash, _) = sizes(&elf);
        let estimate = snakec_emit::report::flash_estimate(&inst).expect("a design with firmware") as f64;
        let error = (estimate - flash as f64).abs() / flash as f64;
        assert!(error < 0.10, "{design}: estimate {estimate} B, avr-size {flash} B");
    }
}

#[test]
fn snake6_firmware_compiles_runs_and_is_safe() {
    if !toolchain() {
        return;
    }
    let fw = firmware("snake6");
    check_static(&fw);
    let Drive::Planar(p) = &fw.drive else { panic!("planar drive") };
    let pm = p.amplitude / 1e3;
    // f at 10 ms; a 50 kPa left bias (asked mid-period, effective at the next period,
    // ramping over it; 172 + 50 kPa exceeds max_pressure, so it is clamped); backward
    // at the period after; then a sensor shorted low (0.2 V, 4 %) on channel 2.
    // Stopped by the fault, it sends telemetry only when asked (`t`).
    let fault_ms = 2603.0;
    let mut cmds = vec![(10.0, "f"), (600.0, "l 50"), (1100.0, "b"), (2700.0, "f")];
    cmds.extend((0..5).map(|k| (2710.0 + 10.0 * k as f64, "t")));
    let r = simulate(&fw, 2760.0, &cmds, Some((fault_ms, 2, 200)));
    let t0 = r.ok_at("forward");
    let t_bias = r.ok_at("bias");
    let t_back = r.ok_at("backward");
    assert_eq!(t_bias, t0 + 1000.0, "bias starts at the next period boundary");
    assert_eq!(t_back, t0 + 2000.0, "reversal starts at the period boundary after");
    let tel = r.telemetry(4);
    let busy = r.busy_max_us();
    eprintln!("snake6: longest tick {busy} us of 5000");
    // The tick fits its period, and the per-channel cost that E0022 assumes holds.
    assert!(busy < 5000.0 * 0.8, "the control tick takes {busy} us of its 5000 us");
    assert!(busy <= 4.0 * TICK_PER_CHANNEL * 1e6, "{busy} us exceeds the cost E0022 assumes");
    let fault_us = r.event("fault_injected").expect("fault injected");
    let one = count_kpa(&fw);

    // 1. Setpoints follow Fig 2.9 (lag, then lead), the ramped bias on path 2 only,
    //    clamped to max_pressure, within one ADC count.
    let mut checked = 0;
    let mut clamped = 0;
    for (t, v) in tel.iter().filter(|(t, _)| *t >= t0 && *t * 1000.0 < fault_us - 6000.0) {
        let tw = (t - t0) / 1000.0;
        let bias = if *t < t_bias { 0.0 } else { 50.0 * ((t - t_bias) / 1000.0).min(1.0) };
        for k in 1..=4 {
            let base = fig_2_9(pm, k, tw, *t >= t_back);
            let want = (base + if k == 2 { bias } else { 0.0 }).clamp(0.0, fw.max_kpa);
            clamped += (base + bias > fw.max_kpa && k == 2) as usize;
            assert!((v[k - 1] - want).abs() <= one, "t={t} path {k}: set {} vs {want:.2}", v[k - 1]);
            assert!(v[k - 1] <= fw.max_kpa + 0.01);
        }
        checked += 1;
    }
    assert!(checked > 100 && clamped > 0, "{checked} lines checked, {clamped} clamped");

    // 2. Quarter-period phase: over the first period path k+1 lags path k by 90°. The
    //    tables hold whole ADC counts, and a count (0.84 kPa) moves a path's
    //    first-harmonic phase by up to about count/p_m (5e-3 rad here), depending on
    //    where the 20 ms samples fall in the wave.
    let first: Vec<&(f64, Vec<f64>)> = tel.iter().filter(|(t, _)| *t >= t0 && *t < t0 + 1000.0).collect();
    assert_eq!(first.len(), 50);
    let ph: Vec<f64> =
        (0..4).map(|k| phase(&first.iter().map(|(t, v)| ((t - t0) / 1000.0, v[k])).collect::<Vec<_>>(), 1.0)).collect();
    for k in 0..3 {
        let lag = wrap(ph[k] - ph[k + 1]);
        let err = (lag + std::f64::consts::FRAC_PI_2).abs();
        assert!(err < one / pm, "path {} vs {}: {lag:.4} rad, {err:.4} off", k + 1, k + 2);
    }
    // The reversal (path k+1 leading) is checked sample by sample in part 1.

    // 3. PID tracking in the first period after the 200 ms start-up, paths without bias:
    //    RMS error ≤ 8 % and peak error ≤ 15 % of p_m (the plant lags by its 50 ms
    //    time constant on the 690 kPa/s ramps of Fig 2.9).
    let (mut se, mut n, mut worst) = (0.0, 0, 0.0f64);
    for (_, v) in tel.iter().filter(|(t, _)| *t >= t0 + 200.0 && *t < t0 + 1000.0) {
        for k in [0, 2, 3] {
            let e = v[k] - v[4 + k];
            se += e * e;
            n += 1;
            worst = worst.max(e.abs());
        }
    }
    let rms = (se / n as f64).sqrt();
    eprintln!("snake6 tracking: RMS {rms:.2} kPa, worst {worst:.2} kPa, p_m {pm:.1} kPa");
    assert!(rms <= 0.08 * pm && worst <= 0.15 * pm, "RMS {rms:.2} worst {worst:.2}");

    // 4. Fixed-rate loop: telemetry stamped every 20 ms of loop clock arrives in step
    //    with simulated time. The arrival lags the stamp by the start-up banner and the
    //    line's own transmission (up to ~8 ms, varying with its length), but must not
    //    drift: the first and last 20 lines before the fault agree within 2 ms.
    let arr: Vec<(f64, f64)> = r.arrivals().into_iter().filter(|(us, _)| *us < fault_us).collect();
    assert!(arr.windows(2).all(|w| (w[1].1 - w[0].1 - 20.0).abs() < 1e-9), "telemetry not every 20 ms");
    let offs: Vec<f64> = arr.iter().map(|(us, t)| us / 1000.0 - t).collect();
    let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
    let (head, tail) = (mean(&offs[..20]), mean(&offs[offs.len() - 20..]));
    let (lo, hi) = offs.iter().fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    eprintln!("telemetry lag {lo:.2}..{hi:.2} ms, first {head:.2}, last {tail:.2}");
    assert!((head - tail).abs() < 2.0 && hi - lo < 10.0, "loop clock drifts or jitters");

    // 5. FAULT: all duties zero within one loop period (5 ms) plus one ADC conversion
    //    (0.11 ms), a FAULT line, and nothing actuated afterwards.
    let zero_us = r.event("all_duties_zero").expect("duties went to zero");
    let latency = zero_us - fault_us;
    eprintln!("fault latency {latency:.0} us");
    assert!((0.0..=5000.0 + 110.0).contains(&latency), "latency {latency} us");
    let (fault_line_us, line) = r.line_at("FAULT sensor 2").expect("FAULT line");
    // The line waits for a telemetry line in flight (≤ 99 chars) and is ~85 chars
    // itself: at 115200 baud that is ≤ 16 ms after the tick that saw the fault.
    let wire_ms = (99.0 + line.len() as f64 + 2.0) * 10.0 / 115.2;
    eprintln!("FAULT line after {:.1} ms", (fault_line_us - fault_us) / 1000.0);
    assert!(fault_line_us - fault_us < 5000.0 + wire_ms * 1000.0, "FAULT line late: {line}");
    assert!(r.event("duty_nonzero_after_fault").is_none(), "a valve came back on");
    assert!(r.line_at("FAULT latched").is_some(), "a command after the fault was not refused");
    let after: Vec<_> = tel.iter().filter(|(t, _)| *t * 1000.0 > zero_us).collect();
    assert_eq!(after.len(), 5, "one telemetry line per `t`, none unasked while stopped");
    for (t, v) in after {
        assert!(v[8..].iter().all(|&d| d == 0.0) && v[..4].iter().all(|&s| s == 0.0), "t={t}: {v:?}");
    }
}

#[test]
fn snake6_steers_right_from_rest_and_answers_commands() {
    if !toolchain() {
        return;
    }
    let fw = firmware("snake6");
    let Drive::Planar(p) = &fw.drive else { panic!("planar drive") };
    let pm = p.amplitude / 1e3;
    // A right bias set while at rest, then forward: eq 4.9 starts from b_pre = 0, so
    // the 20 kPa bias on path 4 ramps in over the first period. Also a bad bias, an
    // unknown command and a status request.
    let cmds = [(10.0, "r 20"), (20.0, "l -3"), (30.0, "x"), (40.0, "?"), (100.0, "f")];
    let r = simulate(&fw, 1300.0, &cmds, None);
    assert!(r.line_at("OK bias 20.00 kPa on channel 3").is_some(), "{:#?}", r.lines);
    assert!(r.line_at("ERR bias must be").is_some() && r.line_at("ERR unknown command").is_some());
    assert!(r.line_at("# snake6 mode=0 fault=0").is_some(), "status line");
    let t0 = r.ok_at("forward");
    let one = count_kpa(&fw);
    let mut n = 0;
    for (t, v) in r.telemetry(4).iter().filter(|(t, _)| *t >= t0) {
        let tw = (t - t0) / 1000.0;
        let bias = 20.0 * tw.min(1.0);
        for k in 1..=4 {
            let want = (fig_2_9(pm, k, tw, false) + if k == 4 { bias } else { 0.0 }).clamp(0.0, fw.max_kpa);
            assert!((v[k - 1] - want).abs() <= one, "t={t} path {k}: {} vs {want:.2}", v[k - 1]);
        }
        n += 1;
    }
    assert!(n >= 55, "{n} lines");
}

/// Whether a line is a command of the Serial protocol (docs/serial.md) for a planar
/// robot: the test's own reading of the protocol, independent of the firmware.
fn is_planar_command(line: &[u8]) -> bool {
    if line.len() > 31 || line.iter().any(|&c| !(0x20..=0x7e).contains(&c)) {
        return false;
    }
    let text = String::from_utf8_lossy(line).to_ascii_lowercase();
    let mut words = text.split(' ').filter(|w| !w.is_empty());
    let (Some(word), rest) = (words.next(), words.collect::<Vec<_>>()) else { return false };
    match word {
        "f" | "forward" | "b" | "backward" | "s" | "stop" | "t" | "telemetry" | "?" => rest.is_empty(),
        "l" | "left" | "r" | "right" => {
            let number = |w: &str| w.parse::<f64>().is_ok() || w.trim_end_matches("kpa").parse::<f64>().is_ok();
            match rest.as_slice() {
                [n] => number(n),
                [n, u] => n.parse::<f64>().is_ok() && *u == "kpa",
                _ => false,
            }
        }
        _ => false,
    }
}

/// `n` bytes of noise, 1-255: xorshift64 from the harness's seed-0 state, the same
/// stream as its `--noise …:0`.
fn noise(n: usize) -> Vec<u8> {
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x % 255 + 1) as u8
        })
        .collect()
}

/// Issue 14: a noisy cable cannot start the robot. 10,000 random bytes typed while it
/// is stopped open no valve, reset nothing, hang nothing, and `?` still answers. The
/// old parser acted on a line's first letter, so noise holding an `f` started the wave.
#[test]
fn snake6_ignores_line_noise_while_stopped() {
    if !toolchain() {
        return;
    }
    let fw = firmware("snake6");
    // Bursts of 40 bytes, 5 ms apart, so that the UART's receive queue never overflows
    // (an overflow would drop bytes the oracle below has seen).
    let mut bursts: Vec<(f64, Vec<u8>)> =
        noise(10_000).chunks(40).enumerate().map(|(i, b)| (10.0 + 5.0 * i as f64, b.to_vec())).collect();
    let stream: Vec<u8> = bursts.iter().flat_map(|(_, b)| b.iter().copied().chain([b'\n'])).collect();
    let lines: Vec<&[u8]> = stream.split(|&c| c == b'\n' || c == b'\r').collect();
    assert!(lines.iter().all(|l| !is_planar_command(l)), "this seed's noise holds a real command");
    assert_eq!(stream.len() - 250, 10_000);
    bursts.push((1300.0, b"?".to_vec()));
    let r = simulate_raw(&fw, 1400.0, &bursts, None);
    assert!(r.event("first_duty_nonzero").is_none(), "a valve opened: {:#?}", r.events);
    let banners = r.lines.iter().filter(|(_, l)| l.starts_with("# snakec firmware")).count();
    assert_eq!(banners, 1, "the board reset");
    let (t, _) = r.line_at("# snake6 mode=0 fault=0").expect("`?` answers after the noise");
    assert!(t > 1300e3, "the status reply comes after the noise");
    assert!(r.lines.iter().any(|(_, l)| l.starts_with("ERR ")), "noise is refused out loud");
    assert!(!r.lines.iter().any(|(_, l)| l.starts_with("OK ")), "no noise line was taken as a command");
}

/// A line is a whole command or nothing: trailing junk, a bad number, a wrong unit, an
/// overlong line and a non-printable byte are refused with ERR and change nothing;
/// the exact words, with either case and an optional kPa, are taken.
#[test]
fn snake6_takes_whole_commands_only() {
    if !toolchain() {
        return;
    }
    let fw = firmware("snake6");
    let long = "l 2".to_string() + &" ".repeat(40);
    let cmds: Vec<(f64, Vec<u8>)> = [
        (10.0, b"f junk".to_vec()),
        (20.0, b"l abc".to_vec()),
        (30.0, b"l 5 psi".to_vec()),
        (40.0, b"forwardx".to_vec()),
        (50.0, long.into_bytes()),
        (60.0, b"s\x07".to_vec()),
        (70.0, b"?".to_vec()),
        (80.0, b"L 20 kPa".to_vec()),
        (90.0, b"right 7.5kpa".to_vec()),
        (100.0, b"  FORWARD  ".to_vec()),
    ]
    .into_iter()
    .collect();
    let r = simulate_raw(&fw, 400.0, &cmds, None);
    let errs: Vec<&str> = r.lines.iter().filter(|(_, l)| l.starts_with("ERR ")).map(|(_, l)| l.as_str()).collect();
    assert_eq!(errs.len(), 6, "{:#?}", r.lines);
    assert!(
        errs[0].contains("unexpected text") && errs[1].contains("bias must be") && errs[2].contains("bias must be")
    );
    assert!(
        errs[3].contains("unknown command") && errs[4].contains("longer than") && errs[5].contains("non-printable")
    );
    // Nothing moved before the real commands.
    assert!(r.line_at("# snake6 mode=0 fault=0").is_some(), "stopped after the refused lines");
    assert!(r.line_at("OK bias 20.00 kPa on channel 1").is_some(), "{:#?}", r.lines);
    assert!(r.line_at("OK bias 7.50 kPa on channel 3").is_some(), "{:#?}", r.lines);
    assert!(r.line_at("OK forward").is_some(), "{:#?}", r.lines);
    let opened = r.event("first_duty_nonzero").expect("forward opens valves");
    assert!(opened / 1e3 >= 100.0, "a valve opened before `FORWARD` was sent at 100 ms: {opened} µs");
}

/// The dead-man (`firmware.deadman`): a host that falls silent while the robot moves
/// stops it, every valve off, within the timeout; a host that keeps talking (any line,
/// here `?`) keeps it moving.
#[test]
fn snake6_dead_man_stops_a_robot_whose_host_fell_silent() {
    if !toolchain() {
        return;
    }
    let fw = firmware_with("snake6", &[r#"firmware.deadman="300 ms""#]);
    // After the stop, telemetry on request shows every valve off.
    let silent = simulate(&fw, 1000.0, &[(10.0, "f"), (500.0, "t"), (900.0, "t")], None);
    let t_fwd = silent.ok_at("forward");
    let (_, line) = silent.line_at("OK stop by the dead-man").expect("the dead-man stops the robot");
    let t_stop: f64 = line.rsplit("t_ms=").next().unwrap().parse().unwrap();
    // 300 ms after the last line (sent at 10 ms), within a tick or two.
    assert!((t_stop - 310.0).abs() <= 5.0, "stopped at {t_stop} ms (forward at {t_fwd})");
    assert!(line.contains("no line for 300 ms"), "{line}");
    let tel = silent.telemetry(4);
    assert!(tel.iter().any(|(t, v)| *t < t_stop && v[8..].iter().any(|&d| d > 0.0)), "it moved before");
    let after: Vec<_> = tel.iter().filter(|(t, _)| *t > t_stop + 5.0).collect();
    assert_eq!(after.len(), 2, "{after:?}");
    for (t, v) in after {
        assert!(v[8..].iter().all(|&d| d == 0.0), "t={t}: a valve is open after the dead-man: {v:?}");
    }
    // A host that answers every 100 ms keeps it going.
    let talk: Vec<(f64, &str)> =
        std::iter::once((10.0, "f")).chain((1..10).map(|k| (10.0 + 100.0 * k as f64, "?"))).collect();
    let alive = simulate(&fw, 1000.0, &talk, None);
    assert!(alive.line_at("OK stop").is_none(), "stopped although the host talks: {:#?}", alive.lines);
    // Without the field there is no dead-man.
    let plain = simulate(&firmware("snake6"), 1000.0, &[(10.0, "f")], None);
    assert!(plain.line_at("OK stop").is_none());
}

#[test]
fn spiral6_firmware_compiles_runs_and_is_safe() {
    if !toolchain() {
        return;
    }
    let fw = firmware("spiral6");
    check_static(&fw);
    let Drive::Spiral(a) = &fw.drive else { panic!("spiral drive") };
    let peak = a.peak() / 1e3;
    // f at 10 ms (a steering bias is refused), stop at 1500 ms, backward from rest at
    // 1700 ms (it starts at once), then a sensor stuck high (4.9 V, 98 %) on channel 0.
    let fault_ms = 2201.0;
    // While stopped it sends telemetry only when asked (`t`).
    let cmds = [(10.0, "f"), (50.0, "l 10"), (1500.0, "s"), (1550.0, "t"), (1600.0, "t"), (1650.0, "t"), (1700.0, "b")];
    let r = simulate(&fw, 2300.0, &cmds, Some((fault_ms, 0, 4900)));
    let t0 = r.ok_at("forward");
    let t_stop = r.ok_at("stop");
    let t_back = r.ok_at("backward");
    assert!(r.line_at("ERR this robot does not steer").is_some(), "spiral must refuse a steering bias");
    let tel = r.telemetry(3);
    let busy = r.busy_max_us();
    eprintln!("spiral6: longest tick {busy} us of 5000");
    // The tick fits its period, and the per-channel cost that E0022 assumes holds.
    assert!(busy < 5000.0 * 0.8, "the control tick takes {busy} us of its 5000 us");
    assert!(busy <= 3.0 * TICK_PER_CHANNEL * 1e6, "{busy} us exceeds the cost E0022 assumes");
    let fault_us = r.event("fault_injected").expect("fault injected");
    let one = count_kpa(&fw);

    // 1. Setpoints are the eq 5.28 allocation at φ = 2πt/T (forward) and φ = −2πt/T
    //    (backward, from its own start), within one ADC count; one chamber is always
    //    at zero; stopped means every setpoint and duty at zero.
    let mut checked = 0;
    for (t, v) in tel.iter().filter(|(t, _)| *t >= t0 && *t * 1000.0 < fault_us - 6000.0) {
        let want = if *t >= t_back {
            a.pressures((t - t_back) / 1000.0, true)
        } else if *t >= t_stop {
            [0.0; 3]
        } else {
            a.pressures((t - t0) / 1000.0, false)
        };
        for ch in 0..3 {
            assert!((v[ch] - want[ch] / 1e3).abs() <= one, "t={t} ch {ch}: {} vs {:.2}", v[ch], want[ch] / 1e3);
        }
        if *t >= t_stop && *t < t_back {
            assert!(v[6..].iter().all(|&d| d == 0.0), "t={t}: a valve is on while stopped");
        }
        assert!(v[..3].iter().any(|&s| s <= one), "t={t}: no chamber at zero: {v:?}");
        checked += 1;
    }
    assert!(checked > 100, "{checked}");
    let stopped = tel.iter().filter(|(t, _)| *t > t_stop && *t < t_back).count();
    assert_eq!(stopped, 3, "telemetry while stopped is one line per `t`");

    // 2. PID tracking from 300 ms after the start to the stop: RMS error ≤ 3 % and
    //    worst ≤ 8 % of the peak pressure (the 6 s period is slow for a 50 ms plant).
    let (mut se, mut n, mut worst) = (0.0, 0, 0.0f64);
    for (_, v) in tel.iter().filter(|(t, _)| *t >= t0 + 300.0 && *t < t_stop) {
        for k in 0..3 {
            let e = v[k] - v[3 + k];
            se += e * e;
            n += 1;
            worst = worst.max(e.abs());
        }
    }
    let rms = (se / n as f64).sqrt();
    eprintln!("spiral6 tracking: RMS {rms:.2} kPa, worst {worst:.2} kPa, peak {peak:.1} kPa");
    assert!(rms <= 0.03 * peak && worst <= 0.08 * peak, "RMS {rms:.2} worst {worst:.2}");

    // 3. A sensor stuck high (4.9 V, 98 %): FAULT and all duties zero within a loop.
    let latency = r.event("all_duties_zero").expect("duties went to zero") - fault_us;
    eprintln!("fault latency {latency:.0} us");
    assert!((0.0..=5000.0 + 110.0).contains(&latency), "latency {latency} us");
    assert!(r.line_at("FAULT sensor 0").is_some());
    assert!(r.event("duty_nonzero_after_fault").is_none());
}

/// Port letter and bit of a Mega 2560 digital pin (variants/mega/pins_arduino.h).
/// The harness's `--step` list: each stepper's STEP and DIR port bits, `A0:A1,...`.
fn step_pins(fwc: &snakec_core::design::Firmware) -> String {
    let pins: Vec<String> = fwc
        .step_pins
        .iter()
        .zip(&fwc.dir_pins)
        .map(|(&s, &d)| {
            let ((sp, sb), (dp, db)) = (mega_port_bit(s), mega_port_bit(d));
            format!("{sp}{sb}:{dp}{db}")
        })
        .collect();
    pins.join(",")
}

fn mega_port_bit(pin: u8) -> (char, u8) {
    match pin {
        22..=29 => ('A', pin - 22),
        30..=37 => ('C', 37 - pin),
        38 => ('D', 7),
        39..=41 => ('G', 41 - pin),
        42..=49 => ('L', 49 - pin),
        50..=53 => ('B', 53 - pin),
        _ => panic!("pin {pin}: not in this test's table"),
    }
}

#[test]
fn arm2_stepper_firmware_follows_its_step_tables() {
    use snakec_core::design::Body;
    use snakec_core::model::cable_steps::CableTimeline;
    if !toolchain() {
        return;
    }
    let (elf, inst) = compile_design("arm2", &[]);
    let Body::Arm(arm) = &inst.design.body else { panic!("arm") };
    let fwc = inst.design.firmware.clone().unwrap();
    let cables = arm.sections * arm.cables;
    let (addr, size, ty) = symbol(&elf, "STEP_TABLE").expect("STEP_TABLE");
    assert!(addr < 0x80_0000 && (ty == 't' || ty == 'T'), "STEP_TABLE not in flash");
    assert_eq!(size as usize, 4 * cables * fwc.samples);
    let (flash, ram) = sizes(&elf);
    eprintln!("arm2: flash {flash} B, static RAM {ram} B");
    assert!(flash < FLASH_LIMIT && ram < RAM_LIMIT / 2);

    // The step tables the firmware should play (checked against the IK and the
    // statics in arm2_step_tables_are_the_ik_trajectory_with_immersed_cable_lengths).
    let timeline = CableTimeline::of(&inst.design, arm, inst.arm.as_ref(), fwc.samples).unwrap();
    let table = timeline.steps();
    let period_ticks = (timeline.period / 0.005).round() as i64;
    // From rest the motors run to the table's first sample at MAX_STEPS_PER_TICK.
    let config = std::fs::read_to_string(elf.with_file_name("firmware/arm2/config.h")).unwrap();
    let max_per_tick: f64 = config
        .lines()
        .find_map(|l| l.strip_prefix("#define MAX_STEPS_PER_TICK "))
        .and_then(|v| v.trim().parse().ok())
        .expect("MAX_STEPS_PER_TICK");
    let approach = table.iter().map(|r| r[0].unsigned_abs()).max().unwrap() as f64 / max_per_tick;
    let approach_ms = 5.0 * (approach.ceil() + 2.0);
    let expect = |c: usize, ph: i64| -> f64 {
        let pos = ph.rem_euclid(period_ticks) * fwc.samples as i64;
        let (i, rem) = ((pos / period_ticks) as usize, pos % period_ticks);
        let (a, b) = (table[c][i] as f64, table[c][(i + 1) % fwc.samples] as f64);
        a + (b - a) * rem as f64 / period_ticks as f64
    };

    let (busy_addr, _, _) = symbol(&elf, "g_busy_max_us").expect("g_busy_max_us");
    // Forward from rest, backward, stop, home.
    let out = run(Command::new(harness())
        .arg(&elf)
        .args(["--ms", "4000", "--step", &step_pins(&fwc), "--busy-addr", &format!("{busy_addr:x}")])
        .args(["--cmd", "10:f", "--cmd", "2010:b", "--cmd", "2510:s", "--cmd", "2600:t", "--cmd", "2700:h"]));
    let mut r = Run::default();
    let mut counted: Vec<(f64, Vec<i64>)> = Vec::new();
    for l in out.lines() {
        let mut it = l.splitn(3, ' ');
        let (kind, us, rest) =
            (it.next().unwrap_or(""), it.next().unwrap_or("0").parse::<f64>().unwrap_or(0.0), it.next().unwrap_or(""));
        match kind {
            "U" => r.lines.push((us, rest.to_string())),
            "E" if rest.starts_with("counted ") => {
                counted.push((us, rest[8..].split(',').map(|x| x.parse().unwrap()).collect()))
            }
            "E" => r.events.push((us, rest.to_string())),
            _ => {}
        }
    }
    let (t_f, t_b, t_s, t_h) = (r.ok_at("forward"), r.ok_at("backward"), r.ok_at("stop"), r.ok_at("home"));
    let tel: Vec<(f64, Vec<f64>)> = r
        .lines
        .iter()
        .filter_map(|(_, l)| l.split(',').map(|x| x.parse::<f64>()).collect::<Result<Vec<_>, _>>().ok())
        .map(|v| (v[0], v[1..].to_vec()))
        .collect();
    let tick = |t: f64| (t / 5.0).round() as i64;
    let (mut moving, mut lines, mut caught) = (0, 0, None);
    for (t, v) in &tel {
        let ph = if *t < t_f {
            continue;
        } else if *t < t_b {
            tick(*t) - tick(t_f)
        } else if *t < t_s {
            (tick(t_b) - tick(t_f)) - (tick(*t) - tick(t_b))
        } else {
            break;
        };
        // Target within one step of the table's interpolation; once the motors have
        // reached the table they stay on it (it never asks for more than
        // MAX_STEPS_PER_TICK).
        for (c, &x) in v[..cables].iter().enumerate() {
            assert!((x - expect(c, ph)).abs() <= 1.0, "t={t} cable {c}: {x} vs {:.2}", expect(c, ph));
        }
        if caught.is_none() && v[..cables] == v[cables..2 * cables] {
            caught = Some(*t);
        }
        if caught.is_some() {
            assert_eq!(v[..cables], v[cables..2 * cables], "t={t}: a position lags its target");
        } else {
            assert!(*t - t_f <= approach_ms + 20.0, "t={t}: still approaching the start after {approach_ms} ms");
        }
        moving += v[..cables].iter().any(|&x| x != 0.0) as usize;
        lines += 1;
    }
    assert!(lines > 60 && moving > 50, "{lines} lines, {moving} away from straight");
    eprintln!("arm2: on the table {:.0} ms after `f` (bound {approach_ms} ms)", caught.unwrap() - t_f);
    // (After `b` the phase runs back from where it was: the targets above retrace the
    // cycle, checked line by line against the table.)
    // Pulses on the pins: while stopped, the counted positions equal the reported ones
    // and do not move; after home every cable is back at zero.
    let stopped: Vec<&(f64, Vec<i64>)> =
        counted.iter().filter(|(us, _)| *us > (t_s + 20.0) * 1000.0 && *us < t_h * 1000.0).collect();
    assert!(stopped.len() > 5 && stopped.windows(2).all(|w| w[0].1 == w[1].1), "motors moved while stopped");
    let held = tel.iter().find(|(t, _)| *t > t_s + 20.0 && *t < t_h).expect("telemetry while stopped");
    for c in 0..cables {
        assert_eq!(stopped[0].1[c] as f64, held.1[cables + c], "cable {c}: pulses counted on the pin vs reported");
    }
    assert!(stopped[0].1.iter().any(|&n| n.abs() > 50), "the arm never moved: {:?}", stopped[0].1);
    let last = counted.last().expect("final count");
    assert!(last.1.iter().all(|&n| n == 0), "not home: {:?}", last.1);
    let busy = r.busy_max_us();
    eprintln!("arm2: longest tick {busy} us of 5000");
    assert!(busy < 4000.0);
}

/// The step tables of waveform.h as integers, [cable][sample].
fn step_table(waveform_h: &str) -> Vec<Vec<i64>> {
    let body = &waveform_h[waveform_h.find("PROGMEM = {").expect("STEP_TABLE")..];
    let mut rows = Vec::new();
    for chunk in body.split('{').skip(2) {
        let vals = chunk.split('}').next().unwrap();
        rows.push(vals.split(',').map(|v| v.trim()).filter(|v| !v.is_empty()).map(|v| v.parse().unwrap()).collect());
    }
    rows
}

/// arm2 has `[arm.trajectory]` (a 30 mm circle at z = 200 mm, 10 s), so its firmware
/// must play the IK's cable lengths, and those must be the immersed-cable statics
/// (eq 6.1-6.21) of the bends the IK chose. Checked independently of the program:
/// - forward kinematics (eq 6.22-6.23, written here with nalgebra) of each sample's
///   bends puts the tip on the design's circle, a hundredth of a turn per sample;
/// - each section's own cables, with cable i at 2π(i−1)/3 from the x axis (§6.2.2), hold
///   the section in equilibrium: inverting each length for the cable arc (eq 6.10,
///   l = 2u·R_g, Δy = R_g sin u), eq 6.13's third line gives its tension, and the
///   moments of eq 6.21 balance K_b·κ_c with no sideways moment; an unloaded cable is
///   at its eq 6.28 baseline and a loaded one is shorter than that (it sinks in);
/// - a cable of section 2 does not change with section 1's bend (it runs through the
///   backbone tubing there, Fig 6.1E): its length is a function of section 2's bend only;
/// - the tables in waveform.h are −Δl·3200/(2π·10 mm), rounded.
#[test]
fn arm2_step_tables_are_the_ik_trajectory_with_immersed_cable_lengths() {
    use nalgebra::{Matrix4, Vector3};
    use snakec_core::design::Body;
    use snakec_core::model::cable_steps::CableTimeline;
    use std::f64::consts::{PI, TAU};
    let path = root().join("designs/arm2.toml");
    let out = build(&path, "fw-arm2-tables");
    let mut sources = Sources::default();
    let id = sources.add(path.display().to_string(), std::fs::read_to_string(&path).unwrap());
    let (inst, diags) = snakec_core::check(&sources, id, &[]);
    let inst = inst.unwrap_or_else(|| panic!("{diags:?}"));
    let Body::Arm(arm) = &inst.design.body else { panic!("arm") };
    let samples = inst.design.firmware.as_ref().unwrap().samples;
    let tl = CableTimeline::of(&inst.design, arm, inst.arm.as_ref(), samples).unwrap();
    assert_eq!(tl.model, "statics");
    // arm2.toml: L = 100 mm, h = 5 mm, d = 10 mm, K_b = 8e-4 N m², K_c = 5e4 N/m².
    let (l, h, d, kb, kc) = (0.1, 0.005, 0.01, 8e-4, 5e4);
    assert!((tl.path_s - 10.0).abs() < 1e-12, "the circle's period");
    // The IK's lap closes (tests/models.rs), so the table repeats the circle alone.
    assert_eq!(tl.return_s, 0.0, "a return of {} s was added", tl.return_s);
    assert!((tl.period - tl.path_s).abs() < 1e-12);

    // Forward kinematics, eq 6.22-6.23.
    let section = |phi: f64, g: f64| -> Matrix4<f64> {
        let cap = Matrix4::new_translation(&Vector3::new(0.0, 0.0, h));
        let rz = |a: f64| Matrix4::from_axis_angle(&Vector3::z_axis(), a);
        let (p, k) = (phi, phi / l);
        let mut arc = Matrix4::from_axis_angle(&Vector3::y_axis(), p);
        if p.abs() > 1e-12 {
            arc[(0, 3)] = (1.0 - p.cos()) / k;
            arc[(2, 3)] = p.sin() / k;
        } else {
            arc[(2, 3)] = l;
        }
        cap * rz(g) * arc * rz(-g) * cap
    };
    let mut last_angle = None;
    let mut on_circle = 0;
    for (s, bd) in tl.bends.iter().enumerate() {
        // Samples on the lap (the return segment leaves the circle).
        if s as f64 * tl.period / samples as f64 > tl.path_s {
            break;
        }
        on_circle += 1;
        let t: Matrix4<f64> = bd.iter().fold(Matrix4::identity(), |m, &(p, g)| m * section(p, g));
        let tip: Vector3<f64> = Vector3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)]);
        assert!((tip.z - 0.2).abs() < 2e-4 && (tip.x.hypot(tip.y) - 0.03).abs() < 2e-4, "sample {s}: tip {tip:?}");
        let ang = tip.y.atan2(tip.x);
        if let Some(a) = last_angle {
            let step: f64 = (ang - a + 3.0 * PI) % TAU - PI;
            let want = TAU * tl.period / tl.path_s / samples as f64;
            assert!((step - want).abs() < 0.01, "sample {s}: turned {step} rad, want {want}");
        }
        last_angle = Some(ang);
    }
    assert!(on_circle >= samples / 2, "only {on_circle} samples on the circle");
    // The table closes: its last sample is no further from its first than the
    // fastest change between neighbouring samples.
    for c in 0..6 {
        let row = &tl.lengths[c];
        let fastest = row.windows(2).map(|w| (w[1] - w[0]).abs()).fold(0.0, f64::max);
        assert!((row[0] - row[samples - 1]).abs() <= 1.5 * fastest + 1e-9, "cable {c} jumps at the wrap");
    }

    // The statics of each section from its own cables' lengths.
    let mut loaded_seen = 0;
    for (s, bd) in tl.bends.iter().enumerate() {
        for (j, &(phi, g)) in bd.iter().enumerate() {
            let kappa = phi / l;
            let (mut m, mut lat) = (0.0, 0.0);
            for i in 0..3 {
                let beta = TAU * i as f64 / 3.0 - g;
                let di = d * beta.cos();
                let len = l + tl.lengths[3 * j + i][s];
                let base = l - di * phi;
                if (len - base).abs() < 1e-12 {
                    continue; // taut, no tension
                }
                assert!(len < base, "sample {s} section {j} cable {i}: a loaded cable sinks in");
                loaded_seen += 1;
                let alpha = phi / 2.0;
                let dy = (1.0 / kappa - di) * alpha.sin();
                // l/(2Δy) = u/sin u, increasing in u on (0, α].
                let target = len / (2.0 * dy);
                let (mut lo, mut hi) = (1e-12, alpha);
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if mid / mid.sin() < target {
                        lo = mid
                    } else {
                        hi = mid
                    }
                }
                let u = 0.5 * (lo + hi);
                let rg = dy / u.sin();
                let th0 = alpha - u;
                let kg = 1.0 / rg;
                let tension = kc / kg * ((1.0 / kappa - di) * (1.0 - alpha.cos()) - (1.0 - (alpha - th0).cos()) / kg);
                assert!(tension > 0.0, "sample {s} section {j} cable {i}: tension {tension}");
                m += tension * d * th0.cos() * beta.cos();
                lat += tension * d * th0.cos() * beta.sin();
            }
            let need = kb * kappa;
            assert!((m - need).abs() < 1e-5 * need.max(1e-6), "sample {s} section {j}: moment {m} vs K_b κ = {need}");
            assert!(lat.abs() < 1e-5 * need.max(1e-6), "sample {s} section {j}: sideways moment {lat}");
        }
    }
    assert!(loaded_seen > samples, "only {loaded_seen} loaded cables over the circle");

    // Section 2's cables depend on section 2's bend only: two samples with (nearly) the
    // same section-2 bend have (nearly) the same section-2 lengths whatever section 1 does.
    for a in 0..samples {
        for b in 0..samples {
            let (pa, pb) = (tl.bends[a][1], tl.bends[b][1]);
            let va = (pa.0 * pa.1.cos(), pa.0 * pa.1.sin());
            let vb = (pb.0 * pb.1.cos(), pb.0 * pb.1.sin());
            if (va.0 - vb.0).hypot(va.1 - vb.1) < 1e-9 {
                for c in 3..6 {
                    assert!((tl.lengths[c][a] - tl.lengths[c][b]).abs() < 1e-9);
                }
            }
        }
    }

    // waveform.h holds exactly these lengths as steps.
    let spm = 3200.0 / (TAU * 0.01);
    let table = step_table(&std::fs::read_to_string(out.join("firmware/arm2/waveform.h")).unwrap());
    assert_eq!(table.len(), 6);
    for (c, row) in table.iter().enumerate() {
        assert_eq!(row.len(), samples);
        for (s, &v) in row.iter().enumerate() {
            assert_eq!(v, (-tl.lengths[c][s] * spm).round() as i64, "cable {c} sample {s}");
        }
    }
    let header = std::fs::read_to_string(out.join("firmware/arm2/waveform.h")).unwrap();
    assert!(header.contains("immersed-cable statics"), "the header names its source");
}

/// The arm's dead-man: told `f` and then nothing, arm2 with a 300 ms dead-man stops
/// at 310 ms and its steppers hold from then on.
#[test]
fn arm2_dead_man_holds_the_cables_when_the_host_falls_silent() {
    if !toolchain() {
        return;
    }
    let (elf, inst) = compile_design("arm2", &[r#"firmware.deadman="300 ms""#]);
    let fwc = inst.design.firmware.clone().unwrap();
    let out =
        run(Command::new(harness()).arg(&elf).args(["--ms", "1200", "--step", &step_pins(&fwc), "--cmd", "10:f"]));
    let mut stop = None;
    let mut counted: Vec<(f64, Vec<i64>)> = Vec::new();
    for l in out.lines() {
        let mut it = l.splitn(3, ' ');
        let (kind, us, rest) =
            (it.next().unwrap_or(""), it.next().unwrap_or("0").parse::<f64>().unwrap_or(0.0), it.next().unwrap_or(""));
        if kind == "U" && rest.starts_with("OK stop by the dead-man") {
            stop = Some(rest.rsplit("t_ms=").next().unwrap().parse::<f64>().unwrap());
        }
        if kind == "E" && rest.starts_with("counted ") {
            counted.push((us / 1e3, rest[8..].split(',').map(|x| x.parse().unwrap()).collect()));
        }
    }
    let t_stop = stop.expect("the dead-man stops the arm");
    assert!((t_stop - 310.0).abs() <= 10.0, "stopped at {t_stop} ms");
    let before: Vec<&Vec<i64>> = counted.iter().filter(|(t, _)| *t < t_stop).map(|(_, c)| c).collect();
    assert!(before.windows(2).any(|w| w[0] != w[1]), "the cables moved before the stop");
    let after: Vec<&Vec<i64>> = counted.iter().filter(|(t, _)| *t > t_stop + 20.0).map(|(_, c)| c).collect();
    assert!(after.len() > 50 && after.windows(2).all(|w| w[0] == w[1]), "the cables move after the dead-man");
}

/// CRC-8 as docs/serial.md states it (polynomial 0x07, initial 0, no reflection), the
/// test's own implementation.
fn crc8(bytes: &[u8]) -> u8 {
    bytes.iter().fold(0u8, |mut c, &b| {
        c ^= b;
        for _ in 0..8 {
            c = if c & 0x80 != 0 { (c << 1) ^ 0x07 } else { c << 1 };
        }
        c
    })
}

/// A framed line, `N<n> <command>*<crc>`.
fn frame(n: u32, command: &str) -> String {
    let body = format!("N{n} {command}");
    format!("{body}*{}", crc8(body.as_bytes()))
}

#[test]
fn the_crc_is_the_catalogued_crc8_and_the_documented_examples() {
    // CRC-8 with polynomial 0x07 and initial value 0 (CRC-8/SMBUS) checks to 0xF4.
    assert_eq!(crc8(b"123456789"), 0xF4);
    let doc = std::fs::read_to_string(root().join("docs/serial.md")).unwrap();
    for n_cmd in [(0, "?"), (1, "f")] {
        assert!(doc.contains(&format!("`{}`", frame(n_cmd.0, n_cmd.1))), "docs/serial.md's example {n_cmd:?}");
    }
}

/// Framed lines: a corrupt, malformed, out-of-order or repeated line is refused with a
/// resend request (or "again") and runs nothing; good frames run once, in order, and
/// their replies carry their numbers. In framed mode an unframed command is refused,
/// but `?` and `s` still work.
#[test]
fn snake6_framed_lines_run_once_and_in_order() {
    if !toolchain() {
        return;
    }
    let fw = firmware("snake6");
    let good_f = frame(1, "f");
    let corrupt = good_f.replace(" f*", " b*"); // one byte changed in flight
    let cmds: Vec<(f64, Vec<u8>)> = vec![
        (10.0, frame(0, "?").into_bytes()),
        (20.0, corrupt.into_bytes()),
        (30.0, b"N1 f*x".to_vec()),
        (40.0, frame(3, "f").into_bytes()),
        (50.0, b"f".to_vec()),
        (60.0, b"N1 f*\x01".to_vec()),
        (70.0, good_f.clone().into_bytes()),
        (80.0, good_f.into_bytes()),
        (90.0, frame(2, "l 20").into_bytes()),
        (100.0, b"?".to_vec()),
        (110.0, frame(3, "t").into_bytes()),
        (120.0, frame(4, "l 2 psi").into_bytes()),
        (130.0, b"s".to_vec()),
    ];
    let r = simulate_raw(&fw, 300.0, &cmds, None);
    let replies: Vec<&str> = r
        .lines
        .iter()
        .map(|(_, l)| l.as_str())
        .filter(|l| !l.starts_with("# snakec") && !l.starts_with("# commands") && !l.starts_with("t_ms"))
        .filter(|l| !l.as_bytes()[0].is_ascii_digit())
        .collect();
    let expect = [
        "N0 # snake6 mode=0 fault=0 framed=1 next_n=1 ",
        "RS 1 checksum",
        "RS 1 malformed",
        "RS 1 out of order",
        "ERR framed mode",
        "RS 1 dropped: line holds a non-printable byte",
        "N1 OK forward at t_ms=",
        "N1 OK again; not repeated",
        "N2 OK bias 20.00 kPa on channel 1",
        "# snake6 mode=1 fault=0 framed=1 next_n=3 ",
        "N3 ",
        "N4 ERR bias must be",
        "OK stop at t_ms=",
    ];
    assert_eq!(replies.len(), expect.len(), "{replies:#?}");
    for (got, want) in replies.iter().zip(expect) {
        assert!(got.starts_with(want), "{got:?} does not start with {want:?}\n{replies:#?}");
    }
    // The `t` reply is a whole telemetry line after its number.
    let t_reply = replies[10].strip_prefix("N3 ").unwrap();
    assert_eq!(t_reply.split(',').filter(|x| x.parse::<f64>().is_ok()).count(), 13, "{t_reply}");
    // Only the good `N1 f` at 70 ms moved the robot, once.
    let opened = r.event("first_duty_nonzero").expect("the good frame starts the wave");
    assert!(opened > 70e3, "a valve opened at {opened} µs, before the good frame");
    assert_eq!(r.lines.iter().filter(|(_, l)| l.contains("OK forward")).count(), 1);
}

/// A leak injected into one channel while the robot moves: a FAULT naming that channel
/// once it has spent `firmware.leak_time` at full duty far below its setpoint (added
/// up over its strokes, as the telemetry shows), then every duty zero and no telemetry
/// unasked. A supply lost on every channel trips the same fault. Before the leak, the
/// healthy robot runs with the same setting and trips nothing.
#[test]
fn snake6_latches_a_leak_fault_on_the_leaking_channel() {
    if !toolchain() {
        return;
    }
    let fw = firmware_with("snake6", &[r#"firmware.leak_time="300 ms""#]);
    let leak_ms = 1500.0;
    let mut cmds: Vec<(f64, Vec<u8>)> = vec![(10.0, b"f".to_vec())];
    cmds.extend((0..3).map(|k| (3600.0 + 50.0 * k as f64, b"t".to_vec())));
    let r = simulate_with(&fw, 3800.0, &cmds, None, &["--leak", &format!("{leak_ms}:1:5")]);
    let (fault_us, line) = r.line_at("FAULT").unwrap_or_else(|| panic!("no FAULT: {:#?}", r.lines));
    assert!(line.starts_with("FAULT leak on channel 1: "), "{line}");
    assert!(line.contains("at full duty for 300 ms"), "{line}");
    let t_fault = fault_us / 1e3;
    assert!(t_fault > leak_ms + 300.0, "FAULT at {t_fault} ms, before the leak could add up");
    // The telemetry (every 20 ms) from the leak to the FAULT: channel 1's time at duty
    // 255 more than 20 kPa below its setpoint, less its time within 20 kPa of a
    // setpoint above zero, is the 300 ms, within the sampling (a line per 4 ticks).
    let tel = r.telemetry(4);
    let (mut starved, mut tracked) = (0.0, 0.0);
    for (_, v) in tel.iter().filter(|(t, _)| *t > leak_ms && *t < t_fault) {
        let e = v[1] - v[5];
        starved += 20.0 * (v[9] == 255.0 && e > 20.0) as u8 as f64;
        tracked += 20.0 * (v[1] > 0.0 && e <= 20.0) as u8 as f64;
    }
    eprintln!("leak: {starved} ms starved, {tracked} ms tracking before the FAULT at {t_fault} ms");
    assert!(starved > 300.0 && (starved - tracked - 300.0).abs() <= 60.0, "{starved} - {tracked} ms");
    let before: Vec<_> = tel.iter().filter(|(t, _)| *t < leak_ms).collect();
    assert!(before.len() > 60 && before.iter().any(|(_, v)| v[8..].iter().any(|&d| d > 0.0)));
    // After it: every valve off, and telemetry only for the three `t`s.
    let zero = r.event("all_duties_zero").expect("duties went to zero");
    assert!(zero <= fault_us + 5000.0, "duties zero at {zero} µs, FAULT line at {fault_us} µs");
    let after: Vec<_> = tel.iter().filter(|(t, _)| *t > t_fault + 25.0).collect();
    assert_eq!(after.len(), 3, "{after:?}");
    assert!(after.iter().all(|(_, v)| v[..4].iter().all(|&s| s == 0.0) && v[8..].iter().all(|&d| d == 0.0)));
    assert!(r.event("duty_nonzero_after_fault").is_none(), "a valve came back on");

    // The supply lost on every channel: a leak FAULT too, on some channel.
    let lost = simulate_with(&fw, 2500.0, &[(10.0, b"f".to_vec())], None, &["--supply-loss", "1000"]);
    let (_, line) = lost.line_at("FAULT").unwrap_or_else(|| panic!("no FAULT: {:#?}", lost.lines));
    assert!(line.starts_with("FAULT leak on channel "), "{line}");
}

/// A hung loop is reset by the watchdog into the power-on state: stopped, every valve
/// off, the banner saying `reset=watchdog`, and `?` answering. The hang is a command
/// that only the test build has (`-DSNAKEC_TEST_HOOKS`).
#[test]
fn snake6_watchdog_resets_a_hung_loop_into_the_safe_state() {
    if !toolchain() {
        return;
    }
    let fw = firmware_flags("snake6", &[], &["-DSNAKEC_TEST_HOOKS"]);
    let cmds = [(10.0, "f"), (400.0, "hang"), (1300.0, "t"), (1310.0, "?")];
    let r = simulate(&fw, 1400.0, &cmds, None);
    let reset = r.events.iter().find(|(_, e)| e.starts_with("reset")).expect("the watchdog reset the board");
    let after_ms = reset.0 / 1e3 - 400.0;
    // WDTO_500MS nominally; the AVR's watchdog oscillator may run ±10 % or so.
    assert!((450.0..650.0).contains(&after_ms), "reset {after_ms} ms after the hang");
    let banners: Vec<&str> =
        r.lines.iter().filter(|(_, l)| l.starts_with("# snakec firmware")).map(|(_, l)| l.as_str()).collect();
    assert_eq!(banners.len(), 2, "{banners:#?}");
    assert!(!banners[0].contains("reset=watchdog") && banners[1].ends_with("reset=watchdog"), "{banners:#?}");
    assert!(banners[1].contains("protocol=2 family=planar channels=4 max_kpa=206.84"), "{}", banners[1]);
    let tel = r.telemetry(4);
    let last = tel.last().expect("the `t` reply");
    assert!(last.1[8..].iter().all(|&d| d == 0.0) && last.1[..4].iter().all(|&s| s == 0.0), "{last:?}");
    assert!(r.line_at("# snake6 mode=0 fault=0").is_some(), "{:#?}", r.lines);
}

/// `firmware.telemetry_rate`: lines at that rate while moving, none while stopped.
#[test]
fn snake6_sends_telemetry_at_the_designs_rate_while_moving() {
    if !toolchain() {
        return;
    }
    let fw = firmware_with("snake6", &[r#"firmware.telemetry_rate="10 Hz""#]);
    let r = simulate(&fw, 1500.0, &[(300.0, "f"), (1200.0, "s")], None);
    let (t_f, t_s) = (r.ok_at("forward"), r.line_at("OK stop").map(|(us, _)| us / 1e3).unwrap());
    let t: Vec<f64> = r.telemetry(4).iter().map(|(t, _)| *t).collect();
    assert!(t.iter().all(|&x| x >= t_f && x <= t_s), "telemetry while stopped: {t:?}");
    assert!(t.windows(2).all(|w| (w[1] - w[0] - 100.0).abs() < 1e-9), "{t:?}");
    assert!(t.len() >= 8, "{t:?}");
}

/// A babbling cable cannot keep a robot moving: with the dead-man at 300 ms, 10,000
/// random bytes typed after `f` (the harness's xorshift stream, 0.9 s on the wire)
/// are no sign of life, so the robot stops on time, and no noise line is taken.
#[test]
fn snake6_noise_does_not_feed_the_dead_man() {
    if !toolchain() {
        return;
    }
    let fw = firmware_with("snake6", &[r#"firmware.deadman="300 ms""#]);
    // The stream the harness types (seed 0), checked by the test's own reading of the
    // protocol: it holds no command that could run.
    let stream = noise(10_000);
    assert!(stream.split(|&c| c == b'\n' || c == b'\r').all(|l| !is_planar_command(l)), "the noise holds a command");
    let r = simulate_with(&fw, 1500.0, &[(10.0, b"f".to_vec())], None, &["--noise", "20:10000:0"]);
    let done = r.event("noise_done").expect("the noise was typed");
    let (_, line) = r.line_at("OK stop by the dead-man").expect("the dead-man stops the robot");
    let t_stop: f64 = line.rsplit("t_ms=").next().unwrap().parse().unwrap();
    assert!((t_stop - 310.0).abs() <= 5.0, "stopped at {t_stop} ms, the noise ran to {} ms", done / 1e3);
    assert!(done / 1e3 > t_stop + 300.0, "the noise outlasted the timeout");
    assert_eq!(r.lines.iter().filter(|(_, l)| l.starts_with("OK ")).count(), 2, "{:#?}", r.lines);
    let banners = r.lines.iter().filter(|(_, l)| l.starts_with("# snakec firmware")).count();
    assert_eq!(banners, 1, "the board reset");
}

/// The arm's sketch speaks the same framed protocol: its banner names it, a corrupt
/// frame gets a resend request and moves nothing, the good frame runs once with its
/// number on the reply, and in framed mode an unframed `f` is refused.
#[test]
fn arm2_takes_framed_lines_like_the_pressure_robots() {
    if !toolchain() {
        return;
    }
    let (elf, inst) = compile_design("arm2", &[]);
    let fwc = inst.design.firmware.clone().unwrap();
    let good = frame(1, "f");
    let mut c = Command::new(harness());
    c.arg(&elf).args(["--ms", "300", "--step", &step_pins(&fwc)]);
    for (t, line) in [
        (10.0, frame(0, "?")),
        (20.0, good.replace(" f*", " b*")),
        (30.0, "f".to_string()),
        (40.0, good.clone()),
        (50.0, good),
        (60.0, frame(2, "s")),
    ] {
        c.arg("--cmd").arg(format!("{t}:{line}"));
    }
    let out = run(&mut c);
    let uart: Vec<&str> =
        out.lines().filter_map(|l| l.strip_prefix("U ")).filter_map(|l| l.split_once(' ')).map(|(_, l)| l).collect();
    let banner = uart.iter().find(|l| l.starts_with("# snakec firmware")).expect("banner");
    assert!(
        banner.starts_with("# snakec firmware arm2 protocol=2 family=arm channels=6 deadman_ms=0 reset="),
        "{banner}"
    );
    let replies: Vec<&&str> = uart
        .iter()
        .filter(|l| {
            !l.starts_with("# snakec")
                && !l.starts_with("# commands")
                && !l.starts_with("t_ms")
                && !l.as_bytes()[0].is_ascii_digit()
        })
        .collect();
    let expect = [
        "N0 # arm2 mode=0 framed=1 next_n=1 ",
        "RS 1 checksum",
        "ERR framed mode",
        "N1 OK forward at t_ms=",
        "N1 OK again; not repeated",
        "N2 OK stop at t_ms=",
    ];
    assert_eq!(replies.len(), expect.len(), "{replies:#?}");
    for (got, want) in replies.iter().zip(expect) {
        assert!(got.starts_with(want), "{got:?} does not start with {want:?}");
    }
    // The steppers moved only after the good frame at 40 ms.
    let moved = out
        .lines()
        .filter_map(|l| l.strip_prefix("E "))
        .filter_map(|l| l.split_once(" counted "))
        .find(|(_, n)| n.split(',').any(|x| x != "0"))
        .map(|(us, _)| us.parse::<f64>().unwrap() / 1e3)
        .expect("the arm moved");
    assert!(moved > 40.0, "a cable moved at {moved} ms");
}
