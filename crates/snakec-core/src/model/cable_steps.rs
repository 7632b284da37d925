//! Arm cable timelines as stepper step tables.
//!
//! Source of the lengths: when the design has `[arm.trajectory]`, the arm model's
//! inverse kinematics (eq 6.25-6.27, [`crate::model::arm`]) gives each section's bend
//! over the trajectory, and each cable's length is the immersed-cable statics of its
//! own section (eq 6.1-6.21, [`crate::model::cable::section_statics`]): that is the
//! length the arm model reports as the one to command, since a loaded cable sinks into
//! the body and must be pulled in further than the geometric baseline says. Without a
//! trajectory, the arm cycles through the design's [[poses]] by the baseline of eq 6.28.
//!
//! Layout: [`crate::model::cable::layout_angle`], the one definition shared with the
//! statics and the MJCF tendons. A cable runs through the backbone tubing in the
//! sections nearer the base, so only its own section changes its length.
//!
//! Eq 6.28: a cable at distance d_i = d·cos(α_i − γ) (eq 6.14-6.15) from the neutral
//! plane of a section bent by φ_b has length L − d_i·φ_b. Between poses each section's
//! bend vector φ_b·(cos γ, sin γ) moves linearly; the baseline is linear in it, so the
//! pose tables are exact between poses. Between trajectory samples the bend vector is
//! interpolated linearly too, and the statics is solved at the interpolated bend.
//!
//! Steps: a pulley of radius r winds 2πr per revolution of steps_per_rev·microsteps
//! steps; positive steps wind the cable in (shorten it).

use super::arm::{bend_vector, ArmModel, Tracking};
use super::cable::{self, layout_angle};
use crate::design::{Arm, Design, Trajectory};
use std::f64::consts::TAU;

/// Cable length changes from straight over one period, and their step tables.
#[derive(Clone, Debug)]
pub struct CableTimeline {
    pub period: f64,
    /// Length change of each cable (section-major) at each sample, m.
    pub lengths: Vec<Vec<f64>>,
    /// Steps per metre of cable.
    pub steps_per_m: f64,
    /// Bend and direction of every section at each sample, [sample][section], rad.
    pub bends: Vec<Vec<(f64, f64)>>,
    /// Where the lengths come from, in words (the sketch's header and the plot title).
    pub source: String,
    /// The cable model: "statics" (eq 6.1-6.21) or "baseline" (eq 6.28).
    pub model: &'static str,
    /// Duration of the trajectory itself within the period (the whole period for poses).
    pub path_s: f64,
    /// Duration of the return segment that closes a non-periodic IK lap, s.
    pub return_s: f64,
}

/// Angle α of cable `i` (0-based) around the backbone; the same in every section.
pub fn cable_angle(arm: &Arm, i: usize) -> f64 {
    layout_angle(i, arm.cables)
}

/// Eq 6.28: length change of every cable (section-major) for per-section bend vectors
/// `b[k] = φ_k·(cos γ_k, sin γ_k)`, m. Each cable feels only its own section.
pub fn length_changes(arm: &Arm, b: &[(f64, f64)]) -> Vec<f64> {
    let mut out = Vec::with_capacity(arm.sections * arm.cables);
    for &(bx, by) in b.iter().take(arm.sections) {
        for i in 0..arm.cables {
            let a = cable_angle(arm, i);
            // −d·cos(α − γ)·φ = −d·(b_x cos α + b_y sin α)
            out.push(-arm.cable_offset * (bx * a.cos() + by * a.sin()));
        }
    }
    out
}

/// Immersed-cable statics (eq 6.1-6.21) of every section: length change of every cable
/// (section-major) for per-section (bend, direction). A section whose statics has no
/// solution falls back to the baseline (the model reports that case as error E0024,
/// so a compiled design never reaches it).
pub fn statics_changes(arm: &Arm, bd: &[(f64, f64)]) -> Vec<f64> {
    let p = super::arm::params(arm);
    let mut out = Vec::with_capacity(arm.sections * arm.cables);
    for &(phi, g) in bd.iter().take(arm.sections) {
        match cable::section_statics(&p, phi, g) {
            Ok(cs) => out.extend(cs.iter().map(|c| c.length - arm.section_length)),
            Err(_) => out.extend(length_changes(arm, &[(phi * g.cos(), phi * g.sin())])),
        }
    }
    out
}

pub fn steps_per_m(arm: &Arm) -> f64 {
    (arm.steps_per_rev * arm.microsteps) as f64 / (TAU * arm.pulley_radius)
}

fn from_vector((x, y): (f64, f64)) -> (f64, f64) {
    let phi = x.hypot(y);
    (phi, if phi > 0.0 { y.atan2(x).rem_euclid(TAU) } else { 0.0 })
}

impl CableTimeline {
    /// The timeline the firmware plays: the IK trajectory when the design has one,
    /// else the pose cycle.
    pub fn of(d: &Design, arm: &Arm, model: Option<&ArmModel>, samples: usize) -> Option<CableTimeline> {
        model
            .and_then(|m| m.tracking.as_ref())
            .and_then(|t| Self::trajectory(arm, t, samples))
            .or_else(|| Self::pose_cycle(d, arm, samples))
    }

    /// The IK's bends along `[arm.trajectory]`, resampled to `samples` points per
    /// period, with the immersed-cable statics lengths. A line runs out and back, so the
    /// table has no jump (period 2T). A circle repeats with its period when the IK ends
    /// the lap where it began, which the tracking's least-bend null-space motion
    /// normally brings about (see [`crate::model::arm`]). If a lap still does not close,
    /// the table adds a return: the bend vectors move linearly from the lap's end back to
    /// its start, no faster than the fastest bend rate of the lap (the tip leaves the
    /// circle meanwhile; `return_s` says for how long).
    pub fn trajectory(arm: &Arm, track: &Tracking, samples: usize) -> Option<CableTimeline> {
        let tr = arm.trajectory.as_ref()?;
        let n = track.samples.len();
        if n < 2 || samples == 0 {
            return None;
        }
        let (t_path, there_and_back, kind) = match tr {
            Trajectory::Circle { period, .. } => (*period, false, "circle"),
            Trajectory::Line { period, .. } => (*period, true, "line, out and back"),
        };
        let dt = t_path / (n - 1) as f64;
        let vecs: Vec<Vec<(f64, f64)>> =
            track.samples.iter().map(|s| s.bends.iter().map(|&b| bend_vector(b)).collect()).collect();
        let dist = |a: &[(f64, f64)], b: &[(f64, f64)]| {
            a.iter().zip(b).map(|(p, q)| (p.0 - q.0).hypot(p.1 - q.1)).fold(0.0, f64::max)
        };
        let return_s = if there_and_back {
            0.0
        } else {
            let gap = dist(&vecs[0], &vecs[n - 1]);
            let rate = vecs.windows(2).map(|w| dist(&w[0], &w[1]) / dt).fold(0.0, f64::max);
            if gap > 1e-6 && rate > 0.0 {
                gap / rate
            } else {
                0.0
            }
        };
        let period = if there_and_back { 2.0 * t_path } else { t_path + return_s };
        let mut lengths = vec![Vec::with_capacity(samples); arm.sections * arm.cables];
        let mut bends = Vec::with_capacity(samples);
        for s in 0..samples {
            let mut t = s as f64 * period / samples as f64;
            if there_and_back && t > t_path {
                t = period - t;
            }
            let (a, b, f) = if t <= t_path {
                let u = (t / dt).clamp(0.0, (n - 1) as f64);
                let k = (u.floor() as usize).min(n - 2);
                (&vecs[k], &vecs[k + 1], u - k as f64)
            } else {
                (&vecs[n - 1], &vecs[0], (t - t_path) / return_s)
            };
            let bd: Vec<(f64, f64)> =
                a.iter().zip(b).map(|(&p, &q)| from_vector((p.0 + (q.0 - p.0) * f, p.1 + (q.1 - p.1) * f))).collect();
            for (c, dl) in statics_changes(arm, &bd).into_iter().enumerate() {
                lengths[c].push(dl);
            }
            bends.push(bd);
        }
        let ret = if return_s > 0.0 {
            format!(
                " then {return_s:.2} s back to the lap's start configuration (the IK's configuration does not close)"
            )
        } else {
            String::new()
        };
        Some(CableTimeline {
            period,
            lengths,
            steps_per_m: steps_per_m(arm),
            bends,
            source: format!(
                "Inverse kinematics (eq 6.25-6.27) along the {kind} of [arm.trajectory]{ret}; cable lengths from the immersed-cable statics (eq 6.1-6.21)"
            ),
            model: "statics",
            path_s: t_path,
            return_s,
        })
    }

    /// The pose cycle of an arm design with poses, sampled `samples` times.
    pub fn pose_cycle(d: &Design, arm: &Arm, samples: usize) -> Option<CableTimeline> {
        if d.poses.is_empty() {
            return None;
        }
        let knots: Vec<Vec<(f64, f64)>> = d
            .poses
            .iter()
            .map(|p| {
                (0..arm.sections)
                    .map(|k| {
                        bend_vector((p.bend.get(k).copied().unwrap_or(0.0), p.direction.get(k).copied().unwrap_or(0.0)))
                    })
                    .collect()
            })
            .collect();
        let m = knots.len();
        let mut lengths = vec![Vec::with_capacity(samples); arm.sections * arm.cables];
        let mut bends = Vec::with_capacity(samples);
        for s in 0..samples {
            let u = s as f64 * m as f64 / samples as f64;
            let (q, f) = (u.floor() as usize % m, u - u.floor());
            let (a, b) = (&knots[q], &knots[(q + 1) % m]);
            let mix: Vec<(f64, f64)> =
                a.iter().zip(b).map(|(&(ax, ay), &(bx, by))| (ax + (bx - ax) * f, ay + (by - ay) * f)).collect();
            for (c, dl) in length_changes(arm, &mix).into_iter().enumerate() {
                lengths[c].push(dl);
            }
            bends.push(mix.into_iter().map(from_vector).collect());
        }
        let names: Vec<&str> = d.poses.iter().map(|p| p.name.as_str()).collect();
        Some(CableTimeline {
            period: d.waveform.period,
            lengths,
            steps_per_m: steps_per_m(arm),
            bends,
            source: format!(
                "Geometric baseline (eq 6.28) through the poses {} and back, over one cycle",
                names.join(" -> ")
            ),
            model: "baseline",
            path_s: d.waveform.period,
            return_s: 0.0,
        })
    }

    /// How far the tip strays from `[arm.trajectory]` when the arm plays the step
    /// tables themselves: every sample's whole steps, turned back into cable lengths,
    /// then into a pose by the inverse statics ([`cable::section_pose`]) and into a tip
    /// by the forward kinematics, against the path's target at that time. Samples of
    /// the return segment (which leaves the path by design) are not compared. Returns
    /// the largest miss and its time, or `None` for a timeline that does not follow a
    /// trajectory.
    pub fn table_error(&self, arm: &Arm) -> Option<Result<(f64, f64), cable::StaticsError>> {
        let tr = arm.trajectory.as_ref().filter(|_| self.model == "statics" && self.path_s > 0.0)?;
        let there_and_back = matches!(tr, Trajectory::Line { .. });
        let p = super::arm::params(arm);
        let kin = super::arm::Kin::of(arm);
        let steps = self.steps();
        let n = self.bends.len();
        let (mut worst, mut at) = (0.0f64, 0.0);
        for (s, sample) in self.bends.iter().enumerate() {
            let mut t = s as f64 * self.period / n as f64;
            if there_and_back && t > self.path_s {
                t = self.period - t;
            }
            if t > self.path_s + 1e-12 {
                continue;
            }
            let mut q = Vec::with_capacity(2 * arm.sections);
            for k in 0..arm.sections {
                let c: Vec<f64> =
                    (0..arm.cables).map(|i| steps[k * arm.cables + i][s] as f64 / self.steps_per_m).collect();
                let (phi, g) = sample[k];
                let guess = [phi * g.cos(), phi * g.sin()];
                let v = match cable::section_pose(&p, &c, Some(guess), std::f64::consts::PI * 0.99) {
                    Ok((v, _)) => v,
                    Err(e) => return Some(Err(e)),
                };
                q.extend([v[1].atan2(v[0]), v[0].hypot(v[1]) / kin.length]);
            }
            let miss = (kin.tip(&q) - super::arm::target(tr, t).0).norm();
            if miss > worst {
                (worst, at) = (miss, t);
            }
        }
        Some(Ok((worst, at)))
    }

    /// Step position of each cable at each sample (positive = wound in).
    pub fn steps(&self) -> Vec<Vec<i32>> {
        self.lengths.iter().map(|l| l.iter().map(|&dl| (-dl * self.steps_per_m).round() as i32).collect()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arm(sections: usize, cables: usize) -> Arm {
        Arm {
            sections,
            section_length: 0.1,
            radius: 0.015,
            cables,
            cable_offset: 0.01,
            endcap_thickness: 0.005,
            backbone_diameter: 0.006,
            cavity_diameter: 0.005,
            k_b: 8e-4,
            k_c: 5e4,
            pulley_radius: 0.01,
            steps_per_rev: 200,
            microsteps: 16,
            fit_clearance: 2e-4,
            trajectory: None,
            tolerance: 1e-3,
        }
    }

    /// Eq 6.28 directly for one section: l = (1/κ_c − d_i)·φ_b with κ_c = φ_b/L.
    #[test]
    fn one_section_matches_the_arc_length_of_eq_6_28() {
        let a = arm(1, 3);
        let (phi, gamma) = (0.7_f64, 0.3_f64);
        let dl = length_changes(&a, &[(phi * gamma.cos(), phi * gamma.sin())]);
        for (i, got) in dl.iter().enumerate() {
            let di = a.cable_offset * (TAU * i as f64 / 3.0 - gamma).cos(); // eq 6.14-6.15
            let kc = phi / a.section_length;
            let l = (1.0 / kc - di) * phi;
            assert!((got - (l - a.section_length)).abs() < 1e-12, "cable {i}");
        }
        // Evenly spaced cables: the changes cancel (the backbone keeps its length).
        assert!(dl.iter().sum::<f64>().abs() < 1e-12);
    }

    #[test]
    fn distal_cables_are_decoupled_from_the_proximal_bend() {
        let a = arm(2, 3);
        // Only section 1 bends, toward cable 1 of section 1 (α = 0).
        let dl = length_changes(&a, &[(0.5, 0.0), (0.0, 0.0)]);
        assert!((dl[0] + 0.01 * 0.5).abs() < 1e-12, "the inside cable shortens by d·φ");
        // Cable 2 of section 1 (α = 120°) lengthens by d·φ·cos 60°.
        assert!((dl[1] - 0.01 * 0.5 * 0.5).abs() < 1e-12);
        // Section-2 cables run through the backbone tubing in section 1 (Fig 6.1E).
        assert!(dl[3..].iter().all(|&x| x == 0.0), "{dl:?}");
    }

    #[test]
    fn steps_follow_the_pulley() {
        let a = arm(1, 3);
        // One pulley turn of cable is 200·16 steps.
        assert!((steps_per_m(&a) * TAU * a.pulley_radius - 3200.0).abs() < 1e-9);
    }
}
