//! The robot name becomes a folder and a sketch name, so it must be a safe file name.

use crate::design::Design;
use crate::diag::{Code, Diagnostic};

pub const MAX_LEN: usize = 48;

/// Why a name is unsafe, if it is.
pub fn problem(name: &str) -> Option<String> {
    if name.is_empty() {
        return Some("the name is empty".into());
    }
    if name.len() > MAX_LEN {
        return Some(format!("the name is {} characters long; the limit is {MAX_LEN}", name.len()));
    }
    if !name.starts_with(|c: char| c.is_ascii_alphabetic()) {
        return Some("the name must start with an ASCII letter".into());
    }
    if let Some(c) = name.chars().find(|c| !(c.is_ascii_alphanumeric() || *c == '_' || *c == '-')) {
        return Some(format!("the name contains `{}`, which is not a letter, digit, `_` or `-`", c.escape_default()));
    }
    None
}

pub fn check(d: &Design, out: &mut Vec<Diagnostic>) {
    if let Some(why) = problem(&d.name) {
        let safe: String = d
            .name
            .chars()
            .filter(|c| c.is_ascii_alphanumeric() || *c == '_' || *c == '-')
            .skip_while(|c| !c.is_ascii_alphabetic())
            .take(MAX_LEN)
            .collect();
        let safe = if safe.is_empty() { "my_robot".to_string() } else { safe };
        out.push(
            Diagnostic::error(
                Code::UnsafeName,
                format!("robot name \"{}\" cannot be used as a folder name: {why}", d.name.escape_default()),
            )
            .at(d.span("robot.name"), "unsafe name")
            .hint(format!("use a name like `name = \"{safe}\"`")),
        );
    }
}
