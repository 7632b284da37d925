//! A routing table must be a permutation in every row: each air path feeds exactly one
//! chamber of each module, and each chamber is fed by exactly one path.

use crate::design::{Body, Design, Routing};
use crate::diag::{Code, Diagnostic};

pub fn check(d: &Design, out: &mut Vec<Diagnostic>) {
    let Body::Planar(p) = &d.body else { return };
    let Routing::Table(rows) = &p.routing else { return };
    let chambers = p.layout.len();
    if p.paths != chambers {
        out.push(
            Diagnostic::error(
                Code::RoutingNotPermutation,
                format!("{} air paths cannot feed {chambers} chambers one-to-one", p.paths),
            )
            .at(d.span("planar.paths"), format!("{} paths", p.paths))
            .also(d.span("planar.layout"), format!("{chambers} chambers per module"))
            .hint(format!("each path feeds exactly one chamber of every module, so use `paths = {chambers}`")),
        );
        return;
    }
    for (t, row) in rows.iter().enumerate() {
        let row_path = format!("planar.routing[{t}]");
        if row.len() != chambers {
            out.push(
                Diagnostic::error(
                    Code::RoutingNotPermutation,
                    format!(
                        "routing row for module type {} has {} entries; a module has {chambers} chambers",
                        t + 1,
                        row.len()
                    ),
                )
                .at(d.span(&row_path), format!("{} entries", row.len()))
                .hint(format!("give one path number per chamber, {chambers} in all")),
            );
            continue;
        }
        for (c, &path) in row.iter().enumerate() {
            if path > p.paths {
                out.push(
                    Diagnostic::error(
                        Code::RoutingNotPermutation,
                        format!(
                            "module type {} routes chamber {} to path {path}, but there are only {} paths",
                            t + 1,
                            c + 1,
                            p.paths
                        ),
                    )
                    .at(d.span(&format!("{row_path}[{c}]")), "no such path")
                    .hint(format!("paths are numbered 1 to {}", p.paths)),
                );
            }
        }
        for path in 1..=p.paths {
            let uses: Vec<usize> = (0..row.len()).filter(|&c| row[c] == path).collect();
            if uses.len() > 1 {
                let mut diag = Diagnostic::error(
                    Code::RoutingNotPermutation,
                    format!(
                        "path {path} feeds {} chambers of module type {} (chambers {})",
                        uses.len(),
                        t + 1,
                        uses.iter().map(|c| (c + 1).to_string()).collect::<Vec<_>>().join(" and ")
                    ),
                )
                .at(d.span(&format!("{row_path}[{}]", uses[1])), format!("path {path} again"));
                diag = diag.also(
                    d.span(&format!("{row_path}[{}]", uses[0])),
                    format!("path {path} first feeds chamber {}", uses[0] + 1),
                );
                let unused: Vec<String> = (1..=p.paths).filter(|q| !row.contains(q)).map(|q| q.to_string()).collect();
                diag = diag.hint(format!(
                    "each path feeds exactly one chamber per module; path(s) {} feed none in this row",
                    unused.join(", ")
                ));
                out.push(diag);
            }
        }
    }
}
