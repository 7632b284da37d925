//! snakec-core: the pure-Rust core of snakec, a compiler for modular soft robots.
//!
//! Everything a Python user or a learner needs, with no C/C++ build, no CLI and no
//! plotting: diagnostics, the design language and the robot models. The pipeline has
//! four steps; the first three are here:
//!
//! 1. **parse** — [`design::tree::parse`]: TOML text to a spanned tree; `--set`
//!    overrides are merged in ([`design::tree::apply_override`]);
//! 2. **validate** — [`design::load`]: types, units and ranges from the language
//!    description ([`design::spec`]), then semantic checks ([`design::checks`]), giving
//!    a typed, SI-unit [`design::Design`];
//! 3. **instantiate** — [`model::instantiate`]: the analytic models of the robot;
//! 4. **emit** — in `snakec-emit`, which turns an [`model::Instance`] into bytes.
//!
//! [`check`] runs the first three and is pure.

pub mod design;
pub mod diag;
pub mod dims;
pub mod model;

use diag::{Diagnostic, FileId, Sources};

/// Parses, validates and instantiates a design: everything `snakec check` reports.
pub fn check(sources: &Sources, file: FileId, overrides: &[FileId]) -> (Option<model::Instance>, Vec<Diagnostic>) {
    let (design, diags) = design::load(sources, file, overrides);
    (design.map(model::instantiate), diags)
}
