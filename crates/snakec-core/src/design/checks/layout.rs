//! The chamber layout: every segment of a module needs one chamber on each side, or
//! its curvature κ = K_b·Δp (left minus right) is not defined.

use crate::design::{Body, Design, Side};
use crate::diag::{Code, Diagnostic};

pub fn check(d: &Design, out: &mut Vec<Diagnostic>) {
    let Body::Planar(p) = &d.body else { return };
    let span = d.span("planar.layout");
    for seg in 0..p.segments() {
        for side in [Side::Left, Side::Right] {
            let n = p.layout.iter().filter(|c| c.segment == seg && c.side == side).count();
            if n != 1 {
                let side_name = side.as_str();
                out.push(
                    Diagnostic::error(
                        Code::Geometry,
                        format!("segment {} of each module has {n} {side_name} chambers; it needs exactly one", seg + 1),
                    )
                    .at(span.clone(), "chamber layout")
                    .hint("every segment needs one left and one right chamber, e.g. [\"right-proximal\", \"right-distal\", \"left-proximal\", \"left-distal\"]"),
                );
            }
        }
    }
}
