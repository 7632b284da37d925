//! Telemetry rate: the firmware sends at most one telemetry line per loop tick, and a
//! line may take at most half of its interval on the wire, so that replies still get
//! through. This file also states how long the lines are, for the emitters.

use crate::design::{Body, Design};
use crate::diag::{Code, Diagnostic};

/// Bits on the wire per character: a start bit, 8 data bits and a stop bit (8N1).
const BITS_PER_CHAR: f64 = 10.0;

/// Longest telemetry line of a design's firmware, in characters with CR LF, or `None`
/// when it has no firmware channels.
/// - pressure robots: t_ms (10 digits), set and meas as ",-689.48" (8 each), pwm ",255"
///   (4), and room for the `N<n> ` of a framed `t` reply (7);
/// - the arm: t_ms, target and position as ",-2147483648" (12 each), the same prefix.
pub fn line_chars(d: &Design) -> Option<usize> {
    const PREFIX: usize = 7;
    match &d.body {
        Body::Arm(a) => Some(PREFIX + 10 + a.sections * a.cables * 24 + 2),
        _ if d.air_paths() > 0 => Some(PREFIX + 10 + d.air_paths() * (8 + 8 + 4) + 2),
        _ => None,
    }
}

/// The fewest loop ticks between lines of `chars` characters so that each takes at
/// most half of its interval at `baud`.
pub fn min_ticks(chars: usize, loop_rate: f64, baud: u32) -> usize {
    let line_s = chars as f64 * BITS_PER_CHAR / baud as f64;
    ((line_s / (0.5 / loop_rate)).ceil() as usize).max(1)
}

/// Loop ticks between telemetry lines while moving: the design's rate rounded to whole
/// ticks, or the fastest the wire allows. `None` without firmware channels.
pub fn ticks(d: &Design) -> Option<usize> {
    let fw = d.firmware.as_ref()?;
    let fastest = min_ticks(line_chars(d)?, fw.loop_rate, fw.baud);
    Some(fw.telemetry_rate.map_or(fastest, |r| ((fw.loop_rate / r).round() as usize).max(1)))
}

pub fn check(d: &Design, out: &mut Vec<Diagnostic>) {
    let (Some(fw), Some(chars)) = (&d.firmware, line_chars(d)) else { return };
    let Some(rate) = fw.telemetry_rate else { return };
    let fastest = min_ticks(chars, fw.loop_rate, fw.baud);
    let asked = (fw.loop_rate / rate).round();
    if asked < fastest as f64 {
        let max_rate = fw.loop_rate / fastest as f64;
        out.push(
            Diagnostic::error(
                Code::TelemetryTooFast,
                format!(
                    "{rate} Hz of telemetry is a line every {asked:.0} loop ticks, but a {chars}-character line needs {fastest} ticks at {} baud and a {:.0} Hz loop",
                    fw.baud, fw.loop_rate
                ),
            )
            .at(d.span("firmware.telemetry_rate"), "faster than the wire carries")
            .hint(format!("use at most `telemetry_rate = \"{}\"`, or raise `baud`", hz(max_rate))),
        );
    }
}

/// A rate rounded down to three significant digits, so the hint's value passes.
fn hz(r: f64) -> String {
    let digits = (2 - r.log10().floor() as i32).max(0);
    let scale = 10f64.powi(digits);
    format!("{} Hz", (r * scale).floor() / scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The smallest whole number of ticks whose half-window holds the line.
    #[test]
    fn a_line_fits_in_half_its_window_and_no_fewer_ticks_would_do() {
        for (chars, rate, baud) in
            [(99, 200.0, 115_200), (79, 200.0, 115_200), (339, 1000.0, 9600), (39, 50.0, 2_000_000)]
        {
            let k = min_ticks(chars, rate, baud);
            let line_s = chars as f64 * 10.0 / baud as f64;
            assert!(line_s <= k as f64 * 0.5 / rate + 1e-12);
            assert!(k == 1 || line_s > (k - 1) as f64 * 0.5 / rate, "{k} is not the smallest");
        }
    }

    #[test]
    fn the_hint_rounds_down() {
        assert_eq!(hz(23.456), "23.4 Hz");
        assert_eq!(hz(200.0), "200 Hz");
        assert_eq!(hz(0.987), "0.987 Hz");
    }
}
