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
/// only warnings), and a function that appends what is wrong.
pub struct Check {
    pub name: &'static str,
    pub stage: Stage,
    pub refuses: bool,
    pub run: fn(&Design, &mut Vec<Diagnostic>),
}

const fn check(name: &'static str, stage: Stage, run: fn(&Design, &mut Vec<Diagnostic>)) -> Check {
    Check { name, stage, refuses: true, run }
}

/// A check that only warns.
const fn warns(name: &'static str, stage: Stage, run: fn(&Design, &mut Vec<Diagnostic>)) -> Check {
    Check { name, stage, refuses: false, run }
}

/// Every check, in the order their diagnostics are reported.
pub const CHECKS: &[Check] = &[
    check("name", Stage::Design, name::check),
    check("layout", Stage::Design, layout::check),
    check("routing", Stage::Design, routing::check),
    check("channels", Stage::Design, channels::check),
    check("pins", Stage::Design, pins::check),
    check("sensor", Stage::Design, sensor::check),
    check("drive_limit", Stage::Design, drive_limit::check),
    check("geometry", Stage::Design, geometry::check),
    check("skin", Stage::Design, skin::check),
    check("poses", Stage::Design, poses::check),
    check("loop_rate", Stage::Design, loop_rate::check),
    warns("printable", Stage::Design, printable::check),
    check("traveling_wave", Stage::Model, traveling_wave::check),
    check("pipe_fit", Stage::Model, pipe_fit::check),
    warns("pipe_contact", Stage::Model, pipe_contact::check),
    check("arm_solvable", Stage::Model, arm_solvable::check),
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
