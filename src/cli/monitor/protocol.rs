//! The host side of docs/serial.md: the CRC-8 and the frame, how a line the firmware
//! sends is read (a reply, an event, telemetry), and the banner and status lines.

/// CRC-8, polynomial 0x07, initial value 0, no reflection, no final XOR.
pub fn crc8(bytes: &[u8]) -> u8 {
    let mut crc = 0u8;
    for &b in bytes {
        crc ^= b;
        for _ in 0..8 {
            crc = if crc & 0x80 != 0 { (crc << 1) ^ 0x07 } else { crc << 1 };
        }
    }
    crc
}

/// `N<n> <command>*<crc>`, the CRC over every byte from the `N` to the one before `*`.
pub fn frame(n: u16, command: &str) -> String {
    let body = format!("N{n} {command}");
    let crc = crc8(body.as_bytes());
    format!("{body}*{crc}")
}

/// The longest line the firmware takes (docs/serial.md: more than 31 characters is dropped).
pub const MAX_LINE: usize = 31;

/// The longest command that still fits a frame with any sequence number
/// (`N65535 ` and `*255` around it).
pub const MAX_FRAMED_COMMAND: usize = MAX_LINE - "N65535 ".len() - "*255".len();

/// What a line from the firmware is.
#[derive(Clone, Debug, PartialEq)]
pub enum Heard {
    /// `RS <k> …`: send line k again; nothing was done.
    Resend(u16),
    /// `N<n> <reply>`: the reply to framed line n (`OK…`, `ERR…`, `# …`, a telemetry
    /// line, `FAULT latched…`, or `OK again; not repeated`).
    Numbered(u16, String),
    /// `OK stop by the dead-man…`: the robot stopped on its own.
    Deadman,
    /// `FAULT sensor …`, `FAULT leak …`: a fault tripped (not a reply).
    Fault,
    /// `# snakec firmware …`: the banner, so the board has just reset.
    Banner,
    /// `# commands: …`, the banner's second line.
    BannerMore,
    /// The telemetry header, `t_ms,…`.
    Header,
    /// A telemetry line (starts with a digit).
    Telemetry,
    /// An `OK`, `ERR`, `FAULT` or `# ` line without a number: the reply to an unframed
    /// line (the monitor's own `s` on the way out), never to a framed one.
    Plain,
    /// Anything else (noise, a line from another program).
    Other,
}

/// Whether a framed line's reply says it was taken before (`OK again; not repeated`).
pub fn is_again(reply: &str) -> bool {
    reply.trim_start().strip_prefix("OK").is_some_and(|r| r.trim_start().starts_with("again"))
}

pub fn classify(line: &str) -> Heard {
    let l = line.trim();
    if let Some(rest) = l.strip_prefix("RS ") {
        return match rest.split_whitespace().next().and_then(|k| k.parse().ok()) {
            Some(k) => Heard::Resend(k),
            None => Heard::Other,
        };
    }
    if let Some(rest) = l.strip_prefix('N') {
        if let Some((num, reply)) = rest.split_once(' ') {
            if let Ok(n) = num.parse() {
                return Heard::Numbered(n, reply.trim_start().to_string());
            }
        }
    }
    if let Some(rest) = l.strip_prefix("OK ") {
        if rest.starts_with("stop by the dead-man") {
            return Heard::Deadman;
        }
        return Heard::Plain;
    }
    if l.starts_with("ERR ") || l == "ERR" {
        return Heard::Plain;
    }
    if let Some(rest) = l.strip_prefix("FAULT") {
        return if rest.trim_start().starts_with("latched") { Heard::Plain } else { Heard::Fault };
    }
    if let Some(rest) = l.strip_prefix("# ") {
        if rest.starts_with("snakec firmware") {
            return Heard::Banner;
        }
        if rest.starts_with("commands:") {
            return Heard::BannerMore;
        }
        return Heard::Plain;
    }
    if l.starts_with("t_ms,") {
        return Heard::Header;
    }
    if l.starts_with(|c: char| c.is_ascii_digit()) {
        return Heard::Telemetry;
    }
    Heard::Other
}

/// The firmware's `key=value` words (banner and status).
fn fields(text: &str) -> impl Iterator<Item = (&str, &str)> {
    text.split_whitespace().filter_map(|w| w.split_once('='))
}

/// The banner: `# snakec firmware <robot> protocol=2 family=… channels=<n> max_kpa=<kPa> reset=…`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Banner {
    pub robot: String,
    pub protocol: Option<String>,
    pub family: Option<String>,
    pub channels: Option<usize>,
    pub max_kpa: Option<f64>,
    /// The firmware's dead-man timeout, ms (0: none).
    pub deadman_ms: Option<u64>,
    pub reset: Option<String>,
}

pub fn parse_banner(line: &str) -> Option<Banner> {
    let rest = line.trim().strip_prefix("# snakec firmware")?.trim_start();
    // The robot name is the first word that is not a field (older sketches put a colon after it).
    let robot = rest.split_whitespace().next().filter(|w| !w.contains('='))?.trim_end_matches(':').to_string();
    let mut b = Banner { robot, ..Banner::default() };
    for (k, v) in fields(rest) {
        match k {
            "protocol" => b.protocol = Some(v.to_string()),
            "family" => b.family = Some(v.to_string()),
            "channels" => b.channels = v.parse().ok(),
            "max_kpa" => b.max_kpa = v.parse().ok(),
            "deadman_ms" => b.deadman_ms = v.parse().ok(),
            "reset" => b.reset = Some(v.to_string()),
            _ => {}
        }
    }
    Some(b)
}

/// The firmware's mode, from `mode=` (a digit or its word).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    Stop,
    Forward,
    Backward,
    Home,
}

impl Mode {
    pub fn parse(v: &str) -> Option<Mode> {
        match v.to_ascii_lowercase().as_str() {
            "0" | "stop" => Some(Mode::Stop),
            "1" | "forward" => Some(Mode::Forward),
            "2" | "backward" => Some(Mode::Backward),
            "3" | "home" => Some(Mode::Home),
            _ => None,
        }
    }

    pub fn word(self) -> &'static str {
        match self {
            Mode::Stop => "stopped",
            Mode::Forward => "forward",
            Mode::Backward => "backward",
            Mode::Home => "homing",
        }
    }

    pub fn moving(self) -> bool {
        self != Mode::Stop
    }
}

/// `# <robot> mode=… fault=<0|1> framed=<0|1> next_n=<n> deadman_ms=<ms> busy_max_us=<µs> telemetry_dropped=<lines>`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Status {
    pub robot: String,
    pub mode: Option<Mode>,
    pub fault: Option<bool>,
    pub framed: Option<bool>,
    pub next_n: Option<u16>,
    pub deadman_ms: Option<u64>,
    pub busy_max_us: Option<u64>,
    pub telemetry_dropped: Option<u64>,
}

pub fn parse_status(line: &str) -> Option<Status> {
    let rest = line.trim().strip_prefix("# ")?;
    let robot = rest.split_whitespace().next().filter(|w| !w.contains('='))?.to_string();
    let mut s = Status { robot, ..Status::default() };
    let mut any = false;
    for (k, v) in fields(rest) {
        any = true;
        match k {
            "mode" => s.mode = Mode::parse(v),
            "fault" => s.fault = Some(v == "1"),
            "framed" => s.framed = Some(v == "1"),
            "next_n" => s.next_n = v.parse().ok(),
            "deadman_ms" => s.deadman_ms = v.parse().ok(),
            "busy_max_us" => s.busy_max_us = v.parse().ok(),
            "telemetry_dropped" => s.telemetry_dropped = v.parse().ok(),
            _ => {}
        }
    }
    any.then_some(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_crc_and_the_frames_match_the_documented_check_values() {
        assert_eq!(crc8(b"123456789"), 244);
        assert_eq!(crc8(b""), 0);
        assert_eq!(frame(0, "?"), "N0 ?*173");
        assert_eq!(frame(1, "f"), "N1 f*78");
        // Two flips of the same bit in different bytes change the CRC (an XOR would not).
        assert_ne!(crc8(b"N1 f"), crc8(b"O1 g"));
        assert!(frame(65535, &"x".repeat(MAX_FRAMED_COMMAND)).len() <= MAX_LINE);
        assert!(frame(65535, &"x".repeat(MAX_FRAMED_COMMAND + 1)).len() > MAX_LINE);
    }

    #[test]
    fn lines_are_told_apart() {
        assert_eq!(classify("RS 3 checksum"), Heard::Resend(3));
        assert_eq!(classify("RS 0 dropped: line longer than 31 characters"), Heard::Resend(0));
        assert_eq!(classify("N4 OK again; not repeated"), Heard::Numbered(4, "OK again; not repeated".into()));
        assert!(is_again("OK again; not repeated") && !is_again("OK forward at t_ms=1"));
        assert_eq!(classify("N2 OK forward at t_ms=120"), Heard::Numbered(2, "OK forward at t_ms=120".into()));
        assert_eq!(classify("N7 1520,1.00,2.00,3"), Heard::Numbered(7, "1520,1.00,2.00,3".into()));
        assert_eq!(classify("N6 # snake6 mode=1"), Heard::Numbered(6, "# snake6 mode=1".into()));
        assert_eq!(classify("OK stop at t_ms=120"), Heard::Plain);
        assert_eq!(classify("OK stop by the dead-man: no line for 2000 ms at t_ms=9"), Heard::Deadman);
        assert_eq!(classify("ERR framed mode: frame the line as N<n> <command>*<crc>"), Heard::Plain);
        assert_eq!(classify("FAULT latched: all valves off; reset the board"), Heard::Plain);
        assert_eq!(classify("FAULT leak on channel 2: 1.00 kPa against a setpoint of 30.00 kPa"), Heard::Fault);
        assert_eq!(classify("# snakec firmware snake6 protocol=2"), Heard::Banner);
        assert_eq!(classify("# commands: f, b; framed: N<n> <command>*<crc8>"), Heard::BannerMore);
        assert_eq!(classify("# snake6 mode=0 fault=0"), Heard::Plain);
        assert_eq!(classify("t_ms,set_0,meas_0,pwm_0"), Heard::Header);
        assert_eq!(classify("120,1.00,2.00,3"), Heard::Telemetry);
        assert_eq!(classify("Nonsense"), Heard::Other);
        assert_eq!(classify("hello"), Heard::Other);
    }

    #[test]
    fn banner_and_status_fields_are_read() {
        let b =
            parse_banner("# snakec firmware snake6 protocol=2 family=planar channels=6 max_kpa=40.5 reset=external")
                .unwrap();
        assert_eq!(b.robot, "snake6");
        assert_eq!((b.channels, b.max_kpa, b.family.as_deref()), (Some(6), Some(40.5), Some("planar")));
        assert_eq!(b.reset.as_deref(), Some("external"));
        let s = parse_status("# snake6 mode=1 fault=0 framed=1 next_n=7 busy_max_us=812 telemetry_dropped=0").unwrap();
        assert_eq!(
            (s.robot.as_str(), s.mode, s.fault, s.next_n),
            ("snake6", Some(Mode::Forward), Some(false), Some(7))
        );
        assert_eq!(parse_status("# snake6 mode=forward").unwrap().mode, Some(Mode::Forward));
        assert!(parse_status("# commands: f").is_none());
    }
}
