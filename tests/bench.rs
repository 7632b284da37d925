//! The bench end to end, without hardware: the generated firmware runs in simavr
//! (tests/firmware/harness.c) against the pneumatic plant, its UART0 exposed as a
//! pseudo-terminal and paced to real time, and `snakec monitor` connects to that pty
//! as it would to a board's /dev/ttyACM0. The harness's own log (every UART line and
//! every plant event, stamped with simulated time) is the witness the tests read.

#[path = "firmware/avr.rs"]
mod avr;
mod common;

use avr::*;
use common::{root, scratch, snakec};
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// A simulated board: the harness with a pty, and what it has printed so far.
struct Board {
    child: Child,
    port: PathBuf,
    log: Arc<Mutex<Vec<String>>>,
}

impl Board {
    /// Starts the harness on `fw` with `--pty` (and `extra` options), for at most `ms`
    /// of simulated time, and waits until its pty is there.
    fn start(fw: &Firmware, name: &str, ms: f64, extra: &[&str]) -> Board {
        let port = scratch(&format!("bench-{name}")).join("ttyACM0");
        let mut c = harness_cmd(fw, ms);
        c.arg("--pty").arg(&port).args(extra).stdout(Stdio::piped()).stderr(Stdio::null());
        let mut child = c.spawn().expect("start the harness");
        let log = Arc::new(Mutex::new(Vec::new()));
        let out = child.stdout.take().unwrap();
        let sink = Arc::clone(&log);
        std::thread::spawn(move || {
            for l in BufReader::new(out).lines().map_while(Result::ok) {
                sink.lock().unwrap().push(l);
            }
        });
        let b = Board { child, port, log };
        b.wait_for(Duration::from_secs(30), |l| l.contains(" pty ")).expect("the harness's pty");
        b
    }

    /// Waits until a log line satisfies `pred`; returns it.
    fn wait_for(&self, timeout: Duration, pred: impl Fn(&str) -> bool) -> Option<String> {
        let start = Instant::now();
        while start.elapsed() < timeout {
            if let Some(l) = self.log.lock().unwrap().iter().find(|l| pred(l)) {
                return Some(l.clone());
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        None
    }

    /// Stops the harness (SIGTERM: it flushes its log) and returns the log.
    fn stop(mut self) -> Log {
        let _ = Command::new("kill").args(["-TERM", &self.child.id().to_string()]).status();
        let _ = self.child.wait();
        std::thread::sleep(Duration::from_millis(100));
        let lines = self.log.lock().unwrap().clone();
        Log::parse(&lines)
    }
}

/// The harness's log: UART lines and events, each at its simulated time in ms.
#[derive(Debug, Default)]
struct Log {
    uart: Vec<(f64, String)>,
    events: Vec<(f64, String)>,
}

impl Log {
    fn parse(lines: &[String]) -> Log {
        let mut log = Log::default();
        for l in lines {
            let mut it = l.splitn(3, ' ');
            let (kind, us, rest) = (it.next().unwrap_or(""), it.next().unwrap_or("0"), it.next().unwrap_or(""));
            let ms = us.parse::<f64>().unwrap_or(0.0) / 1e3;
            match kind {
                "U" => log.uart.push((ms, rest.to_string())),
                "E" => log.events.push((ms, rest.to_string())),
                _ => {}
            }
        }
        log
    }
    fn line(&self, prefix: &str) -> Option<(f64, &str)> {
        self.uart.iter().find(|(_, l)| l.starts_with(prefix)).map(|(t, l)| (*t, l.as_str()))
    }
    fn lines(&self, contains: &str) -> Vec<(f64, &str)> {
        self.uart.iter().filter(|(_, l)| l.contains(contains)).map(|(t, l)| (*t, l.as_str())).collect()
    }
    /// The firmware's t_ms of every unasked telemetry line (a line that starts with a
    /// digit; a framed `t` reply starts with `N`). Lines arrive some ms after their
    /// stamp, behind what the UART still has to send.
    fn stamps(&self) -> Vec<f64> {
        self.uart
            .iter()
            .filter(|(_, l)| l.as_bytes().first().is_some_and(u8::is_ascii_digit))
            .filter_map(|(_, l)| l.split(',').next()?.parse().ok())
            .collect()
    }
    fn event(&self, prefix: &str) -> Option<f64> {
        self.events.iter().find(|(_, e)| e.starts_with(prefix)).map(|(t, _)| *t)
    }
}

/// `snakec monitor` on the board's port with the design and a script.
fn monitor(board: &Board, design: &str, sets: &[&str], script: &str, out: Option<&Path>) -> Command {
    let mut c = snakec();
    c.arg("monitor").arg("--port").arg(&board.port).arg("--design").arg(root().join("designs").join(design));
    for s in sets {
        c.args(["--set", s]);
    }
    c.args(["--run", script]);
    if let Some(o) = out {
        c.arg("-o").arg(o);
    }
    c
}

fn ok(o: &Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "monitor failed ({:?}):\n{}\n{err}", o.status, String::from_utf8_lossy(&o.stdout));
    err
}

/// CSV rows as maps from the header's names.
fn csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().expect("a header").split(',').map(str::to_string).collect();
    let rows = lines.map(|l| l.split(',').map(str::to_string).collect()).collect();
    (header, rows)
}

fn column(header: &[String], name: &str) -> usize {
    header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

/// One simulated board at a time: each takes a core to keep up with real time.
fn one_board() -> std::sync::MutexGuard<'static, ()> {
    static BENCH: Mutex<()> = Mutex::new(());
    BENCH.lock().unwrap_or_else(|e| e.into_inner())
}

/// t_ms announced by the firmware's "OK <what> ... at t_ms=N" (framed or not).
fn ok_at(log: &Log, what: &str) -> f64 {
    let (_, l) = log
        .uart
        .iter()
        .find(|(_, l)| l.contains(&format!("OK {what}")) && l.contains("t_ms="))
        .unwrap_or_else(|| panic!("no `OK {what}` in {:#?}", log.uart));
    l.rsplit("t_ms=").next().unwrap().parse().unwrap()
}

/// The setpoint the firmware should command, kPa: the design's table for `ch` in whole
/// ADC counts, interpolated as the firmware does at `ticks` into the wave.
fn table_kpa(inst: &snakec_core::model::Instance, fw: &Firmware, ch: usize, ticks: u64, period_ticks: u64) -> f64 {
    let table = &inst.tables.as_ref().expect("pressure tables").forward[ch];
    let counts = |p: f64| (1024.0 * (0.8 * p / (fw.fs_kpa * 1e3) + 0.1)).round();
    let pos = (ticks % period_ticks) * fw.samples as u64;
    let (i, rem) = ((pos / period_ticks) as usize, pos % period_ticks);
    let (a, b) = (counts(table[i]), counts(table[(i + 1) % fw.samples]));
    let c = a + (b - a) * rem as f64 / period_ticks as f64;
    (c / 1024.0 - 0.1) / 0.8 * fw.fs_kpa
}

/// Forward, steer, stop from a script: the monitor records telemetry in SI whose
/// setpoints are the design's tables (and the eq 4.9 bias ramp once the bias takes
/// effect), writes the events and plots them; the firmware saw framed lines only.
#[test]
fn a_scripted_run_is_recorded_with_the_designs_setpoints() {
    if !toolchain() {
        return;
    }
    let _one = one_board();
    let (elf, inst) = compile_design("snake6", &[]);
    let fw = firmware_of(elf, &inst);
    let board = Board::start(&fw, "scripted", 60_000.0, &[]);
    let out = scratch("bench-scripted-out");
    let o = monitor(&board, "snake6.toml", &[], "f; wait 2 s; l 20 kPa; wait 4 s; s", Some(&out)).output().unwrap();
    let log = board.stop();
    let stderr = ok(&o);
    assert!(!stderr.contains("warning"), "the board matches the design: {stderr}");
    let t_f = ok_at(&log, "forward");
    let t_b = ok_at(&log, "bias 20.00 kPa on channel 1");
    assert!(log.uart.iter().any(|(_, l)| l.starts_with("N") && l.contains(" OK forward")), "f was framed");

    let (h, rows) = csv(&out.join("telemetry.csv"));
    let (time, set0, meas0, duty0) =
        (column(&h, "time_s"), column(&h, "set_0_pa"), column(&h, "meas_0_pa"), column(&h, "duty_0"));
    assert!(rows.len() > 100, "{} rows", rows.len());
    let period_ticks = 200; // 1 s at 200 Hz
    let max_kpa = inst.design.firmware.as_ref().unwrap().max_pressure.unwrap() / 1e3;
    let mut checked = 0;
    for r in &rows {
        let t_ms = r[time].parse::<f64>().unwrap() * 1e3;
        if t_ms < t_f {
            continue;
        }
        let ticks = ((t_ms - t_f) / 5.0).round() as u64;
        for ch in 0..4 {
            let mut want = table_kpa(&inst, &fw, ch, ticks, period_ticks);
            if ch == 1 && t_ms >= t_b {
                want += 20.0 * ((t_ms - t_b) / 1000.0).min(1.0);
            }
            let want = want.clamp(0.0, max_kpa);
            let set = r[set0 + ch].parse::<f64>().unwrap() / 1e3;
            assert!((set - want).abs() <= 0.02, "t={t_ms} ms ch {ch}: recorded {set} kPa, table {want:.3}");
            let meas = r[meas0 + ch].parse::<f64>().unwrap();
            let duty = r[duty0 + ch].parse::<f64>().unwrap();
            assert!((0.0..=1.0).contains(&duty) && meas > -10e3 && meas < 700e3, "{r:?}");
        }
        checked += 1;
    }
    assert!(checked > 100, "{checked} rows checked");
    // The bias took effect at a period boundary after the wave began, and was recorded.
    assert_eq!((t_b - t_f) % 1000.0, 0.0);
    assert!(rows.iter().any(|r| r[time].parse::<f64>().unwrap() * 1e3 > t_b + 1000.0), "no row after the ramp");
    let events = std::fs::read_to_string(out.join("events.csv")).unwrap();
    assert!(events.lines().any(|e| e.contains(",ok,") && e.contains("OK forward")), "{events}");
    assert!(events.lines().any(|e| e.contains(",ok,") && e.contains("OK stop")), "{events}");
    let svg = std::fs::read_to_string(out.join("telemetry.svg")).unwrap();
    assert!(svg.starts_with("<svg") || svg.starts_with("<?xml"), "not an SVG");
    assert!(svg.matches("<polyline").count() + svg.matches("<path").count() >= 8, "4 channels × set and meas");
    // After `s` the robot is stopped: no telemetry comes unasked.
    let t_s = ok_at(&log, "stop");
    let unasked = log.stamps().into_iter().filter(|&t| t > t_s).count();
    assert_eq!(unasked, 0, "telemetry after the stop");
}

/// A cable that flips a bit in every 23rd byte the host sends (every second or third
/// line; a resent line, shorter than 23 bytes, then gets through): every corrupt
/// frame is refused with a resend request, the monitor resends it, and each command
/// runs once.
#[test]
fn corrupted_frames_are_resent_and_run_once() {
    if !toolchain() {
        return;
    }
    let _one = one_board();
    let (elf, inst) = compile_design("snake6", &[]);
    let fw = firmware_of(elf, &inst);
    let board = Board::start(&fw, "flip", 60_000.0, &["--flip", "23"]);
    let script = "l 5 kPa; l 10 kPa; r 5 kPa; l 0; ?; t; l 15 kPa; s";
    let o = monitor(&board, "snake6.toml", &[], script, None).output().unwrap();
    let log = board.stop();
    ok(&o);
    let flips = log.events.iter().filter(|(_, e)| e.starts_with("flipped")).count();
    let resends = log.lines("RS ").len();
    assert!(flips >= 3 && resends >= 3, "{flips} flips, {resends} resend requests: {:#?}", log.uart);
    for (want, n) in [
        ("OK bias 5.00 kPa on channel 1", 1),
        ("OK bias 10.00 kPa on channel 1", 1),
        ("OK bias 5.00 kPa on channel 3", 1),
        ("OK bias 0.00 kPa on channel 1", 1),
        ("OK bias 15.00 kPa on channel 1", 1),
    ] {
        let got = log.lines(want).len();
        assert_eq!(got, n, "`{want}` {got} times: {:#?}", log.uart);
    }
    // Nothing was misread as another command, and nothing moved.
    assert!(log.lines("OK forward").is_empty() && log.lines("OK backward").is_empty());
    assert!(log.event("first_duty_nonzero").is_none(), "a valve opened");
}

/// A leak injected into channel 2 while the robot moves: the firmware latches a FAULT
/// naming that channel once the leak has cost the design's leak_time, every duty goes
/// to zero, and the monitor records the FAULT and marks it on the plot.
#[test]
fn a_leak_is_a_fault_on_its_channel_and_is_recorded() {
    if !toolchain() {
        return;
    }
    let _one = one_board();
    let (elf, inst) = compile_design("snake6", &[]);
    let fw = firmware_of(elf, &inst);
    let leak_time = inst.design.firmware.as_ref().unwrap().leak_time * 1e3;
    let board = Board::start(&fw, "leak", 60_000.0, &["--leak", "1500:2:5"]);
    let out = scratch("bench-leak-out");
    let o = monitor(&board, "snake6.toml", &[], "f; wait 6 s; s", Some(&out)).output().unwrap();
    let log = board.stop();
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    let (t_fault, line) = log.line("FAULT").unwrap_or_else(|| panic!("no FAULT: {:#?}", log.uart));
    assert!(line.starts_with("FAULT leak on channel 2"), "{line}");
    let leak = log.event("leak_injected").unwrap();
    assert!(t_fault > leak + leak_time && t_fault < leak + 3.0 * leak_time, "FAULT {t_fault} ms, leak at {leak} ms");
    let zero = log.event("all_duties_zero").expect("every duty zero");
    assert!(zero <= t_fault + 5.0, "duties zero at {zero} ms, FAULT line at {t_fault} ms");
    assert!(log.event("duty_nonzero_after_fault").is_none());
    assert!(stderr.contains("FAULT leak on channel 2") || String::from_utf8_lossy(&o.stdout).contains("FAULT leak"));
    let events = std::fs::read_to_string(out.join("events.csv")).unwrap();
    assert!(events.starts_with("time_s,kind,text\n"), "{events}");
    assert!(events.lines().any(|e| e.contains(",fault,") && e.contains("FAULT leak on channel 2")), "{events}");
    let svg = std::fs::read_to_string(out.join("telemetry.svg")).unwrap();
    assert!(svg.contains("FAULT"), "the plot marks the FAULT");
}

/// The dead-man with a real host: while the monitor runs it keeps the robot moving
/// (longer than the timeout); frozen (SIGSTOP), it falls silent and the robot stops;
/// killed (SIGKILL) mid-run, the same.
#[test]
fn a_host_that_falls_silent_or_dies_is_stopped_by_the_dead_man() {
    if !toolchain() {
        return;
    }
    let _one = one_board();
    let sets = [r#"firmware.deadman="500 ms""#];
    let (elf, inst) = compile_design("snake6", &sets);
    let fw = firmware_of(elf, &inst);
    for how in ["STOP", "KILL"] {
        let board = Board::start(&fw, &format!("deadman-{how}"), 60_000.0, &[]);
        let mut child = monitor(&board, "snake6.toml", &sets, "f; wait 30 s; s", None)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        board.wait_for(Duration::from_secs(20), |l| l.contains(" OK forward")).expect("forward");
        // Moving for 2.5 s (5 timeouts) on the monitor's keep-alive.
        std::thread::sleep(Duration::from_millis(2500));
        let _ = Command::new("kill").args([&format!("-{how}"), &child.id().to_string()]).status();
        let stop = board.wait_for(Duration::from_secs(20), |l| l.contains("OK stop by the dead-man"));
        if how == "STOP" {
            let _ = child.kill();
        }
        let _ = child.wait();
        let log = board.stop();
        let stop = stop.unwrap_or_else(|| panic!("{how}: no dead-man stop: {:#?}", log.uart));
        let t_f = ok_at(&log, "forward");
        let t_stop: f64 = stop.rsplit("t_ms=").next().unwrap().parse().unwrap();
        assert!(t_stop - t_f > 1500.0, "{how}: stopped {} ms after forward, while the host talked", t_stop - t_f);
        // The last line the firmware took came at most 500 ms (and a tick) before.
        let last_heard = log
            .uart
            .iter()
            .filter(|(t, l)| l.starts_with('N') && *t <= t_stop + 1.0)
            .map(|(t, _)| *t)
            .fold(0.0, f64::max);
        assert!(t_stop - last_heard <= 520.0 + 20.0, "{how}: stop at {t_stop} ms, last reply at {last_heard} ms");
        // Stopped means no more telemetry unasked.
        let after = log.stamps().into_iter().filter(|&t| t > t_stop).collect::<Vec<_>>();
        assert!(after.is_empty(), "{how}: telemetry stamped after the stop at {t_stop} ms: {after:?}");
    }
}

/// Records the README's bench plot (docs/snake6-bench.svg and its PNG): snake6's
/// firmware in simavr, driven by `snakec monitor`, with a leak on channel 3 from 3 s.
/// Run it with `cargo test --release --test bench -- --ignored readme`.
#[test]
#[ignore]
fn readme_bench_plot() {
    if !toolchain() {
        return;
    }
    let _one = one_board();
    let (elf, inst) = compile_design("snake6", &[]);
    let fw = firmware_of(elf, &inst);
    let board = Board::start(&fw, "readme", 60_000.0, &["--leak", "3000:3:5"]);
    let out = scratch("bench-readme-out");
    let o = monitor(&board, "snake6.toml", &[], "f; wait 2 s; l 20 kPa; wait 8 s; s", Some(&out)).output().unwrap();
    board.stop();
    ok(&o);
    std::fs::copy(out.join("telemetry.svg"), root().join("docs/snake6-bench.svg")).unwrap();
    let png = Command::new("rsvg-convert")
        .args(["-w", "1000", "-o"])
        .arg(root().join("docs/snake6-bench.png"))
        .arg(out.join("telemetry.svg"))
        .status();
    assert!(png.is_ok_and(|s| s.success()), "rsvg-convert");
}
