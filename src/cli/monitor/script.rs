//! The monitor's script (`--run "f; wait 5 s; l 20 kPa; s"`) and what is typed on stdin:
//! items separated by `;`, each `wait <quantity>` or a firmware command of
//! docs/serial.md, checked whole before anything is sent.

use super::protocol::MAX_FRAMED_COMMAND;
use std::time::Duration;

/// A firmware command, as it will be sent (words lower case, single spaces).
#[derive(Clone, Debug, PartialEq)]
pub struct Command {
    pub text: String,
    pub kind: Kind,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    Forward,
    Backward,
    Stop,
    /// A steering bias, kPa: left (path 2) or right (path 4).
    Bias {
        right: bool,
        kpa: f64,
    },
    Home,
    Telemetry,
    Status,
}

impl Command {
    /// A command parsed from trusted text (the monitor's own `?`, `s`, `t`).
    pub fn of(text: &str) -> Command {
        parse_command(text).unwrap_or_else(|_| Command { text: text.into(), kind: Kind::Status })
    }

    /// Whether the robot moves once the firmware took it.
    pub fn starts_motion(&self) -> bool {
        matches!(self.kind, Kind::Forward | Kind::Backward | Kind::Home)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    Wait(Duration),
    Send(Command),
}

/// A refused item: what it was, why, and what to write instead.
#[derive(Clone, Debug, PartialEq)]
pub struct ScriptError {
    pub item: String,
    pub message: String,
    pub hint: String,
}

impl std::fmt::Display for ScriptError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "script item `{}`: {}\nhelp: {}", self.item, self.message, self.hint)
    }
}

const COMMANDS: &str =
    "the items are `wait <n> s`, `wait <n> ms` and the firmware's commands f, b, s, l <kPa>, r <kPa>, h, t, ?";

/// Parses a whole script; empty items (`f;; s`, a trailing `;`) are skipped.
pub fn parse(script: &str) -> Result<Vec<Item>, ScriptError> {
    script.split(';').map(str::trim).filter(|s| !s.is_empty()).map(parse_item).collect()
}

pub fn parse_item(item: &str) -> Result<Item, ScriptError> {
    let words: Vec<&str> = item.split_whitespace().collect();
    if words.first().is_some_and(|w| w.eq_ignore_ascii_case("wait")) {
        let rest = words[1..].join(" ");
        return parse_duration(&rest).map(Item::Wait).map_err(|message| ScriptError {
            item: item.into(),
            message,
            hint: "write a wait as `wait 5 s` or `wait 500 ms`".into(),
        });
    }
    parse_command(item).map(Item::Send)
}

fn err(item: &str, message: impl Into<String>, hint: impl Into<String>) -> ScriptError {
    ScriptError { item: item.into(), message: message.into(), hint: hint.into() }
}

/// A firmware command, checked as docs/serial.md states the firmware checks it.
pub fn parse_command(item: &str) -> Result<Command, ScriptError> {
    let words: Vec<String> = item.split_whitespace().map(|w| w.to_ascii_lowercase()).collect();
    let Some(first) = words.first() else { return Err(err(item, "empty item", COMMANDS)) };
    let bare = |kind: Kind, word: &str| {
        if words.len() > 1 {
            Err(err(item, format!("`{word}` takes nothing after it"), format!("write just `{word}`")))
        } else {
            Ok(Command { text: word.to_string(), kind })
        }
    };
    let cmd = match first.as_str() {
        "f" | "forward" => bare(Kind::Forward, first)?,
        "b" | "backward" => bare(Kind::Backward, first)?,
        "s" | "stop" => bare(Kind::Stop, first)?,
        "h" | "home" => bare(Kind::Home, first)?,
        "t" | "telemetry" => bare(Kind::Telemetry, first)?,
        "?" => bare(Kind::Status, first)?,
        "l" | "left" | "r" | "right" => {
            let right = first.starts_with('r');
            let arg = words[1..].join(" ");
            let hint = format!("a bias is a number of kPa >= 0: `{first} 20` or `{first} 20 kPa`");
            let number = arg.strip_suffix("kpa").unwrap_or(&arg).trim();
            if number.is_empty() {
                return Err(err(item, "the bias is missing", hint));
            }
            let kpa: f64 = match number.parse() {
                Ok(v) if number.chars().all(|c| c.is_ascii_digit() || c == '.' || c == '-' || c == '+') => v,
                _ => return Err(err(item, format!("`{arg}` is not a number of kPa"), hint)),
            };
            if !kpa.is_finite() || kpa < 0.0 {
                return Err(err(item, "a bias must be >= 0 kPa", hint));
            }
            let unit = if arg.ends_with("kpa") { " kPa" } else { "" };
            Command { text: format!("{first} {number}{unit}"), kind: Kind::Bias { right, kpa } }
        }
        _ => return Err(err(item, format!("unknown item `{first}`"), COMMANDS)),
    };
    if cmd.text.len() > MAX_FRAMED_COMMAND {
        return Err(err(
            item,
            format!("longer than the {MAX_FRAMED_COMMAND} characters a framed line leaves a command"),
            "shorten the number",
        ));
    }
    Ok(cmd)
}

/// `5 s`, `500 ms`, `1.5s`: a duration in seconds or milliseconds.
pub fn parse_duration(text: &str) -> Result<Duration, String> {
    let t = text.trim();
    let split = t.find(|c: char| !(c.is_ascii_digit() || c == '.')).unwrap_or(t.len());
    let (number, unit) = (t[..split].trim(), t[split..].trim());
    if number.is_empty() {
        return Err(format!("`{t}` is not a duration"));
    }
    let v: f64 = number.parse().map_err(|_| format!("`{number}` is not a number"))?;
    let secs = match unit {
        "s" => v,
        "ms" => v / 1e3,
        "" => return Err(format!("`{t}` has no unit (s or ms)")),
        u => return Err(format!("unknown unit `{u}`: use s or ms")),
    };
    if !secs.is_finite() || secs > 1e7 {
        return Err(format!("`{t}` is out of range"));
    }
    Ok(Duration::from_secs_f64(secs))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_script_parses_into_waits_and_commands() {
        let items = parse("f; wait 5 s; L 20kPa; wait 500 ms;r 5 ; s;").unwrap();
        assert_eq!(items.len(), 6);
        assert_eq!(items[0], Item::Send(Command { text: "f".into(), kind: Kind::Forward }));
        assert_eq!(items[1], Item::Wait(Duration::from_secs(5)));
        assert_eq!(
            items[2],
            Item::Send(Command { text: "l 20 kPa".into(), kind: Kind::Bias { right: false, kpa: 20.0 } })
        );
        assert_eq!(items[3], Item::Wait(Duration::from_millis(500)));
        assert_eq!(items[4], Item::Send(Command { text: "r 5".into(), kind: Kind::Bias { right: true, kpa: 5.0 } }));
        assert!(parse("?; t; h; forward; backward; stop; telemetry").is_ok());
    }

    #[test]
    fn bad_items_are_refused_with_their_text() {
        for (bad, names) in [
            ("f; jump; s", "jump"),
            ("wait 5", "wait 5"),
            ("wait 5 min", "wait 5 min"),
            ("wait soon", "wait soon"),
            ("l abc", "l abc"),
            ("l 20 psi", "l 20 psi"),
            ("l -3", "l -3"),
            ("l", "l"),
            ("f junk", "f junk"),
            ("r 1234567890123456789", "r 1234567890123456789"),
        ] {
            let e = parse(bad).unwrap_err();
            assert_eq!(e.item, names, "{bad}");
            assert!(!e.hint.is_empty());
        }
    }

    #[test]
    fn durations_take_s_and_ms() {
        assert_eq!(parse_duration("30 s"), Ok(Duration::from_secs(30)));
        assert_eq!(parse_duration("250ms"), Ok(Duration::from_millis(250)));
        assert_eq!(parse_duration("1.5 s"), Ok(Duration::from_millis(1500)));
        assert!(parse_duration("30").is_err());
        assert!(parse_duration("-1 s").is_err());
    }
}
