//! controls.csv: one period of actuator targets for the simulator, derived from the
//! same drive as the firmware, so the simulated robot runs the hardware's waveform.
//!
//! Header `t,<actuator name>,...`, then one row per firmware table sample (64 when
//! the design has no firmware), t in [0, T). With air-path actuators (the default for
//! planar and spiral pressure drives) the columns are `path1`.. and each value is the
//! path's gauge pressure in kPa: the firmware's table sample plus the steady steering
//! bias it adds, clamped as it clamps (the MJCF turns it into hinge moments). With
//! `export.actuators = "joints"` the columns are the hinges: planar, each path's
//! pressure from the waveform, Δp = left − right per half-module through the air-path
//! map, κ = K_b·Δp (eq 4.6), joint angle = κ × link length; spiral, every section bent
//! by θ with orientation φ = ±2πt/T (eq 5.28's intent), as two hinge angles per joint.
//! Arm: baseline cable lengths (eq 6.28, the geometry the MJCF tendons follow) of the
//! IK trajectory the firmware plays when the design has one, else of its poses, each
//! held in turn.

use super::mjcf::{actuator_names, n};
use super::Artifact;
use snakec_core::model::Instance;
use std::fmt::Write;

pub fn emit(inst: &Instance, out: &mut Vec<Artifact>) {
    let c = &inst.chain;
    let names = actuator_names(c);
    let mut s = String::from("t");
    for a in &names {
        s.push(',');
        s.push_str(a);
    }
    s.push('\n');
    for (t, targets) in &inst.controls {
        let _ = write!(s, "{}", n(*t));
        for &v in targets {
            let _ = write!(s, ",{}", n(v));
        }
        s.push('\n');
    }
    out.push(Artifact::text("controls.csv", s));
}
