//! The session: the port's reader thread and the stdin thread feed events to one loop
//! that sends framed lines one at a time, feeds the dead-man, follows the board's
//! state, records, and on the way out stops the robot and writes the recording.

use super::display::{status_text, Channels, Display};
use super::protocol::{classify, frame, is_again, parse_banner, parse_status, Banner, Heard, Mode};
use super::record::{Layout, Recorder};
use super::script::{self, Command, Item, Kind};
use super::{command_warnings, Expected, MonitorArgs, ATTEMPTS, BANNER_WAIT, DEFAULT_BAUD, REPLY_TIMEOUT, STOP_WAIT};
use crate::cli::usage_error;
use snakec_core::design::Family;
use snakec_emit::telemetry_svg::{Marker, Row};
use std::collections::VecDeque;
use std::io::{BufRead, IsTerminal, Read, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::time::{Duration, Instant};

/// What the port and stdin threads tell the session.
enum Event {
    Line(String),
    PortLost(String),
    Input(String),
    InputClosed,
}

/// How the session ends.
#[derive(Clone, Debug, PartialEq)]
enum End {
    Done,
    Interrupted,
    /// A lost port, a firmware that does not answer: exit 2 with this message.
    Failed(String),
}

/// A framed line waiting for its reply.
struct Pending {
    n: u16,
    cmd: Command,
    sent: Instant,
    attempts: u32,
    /// The monitor's own `?` (start-up and dead-man feed), not shown on a terminal.
    quiet: bool,
}

struct Session<'a> {
    port: Box<dyn serialport::SerialPort>,
    port_name: String,
    display: Display,
    rec: Option<Recorder>,
    expected: Option<&'a Expected>,
    opened: Instant,
    next_n: u16,
    pending: Option<Pending>,
    queue: VecDeque<(Item, bool)>,
    wait_until: Option<Instant>,
    last_sent: Instant,
    keepalive: Duration,
    moving: bool,
    fault: bool,
    /// Whether the session's first framed line has been answered (the start-up is over).
    started: bool,
    banner: Option<Banner>,
    robot: Option<String>,
    layout: Option<Layout>,
    layout_guessed: bool,
    /// The firmware's clock: a time it told (s) and when the host heard it.
    clock: Option<(f64, Instant)>,
    rows: Vec<Row>,
    faults: Vec<Marker>,
    latest: Option<Channels>,
    latest_t: Option<f64>,
    checked_status: bool,
    /// Whether the board's dead-man was compared with the design's.
    checked_deadman: bool,
    checked_header: bool,
}

pub(super) fn session(a: &MonitorArgs, items: Option<Vec<Item>>, expected: Option<Expected>) -> i32 {
    let baud = a.baud.or(expected.as_ref().map(|e| e.baud)).unwrap_or(DEFAULT_BAUD);
    let rec = match &a.out {
        Some(dir) => match Recorder::create(dir) {
            Ok(r) => Some(r),
            Err(e) => return usage_error(e) as i32,
        },
        None => None,
    };
    let port = match serialport::new(&a.port, baud)
        .data_bits(serialport::DataBits::Eight)
        .parity(serialport::Parity::None)
        .stop_bits(serialport::StopBits::One)
        .flow_control(serialport::FlowControl::None)
        .timeout(Duration::from_millis(50))
        .open()
    {
        Ok(p) => p,
        Err(e) => {
            let ports = serialport::available_ports().unwrap_or_default();
            let list = if ports.is_empty() {
                "no serial ports were found: is the board plugged in?".to_string()
            } else {
                format!("ports found: {}", ports.iter().map(|p| p.port_name.as_str()).collect::<Vec<_>>().join(", "))
            };
            return usage_error(format!(
                "cannot open the serial port {}: {e}\nhelp: {list}; on Linux your user may need to be in the dialout group",
                a.port
            )) as i32;
        }
    };
    let reader = match port.try_clone() {
        Ok(r) => r,
        Err(e) => return usage_error(format!("cannot read the serial port {}: {e}", a.port)) as i32,
    };
    let interrupted = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        let _ = signal_hook::flag::register(sig, Arc::clone(&interrupted));
    }
    let (tx, rx) = mpsc::channel();
    spawn_reader(reader, tx.clone());
    let interactive = items.is_none() && std::io::stdin().is_terminal();
    if interactive {
        spawn_stdin(tx);
    }
    let keepalive = keepalive(expected.as_ref().and_then(|e| e.deadman));
    let now = Instant::now();
    let mut s = Session {
        port,
        port_name: a.port.clone(),
        display: Display::new(),
        rec,
        expected: expected.as_ref(),
        opened: now,
        next_n: 0,
        pending: None,
        queue: VecDeque::new(),
        wait_until: None,
        last_sent: now,
        keepalive,
        moving: false,
        fault: false,
        started: false,
        banner: None,
        robot: None,
        layout: None,
        layout_guessed: false,
        clock: None,
        rows: Vec::new(),
        faults: Vec::new(),
        latest: None,
        latest_t: None,
        checked_status: false,
        checked_deadman: false,
        checked_header: false,
    };
    if interactive {
        s.display.line(&format!(
            "snakec monitor on {} at {baud} baud: type commands (f, b, s, l <kPa>, r <kPa>, h, t, ?, wait 2 s); Ctrl-D ends, Ctrl-C stops at once",
            a.port
        ));
    }
    let end = s.run(&rx, items, interactive, a.duration, &interrupted);
    s.finish(end, &rx)
}

/// events.csv's kind of a line: ok, err, fault, rs or #.
fn event_kind(line: &str) -> &'static str {
    match line.split_whitespace().next().unwrap_or("") {
        "OK" => "ok",
        "ERR" => "err",
        "FAULT" => "fault",
        "RS" => "rs",
        _ => "#",
    }
}

fn spawn_reader(mut port: Box<dyn serialport::SerialPort>, tx: mpsc::Sender<Event>) {
    std::thread::spawn(move || {
        let mut buf = [0u8; 512];
        let mut line: Vec<u8> = Vec::new();
        loop {
            match port.read(&mut buf) {
                Ok(0) => {
                    let _ = tx.send(Event::PortLost("the port closed (end of file)".into()));
                    return;
                }
                Ok(k) => {
                    for &b in &buf[..k] {
                        if b == b'\n' || b == b'\r' {
                            if !line.is_empty() {
                                let text = String::from_utf8_lossy(&line).into_owned();
                                line.clear();
                                if tx.send(Event::Line(text)).is_err() {
                                    return;
                                }
                            }
                        } else if line.len() < 4096 {
                            line.push(b);
                        }
                    }
                }
                Err(e) if matches!(e.kind(), std::io::ErrorKind::TimedOut | std::io::ErrorKind::Interrupted) => {}
                Err(e) => {
                    let _ = tx.send(Event::PortLost(e.to_string()));
                    return;
                }
            }
        }
    });
}

fn spawn_stdin(tx: mpsc::Sender<Event>) {
    std::thread::spawn(move || {
        for line in std::io::stdin().lock().lines() {
            let Ok(line) = line else { break };
            if tx.send(Event::Input(line)).is_err() {
                return;
            }
        }
        let _ = tx.send(Event::InputClosed);
    });
}

impl Session<'_> {
    /// Host seconds since the port opened.
    fn host_s(&self) -> f64 {
        self.opened.elapsed().as_secs_f64()
    }

    /// The firmware's clock as well as the host knows it (see the module's docs).
    fn now_s(&self) -> f64 {
        match self.clock {
            Some((t, at)) => t + at.elapsed().as_secs_f64(),
            None => self.host_s(),
        }
    }

    fn event(&mut self, kind: &str, text: &str) {
        let t = self.now_s();
        if let Some(r) = &mut self.rec {
            r.event(t, kind, text);
        }
    }

    fn refresh(&self) {
        let robot = self.robot.as_deref().unwrap_or("?");
        let mode = if self.fault {
            "FAULT"
        } else if self.moving {
            "moving"
        } else {
            "stopped"
        };
        self.display.status(status_text(robot, mode, self.latest_t, self.latest.as_ref()));
    }

    fn write_line(&mut self, text: &str) -> Result<(), String> {
        let mut bytes = text.as_bytes().to_vec();
        bytes.push(b'\n');
        self.port
            .write_all(&bytes)
            .and_then(|_| self.port.flush())
            .map_err(|e| format!("cannot write to {}: {e}", self.port_name))
    }

    fn send(&mut self, cmd: Command, quiet: bool) -> Result<(), String> {
        let n = self.next_n;
        self.pending = Some(Pending { n, cmd, sent: Instant::now(), attempts: 0, quiet });
        self.transmit()
    }

    /// (Re)sends the pending line under its number.
    fn transmit(&mut self) -> Result<(), String> {
        let Some(p) = &mut self.pending else { return Ok(()) };
        p.attempts += 1;
        p.sent = Instant::now();
        let (line, quiet, again) = (frame(p.n, &p.cmd.text), p.quiet, p.attempts > 1);
        self.last_sent = Instant::now();
        self.event(if again { "resent" } else { "sent" }, &line);
        if !quiet && !self.display_is_tty() {
            self.display.line(&format!("> {line}"));
        }
        self.write_line(&line)
    }

    fn display_is_tty(&self) -> bool {
        std::io::stdout().is_terminal()
    }

    fn run(
        &mut self,
        rx: &mpsc::Receiver<Event>,
        items: Option<Vec<Item>>,
        interactive: bool,
        duration: Option<Duration>,
        interrupted: &AtomicBool,
    ) -> End {
        // The banner (an Arduino resets when the port opens), then the header after it.
        let banner_deadline = self.opened + BANNER_WAIT;
        let mut banner_at: Option<Instant> = None;
        while Instant::now() < banner_deadline {
            if interrupted.load(Ordering::SeqCst) {
                return End::Interrupted;
            }
            if banner_at.is_some_and(|t| self.layout.is_some() || t.elapsed() > Duration::from_millis(300)) {
                break;
            }
            match rx.recv_timeout(Duration::from_millis(20)) {
                Ok(Event::Line(l)) => {
                    if classify(&l) == Heard::Banner {
                        banner_at = Some(Instant::now());
                    }
                    if let Err(end) = self.heard(&l) {
                        return end;
                    }
                }
                Ok(Event::PortLost(e)) => return self.lost(&e),
                Ok(Event::Input(l)) => self.typed(&l),
                Ok(Event::InputClosed) => {}
                Err(mpsc::RecvTimeoutError::Timeout) => {}
                Err(mpsc::RecvTimeoutError::Disconnected) => return self.lost("the reader stopped"),
            }
        }
        if self.banner.is_none() {
            self.event("host", "no banner within 2.5 s of opening; asking for the status");
        }
        // The framed session starts with N0: the status, then one telemetry line for the
        // clock, before anything typed meanwhile.
        self.queue.push_front((Item::Send(Command::of("t")), true));
        self.queue.push_front((Item::Send(Command::of("?")), true));
        let scripted = items.is_some();
        for item in items.into_iter().flatten() {
            self.queue.push_back((item, false));
        }
        let deadline = duration.map(|d| Instant::now() + d);
        let mut input_open = interactive;
        let mut ending = false;
        let mut stop_sent = false;
        loop {
            if interrupted.load(Ordering::SeqCst) {
                return End::Interrupted;
            }
            let now = Instant::now();
            if !ending && deadline.is_some_and(|d| now >= d) {
                self.event("host", "--duration reached");
                ending = true;
            }
            if !ending && self.started && (scripted || interactive) && self.queue.is_empty() && self.pending.is_none() {
                let waiting = self.wait_until.is_some_and(|w| now < w);
                if !waiting && (scripted || !input_open) {
                    ending = true;
                }
            }
            if ending {
                self.queue.clear();
                self.wait_until = None;
            }
            // The pending line: resend after its timeout, or give up.
            if let Some(p) = &self.pending {
                if now.duration_since(p.sent) >= REPLY_TIMEOUT {
                    if p.attempts >= ATTEMPTS {
                        let line = frame(p.n, &p.cmd.text);
                        let msg = format!(
                            "the firmware on {} did not answer `{line}` in {ATTEMPTS} tries of {} ms\nhelp: check that the board runs the snakec firmware (docs/serial.md, protocol 2) at this baud rate (--baud)",
                            self.port_name,
                            REPLY_TIMEOUT.as_millis()
                        );
                        return End::Failed(msg);
                    }
                    self.event("host", "no reply within 0.5 s; sending the line again");
                    if let Err(e) = self.transmit() {
                        return self.lost(&e);
                    }
                }
            } else if ending {
                if self.moving && !stop_sent && !self.fault {
                    stop_sent = true;
                    if let Err(e) = self.send(Command::of("s"), false) {
                        return self.lost(&e);
                    }
                } else {
                    return End::Done;
                }
            } else if self.wait_until.is_some_and(|w| now < w) {
                // Waiting: only the dead-man's feed below.
            } else if let Some((item, quiet)) = self.queue.pop_front() {
                self.wait_until = None;
                match item {
                    Item::Wait(d) => self.wait_until = Some(now + d),
                    Item::Send(c) => {
                        if let Err(e) = self.send(c, quiet) {
                            return self.lost(&e);
                        }
                    }
                }
            }
            if self.pending.is_none() && self.moving && now.duration_since(self.last_sent) >= self.keepalive {
                if let Err(e) = self.send(Command::of("?"), true) {
                    return self.lost(&e);
                }
            }
            match rx.recv_timeout(Duration::from_millis(10)) {
                Ok(Event::Line(l)) => {
                    if let Err(end) = self.heard(&l) {
                        return end;
                    }
                }
                Ok(Event::PortLost(e)) => return self.lost(&e),
                Ok(Event::Input(l)) => self.typed(&l),
                Ok(Event::InputClosed) => input_open = false,
                Err(mpsc::RecvTimeoutError::Timeout) => {}
                Err(mpsc::RecvTimeoutError::Disconnected) => return self.lost("the reader stopped"),
            }
            self.refresh();
        }
    }

    fn lost(&mut self, err: &str) -> End {
        End::Failed(format!(
            "lost the serial port {}: {err}\nhelp: check the USB cable and that the board is powered; `snakec monitor --port` lists the ports it finds when it cannot open one",
            self.port_name
        ))
    }

    /// A line typed on stdin: items as in --run; a bad one is reported and skipped.
    fn typed(&mut self, line: &str) {
        match script::parse(line) {
            Ok(items) => {
                for item in items {
                    if let (Item::Send(c), Some(e)) = (&item, self.expected) {
                        for w in command_warnings(c, e) {
                            self.display.warn(&format!("warning: {w}"));
                        }
                    }
                    self.queue.push_back((item, false));
                }
            }
            Err(e) => self.display.warn(&format!("error: {e}")),
        }
    }

    /// A line from the board.
    fn heard(&mut self, line: &str) -> Result<(), End> {
        match classify(line) {
            Heard::Telemetry => self.telemetry(line),
            Heard::Header => {
                self.event("header", line);
                if self.layout.is_none() || self.layout_guessed {
                    let l = Layout::from_header(line);
                    self.check_channels(l.channels(), "telemetry header");
                    self.layout = Some(l);
                    self.layout_guessed = false;
                }
            }
            Heard::Other => self.display.line(&format!("? {line}")),
            Heard::Numbered(n, reply) => return self.reply(line, n, &reply),
            Heard::Resend(k) => {
                self.event("rs", line);
                self.display.line(line);
                if self.pending.as_ref().is_some_and(|p| p.n == k) {
                    if self.pending.as_ref().is_some_and(|p| p.attempts >= ATTEMPTS) {
                        return Err(End::Failed(format!(
                            "the firmware on {} asked for line {k} again {ATTEMPTS} times (last: `{line}`)\nhelp: a noisy cable or a wrong baud rate (--baud) corrupts the lines",
                            self.port_name
                        )));
                    }
                    self.transmit().map_err(|e| self.lost(&e))?;
                } else {
                    // Noise that arrived while this line waited, or an older line's.
                    self.event("host", "ignored: the RS names another line than the one waiting");
                }
            }
            other => {
                if other == Heard::Banner {
                    // The board has just reset: its clock starts now (this line included).
                    self.clock = Some((0.0, Instant::now()));
                }
                self.event(event_kind(line), line);
                self.display.line(line);
                match other {
                    Heard::Banner => self.banner(line),
                    Heard::Deadman => {
                        self.moving = false;
                        self.display.warn(&format!("warning: {line}"));
                    }
                    Heard::Fault => self.tripped(line),
                    Heard::Plain if line.starts_with("# ") => self.status(line),
                    Heard::Plain if line.starts_with("FAULT") => {
                        self.fault = true;
                        self.moving = false;
                    }
                    _ => {}
                }
            }
        }
        Ok(())
    }

    /// `N<n> <reply>`: the reply to framed line n.
    fn reply(&mut self, line: &str, n: u16, reply: &str) -> Result<(), End> {
        let mine = self.pending.as_ref().is_some_and(|p| p.n == n);
        let quiet = mine && self.pending.as_ref().is_some_and(|p| p.quiet);
        if reply.starts_with(|c: char| c.is_ascii_digit()) {
            // A telemetry line, the reply to `t`.
            self.telemetry(reply);
        } else {
            self.event(event_kind(reply), line);
            if !(quiet && (reply.starts_with("# ") || is_again(reply))) {
                self.display.line(line);
            }
            if reply.starts_with("# ") {
                self.status(reply);
            }
        }
        if !mine {
            self.event("host", "ignored: a reply to another line than the one waiting");
            return Ok(());
        }
        if is_again(reply) {
            self.taken(None);
        } else {
            self.taken(Some(reply));
        }
        Ok(())
    }

    /// The pending line was taken (its reply, or `N<n> OK again`).
    fn taken(&mut self, reply: Option<&str>) {
        let Some(p) = self.pending.take() else { return };
        self.next_n = p.n.wrapping_add(1);
        self.started = true;
        let ok = reply.is_none_or(|r| r.starts_with("OK") || r.starts_with("# "));
        if reply.is_some_and(|r| r.starts_with("FAULT")) {
            self.fault = true;
            self.moving = false;
        }
        if ok {
            match p.cmd.kind {
                Kind::Stop => self.moving = false,
                _ if p.cmd.starts_motion() && !self.fault => self.moving = true,
                _ => {}
            }
        }
        if reply.is_some_and(|r| r.starts_with("ERR")) && !p.quiet {
            self.display.warn(&format!("warning: the firmware refused `{}`", p.cmd.text));
        }
    }

    fn banner(&mut self, line: &str) {
        let Some(b) = parse_banner(line) else { return };
        if self.started || self.pending.is_some() {
            self.display.warn(&format!(
                "warning: the board reset (reset={}): it is stopped and out of framed mode; numbering restarts at N0",
                b.reset.as_deref().unwrap_or("?")
            ));
            self.moving = false;
            self.fault = false;
            self.next_n = 0;
            if let Some(p) = &mut self.pending {
                p.n = 0;
                // Sent again at once under N0.
                p.sent = Instant::now().checked_sub(REPLY_TIMEOUT).unwrap_or(p.sent);
                p.attempts = p.attempts.saturating_sub(1);
            }
        }
        self.clock = Some((0.0, Instant::now()));
        self.robot = Some(b.robot.clone());
        if let Some(ms) = b.deadman_ms {
            self.heed_deadman(ms);
        }
        if b.protocol.as_deref().is_some_and(|p| p != "2") {
            self.display.warn(&format!(
                "warning: the board speaks protocol {}; this monitor speaks protocol 2 (docs/serial.md)",
                b.protocol.as_deref().unwrap_or("?")
            ));
        }
        match self.expected {
            Some(e) => {
                if b.robot != e.name {
                    self.mismatch(format!("the board runs the firmware of `{}`, not `{}`", b.robot, e.name));
                }
                if let Some(f) = b.family.as_deref().filter(|f| *f != e.family.as_str()) {
                    self.mismatch(format!("the board's robot is {f}, the design's {}", e.family.as_str()));
                }
                if let Some(c) = b.channels {
                    self.check_channels(c, "banner");
                }
                if let (Some(got), Some(want)) = (b.max_kpa, e.max_kpa) {
                    if (got - want).abs() > 0.005 + 1e-6 * want.abs() {
                        self.mismatch(format!(
                            "the board's pressure limit is {got} kPa, the design's firmware.max_pressure {want} kPa"
                        ));
                    }
                }
            }
            None => {
                let mut found = format!("found `{}`", b.robot);
                for (k, v) in [
                    ("protocol", b.protocol.clone()),
                    ("family", b.family.clone()),
                    ("channels", b.channels.map(|c| c.to_string())),
                    ("max", b.max_kpa.map(|m| format!("{m} kPa"))),
                    ("reset", b.reset.clone()),
                ] {
                    if let Some(v) = v {
                        found.push_str(&format!(", {k} {v}"));
                    }
                }
                self.display.warn(&format!("{}: {found}", self.port_name));
            }
        }
        self.banner = Some(b);
    }

    fn mismatch(&self, what: String) {
        let file = self.expected.map_or("", |e| e.file.as_str());
        self.display.warn(&format!("warning: the board does not match {file}: {what}"));
    }

    fn check_channels(&mut self, got: usize, from: &str) {
        if let Some(e) = self.expected {
            if got != e.channels && !(from == "telemetry header" && self.checked_header) {
                self.mismatch(format!("its {from} says {got} channels, the design has {}", e.channels));
            }
        }
        if from == "telemetry header" {
            self.checked_header = true;
        }
    }

    /// Feeds the firmware's own dead-man, a third of its timeout, and says when the
    /// design expects another one.
    fn heed_deadman(&mut self, ms: u64) {
        if ms > 0 {
            self.keepalive = keepalive(Some(ms as f64 / 1e3));
        }
        if let Some(e) = self.expected {
            let want = e.deadman.map_or(0, |d| (d * 1e3).round() as u64);
            if want != ms && !self.checked_deadman {
                self.mismatch(format!("the board's dead-man is {ms} ms (0: none), the design's {want} ms"));
            }
        }
        self.checked_deadman = true;
    }

    fn status(&mut self, line: &str) {
        let Some(s) = parse_status(line) else { return };
        if let Some(ms) = s.deadman_ms {
            self.heed_deadman(ms);
        }
        if let Some(m) = s.mode {
            self.moving = m.moving() && !self.fault;
            if m == Mode::Stop {
                self.moving = false;
            }
        }
        if let Some(f) = s.fault {
            self.fault = f;
            if f {
                self.moving = false;
            }
        }
        if self.robot.is_none() {
            self.robot = Some(s.robot.clone());
        }
        if !self.checked_status {
            self.checked_status = true;
            match self.expected {
                Some(e) if s.robot != e.name => {
                    self.mismatch(format!("its status names the robot `{}`, not `{}`", s.robot, e.name))
                }
                None if self.banner.is_none() => self.display.warn(&format!(
                    "{}: found `{}`, {}{}",
                    self.port_name,
                    s.robot,
                    s.mode.map_or("mode ?", |m| m.word()),
                    if s.fault == Some(true) { ", FAULT latched" } else { "" }
                )),
                _ => {}
            }
        }
    }

    fn tripped(&mut self, line: &str) {
        self.fault = true;
        self.moving = false;
        let t = self.now_s();
        let label = line.split(';').next().unwrap_or(line).to_string();
        self.faults.push(Marker { time_s: t, label });
        self.display.warn(&format!("FAULT: {line}"));
    }

    fn telemetry(&mut self, line: &str) {
        let fields = line.trim().split(',').count();
        if self.layout.is_none() {
            let made = match self.expected {
                Some(e) => Some(Layout::of(e.family == Family::Arm, e.channels)),
                None => Layout::guess(fields),
            };
            if let Some(l) = made.filter(|l| l.columns.len() == fields) {
                self.display.warn(&format!(
                    "warning: no telemetry header was heard; reading the lines as `{}`",
                    l.columns.iter().map(|c| c.si_name()).collect::<Vec<_>>().join(",")
                ));
                self.layout = Some(l);
                self.layout_guessed = true;
            }
        }
        let Some(layout) = &self.layout else {
            self.event("host", &format!("telemetry line without a header, not recorded: {line}"));
            return;
        };
        let Some(si) = layout.convert(line) else {
            self.event("host", &format!("telemetry line that does not fit the header, not recorded: {line}"));
            return;
        };
        let row = layout.row(&si);
        let duty = layout.duties(&si);
        let arm = layout.arm();
        let mut duties = vec![None; row.set.len()];
        for (i, d) in duty {
            if let Some(slot) = duties.get_mut(i) {
                *slot = Some(d);
            }
        }
        if row.time_s.is_finite() {
            self.clock = Some((row.time_s, Instant::now()));
            self.latest_t = Some(row.time_s);
        }
        self.latest = Some(Channels { arm, set: row.set.clone(), meas: row.meas.clone(), duty: duties });
        if let Some(r) = &mut self.rec {
            if let Some(layout) = &self.layout {
                r.telemetry(layout, &si);
            }
        }
        self.rows.push(row);
    }

    /// Stops the robot when the session did not, writes the recording, says how it ended.
    fn finish(mut self, end: End, rx: &mpsc::Receiver<Event>) -> i32 {
        if end != End::Done || self.moving {
            // Unframed `s` is taken in framed mode too; it waits for nothing but a short OK.
            let why = match &end {
                End::Interrupted => "interrupted",
                End::Failed(_) => "failed",
                End::Done => "ending",
            };
            self.event("host", &format!("{why}: sending an unframed stop"));
            if self.write_line("s").is_ok() {
                self.event("sent", "s");
                let until = Instant::now() + STOP_WAIT;
                while let Some(left) = until.checked_duration_since(Instant::now()) {
                    match rx.recv_timeout(left) {
                        Ok(Event::Line(l)) => {
                            let stop = l.starts_with("OK stop");
                            let _ = self.heard(&l);
                            if stop {
                                self.moving = false;
                                break;
                            }
                        }
                        Ok(Event::PortLost(_)) | Err(_) => break,
                        Ok(_) => {}
                    }
                }
            }
        }
        self.display.finish();
        let mut code = match &end {
            End::Done => 0,
            End::Interrupted => 130,
            End::Failed(_) => 2,
        };
        match &end {
            End::Done => {}
            End::Interrupted => eprintln!("interrupted: sent stop (`s`) to {}", self.port_name),
            End::Failed(msg) => eprintln!("error: {msg}"),
        }
        if let Some(rec) = self.rec.take() {
            let dir = rec.dir.clone();
            let title = self.robot.clone().unwrap_or_else(|| self.port_name.clone());
            match rec.finish(&title, self.layout.as_ref(), &self.rows, &self.faults) {
                Ok(()) => eprintln!(
                    "wrote {} telemetry rows and the events to {} (telemetry.csv, events.csv, telemetry.svg)",
                    self.rows.len(),
                    dir.display()
                ),
                Err(e) => {
                    eprintln!("error: {e}");
                    code = 2;
                }
            }
        }
        code
    }
}

/// How often to send `?` while moving: a third of the dead-man's timeout (at least
/// 50 ms), or every second when there is none.
fn keepalive(deadman: Option<f64>) -> Duration {
    deadman.map_or(Duration::from_secs(1), |d| Duration::from_secs_f64(d / 3.0).max(Duration::from_millis(50)))
}
