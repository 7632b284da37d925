//! Printability (see [`crate::dims::printability`]): a part whose walls would be too
//! thin to make, or whose scales would fuse, is reported here as a warning that names
//! the field to change; the build then leaves those parts out instead of writing a
//! broken mesh, and still writes everything else.

use crate::design::Design;
use crate::diag::Diagnostic;
use crate::dims::printability::problems;

pub fn check(d: &Design, out: &mut Vec<Diagnostic>) {
    for p in problems(d) {
        out.push(
            Diagnostic::warning(p.code, p.message)
                .at(d.span(p.path), format!("{} will not be meshed", p.group.describe()))
                .hint(p.hint),
        );
    }
}
