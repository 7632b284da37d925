//! The multi-section cable arm of chapter 6: forward kinematics (eq 6.22-6.23), the
//! analytic Jacobian (eq 6.24), damped-least-squares inverse kinematics with error
//! feedback (eq 6.25-6.27), and, for every pose and trajectory sample, the cable
//! lengths under both the immersed-cable statics and the geometric baseline.
//!
//! The arm is redundant (2n bends for a 3-D tip), and eq 6.27 leaves the null space
//! free: along a circle it drifts, so a lap ends in another configuration than it
//! began. Tracking adds the gradient projection of Liégeois (1977) that lowers the
//! total bend Σφ_b² inside the null space, which does not move the tip. The motion then
//! settles onto one closed lap, and the firmware can repeat it.
//!
//! The configuration is q = [γ_1, κ_1, …, γ_n, κ_n] (section 1 is at the base). A
//! negative κ is the same arc as +κ in the opposite plane; outputs report bend
//! φ_b = |κ|·L ≥ 0 and a direction in [0, 2π).

use super::cable::{self, CableState, SectionParams, StaticsError};
use super::pcc::{arc_in_plane, d_sinc, d_versinc, homogeneous, rot_z, translation};
use crate::design::{Arm, Design, Pose, Trajectory};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix4, Vector3};
use std::f64::consts::{PI, TAU};

/// The largest bend per section the IK may command and the workspace plot samples.
pub const MAX_BEND: f64 = 2.0 * PI / 3.0;

/// Geometry of the arm for the kinematics.
#[derive(Clone, Copy, Debug)]
pub struct Kin {
    pub sections: usize,
    pub length: f64,
    /// Endcap thickness h.
    pub endcap: f64,
}

impl Kin {
    pub fn of(a: &Arm) -> Kin {
        Kin { sections: a.sections, length: a.section_length, endcap: a.endcap_thickness }
    }

    fn cap(&self) -> Matrix4<f64> {
        homogeneous(&Matrix3::identity(), &Vector3::new(0.0, 0.0, self.endcap))
    }

    /// Eq 6.22: one section, straight–bending–straight.
    pub fn section(&self, direction: f64, kappa: f64) -> Matrix4<f64> {
        let cap = self.cap();
        cap * arc_in_plane(kappa, direction, self.length) * cap
    }

    /// Eq 6.23: base-to-tip transform.
    pub fn forward(&self, q: &[f64]) -> Matrix4<f64> {
        (0..self.sections).fold(Matrix4::identity(), |t, i| t * self.section(q[2 * i], q[2 * i + 1]))
    }

    pub fn tip(&self, q: &[f64]) -> Vector3<f64> {
        translation(&self.forward(q))
    }

    /// Points along the centre line, base to tip: the base, then `per_section` points
    /// along each section's arc and the top of its endcap.
    pub fn centre_line(&self, q: &[f64], per_section: usize) -> Vec<Vector3<f64>> {
        let m = per_section.max(1);
        let cap = self.cap();
        let mut t = Matrix4::identity();
        let mut pts = vec![Vector3::zeros()];
        for i in 0..self.sections {
            let (direction, kappa) = (q[2 * i], q[2 * i + 1]);
            t *= cap;
            for j in 1..=m {
                pts.push(translation(&(t * arc_in_plane(kappa, direction, self.length * j as f64 / m as f64))));
            }
            t = t * arc_in_plane(kappa, direction, self.length) * cap;
            pts.push(translation(&t));
        }
        pts
    }

    /// d(section)/dγ and d(section)/dκ.
    fn section_derivatives(&self, direction: f64, kappa: f64) -> (Matrix4<f64>, Matrix4<f64>) {
        let cap = self.cap();
        let m = arc_in_plane(kappa, direction, self.length);
        let mut k = Matrix4::zeros();
        k[(0, 1)] = -1.0;
        k[(1, 0)] = 1.0;
        let d_gamma = cap * (k * m - m * k) * cap;
        let l = self.length;
        let phi = kappa * l;
        let (s, c) = phi.sin_cos();
        let d_rot = Matrix3::new(-s, 0.0, c, 0.0, 0.0, 0.0, -c, 0.0, -s) * l;
        let mut db = Matrix4::zeros();
        db.fixed_view_mut::<3, 3>(0, 0).copy_from(&d_rot);
        db[(0, 3)] = l * l * d_versinc(phi);
        db[(2, 3)] = l * l * d_sinc(phi);
        let rz = homogeneous(&rot_z(direction), &Vector3::zeros());
        let rz_back = homogeneous(&rot_z(-direction), &Vector3::zeros());
        let d_kappa = cap * rz * db * rz_back * cap;
        (d_gamma, d_kappa)
    }

    /// Eq 6.24: the 3×2n Jacobian of the tip position, in closed form by the product rule.
    pub fn jacobian(&self, q: &[f64]) -> DMatrix<f64> {
        let n = self.sections;
        let secs: Vec<Matrix4<f64>> = (0..n).map(|i| self.section(q[2 * i], q[2 * i + 1])).collect();
        let mut prefix = vec![Matrix4::<f64>::identity(); n + 1];
        for i in 0..n {
            prefix[i + 1] = prefix[i] * secs[i];
        }
        let mut suffix = vec![Matrix4::<f64>::identity(); n + 1];
        for i in (0..n).rev() {
            suffix[i] = secs[i] * suffix[i + 1];
        }
        let mut j = DMatrix::zeros(3, 2 * n);
        for i in 0..n {
            let (dg, dk) = self.section_derivatives(q[2 * i], q[2 * i + 1]);
            for (col, d) in [(2 * i, dg), (2 * i + 1, dk)] {
                let t: Matrix4<f64> = prefix[i] * d * suffix[i + 1];
                for r in 0..3 {
                    j[(r, col)] = t[(r, 3)];
                }
            }
        }
        j
    }

    /// The damped pseudo-inverse of eq 6.25 applied to a task-space vector.
    pub fn dls_step(&self, q: &[f64], v: &Vector3<f64>, damping: f64) -> DVector<f64> {
        let j = self.jacobian(q);
        let jjt = &j * j.transpose() + DMatrix::identity(3, 3) * (damping * damping);
        let rhs = DVector::from_column_slice(v.as_slice());
        match jjt.cholesky() {
            Some(ch) => j.transpose() * ch.solve(&rhs),
            None => DVector::zeros(2 * self.sections),
        }
    }

    /// The part of `g` in the Jacobian's null space: (I − J⁺J)·g with the exact
    /// pseudo-inverse (singular values under 1 µm count as zero), so that it never
    /// moves the tip to first order.
    pub fn null_space_part(&self, q: &[f64], g: &DVector<f64>) -> DVector<f64> {
        let j = self.jacobian(q);
        // nalgebra's SVD iterates without bound on a non-finite matrix (a check's
        // extreme design values can make one): refuse those and cap the iterations.
        if !j.iter().all(|v| v.is_finite()) {
            return DVector::zeros(g.len());
        }
        match nalgebra::SVD::try_new(j.clone(), true, true, f64::EPSILON, 10_000).map(|s| s.pseudo_inverse(1e-6)) {
            Some(Ok(pinv)) => g - pinv * (j * g),
            _ => DVector::zeros(g.len()),
        }
    }

    /// The descent direction of the total bend ½Σ(κ_i·L)², which only the κ's carry.
    fn least_bend_gradient(&self, q: &[f64]) -> DVector<f64> {
        let l2 = self.length * self.length;
        DVector::from_iterator(q.len(), q.iter().enumerate().map(|(i, &x)| if i % 2 == 1 { -x * l2 } else { 0.0 }))
    }

    /// Keeps each section's bend within the physical range the model covers.
    pub fn clamp(&self, q: &mut [f64]) {
        let k_max = MAX_BEND / self.length;
        for i in 0..self.sections {
            q[2 * i + 1] = q[2 * i + 1].clamp(-k_max, k_max);
        }
    }

    /// Static IK: iterates eq 6.27 with no feed-forward until the tip is within `tol`.
    pub fn solve(&self, target: &Vector3<f64>, q0: &[f64], tol: f64) -> Result<Vec<f64>, (Vec<f64>, f64)> {
        let mut q = q0.to_vec();
        let mut err = f64::INFINITY;
        for _ in 0..2000 {
            let e = target - self.tip(&q);
            err = e.norm();
            if err < tol {
                return Ok(q);
            }
            let dq = self.dls_step(&q, &e, DAMPING);
            for (a, b) in q.iter_mut().zip(dq.iter()) {
                *a += b;
            }
            self.clamp(&mut q);
        }
        Err((q, err))
    }
}

/// Damping k of eq 6.25, in metres (the task space is in metres).
pub const DAMPING: f64 = 1e-3;

/// Time constant of the least-bend null-space motion, as a fraction of the
/// trajectory's period: slow next to the path, fast enough to settle in one lap.
pub const NULL_SPACE_TIME: f64 = 0.25;

/// Laps a circle is tracked at most before its configuration is taken as periodic.
const SETTLING_LAPS: usize = 20;

/// A configuration as bend and direction per section.
pub fn bends(k: &Kin, q: &[f64]) -> Vec<(f64, f64)> {
    (0..k.sections)
        .map(|i| {
            let (g, kap) = (q[2 * i], q[2 * i + 1]);
            if kap < 0.0 {
                (-kap * k.length, (g + PI).rem_euclid(TAU))
            } else {
                (kap * k.length, g.rem_euclid(TAU))
            }
        })
        .collect()
}

/// The configuration of bends and directions.
pub fn config(k: &Kin, bd: &[(f64, f64)]) -> Vec<f64> {
    bd.iter().flat_map(|&(b, g)| [g, b / k.length]).collect()
}

/// Cable lengths of every section under both models.
#[derive(Clone, Debug)]
pub struct CableLengths {
    /// Immersed-cable statics, [section][cable].
    pub statics: Vec<Vec<CableState>>,
    /// Eq 6.28, [section][cable].
    pub baseline: Vec<Vec<f64>>,
}

pub fn cable_lengths(p: &SectionParams, bd: &[(f64, f64)]) -> Result<CableLengths, StaticsError> {
    let mut statics = Vec::with_capacity(bd.len());
    let mut baseline = Vec::with_capacity(bd.len());
    for &(b, g) in bd {
        statics.push(cable::section_statics(p, b, g)?);
        baseline.push(cable::section_baseline(p, b, g));
    }
    Ok(CableLengths { statics, baseline })
}

#[derive(Clone, Debug)]
pub struct PoseResult {
    pub name: String,
    pub bends: Vec<(f64, f64)>,
    pub tip: Matrix4<f64>,
    pub cables: Option<CableLengths>,
}

#[derive(Clone, Debug)]
pub struct Sample {
    pub t: f64,
    pub target: Vector3<f64>,
    pub tip: Vector3<f64>,
    pub bends: Vec<(f64, f64)>,
    pub cables: Option<CableLengths>,
}

#[derive(Clone, Debug)]
pub struct Tracking {
    pub kind: &'static str,
    pub samples: Vec<Sample>,
    pub max_error: f64,
    /// Whether the start of the path was reached by the static IK.
    pub start_reached: bool,
    /// The first sample whose cable statics have no solution: (t, why).
    pub statics_failure: Option<(f64, String)>,
}

#[derive(Clone, Debug)]
pub struct ArmModel {
    pub kin: Kin,
    pub params: SectionParams,
    pub poses: Vec<PoseResult>,
    pub tracking: Option<Tracking>,
    /// Tip positions over a grid of bends and directions, for the workspace plot.
    pub workspace: Vec<Vector3<f64>>,
}

pub fn params(a: &Arm) -> SectionParams {
    SectionParams { length: a.section_length, offset: a.cable_offset, cables: a.cables, k_b: a.k_b, k_c: a.k_c }
}

/// The target and its velocity at time t.
pub fn target(tr: &Trajectory, t: f64) -> (Vector3<f64>, Vector3<f64>) {
    match tr {
        Trajectory::Circle { center, radius, normal, period, .. } => {
            let n = Vector3::from(*normal).try_normalize(1e-12).unwrap_or(Vector3::z());
            let a = if n.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
            let u = (a - n * a.dot(&n)).normalize();
            let v = n.cross(&u);
            let w = TAU / period;
            let (s, c) = (w * t).sin_cos();
            (Vector3::from(*center) + (u * c + v * s) * *radius, (v * c - u * s) * (*radius * w))
        }
        Trajectory::Line { start, end, period, .. } => {
            let (a, b) = (Vector3::from(*start), Vector3::from(*end));
            (a + (b - a) * (t / period).min(1.0), (b - a) / *period)
        }
    }
}

/// (time, target, tip) of one tracking step.
pub type TrackPoint = (f64, Vector3<f64>, Vector3<f64>);

/// Tracks a trajectory with eq 6.27 integrated by eq 6.26. Returns the configurations
/// (2n values per sample), the points, and whether the static IK reached the start.
pub fn track(k: &Kin, tr: &Trajectory) -> (Vec<f64>, Vec<TrackPoint>, bool) {
    let (x0, _) = target(tr, 0.0);
    let (mut q, reached) = match solve_from_guesses(k, &x0, 1e-6) {
        Ok(q) => (q, true),
        Err((q, _)) => (q, false),
    };
    // A circle repeats: track it from where the previous lap ended until a lap ends
    // where it began, and report that lap. A line is played out and back instead.
    if let Trajectory::Circle { .. } = tr {
        let m = q.len();
        for _ in 0..SETTLING_LAPS {
            let (qs, _) = track_from(k, tr, q.clone());
            let end = qs[qs.len() - m..].to_vec();
            let gap =
                bend_vectors(k, &q).iter().zip(bend_vectors(k, &end)).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            q = end;
            if gap < 1e-9 {
                break;
            }
        }
    }
    let (qs, out) = track_from(k, tr, q);
    (qs, out, reached)
}

/// A section's bend vector (φ_b cos γ, φ_b sin γ): continuous through a straight
/// section, unlike (φ_b, γ), so configurations are compared and mixed through it.
pub fn bend_vector((phi, g): (f64, f64)) -> (f64, f64) {
    (phi * g.cos(), phi * g.sin())
}

/// The bend vectors of every section, flattened.
fn bend_vectors(k: &Kin, q: &[f64]) -> Vec<f64> {
    bends(k, q).into_iter().flat_map(|b| <[f64; 2]>::from(bend_vector(b))).collect()
}

/// Tracks a trajectory from the configuration `q` (eq 6.26-6.27, as [`track`]).
pub fn track_from(k: &Kin, tr: &Trajectory, mut q: Vec<f64>) -> (Vec<f64>, Vec<TrackPoint>) {
    let (period, samples) = match tr {
        Trajectory::Circle { period, samples, .. } | Trajectory::Line { period, samples, .. } => (*period, *samples),
    };
    let dt = period / (samples - 1) as f64;
    // Integrate with at most T/400 per step whatever the output sampling, so that a
    // coarse timeline does not make the Euler steps coarse.
    let sub = (dt / (period / 400.0)).ceil().max(1.0) as usize;
    let h = dt / sub as f64;
    // Feedback gain K of eq 6.27: halves the error every integration step.
    let gain = 0.5 / h;
    // The null-space descent relaxes the bends at the rate 1/(NULL_SPACE_TIME·T).
    let relax = 1.0 / (NULL_SPACE_TIME * period * k.length * k.length);
    let mut out = Vec::with_capacity(samples);
    let mut qs = Vec::with_capacity(samples * q.len());
    for s in 0..samples {
        let t = dt * s as f64;
        let (xd, _) = target(tr, t);
        out.push((t, xd, k.tip(&q)));
        qs.extend_from_slice(&q);
        for j in 0..sub {
            let tj = t + h * j as f64;
            let (xd, vd) = target(tr, tj);
            let e = xd - k.tip(&q);
            let dq =
                k.dls_step(&q, &(vd + e * gain), DAMPING) + k.null_space_part(&q, &(k.least_bend_gradient(&q) * relax));
            for (a, b) in q.iter_mut().zip(dq.iter()) {
                *a += b * h;
            }
            k.clamp(&mut q);
        }
    }
    (qs, out)
}

/// Tracks `laps` periods of a trajectory from the configuration `q`, each lap starting
/// where the last ended: a circle goes round, a line runs out and back. Times run on
/// from lap to lap, and a lap's first sample (its predecessor's last) is not repeated.
pub fn track_laps(k: &Kin, tr: &Trajectory, mut q: Vec<f64>, laps: usize) -> (Vec<f64>, Vec<TrackPoint>) {
    let legs: Vec<Trajectory> = match tr {
        Trajectory::Circle { .. } => vec![tr.clone()],
        Trajectory::Line { start, end, period, samples } => {
            vec![tr.clone(), Trajectory::Line { start: *end, end: *start, period: *period, samples: *samples }]
        }
    };
    let m = q.len();
    let (mut qs, mut out) = (Vec::new(), Vec::new());
    let mut t0 = 0.0;
    for leg in legs.iter().cycle().take(laps * legs.len()) {
        let (lq, lp) = track_from(k, leg, q);
        let skip = usize::from(!out.is_empty());
        let duration = lp.last().map_or(0.0, |p| p.0);
        qs.extend_from_slice(&lq[skip * m..]);
        out.extend(lp.into_iter().skip(skip).map(|(t, xd, tip)| (t0 + t, xd, tip)));
        q = lq[lq.len() - m..].to_vec();
        t0 += duration;
    }
    (qs, out)
}

/// Deterministic start configurations: all sections toward the target, then S-shapes
/// with the base section away from or toward it, each with a small and a larger bend.
/// None is straight, so that the Jacobian is not singular (the δ of §6.2.3).
pub fn initial_guesses(k: &Kin, target: &Vector3<f64>) -> Vec<Vec<f64>> {
    let dir = target.y.atan2(target.x);
    let mut out = Vec::new();
    for bend in [0.05, 0.5] {
        for pattern in [[1.0, 1.0], [-1.0, 1.0], [1.0, -1.0]] {
            out.push((0..k.sections).flat_map(|i| [dir, pattern[(i > 0) as usize] * bend / k.length]).collect());
        }
    }
    out
}

/// Static IK from every start of [`initial_guesses`]; the first that converges wins,
/// else the closest miss is returned with its distance.
pub fn solve_from_guesses(k: &Kin, target: &Vector3<f64>, tol: f64) -> Result<Vec<f64>, (Vec<f64>, f64)> {
    let mut best: Option<(Vec<f64>, f64)> = None;
    for q0 in initial_guesses(k, target) {
        match k.solve(target, &q0, tol) {
            Ok(q) => return Ok(q),
            Err((q, e)) => {
                if best.as_ref().is_none_or(|b| e < b.1) {
                    best = Some((q, e));
                }
            }
        }
    }
    Err(best.unwrap_or_else(|| (vec![0.0; 2 * k.sections], f64::INFINITY)))
}

/// The (bend ≥ 0, direction in [0, 2π)) of each section in a `[[poses]]` entry: a
/// negative bend is the same bend in the opposite direction; missing entries are straight.
pub fn pose_bends(pose: &Pose, sections: usize) -> Vec<(f64, f64)> {
    (0..sections)
        .map(|s| {
            let b = pose.bend.get(s).copied().unwrap_or(0.0);
            let g = pose.direction.get(s).copied().unwrap_or(0.0);
            if b < 0.0 {
                (-b, (g + PI).rem_euclid(TAU))
            } else {
                (b, g.rem_euclid(TAU))
            }
        })
        .collect()
}

/// The IK tracking of the design's trajectory, with the cable statics along it.
pub fn tracking(kin: &Kin, p: &SectionParams, tr: &Trajectory) -> Tracking {
    let (qs, pts, reached) = track(kin, tr);
    let m = 2 * kin.sections;
    let mut max_error: f64 = 0.0;
    let mut samples = Vec::with_capacity(pts.len());
    let mut statics_failure = None;
    for (s, (t, xd, tip)) in pts.into_iter().enumerate() {
        let bd = bends(kin, &qs[s * m..(s + 1) * m]);
        max_error = max_error.max((xd - tip).norm());
        let cables = match cable_lengths(p, &bd) {
            Ok(c) => Some(c),
            Err(e) => {
                statics_failure.get_or_insert((t, e.to_string()));
                None
            }
        };
        samples.push(Sample { t, target: xd, tip, bends: bd, cables });
    }
    Tracking { kind: tr.kind(), samples, max_error, start_reached: reached, statics_failure }
}

/// Whether the tracking reaches its path: the tip never strays by more than
/// `tolerance` (the design's `arm.trajectory.tolerance`), the start included.
impl Tracking {
    pub fn reaches(&self, tolerance: f64) -> bool {
        self.max_error <= tolerance
    }
}

/// The arm's models; the design has passed the checks, so every pose has statics.
pub fn build(d: &Design, a: &Arm) -> ArmModel {
    let kin = Kin::of(a);
    let p = params(a);
    let poses = d
        .poses
        .iter()
        .map(|pose| {
            let bd = pose_bends(pose, a.sections);
            let tip = kin.forward(&config(&kin, &bd));
            let cables = cable_lengths(&p, &bd).ok();
            PoseResult { name: pose.name.clone(), bends: bd, tip, cables }
        })
        .collect();
    let tracking = a.trajectory.as_ref().map(|tr| tracking(&kin, &p, tr));
    ArmModel { kin, params: p, poses, tracking, workspace: workspace(&kin) }
}

/// Tip positions over an even grid of bends (0..MAX_BEND) and directions per section.
pub fn workspace(k: &Kin) -> Vec<Vector3<f64>> {
    let (nb, nd) = match k.sections {
        1 => (12, 24),
        2 => (5, 8),
        _ => (2, 3),
    };
    let per: Vec<(f64, f64)> = (0..nb)
        .flat_map(|i| {
            let b = MAX_BEND * (i + 1) as f64 / nb as f64;
            (0..nd).map(move |j| (b, TAU * j as f64 / nd as f64))
        })
        .chain(std::iter::once((0.0, 0.0)))
        .collect();
    let total = per.len().pow(k.sections.min(4) as u32);
    (0..total)
        .map(|mut idx| {
            let mut bd = vec![(0.0, 0.0); k.sections];
            for s in bd.iter_mut().take(k.sections.min(4)) {
                *s = per[idx % per.len()];
                idx /= per.len();
            }
            k.tip(&config(k, &bd))
        })
        .collect()
}
