//! A spiral meant for a pipe must enter it (2r below the diameter) and reach its wall
//! (encapsulating radius R of eq 5.25 at least the pipe radius), or the spiral wave
//! has nothing to push on (§5.2.3).

use crate::design::{Body, Design};
use crate::diag::{Code, Diagnostic};
use crate::model::spiral::{encapsulating_radius, pipe_fit, signed_twist};

pub fn check(d: &Design, out: &mut Vec<Diagnostic>) {
    let Body::Spiral(s) = &d.body else { return };
    let Some(p) = pipe_fit(d, s) else { return };
    let mm = |x: f64| format!("{:.1} mm", x * 1e3);
    if !p.fits {
        out.push(
            Diagnostic::error(
                Code::PipeTooNarrow,
                format!("the spiral body ({} across) cannot enter the {} pipe", mm(2.0 * s.radius), mm(p.diameter)),
            )
            .at(d.span("environment.pipe_diameter"), "pipe given here")
            .also(d.span("spiral.radius"), "body radius")
            .hint(format!("use a pipe wider than {} or a thinner actuator", mm(2.0 * s.radius))),
        );
    } else if !p.touches {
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
