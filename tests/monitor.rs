//! `snakec monitor` against a fake board on a pseudo-terminal: a thread that speaks
//! docs/serial.md (banner, header, framed replies `N<n> …`, `RS` on a bad CRC,
//! telemetry while moving), with the real binary on the pty's other end.
#![cfg(unix)]

use serialport::{SerialPort, TTYPort};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// The protocol's CRC-8 (poly 0x07, init 0), written again here so that the test does
/// not trust the monitor's.
fn crc8(bytes: &[u8]) -> u8 {
    let mut c = 0u8;
    for &b in bytes {
        c ^= b;
        for _ in 0..8 {
            c = if c & 0x80 != 0 { (c << 1) ^ 0x07 } else { c << 1 };
        }
    }
    c
}

fn frame(n: u16, cmd: &str) -> String {
    let body = format!("N{n} {cmd}");
    format!("{body}*{}", crc8(body.as_bytes()))
}

#[derive(Clone, Default)]
struct Behaviour {
    robot: &'static str,
    channels: usize,
    max_kpa: f64,
    /// Answer the first frame of this command with `RS <n> checksum` (as if it arrived corrupt).
    rs_first: Option<&'static str>,
    /// Run the first frame of this command but lose its reply.
    lose_reply: Option<&'static str>,
    /// Close the port this long after the robot starts moving.
    vanish_after: Option<Duration>,
    /// Trip a leak FAULT this long after the robot starts moving.
    fault_after: Option<Duration>,
    /// Send the banner, then answer nothing.
    mute: bool,
}

#[derive(Default)]
struct Log {
    /// Every line the board received.
    received: Vec<String>,
    /// Every command it ran.
    executed: Vec<String>,
}

struct Fake {
    path: String,
    log: Arc<Mutex<Log>>,
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Drop for Fake {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

struct Board {
    b: Behaviour,
    start: Instant,
    moving: bool,
    set: Vec<f64>,
    expected: u16,
    last: Option<u16>,
    framed: bool,
    rs_done: bool,
    lost_done: bool,
    moving_since: Option<Instant>,
    fault: bool,
}

impl Board {
    fn t_ms(&self) -> u128 {
        self.start.elapsed().as_millis()
    }

    fn telemetry(&self) -> String {
        let n = self.b.channels;
        let mut s = format!("{}", self.t_ms());
        for i in 0..n {
            s += &format!(",{:.2}", self.set[i]);
        }
        for i in 0..n {
            s += &format!(",{:.2}", (self.set[i] - 0.5).max(0.0));
        }
        for i in 0..n {
            s += if self.set[i] > 0.0 { ",128" } else { ",0" };
        }
        s
    }

    fn status(&self) -> String {
        format!(
            "# {} mode={} fault={} framed={} next_n={} busy_max_us=800 telemetry_dropped=0",
            self.b.robot,
            u8::from(self.moving),
            u8::from(self.fault),
            u8::from(self.framed),
            self.expected
        )
    }

    fn run(&mut self, cmd: &str, log: &Mutex<Log>) -> String {
        let words: Vec<&str> = cmd.split_whitespace().collect();
        if self.fault && !matches!(words.first().copied(), Some("?" | "s" | "t")) {
            return "FAULT latched: all valves off; reset the board".into();
        }
        log.lock().unwrap().executed.push(cmd.to_string());
        match words.first().copied().unwrap_or("") {
            "f" | "b" => {
                self.moving = true;
                self.moving_since.get_or_insert_with(Instant::now);
                self.set[0] = 20.0;
                format!("OK {} at t_ms={}", if words[0] == "f" { "forward" } else { "backward" }, self.t_ms())
            }
            "s" | "stop" => {
                self.moving = false;
                self.set.iter_mut().for_each(|v| *v = 0.0);
                format!("OK stop at t_ms={}", self.t_ms())
            }
            "l" => {
                let kpa: f64 = words.get(1).and_then(|w| w.parse().ok()).unwrap_or(-1.0);
                self.set[1] = kpa;
                format!("OK bias {kpa:.2} kPa on channel 1 at t_ms={}", self.t_ms())
            }
            "?" => self.status(),
            "t" => self.telemetry(),
            _ => "ERR unknown command; nothing done".into(),
        }
    }

    /// The reply to one line, if any.
    fn handle(&mut self, line: &str, log: &Mutex<Log>) -> Option<String> {
        let Some(rest) = line.strip_prefix('N') else {
            if self.framed && !matches!(line, "s" | "stop" | "?") {
                return Some("ERR framed mode: frame the line as N<n> <command>*<crc>".into());
            }
            return Some(self.run(line, log));
        };
        let e = self.expected;
        let Some((body, crc)) = line.rsplit_once('*') else { return Some(format!("RS {e} malformed")) };
        let (Some((num, cmd)), Ok(crc)) = (rest.split_once(' '), crc.parse::<u8>()) else {
            return Some(format!("RS {e} malformed"));
        };
        let cmd = cmd.split('*').next().unwrap_or("").trim().to_string();
        let Ok(n) = num.parse::<u16>() else { return Some(format!("RS {e} malformed")) };
        if crc8(body.as_bytes()) != crc {
            return Some(format!("RS {e} checksum"));
        }
        if n == 0 || n == e {
            if !self.rs_done && self.b.rs_first == Some(cmd.as_str()) {
                self.rs_done = true;
                return Some(format!("RS {e} checksum"));
            }
            let reply = self.run(&cmd, log);
            self.framed = true;
            self.last = Some(n);
            self.expected = n.wrapping_add(1);
            if !self.lost_done && self.b.lose_reply == Some(cmd.as_str()) {
                self.lost_done = true;
                return None;
            }
            return Some(format!("N{n} {reply}"));
        }
        if self.last == Some(n) {
            return Some(format!("N{n} OK again; not repeated"));
        }
        Some(format!("RS {e} out of order"))
    }
}

/// Held while a pty pair is made and while a monitor is spawned: `TTYPort::pair` opens
/// its fds without close-on-exec, so a monitor spawned meanwhile by another test would
/// inherit them and keep a "vanished" device open.
static SPAWN: Mutex<()> = Mutex::new(());

/// The pair, as copies that are closed on exec.
fn pair() -> (TTYPort, TTYPort) {
    let _g = SPAWN.lock().unwrap_or_else(|e| e.into_inner());
    let (master, slave) = TTYPort::pair().expect("a pseudo-terminal pair");
    (master.try_clone_native().unwrap(), slave.try_clone_native().unwrap())
}

fn fake(b: Behaviour) -> Fake {
    let (mut master, slave) = pair();
    let path = slave.name().expect("the pty's path");
    master.set_timeout(Duration::from_millis(10)).unwrap();
    let log = Arc::new(Mutex::new(Log::default()));
    let stop = Arc::new(AtomicBool::new(false));
    let (log2, stop2) = (Arc::clone(&log), Arc::clone(&stop));
    let thread = std::thread::spawn(move || {
        let _slave = slave;
        let mut board = Board {
            set: vec![0.0; b.channels],
            b: b.clone(),
            start: Instant::now(),
            moving: false,
            expected: 0,
            last: None,
            framed: false,
            rs_done: false,
            lost_done: false,
            moving_since: None,
            fault: false,
        };
        let n = b.channels;
        let mut header = String::from("t_ms");
        for g in ["set_", "meas_", "pwm_"] {
            for i in 0..n {
                header += &format!(",{g}{i}");
            }
        }
        let banner = format!(
            "# snakec firmware {} protocol=2 family=planar channels={n} max_kpa={} reset=external\r\n# commands: f, b, s, l <kPa>, r <kPa>, t, ?; framed: N<n> <command>*<crc8>\r\n{header}\r\n",
            b.robot, b.max_kpa
        );
        let _ = master.write_all(banner.as_bytes());
        let (mut buf, mut line) = ([0u8; 256], Vec::new());
        let mut last_tel = Instant::now();
        let deadline = Instant::now() + Duration::from_secs(60);
        while !stop2.load(Ordering::SeqCst) && Instant::now() < deadline {
            if let (Some(after), Some(since)) = (b.vanish_after, board.moving_since) {
                if since.elapsed() >= after {
                    return; // drops the master: the device is gone
                }
            }
            if let (Some(after), Some(since), false) = (b.fault_after, board.moving_since, board.fault) {
                if since.elapsed() >= after {
                    board.fault = true;
                    board.moving = false;
                    board.set.iter_mut().for_each(|v| *v = 0.0);
                    let _ = master.write_all(
                        b"FAULT leak on channel 0: 2.00 kPa against a setpoint of 20.00 kPa at full duty for 1000 ms; all valves off until reset\r\n",
                    );
                }
            }
            if let Ok(k) = master.read(&mut buf) {
                for &c in &buf[..k] {
                    if c == b'\n' || c == b'\r' {
                        if !line.is_empty() {
                            let text = String::from_utf8_lossy(&line).into_owned();
                            line.clear();
                            log2.lock().unwrap().received.push(text.clone());
                            if b.mute {
                                continue;
                            }
                            if let Some(r) = board.handle(&text, &log2) {
                                let _ = master.write_all(format!("{r}\r\n").as_bytes());
                            }
                        }
                    } else {
                        line.push(c);
                    }
                }
            }
            if board.moving && last_tel.elapsed() >= Duration::from_millis(50) {
                last_tel = Instant::now();
                let _ = master.write_all(format!("{}\r\n", board.telemetry()).as_bytes());
            }
        }
    });
    Fake { path, log, stop, thread: Some(thread) }
}

fn snake(channels: usize) -> Behaviour {
    Behaviour { robot: "snake6", channels, max_kpa: 206.84, ..Behaviour::default() }
}

fn monitor(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_snakec"));
    c.arg("monitor").args(args).current_dir(env!("CARGO_MANIFEST_DIR")).stdin(Stdio::null());
    c
}

fn spawn(mut c: Command) -> std::process::Child {
    let _g = SPAWN.lock().unwrap_or_else(|e| e.into_inner());
    c.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("snakec runs")
}

fn run(args: &[&str]) -> Output {
    spawn(monitor(args)).wait_with_output().expect("snakec runs")
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("snakec-monitor-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The CSV as rows of named columns.
fn csv(text: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let mut lines = text.lines();
    let header = lines.next().unwrap_or("").split(',').map(String::from).collect();
    (header, lines.map(|l| l.split(',').map(String::from).collect()).collect())
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn the_crc_check_values_hold_and_the_session_opens_with_n0() {
    assert_eq!(crc8(b"123456789"), 244);
    assert_eq!(frame(0, "?"), "N0 ?*173");
    assert_eq!(frame(1, "f"), "N1 f*78");
    let dev = fake(snake(2));
    let o = run(&["--port", &dev.path, "--run", "?"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let log = dev.log.lock().unwrap();
    // The fake checks every CRC: a wrong one would have been answered RS and not run.
    assert_eq!(log.received[..3], ["N0 ?*173".to_string(), frame(1, "t"), frame(2, "?")], "{:?}", log.received);
    assert_eq!(log.executed, ["?", "t", "?"]);
    // Without a design it says what it found.
    assert!(stderr(&o).contains("found `snake6`, protocol 2, family planar, channels 2"), "{}", stderr(&o));
}

#[test]
fn a_scripted_run_records_si_telemetry_events_and_a_plot() {
    let dev = fake(snake(2));
    let dir = temp_dir("script");
    let o =
        run(&["--port", &dev.path, "--run", "f; wait 300 ms; l 20 kPa; wait 300 ms; s", "-o", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let executed: Vec<String> = dev.log.lock().unwrap().executed.iter().filter(|c| *c != "?").cloned().collect();
    assert_eq!(executed, ["t", "f", "l 20 kPa", "s"]);

    let (header, rows) = csv(&read(&dir.join("telemetry.csv")));
    assert_eq!(header, ["time_s", "set_0_pa", "set_1_pa", "meas_0_pa", "meas_1_pa", "duty_0", "duty_1"]);
    assert!(rows.len() >= 5, "{} rows", rows.len());
    // Moving, biased: 20 kPa set and 19.5 kPa measured on both channels, duty 128/255.
    let biased = rows.iter().find(|r| r[2] == "20000").expect("a row after the bias");
    assert_eq!(biased[1..], ["20000", "20000", "19500", "19500", "0.501960784", "0.501960784"]);
    let times: Vec<f64> = rows.iter().map(|r| r[0].parse().unwrap()).collect();
    assert!(times.windows(2).all(|w| w[1] >= w[0]), "{times:?}");
    assert!(times.last().unwrap() < &30.0 && times.last().unwrap() > &0.3, "time_s is in s: {times:?}");

    let events = read(&dir.join("events.csv"));
    assert!(events.starts_with("time_s,kind,text\n"));
    assert!(events.contains(&format!("sent,\"{}\"", frame(2, "f"))), "{events}");
    assert!(events.contains("ok,\"N2 OK forward at t_ms="), "{events}");

    let svg = read(&dir.join("telemetry.svg"));
    let mut reader = quick_xml::Reader::from_str(&svg);
    let mut root = None;
    loop {
        match reader.read_event() {
            Ok(quick_xml::events::Event::Eof) => break,
            Ok(quick_xml::events::Event::Start(e)) if root.is_none() => {
                root = Some(String::from_utf8_lossy(e.name().as_ref()).into_owned())
            }
            Ok(_) => {}
            Err(e) => panic!("telemetry.svg is not XML: {e}"),
        }
    }
    assert_eq!(root.as_deref(), Some("svg"));
    assert!(svg.contains("channel 0") && svg.contains("channel 1"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_lost_reply_or_an_rs_gets_the_line_resent_and_run_once() {
    let dev = fake(Behaviour { rs_first: Some("f"), lose_reply: Some("l 20 kPa"), ..snake(2) });
    let dir = temp_dir("resend");
    let o = run(&["--port", &dev.path, "--run", "f; l 20 kPa; s", "-o", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let log = dev.log.lock().unwrap();
    let count = |v: &[String], s: &str| v.iter().filter(|x| *x == s).count();
    assert_eq!(count(&log.executed, "f"), 1, "{:?}", log.executed);
    assert_eq!(count(&log.executed, "l 20 kPa"), 1, "{:?}", log.executed);
    // Each was sent twice: f after its RS, the bias after 0.5 s without a reply.
    assert_eq!(count(&log.received, &frame(2, "f")), 2, "{:?}", log.received);
    assert_eq!(count(&log.received, &frame(3, "l 20 kPa")), 2, "{:?}", log.received);
    assert_eq!(log.received.iter().filter(|l| l.starts_with("N4 s*")).count(), 1, "{:?}", log.received);
    let events = read(&dir.join("events.csv"));
    assert!(events.contains("rs,\"RS 2 checksum\"") && events.contains("N3 OK again; not repeated"), "{events}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_script_item_is_a_usage_error_naming_it() {
    for (script, item) in [("f; jump; s", "jump"), ("f; wait 5; s", "wait 5"), ("l 20 psi", "l 20 psi")] {
        let o = run(&["--port", "/dev/snakec-no-such-port", "--run", script]);
        assert_eq!(o.status.code(), Some(2), "{script}");
        let e = stderr(&o);
        assert!(e.contains(&format!("`{item}`")) && e.contains("help:"), "{script}: {e}");
        assert!(!e.contains("cannot open"), "the script is checked before the port: {e}");
    }
}

#[test]
fn a_missing_port_is_a_usage_error_with_a_hint() {
    let o = run(&["--port", "/dev/snakec-no-such-port", "--run", "f"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("cannot open the serial port /dev/snakec-no-such-port") && e.contains("help:"), "{e}");
    assert!(!e.contains("panicked"), "{e}");
}

#[test]
fn a_board_that_differs_from_the_design_is_warned_about() {
    // snake6 drives 4 air paths; this board says 2 channels.
    let dev = fake(snake(2));
    let o = run(&["--port", &dev.path, "--design", "designs/snake6.toml", "--run", "l 500 kPa; s"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("warning: the board does not match designs/snake6.toml"), "{e}");
    assert!(e.contains("says 2 channels, the design has 4"), "{e}");
    assert!(!e.contains("not `snake6`"), "the name matches: {e}");
    assert!(e.contains("clips it"), "a bias above max_pressure: {e}");
    // The same board against a matching design: no warning.
    let dev = fake(snake(4));
    let o = run(&["--port", &dev.path, "--design", "designs/snake6.toml", "--run", "?"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
}

#[test]
fn a_vanishing_device_exits_2_and_keeps_the_recording() {
    let dev = fake(Behaviour { vanish_after: Some(Duration::from_millis(400)), ..snake(2) });
    let dir = temp_dir("vanish");
    let o = run(&["--port", &dev.path, "--run", "f; wait 10 s; s", "-o", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains(&format!("lost the serial port {}", dev.path)) && e.contains("help:"), "{e}");
    let (header, rows) = csv(&read(&dir.join("telemetry.csv")));
    assert_eq!(header[0], "time_s");
    assert!(rows.len() >= 3, "{} rows", rows.len());
    assert!(read(&dir.join("events.csv")).contains("N2 OK forward"));
    assert!(read(&dir.join("telemetry.svg")).contains("</svg>"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sigint_sends_stop_then_exits_130() {
    let dev = fake(snake(2));
    let dir = temp_dir("sigint");
    let mut child = spawn(monitor(&["--port", &dev.path, "--run", "f; wait 20 s; s", "-o", dir.to_str().unwrap()]));
    let t0 = Instant::now();
    while !dev.log.lock().unwrap().executed.iter().any(|c| c == "f") {
        assert!(t0.elapsed() < Duration::from_secs(10), "the monitor never sent f");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(200));
    let sent_before = dev.log.lock().unwrap().received.len();
    let kill = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(kill.success());
    let t1 = Instant::now();
    while child.try_wait().unwrap().is_none() {
        assert!(t1.elapsed() < Duration::from_secs(5), "the monitor did not exit after SIGINT");
        std::thread::sleep(Duration::from_millis(20));
    }
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    let log = dev.log.lock().unwrap();
    let after: Vec<&String> = log.received[sent_before..].iter().collect();
    assert!(after.iter().any(|l| *l == "s"), "no stop after SIGINT: {after:?}");
    assert_eq!(log.executed.last().map(String::as_str), Some("s"));
    assert!(stderr(&o).contains("interrupted"), "{}", stderr(&o));
    assert!(dir.join("telemetry.csv").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_dead_man_is_fed_while_the_robot_moves() {
    // No design: a `?` every second while moving.
    let dev = fake(snake(2));
    let o = run(&["--port", &dev.path, "--run", "f; wait 2600 ms; s"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let log = dev.log.lock().unwrap();
    let from = log.received.iter().position(|l| *l == frame(2, "f")).expect("f was sent");
    let to = log.received.iter().position(|l| l.contains(" s*")).expect("s was sent");
    let feeds = log.received[from..to].iter().filter(|l| l.contains(" ?*")).count();
    assert!((2..=3).contains(&feeds), "{feeds} feeds in 2.6 s: {:?}", log.received);
    // Stopped, the robot needs none: the session's first `?` is the only one before f.
    assert_eq!(log.received[..from].iter().filter(|l| l.contains(" ?*")).count(), 1);
}

#[test]
fn a_fault_is_shown_recorded_and_marked_in_the_plot() {
    let dev = fake(Behaviour { fault_after: Some(Duration::from_millis(250)), ..snake(2) });
    let dir = temp_dir("fault");
    let o = run(&["--port", &dev.path, "--run", "f; wait 600 ms; b", "-o", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("FAULT leak on channel 0") && out.contains("FAULT latched"), "{out}");
    let events = read(&dir.join("events.csv"));
    assert!(events.contains(",fault,\"FAULT leak on channel 0"), "{events}");
    assert!(events.contains(",fault,\"N3 FAULT latched"), "{events}");
    assert!(read(&dir.join("telemetry.svg")).contains("FAULT leak on channel 0"));
    // `b` was refused by the latched fault, so the robot was never moving again: no framed stop.
    let log = dev.log.lock().unwrap();
    assert!(!log.received.iter().any(|l| l.contains(" s*")), "{:?}", log.received);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_board_that_never_answers_is_given_up_on_after_five_tries() {
    let dev = fake(Behaviour { mute: true, ..snake(2) });
    let t0 = Instant::now();
    let o = run(&["--port", &dev.path, "--run", "f"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("did not answer `N0 ?*173` in 5 tries") && e.contains("help:"), "{e}");
    assert!(t0.elapsed() < Duration::from_secs(8));
    let log = dev.log.lock().unwrap();
    assert_eq!(log.received.iter().filter(|l| *l == "N0 ?*173").count(), 5, "{:?}", log.received);
    // f was never sent; the stop on the way out was.
    assert!(!log.received.iter().any(|l| l.contains(" f*")) && log.received.last().map(String::as_str) == Some("s"));
}

#[test]
fn duration_ends_a_recording_without_a_script() {
    let dev = fake(snake(2));
    let dir = temp_dir("duration");
    let t0 = Instant::now();
    let o = run(&["--port", &dev.path, "--duration", "700 ms", "-o", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(t0.elapsed() < Duration::from_secs(5), "{:?}", t0.elapsed());
    let (_, rows) = csv(&read(&dir.join("telemetry.csv")));
    assert_eq!(rows.len(), 1, "stopped: only the start-up `t` line");
    let _ = std::fs::remove_dir_all(&dir);
}
