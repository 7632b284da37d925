//! A spiral meant for a pipe must enter it: its body, 2r across, must be narrower than
//! the pipe (E0023).

use crate::design::{Body, Design};
use crate::diag::{Code, Diagnostic};
use crate::model::spiral::pipe_fit;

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
    }
}
