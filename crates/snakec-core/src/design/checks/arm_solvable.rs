//! The arm's models must have answers: the cable statics (eq 6.13-6.21) for every
//! `[[poses]]` entry and every sample of the trajectory (E0025), and the inverse
//! kinematics (eq 6.25-6.27) must keep the tip on the trajectory (E0026, a warning).

use crate::design::{Body, Design};
use crate::diag::{Code, Diagnostic};
use crate::model::arm::{self, cable_lengths, Kin, MAX_BEND};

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
    if !tracking.reaches() {
        out.push(
            Diagnostic::warning(
                Code::Unreachable,
                format!("the arm's tip misses the trajectory by up to {:.1} mm", tracking.max_error * 1e3),
            )
            .at(d.span("arm.trajectory"), "this trajectory")
            .hint(format!(
                "keep the path inside the workspace: within {:.0} mm of the base, bends up to {:.0} deg per section",
                (kin.length + 2.0 * kin.endcap) * kin.sections as f64 * 1e3,
                MAX_BEND.to_degrees()
            )),
        );
    }
}
