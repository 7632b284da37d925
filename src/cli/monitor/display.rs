//! What the person at the bench sees. On a terminal: one status line on stdout redrawn
//! in place (setpoint, measurement and duty per channel), with the firmware's replies
//! printed above it. Elsewhere (a pipe, a log): the replies as plain lines, no redraw.
//! Warnings go to stderr, with the status line put aside while they print.

use std::io::IsTerminal;

pub struct Display {
    bar: Option<indicatif::ProgressBar>,
}

impl Display {
    pub fn new() -> Display {
        if !std::io::stdout().is_terminal() {
            return Display { bar: None };
        }
        let bar = indicatif::ProgressBar::with_draw_target(None, indicatif::ProgressDrawTarget::stdout());
        bar.set_style(
            indicatif::ProgressStyle::with_template("{wide_msg}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
        );
        Display { bar: Some(bar) }
    }

    /// A line above the status line (or on its own).
    pub fn line(&self, text: &str) {
        match &self.bar {
            Some(b) => b.println(text),
            None => println!("{text}"),
        }
    }

    /// A warning or an error, on stderr.
    pub fn warn(&self, text: &str) {
        match &self.bar {
            Some(b) => b.suspend(|| eprintln!("{text}")),
            None => eprintln!("{text}"),
        }
    }

    /// The status line (terminal only).
    pub fn status(&self, text: String) {
        if let Some(b) = &self.bar {
            b.set_message(text);
        }
    }

    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// The status line's text: the mode, the firmware's time, then per channel
/// `set/meas kPa duty%` (the arm: `target/pos st`).
pub fn status_text(robot: &str, mode: &str, time_s: Option<f64>, row: Option<&Channels>) -> String {
    let mut s = format!("{robot} {mode}");
    if let Some(t) = time_s {
        s.push_str(&format!(" t={t:.2} s"));
    }
    if let Some(c) = row {
        for i in 0..c.set.len() {
            let (set, meas) = (c.set[i], c.meas.get(i).copied().unwrap_or(f64::NAN));
            if c.arm {
                s.push_str(&format!(" | {i}: {set:.0}/{meas:.0} st"));
            } else {
                let duty = c.duty.get(i).copied().flatten().map_or(String::new(), |d| format!(" {:.0}%", d * 100.0));
                s.push_str(&format!(" | {i}: {:.1}/{:.1} kPa{duty}", set / 1e3, meas / 1e3));
            }
        }
    }
    s
}

/// The latest telemetry per channel, SI.
pub struct Channels {
    pub arm: bool,
    pub set: Vec<f64>,
    pub meas: Vec<f64>,
    pub duty: Vec<Option<f64>>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_status_line_shows_kpa_and_percent() {
        let c =
            Channels { arm: false, set: vec![20e3, 0.0], meas: vec![19.87e3, 0.0], duty: vec![Some(0.5), Some(0.0)] };
        assert_eq!(
            status_text("snake6", "forward", Some(1.5), Some(&c)),
            "snake6 forward t=1.50 s | 0: 20.0/19.9 kPa 50% | 1: 0.0/0.0 kPa 0%"
        );
        let a = Channels { arm: true, set: vec![-120.0], meas: vec![-118.0], duty: vec![] };
        assert_eq!(status_text("arm2", "homing", None, Some(&a)), "arm2 homing | 0: -120/-118 st");
    }
}
