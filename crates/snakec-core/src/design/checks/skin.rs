//! The skin: only planar robots wear one, its substrate needs a friction table, and each
//! table has one coefficient per angle.

use crate::design::{Design, Family};
use crate::diag::{Code, Diagnostic};

pub fn check(d: &Design, out: &mut Vec<Diagnostic>) {
    let Some(skin) = &d.skin else { return };
    if d.family != Family::Planar {
        out.push(
            Diagnostic::error(Code::FamilyMismatch, format!("a {} robot has no snakeskin", d.family.as_str()))
                .at(d.span("skin"), "skin given here")
                .hint("remove [skin]; skins belong to planar snakes (chapter 3)"),
        );
    }
    if skin.table().is_none() {
        let names: Vec<&str> = skin.friction.iter().map(|(n, _)| n.as_str()).collect();
        let mut diag = Diagnostic::error(
            Code::UnknownSubstrate,
            format!("no friction table for substrate \"{}\"", skin.substrate),
        )
        .at(d.span("skin.substrate"), "unknown substrate");
        diag = match crate::design::read::closest(&skin.substrate, names.iter().copied()) {
            Some(best) => diag.hint(format!("did you mean \"{best}\"?")),
            None if names.is_empty() => diag.hint(format!("add a [skin.friction.{}] table", skin.substrate)),
            None => diag.hint(format!("substrates with tables: {}", names.join(", "))),
        };
        out.push(diag);
    }
    for (name, t) in &skin.friction {
        if t.theta.len() != t.mu.len() {
            out.push(
                Diagnostic::error(
                    Code::LengthMismatch,
                    format!("friction table \"{name}\" has {} angles but {} coefficients", t.theta.len(), t.mu.len()),
                )
                .at(d.span(&format!("skin.friction.{name}.mu")), format!("{} coefficients", t.mu.len()))
                .also(d.span(&format!("skin.friction.{name}.theta")), format!("{} angles", t.theta.len()))
                .hint("give one μ per angle θ"),
            );
        }
        if t.theta.windows(2).any(|w| w[1] <= w[0]) {
            out.push(
                Diagnostic::error(Code::OutOfRange, format!("the angles of friction table \"{name}\" must increase"))
                    .at(d.span(&format!("skin.friction.{name}.theta")), "not increasing")
                    .hint("list θ from smallest to largest, e.g. [\"0 deg\", \"45 deg\", \"90 deg\"]"),
            );
        }
    }
}
