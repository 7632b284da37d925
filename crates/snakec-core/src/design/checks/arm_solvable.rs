//! The arm's models must have answers: the cable statics (eq 6.13-6.21) for every
//! `[[poses]]` entry and every sample of the trajectory (E0025), and the inverse
//! kinematics (eq 6.25-6.27) must keep the tip within `arm.trajectory.tolerance` of the
//! trajectory (E0026): the firmware plays the IK's cable lengths, so a path the IK
//! cannot track would drive the real arm somewhere else.

use crate::design::{Body, Design, Trajectory};
use crate::diag::{Code, Diagnostic};
use crate::model::arm::{self, cable_lengths, Kin, MAX_BEND};
use crate::model::cable_steps::CableTimeline;

pub fn check(d: &Design, out: &mut Vec<Diagnostic>) {
    let Body::Arm(a) = &d.body else { return };
    let kin = Kin::of(a);
    let p = arm::params(a);
    for (i, pose) in d.poses.iter().enumerate() {
        if let Err(e) = cable_lengths(&p, &arm::pose_bends(pose, a.sections)) {
            out.push(
                Diagnostic::error(Code::NoStaticSolution, format!("pose \"{}\": {e}", pose.name))
                    .at(d.span(&format!("poses[{i}].bend")), "this pose")
                    .hint("lower the bend, or reduce arm.cable_offset so that κ·d stays below 1"),
            );
        }
    }
    let Some(tr) = &a.trajectory else { return };
    let tracking = arm::tracking(&kin, &p, tr);
    if let Some((t, e)) = &tracking.statics_failure {
        out.push(
            Diagnostic::error(Code::NoStaticSolution, format!("trajectory at t = {t:.3} s: {e}"))
                .at(d.span("arm.trajectory"), "this trajectory")
                .hint("move the trajectory closer to the arm's straight pose"),
        );
    }
    if !tracking.reaches(a.tolerance) {
        let start = if tracking.start_reached { "" } else { " (its start is out of reach)" };
        let what = format!(
            "the arm's tip misses the trajectory{start} by up to {:.1} mm, more than its tolerance of {:.1} mm",
            tracking.max_error * 1e3,
            a.tolerance * 1e3
        );
        // Point at the fields that place the path.
        let (primary, other) = match tr {
            Trajectory::Circle { .. } => {
                (("arm.trajectory.center", "the path's centre"), ("arm.trajectory.radius", "and radius"))
            }
            Trajectory::Line { .. } => {
                (("arm.trajectory.end", "the path's end"), ("arm.trajectory.start", "and start"))
            }
        };
        out.push(
            Diagnostic::error(Code::Unreachable, what)
                .at(d.span(primary.0), primary.1)
                .also(d.span(other.0), other.1)
                .hint(format!(
                    "keep the path inside the workspace: within {:.0} mm of the base, bends up to {:.0} deg per section",
                    (kin.length + 2.0 * kin.endcap) * kin.sections as f64 * 1e3,
                    MAX_BEND.to_degrees()
                ))
                .hint("or, if the arm may stray that far, raise arm.trajectory.tolerance"),
        );
        return;
    }
    // The firmware plays whole steps, not the IK's lengths: the tables themselves
    // must keep the tip on the path (E0028).
    if d.firmware.is_none() || tracking.statics_failure.is_some() {
        return;
    }
    let Some(table) = CableTimeline::trajectory(a, &tracking, crate::model::table_samples(d)) else { return };
    match table.table_error(a) {
        Some(Ok((miss, t))) if miss > a.tolerance => out.push(
            Diagnostic::error(
                Code::StepTableOffPath,
                format!(
                    "the firmware's step tables miss the trajectory by up to {:.2} mm (at t = {t:.2} s), more than its tolerance of {:.2} mm",
                    miss * 1e3,
                    a.tolerance * 1e3
                ),
            )
            .at(
                d.span("arm.trajectory.tolerance"),
                if d.given("arm.trajectory.tolerance") { "this tolerance" } else { "its tolerance, 1 mm by default" },
            )
            .also(d.span("arm.pulley_radius"), "one step of cable is 2π·r/(steps_per_rev·microsteps)")
            .hint("use finer steps (more microsteps or a smaller pulley), more firmware.samples, or a looser tolerance"),
        ),
        Some(Err(e)) => out.push(
            Diagnostic::error(Code::NoStaticSolution, format!("the firmware's step tables: {e}"))
                .at(d.span("arm.trajectory"), "this trajectory")
                .hint("move the trajectory closer to the arm's straight pose"),
        ),
        _ => {}
    }
}
