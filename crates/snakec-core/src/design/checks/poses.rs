//! Arm poses give one bend angle (and direction) per section.

use crate::design::{Body, Design};
use crate::diag::{Code, Diagnostic};

pub fn check(d: &Design, out: &mut Vec<Diagnostic>) {
    let Body::Arm(a) = &d.body else {
        if !d.poses.is_empty() {
            out.push(
                Diagnostic::error(Code::FamilyMismatch, format!("a {} robot has no [[poses]]", d.family.as_str()))
                    .at(d.span("poses"), "poses given here")
                    .hint("[[poses]] are static arm configurations; remove them"),
            );
        }
        return;
    };
    for (i, p) in d.poses.iter().enumerate() {
        for (field, n) in [("bend", p.bend.len()), ("direction", p.direction.len())] {
            if n != a.sections {
                out.push(
                    Diagnostic::error(
                        Code::LengthMismatch,
                        format!("pose \"{}\" gives {n} {field} values for an arm of {} sections", p.name, a.sections),
                    )
                    .at(d.span(&format!("poses[{i}].{field}")), format!("{n} values"))
                    .hint(format!("give one value per section, tail first: {} in all", a.sections)),
                );
            }
        }
    }
}
