//! Every check of a design, one file per check, registered in [`CHECKS`]: the one
//! place that says what makes a design valid. [`run`] applies them for every compile
//! (`snakec check`, `build`, `simulate`) and for every sweep point, so a sweep never
//! answers where `check` refuses.
//!
//! Each check looks at the whole design and reports every violation it finds, each
//! with a span into the TOML and a hint. Checks of the [`Stage::Design`] stage read
//! the design alone; those of the [`Stage::Model`] stage ask the models (a traveling
//! wave, a pipe fit, cable statics) and run only when the design stage found no
//! error, because the models assume a consistent design.

mod arm_solvable;
mod channels;
mod drive_limit;
mod geometry;
mod layout;
pub mod loop_rate;
mod name;
mod pins;
mod pipe_contact;
mod pipe_fit;
mod poses;
mod printable;
mod routing;
pub mod sensor;
mod skin;
pub mod telemetry;
mod traveling_wave;

use super::Design;
use crate::diag::{has_errors, Diagnostic};

/// When a check runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Reads the design alone.
    Design,
    /// Asks a model; runs after the design stage passed.
    Model,
}

/// A check: its name, its stage, whether it can refuse a design (report an error, not
/// only warnings), the fields its verdict can depend on, and a function that appends
/// what is wrong.
pub struct Check {
    pub name: &'static str,
    pub stage: Stage,
    pub refuses: bool,
    /// Dotted-path prefixes of every field whose value can change whether this check
    /// reports an error (`"firmware"` covers `firmware.pid.kp`, `""` every field). A sweep re-runs the
    /// check only when a varied field under one of them changes, so the list must be
    /// complete; `tests/sweep_check.rs` varies every other field and asks.
    pub reads: &'static [&'static str],
    pub run: fn(&Design, &mut Vec<Diagnostic>),
}

impl Check {
    /// Whether a change of the field at `path` can change this check's verdict.
    pub fn reads(&self, path: &str) -> bool {
        self.reads.iter().any(|p| {
            p.is_empty() || path == *p || path.strip_prefix(p).is_some_and(|rest| rest.starts_with(['.', '[']))
        })
    }
}

const fn check(
    name: &'static str,
    stage: Stage,
    reads: &'static [&'static str],
    run: fn(&Design, &mut Vec<Diagnostic>),
) -> Check {
    Check { name, stage, refuses: true, reads, run }
}

/// A check that only warns; sweeps never run it, so it reads (`""`) every field.
const fn warns(name: &'static str, stage: Stage, run: fn(&Design, &mut Vec<Diagnostic>)) -> Check {
    Check { name, stage, refuses: false, reads: &[""], run }
}

/// The spiral fields the eq 5.28 allocation reads (not the twist or the molds).
const ALLOCATION: &[&str] = &[
    "waveform",
    "firmware",
    "material",
    "spiral.section_length",
    "spiral.radius",
    "spiral.chamber_inner_radius",
    "spiral.chamber_outer_radius",
    "spiral.chamber_span",
    "spiral.ei",
    "spiral.tube_radius",
];

/// Every check, in the order their diagnostics are reported.
pub const CHECKS: &[Check] = &[
    check("name", Stage::Design, &["robot"], name::check),
    check("layout", Stage::Design, &["planar"], layout::check),
    check("routing", Stage::Design, &["planar"], routing::check),
    check("channels", Stage::Design, &["firmware", "planar", "arm"], channels::check),
    check("pins", Stage::Design, &["firmware"], pins::check),
    check("sensor", Stage::Design, &["firmware"], sensor::check),
    check("drive_limit", Stage::Design, ALLOCATION, drive_limit::check),
    check(
        "geometry",
        Stage::Design,
        &[
            "planar",
            "arm",
            "spiral.radius",
            "spiral.chamber_inner_radius",
            "spiral.chamber_outer_radius",
            "spiral.tube_radius",
        ],
        geometry::check,
    ),
    check("skin", Stage::Design, &["skin"], skin::check),
    check("poses", Stage::Design, &["poses", "arm"], poses::check),
    check("loop_rate", Stage::Design, &["firmware", "planar"], loop_rate::check),
    check("telemetry", Stage::Design, &["firmware", "planar", "arm"], telemetry::check),
    warns("printable", Stage::Design, printable::check),
    check("traveling_wave", Stage::Model, &["planar", "waveform"], traveling_wave::check),
    // Only whether the body passes the pipe (2r < D); the spiral's reach is a warning.
    check("pipe_fit", Stage::Model, &["spiral.radius", "environment.pipe_diameter"], pipe_fit::check),
    warns("pipe_contact", Stage::Model, pipe_contact::check),
    check("arm_solvable", Stage::Model, &["arm", "poses", "firmware"], arm_solvable::check),
];

/// Runs every check: the design stage, then (when it found no error) the model stage.
pub fn run(design: &Design, diags: &mut Vec<Diagnostic>) {
    run_where(design, diags, |_| true);
}

/// Runs the checks that can refuse a design, in the same stages: whether `check`
/// accepts a design, without the work of its warnings. A sweep point runs these.
pub fn run_refusing(design: &Design, diags: &mut Vec<Diagnostic>) {
    run_where(design, diags, |c| c.refuses);
}

fn run_where(design: &Design, diags: &mut Vec<Diagnostic>, keep: impl Fn(&Check) -> bool) {
    for stage in [Stage::Design, Stage::Model] {
        if stage == Stage::Model && has_errors(diags) {
            return;
        }
        for c in CHECKS.iter().filter(|c| c.stage == stage && keep(c)) {
            (c.run)(design, diags);
        }
    }
}
