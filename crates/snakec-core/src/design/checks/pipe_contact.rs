//! A spiral in a pipe must reach the wall: its encapsulating radius R (eq 5.25) must be
//! at least the pipe radius, or the spiral wave has nothing to push on (§5.2.3, E0024,
//! a warning). The hint searches the bend that would reach it.

use crate::design::{Body, Design};
use crate::diag::{Code, Diagnostic};
use crate::model::spiral::{encapsulating_radius, pipe_fit, signed_twist};

pub fn check(d: &Design, out: &mut Vec<Diagnostic>) {
    let Body::Spiral(s) = &d.body else { return };
    let Some(p) = pipe_fit(d, s) else { return };
    let mm = |x: f64| format!("{:.1} mm", x * 1e3);
    if p.fits && !p.touches {
        let (gamma, l) = (signed_twist(s), s.section_length);
        // The bend that would reach the wall, if any bend below 180° does.
        let reach = (1..=180)
            .map(|k| (k as f64).to_radians())
            .find(|&b| encapsulating_radius(b, gamma, l, s.radius) >= p.diameter / 2.0);
        let hint = match reach {
            Some(b) => {
                format!("raise waveform.bend to about {:.0} deg, or lengthen the sections", b.to_degrees().ceil())
            }
            None => {
                "lengthen spiral.section_length or lower spiral.twist: no bend up to 180 deg reaches the wall".into()
            }
        };
        out.push(
            Diagnostic::warning(
                Code::PipeNoContact,
                format!(
                    "the spiral's encapsulating radius {} is below the pipe radius {}: it cannot push on the wall",
                    mm(p.diameter / 2.0 + p.interference),
                    mm(p.diameter / 2.0)
                ),
            )
            .at(d.span("environment.pipe_diameter"), "pipe given here")
            .also(d.span("waveform.bend"), "bend angle")
            .hint(hint),
        );
    }
}
