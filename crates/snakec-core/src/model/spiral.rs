//! The spiral snake of chapter 5.
//!
//! - section statics (eq 5.1-5.7): chamber pressures over the annulus r1..r2 give the
//!   moments, the bend angle θ and the orientation φ;
//! - the PCC chain (eq 5.8-5.14): section i is the arc H(s, κ) of eq 5.9 placed by the
//!   product of H(l, κ)·Rx(γ) over the sections before it (section 1 is the tail);
//! - the central axis and global frame g (eq 5.15-5.22), computed as printed: g_x from
//!   the start tangents (eq 5.18), the intermediate frame (eq 5.19), the circle through
//!   the projected section starts, and g_z = g_x × g_y (eq 5.21 prints g_y twice);
//! - the encapsulating radius R (eq 5.23-5.25), both as the maximum over the arcs and at
//!   the section midpoints;
//! - in-pipe kinematics (eq 5.26-5.27) and a pipe-fit check.
//!
//! Because every section is the same rigid motion A = H(l, κ)·Rx(γ), the central axis is
//! the screw axis of A. [`Screw`] gives it in closed form; the sweep's hot path uses it
//! and tests check it against the printed construction.

use super::pcc::{arc_xy, homogeneous, rot_x, rotation, translation};
use crate::design::{Design, Handedness, Phase, Spiral};
use nalgebra::{Matrix3, Matrix4, Unit, UnitQuaternion, Vector3};
use std::f64::consts::{PI, TAU};

/// Geometry of one section's chambers for eq 5.2-5.7.
#[derive(Clone, Copy, Debug)]
pub struct SectionStatics {
    pub r1: f64,
    pub r2: f64,
    /// Angular span of one chamber.
    pub span: f64,
    pub length: f64,
    pub ei: f64,
}

impl SectionStatics {
    /// Start angle ψ of chamber `i` (0-based): chambers sit at 120° steps and are centred
    /// in their third, so chamber 1 covers [0, 2π/3] when the span is 120° (eq 5.2).
    pub fn chamber_start(&self, i: usize) -> f64 {
        TAU * i as f64 / 3.0 + (TAU / 3.0 - self.span) / 2.0
    }

    /// Eq 5.2-5.3 in closed form: ∫∫ P r² sin ψ and ∫∫ P r² cos ψ over the chamber.
    pub fn chamber_moment(&self, i: usize, pressure: f64) -> (f64, f64) {
        let radial = (self.r2.powi(3) - self.r1.powi(3)) / 3.0;
        let a = self.chamber_start(i);
        let b = a + self.span;
        (pressure * radial * (a.cos() - b.cos()), pressure * radial * (b.sin() - a.sin()))
    }

    /// Eq 5.4-5.7: bend angle θ and orientation φ from the three chamber pressures.
    pub fn bend(&self, p: [f64; 3]) -> (f64, f64) {
        let (mut mx, mut my) = (0.0, 0.0);
        for (i, &pi) in p.iter().enumerate() {
            let (x, y) = self.chamber_moment(i, pi);
            mx += x;
            my += y;
        }
        let m = mx.hypot(my);
        // Eq 5.7 as atan2, so that φ covers the whole circle.
        (self.length * m / self.ei, my.atan2(mx))
    }

    /// The pressure that one chamber alone needs for a bend θ.
    pub fn single_chamber_pressure(&self, theta: f64) -> f64 {
        let (mx, my) = self.chamber_moment(0, 1.0);
        theta * self.ei / (self.length * mx.hypot(my))
    }
}

/// The screw motion of one section plus twist, A = H(l, κ)·Rx(γ): the central axis.
#[derive(Clone, Copy, Debug)]
pub struct Screw {
    /// Unit axis direction, oriented so that the robot advances along it (tail to head).
    pub axis: [f64; 3],
    /// The point of the axis nearest the tail origin.
    pub point: [f64; 3],
    /// Rotation angle per section about the axis, in [0, π].
    pub omega: f64,
    /// Advance along the axis per section.
    pub advance: f64,
}

/// The closed-form screw of A for bend θ, signed twist γ and section length l.
///
/// The rotation Rz(θ)·Rx(γ) is the quaternion product of (cos θ/2, 0, 0, sin θ/2) and
/// (cos γ/2, sin γ/2, 0, 0), whose vector part is
/// (cos θ/2 · sin γ/2, sin θ/2 · sin γ/2, sin θ/2 · cos γ/2). The translation is the arc
/// chord p of eq 5.9. The point on the axis solves (I − R)c = p⊥ with c ⊥ axis, which is
/// c = (p⊥ + cot(ω/2)·axis × p⊥)/2.
#[inline(always)]
pub fn screw(theta: f64, gamma: f64, l: f64) -> Screw {
    let (st, ct) = (0.5 * theta).sin_cos();
    let (sg, cg) = (0.5 * gamma).sin_cos();
    let (vx, vy, vz) = (ct * sg, st * sg, st * cg);
    let w = ct * cg;
    let sv = (vx * vx + vy * vy + vz * vz).sqrt();
    // Chord of the arc of eq 5.9: length l·2sin(θ/2)/θ along the angle θ/2.
    let chord = l * half_sinc(st, theta);
    let (px, py) = (chord * ct, chord * st);
    if sv < 1e-15 {
        // No rotation: a pure translation along the chord.
        let n = px.hypot(py).max(f64::MIN_POSITIVE);
        return Screw { axis: [px / n, py / n, 0.0], point: [0.0; 3], omega: 0.0, advance: n };
    }
    let (mut ax, mut ay, mut az) = (vx / sv, vy / sv, vz / sv);
    let mut omega = 2.0 * sv.atan2(w);
    // Keep ω in [0, π] by flipping the axis; then orient the axis tail to head.
    if omega > PI {
        omega = TAU - omega;
        ax = -ax;
        ay = -ay;
        az = -az;
    }
    let mut d = ax * px + ay * py;
    let (qx, qy, qz) = (px - d * ax, py - d * ay, -d * az);
    let cot = (0.5 * omega).cos() / (0.5 * omega).sin();
    // axis × p⊥ with the rotation's own sense; independent of the later orientation flip.
    let (cx, cy, cz) = (ay * qz - az * qy, az * qx - ax * qz, ax * qy - ay * qx);
    let point = [0.5 * (qx + cot * cx), 0.5 * (qy + cot * cy), 0.5 * (qz + cot * cz)];
    if d < 0.0 {
        ax = -ax;
        ay = -ay;
        az = -az;
        d = -d;
    }
    Screw { axis: [ax, ay, az], point, omega, advance: d }
}

/// 2·sin(θ/2)/θ, the chord length per arc length, finite at θ = 0.
#[inline(always)]
fn half_sinc(sin_half: f64, theta: f64) -> f64 {
    if theta.abs() < 1e-8 {
        1.0
    } else {
        2.0 * sin_half / theta
    }
}

/// Distance of a point from the screw axis.
#[inline(always)]
pub fn axis_distance(s: &Screw, x: [f64; 3]) -> f64 {
    let d = [x[0] - s.point[0], x[1] - s.point[1], x[2] - s.point[2]];
    let t = d[0] * s.axis[0] + d[1] * s.axis[1] + d[2] * s.axis[2];
    let e = [d[0] - t * s.axis[0], d[1] - t * s.axis[1], d[2] - t * s.axis[2]];
    (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt()
}

/// Eq 5.25 in closed form: R = distance of the first section's midpoint from the axis
/// plus the actuator radius r. Allocation-free and without inverse trigonometry; this
/// is the sweep's hot path, and tests check it against [`screw`] and eq 5.18-5.24.
#[inline(always)]
pub fn encapsulating_radius(theta: f64, gamma: f64, l: f64, r: f64) -> f64 {
    encapsulating_radius_of(&BendPart::new(theta, l), &TwistPart::new(gamma), r)
}

/// What [`encapsulating_radius_of`] needs of a bend θ and a section length l: the
/// trigonometry of θ/2, the section's chord and its midpoint. A sweep makes one per
/// grid value instead of one per point.
#[derive(Clone, Copy, Debug)]
pub struct BendPart {
    st: f64,
    ct: f64,
    /// The chord of eq 5.9, (px, py, 0).
    px: f64,
    py: f64,
    /// The section's midpoint, eq 5.9 at s = l/2.
    mx: f64,
    my: f64,
}

impl BendPart {
    #[inline(always)]
    pub fn new(theta: f64, l: f64) -> BendPart {
        // θ/2 from θ/4 by the double-angle formulas: one sin_cos fewer.
        let (sq, cq) = (0.25 * theta).sin_cos();
        let (st, ct) = (2.0 * sq * cq, 1.0 - 2.0 * sq * sq);
        let chord = l * half_sinc(st, theta);
        // Midpoint at s = l/2: chord (l/2)·2sin(θ/4)/(θ/2) along the angle θ/4.
        let half = 0.5 * l * half_sinc(sq, 0.5 * theta);
        BendPart { st, ct, px: chord * ct, py: chord * st, mx: half * cq, my: half * sq }
    }
}

/// What [`encapsulating_radius_of`] needs of a signed twist γ: the trigonometry of γ/2.
#[derive(Clone, Copy, Debug)]
pub struct TwistPart {
    sg: f64,
    cg: f64,
}

impl TwistPart {
    #[inline(always)]
    pub fn new(gamma: f64) -> TwistPart {
        let (sg, cg) = (0.5 * gamma).sin_cos();
        TwistPart { sg, cg }
    }
}

/// [`encapsulating_radius`] from its bend's and its twist's parts: the same arithmetic
/// in the same order, so the same bits.
#[inline(always)]
pub fn encapsulating_radius_of(b: &BendPart, t: &TwistPart, r: f64) -> f64 {
    let BendPart { st, ct, px, py, mx, my } = *b;
    let TwistPart { sg, cg } = *t;
    // Selects instead of branches, so that a loop over many points vectorizes; the
    // arithmetic and its order are unchanged.
    let (ax, ay, az) = (ct * sg, st * sg, st * cg);
    let w = ct * cg;
    let sv = (ax * ax + ay * ay + az * az).sqrt();
    let inv = 1.0 / sv;
    let (ax, ay, az) = (ax * inv, ay * inv, az * inv);
    // ω/2 in [0, π/2]: flip the axis when cos(ω/2) < 0.
    let flip = w < 0.0;
    let w = if flip { -w } else { w };
    let (ax, ay, az) = if flip { (-ax, -ay, -az) } else { (ax, ay, az) };
    let cot = w * inv;
    let d = ax * px + ay * py;
    let (qx, qy, qz) = (px - d * ax, py - d * ay, -d * az);
    let (cx, cy, cz) = (ay * qz - az * qy, az * qx - ax * qz, ax * qy - ay * qx);
    let (ox, oy, oz) = (0.5 * (qx + cot * cx), 0.5 * (qy + cot * cy), 0.5 * (qz + cot * cz));
    let (ex, ey, ez) = (mx - ox, my - oy, -oz);
    let t = ex * ax + ey * ay + ez * az;
    let (fx, fy, fz) = (ex - t * ax, ey - t * ay, ez - t * az);
    let radius = (fx * fx + fy * fy + fz * fz).sqrt() + r;
    // A straight robot lies on its axis.
    if sv < 1e-15 {
        r
    } else {
        radius
    }
}

/// The twist parts of many twist values as two columns, so that
/// [`encapsulating_radii_over_twists`] reads them as vectors.
#[derive(Clone, Debug, Default)]
pub struct TwistParts {
    sg: Vec<f64>,
    cg: Vec<f64>,
}

impl TwistParts {
    pub fn new(gammas: impl Iterator<Item = f64>) -> TwistParts {
        let mut out = TwistParts::default();
        for g in gammas {
            let p = TwistPart::new(g);
            out.sg.push(p.sg);
            out.cg.push(p.cg);
        }
        out
    }

    #[inline(always)]
    pub fn get(&self, i: usize) -> TwistPart {
        TwistPart { sg: self.sg[i], cg: self.cg[i] }
    }
}

/// [`encapsulating_radius_of`] at one bend and the twists `first..first + out.len()`
/// of `twists`, into `out`: one sweep row's run, as a tight loop. On a CPU with AVX the
/// loop takes four points at a time instead of two, with AVX-512 eight; the operations
/// are the same (no fused multiply-adds), so are the bits.
pub fn encapsulating_radii_over_twists(b: &BendPart, twists: &TwistParts, first: usize, r: f64, out: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has AVX-512F, as just checked.
            return unsafe { radii_over_twists_avx512(b, twists, first, r, out) };
        }
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU has AVX, as just checked.
            return unsafe { radii_over_twists_avx(b, twists, first, r, out) };
        }
    }
    radii_over_twists(b, twists, first, r, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn radii_over_twists_avx(b: &BendPart, twists: &TwistParts, first: usize, r: f64, out: &mut [f64]) {
    radii_over_twists(b, twists, first, r, out)
}

/// Eight points at a time. A point's square roots and division wait on each other, so
/// the loop is bound by their latency, and wider vectors carry more points through it.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn radii_over_twists_avx512(b: &BendPart, twists: &TwistParts, first: usize, r: f64, out: &mut [f64]) {
    radii_over_twists(b, twists, first, r, out)
}

#[inline(always)]
fn radii_over_twists(b: &BendPart, twists: &TwistParts, first: usize, r: f64, out: &mut [f64]) {
    let n = out.len();
    let (sg, cg) = (&twists.sg[first..first + n], &twists.cg[first..first + n]);
    for ((o, &sg), &cg) in out.iter_mut().zip(sg).zip(cg) {
        *o = encapsulating_radius_of(b, &TwistPart { sg, cg }, r);
    }
}

/// [`encapsulating_radius_of`] at one twist and the bends `first..first + out.len()` of
/// `bends`, into `out`.
pub fn encapsulating_radii_over_bends(bends: &[BendPart], first: usize, t: &TwistPart, r: f64, out: &mut [f64]) {
    for (o, b) in out.iter_mut().zip(&bends[first..]) {
        *o = encapsulating_radius_of(b, t, r);
    }
}

/// Axial length of one full turn of the spiral.
pub fn pitch(s: &Screw) -> f64 {
    if s.omega < 1e-12 {
        f64::INFINITY
    } else {
        TAU * s.advance / s.omega
    }
}

/// Eq 5.26: angle between the tail tangent Σ_{0,s,x} and the axis.
pub fn travel_angle(s: &Screw) -> f64 {
    s.axis[0].clamp(-1.0, 1.0).acos()
}

/// Eq 5.27: speed along the pipe, v = 2πr/T·cos θ. Positive toward the head, which is
/// the direction of the phase-lag drive (Fig 5.19); the lead drive reverses it (Fig 5.20).
pub fn pipe_speed(s: &Screw, r: f64, period: f64, phase: Phase) -> f64 {
    phase.sign() * TAU * r / period * travel_angle(s).cos()
}

/// Signed twist: right-handed spirals turn linked chambers counterclockwise (+γ).
pub fn signed_twist(s: &Spiral) -> f64 {
    match s.handedness {
        Handedness::Right => s.twist,
        Handedness::Left => -s.twist,
    }
}

/// The global frame g of eq 5.19-5.22, computed as printed.
#[derive(Clone, Debug)]
pub struct GlobalFrame {
    pub g_x: Vector3<f64>,
    pub g_y: Vector3<f64>,
    pub g_z: Vector3<f64>,
    /// Origin O_g in the base frame Σ_{0,s}.
    pub origin: Vector3<f64>,
    /// H^g_{0,s}: base-frame points to frame g.
    pub from_base: Matrix4<f64>,
}

/// The whole-robot shape of one bend angle.
#[derive(Clone, Debug)]
pub struct Shape {
    pub kappa: f64,
    /// Σ_{i,s} for i = 0..n (the start frame of section i+1; the last is the head end).
    pub frames: Vec<Matrix4<f64>>,
    /// Start tangents T_i of eq 5.12.
    pub tangents: Vec<Vector3<f64>>,
    pub frame: GlobalFrame,
}

/// Eq 5.13: the start frames of sections 1..=count (and the end frame after them).
pub fn chain(theta: f64, gamma: f64, l: f64, count: usize) -> Vec<Matrix4<f64>> {
    let kappa = theta / l;
    let step = arc_xy(kappa, l) * homogeneous(&rot_x(gamma), &Vector3::zeros());
    let mut frames = Vec::with_capacity(count + 1);
    let mut f = Matrix4::identity();
    frames.push(f);
    for _ in 0..count {
        f *= step;
        frames.push(f);
    }
    frames
}

/// Eq 5.11: a point at arc length s of section i (1-based) in the base frame.
pub fn point(frames: &[Matrix4<f64>], kappa: f64, i: usize, s: f64) -> Vector3<f64> {
    translation(&(frames[i - 1] * arc_xy(kappa, s)))
}

/// Eq 5.18 with its special cases, then eq 5.19-5.22.
pub fn global_frame(theta: f64, gamma: f64, l: f64) -> (Vec<Vector3<f64>>, GlobalFrame) {
    // Three start frames are needed for eq 5.18 and the circle; a robot with fewer
    // sections has the same axis, so the construction uses virtual sections.
    let frames = chain(theta, gamma, l, 3);
    let tangents: Vec<Vector3<f64>> = frames.iter().map(|f| rotation(f) * Vector3::x()).collect();
    let (t1, t2, t3) = (tangents[0], tangents[1], tangents[2]);
    let cross = (t3 - t2).cross(&(t2 - t1));
    // Relative test: the chords shrink with the bend, and so does their cross product.
    let scale = (t3 - t2).norm() * (t2 - t1).norm();
    let mut g_x = if cross.norm() > 1e-9 * scale {
        cross.normalize()
    } else if (t3 - t1).norm() < 1e-9 && (t1 + t2).norm() > 1e-9 {
        // The special case T3 = T1 printed after eq 5.18.
        (t1 + t2).normalize()
    } else {
        // All tangents equal: a straight robot.
        t1
    };
    // Orient g_x from tail to head (eq 5.18 fixes it only up to sign).
    let head = translation(&frames[3]);
    if g_x.dot(&head) < 0.0 {
        g_x = -g_x;
    }
    // Eq 5.19: rotate Σ_{0,s} about β = g_x × Σ_{0,s,x} by α so that its x axis meets g_x.
    let ex = Vector3::x();
    let alpha = g_x.dot(&ex).clamp(-1.0, 1.0).acos();
    let beta = g_x.cross(&ex);
    let r_inte = if beta.norm() > 1e-12 {
        UnitQuaternion::from_axis_angle(&Unit::new_normalize(beta), alpha).to_rotation_matrix().into_inner()
    } else if g_x.x > 0.0 {
        Matrix3::identity()
    } else {
        super::pcc::rot_z(PI)
    };
    // Eq 5.20: section starts P1..P3 in Σ_inte, on its YOZ plane.
    let p: Vec<Vector3<f64>> = frames[..3].iter().map(|f| r_inte * translation(f)).collect();
    let o_inte =
        circle_centre_yz(&p).unwrap_or_else(|| Vector3::new(0.0, 0.5 * (p[0].y + p[1].y), 0.5 * (p[0].z + p[1].z)));
    // g_y points from O_g to the origin of Σ_{0,s}.
    let g_y_inte = if o_inte.norm() > 1e-12 { -o_inte / o_inte.norm() } else { Vector3::y() };
    let g_x_inte = Vector3::x();
    let g_z_inte = g_x_inte.cross(&g_y_inte);
    let back = r_inte.transpose();
    let (g_y, g_z, origin) = (back * g_y_inte, back * g_z_inte, back * o_inte);
    let g = Matrix3::from_columns(&[g_x, g_y, g_z]);
    let from_base = homogeneous(&g.transpose(), &(-(g.transpose() * origin)));
    (tangents, GlobalFrame { g_x, g_y, g_z, origin, from_base })
}

/// Centre of the circle through three points, on the y-z plane (x is ignored).
fn circle_centre_yz(p: &[Vector3<f64>]) -> Option<Vector3<f64>> {
    let (ax, ay) = (p[0].y, p[0].z);
    let (bx, by) = (p[1].y, p[1].z);
    let (cx, cy) = (p[2].y, p[2].z);
    let d = 2.0 * (ax * (by - cy) + bx * (cy - ay) + cx * (ay - by));
    let scale = (bx - ax).hypot(by - ay).max((cx - ax).hypot(cy - ay)).max(1e-300);
    if d.abs() < 1e-9 * scale * scale {
        return None;
    }
    let (a2, b2, c2) = (ax * ax + ay * ay, bx * bx + by * by, cx * cx + cy * cy);
    let ux = (a2 * (by - cy) + b2 * (cy - ay) + c2 * (ay - by)) / d;
    let uy = (a2 * (cx - bx) + b2 * (ax - cx) + c2 * (bx - ax)) / d;
    Some(Vector3::new(0.0, ux, uy))
}

/// The encapsulating radius both ways, with where the maximum is.
#[derive(Clone, Copy, Debug)]
pub struct Encapsulation {
    /// Eq 5.24: max over all arcs of ||g_x × X^g(s)|| + r.
    pub max_over_arcs: f64,
    /// Arc length of the maximum as a fraction of l, for the section that attains it.
    pub argmax_fraction: f64,
    /// Eq 5.25: at the section midpoint.
    pub at_midpoint: f64,
}

/// Eq 5.24 by dense sampling refined with golden-section search, and eq 5.25. In
/// frame g the axis is e_x, so ||g_x × X^g|| is the y-z norm of X^g.
pub fn encapsulation(shape: &Shape, sections: usize, l: f64, r: f64) -> Encapsulation {
    let dist = |i: usize, s: f64| -> f64 {
        let x = point(&shape.frames, shape.kappa, i, s);
        let xg = shape.frame.from_base.transform_point(&x.into());
        xg.y.hypot(xg.z)
    };
    const SAMPLES: usize = 64;
    let h = l / SAMPLES as f64;
    let (mut best, mut best_s) = (f64::NEG_INFINITY, 0.0);
    for i in 1..=sections {
        let (mut sb, mut db) = (0.0, f64::NEG_INFINITY);
        for k in 0..=SAMPLES {
            let s = h * k as f64;
            let d = dist(i, s);
            if d > db {
                db = d;
                sb = s;
            }
        }
        // Golden-section refinement inside the neighbouring samples.
        let (mut a, mut b) = ((sb - h).max(0.0), (sb + h).min(l));
        let g = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..80 {
            let c = b - g * (b - a);
            let e = a + g * (b - a);
            if dist(i, c) > dist(i, e) {
                b = e;
            } else {
                a = c;
            }
        }
        for s in [0.5 * (a + b), sb] {
            let d = dist(i, s);
            if d > best {
                best = d;
                best_s = s;
            }
        }
    }
    Encapsulation { max_over_arcs: best + r, argmax_fraction: best_s / l, at_midpoint: dist(1, l / 2.0) + r }
}

/// Builds the shape of eq 5.8-5.22 for bend θ and signed twist γ.
pub fn shape(theta: f64, gamma: f64, l: f64, sections: usize) -> Shape {
    let (_, frame) = global_frame(theta, gamma, l);
    let frames = chain(theta, gamma, l, sections);
    let tangents = frames.iter().map(|f| rotation(f) * Vector3::x()).collect();
    Shape { kappa: theta / l, frames, tangents, frame }
}

/// Spreads of the P5.1-P5.3 invariants over the sections: (mean, max − min) each.
pub fn properties(shape: &Shape, sections: usize) -> [(f64, f64); 3] {
    let g = shape.frame.g_x;
    let spread = |v: Vec<f64>| {
        let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        (v.iter().sum::<f64>() / v.len().max(1) as f64, hi - lo)
    };
    let z: Vec<f64> = (0..sections).map(|i| (rotation(&shape.frames[i]) * Vector3::z()).dot(&g)).collect();
    let t: Vec<f64> = (0..sections).map(|i| shape.tangents[i].dot(&g)).collect();
    let tt: Vec<f64> =
        (0..sections.saturating_sub(1).max(1)).map(|i| shape.tangents[i].dot(&shape.tangents[i + 1])).collect();
    [spread(z), spread(t), spread(tt)]
}

/// Whether and how the robot fits the design's pipe.
#[derive(Clone, Copy, Debug)]
pub struct PipeFit {
    pub diameter: f64,
    /// The straight body (diameter 2r) passes the pipe.
    pub fits: bool,
    /// The spiral reaches the wall (R ≥ D/2), so the contacts can push.
    pub touches: bool,
    /// R − D/2: how far the spiral is pressed against the wall (negative: a gap).
    pub interference: f64,
}

/// All spiral predictions of a design.
#[derive(Clone, Debug)]
pub struct SpiralModel {
    pub sections: usize,
    pub section_length: f64,
    pub radius: f64,
    pub bend: f64,
    pub twist: f64,
    pub statics: Option<SectionStatics>,
    pub shape: Shape,
    pub screw: Screw,
    pub encapsulation: Encapsulation,
    /// R from the closed-form screw axis, for comparison with the printed construction.
    pub radius_closed_form: f64,
    pub properties: [(f64, f64); 3],
    pub travel_angle: f64,
    pub pipe_speed: f64,
    pub pipe: Option<PipeFit>,
    /// How the robot moves in its pipe (eq 5.26-5.27).
    pub in_pipe: InPipe,
    /// Axial length of one turn of the spiral, m (infinite when it does not turn).
    pub pitch: f64,
    /// The section midpoints (where the encapsulating radius peaks, eq 5.25) in the
    /// global frame of eq 5.19-5.22, m.
    pub contact_points: Vec<Vector3<f64>>,
    /// The centre line of every section at [`CENTERLINE_SAMPLES`] + 1 points, in the
    /// global frame, m.
    pub centerline: Vec<Vec<Vector3<f64>>>,
    /// R against bend angle at the design's twist, for the plot (bend, R).
    pub r_vs_bend: Vec<(f64, f64)>,
}

/// In-pipe kinematics (eq 5.26-5.27): the contact points move at 2πr/T along the tail
/// tangent Σ_{0,s,x}; the component along the axis g_x is the pipe speed
/// v = 2πr/T·cos θ, and the component across it turns the robot about the axis (the
/// text under eq 5.26). We take that turn as a rigid rotation at the contact radius R
/// (eq 5.25's encapsulating radius, or D/2 in a pipe it is pressed into), so
/// Ω = 2πr/T·sin θ / R, with the sense of the tail's motion about the axis. Both
/// reverse with the phase (Fig 5.19-5.20).
#[derive(Clone, Copy, Debug)]
pub struct InPipe {
    /// Along the pipe axis, m/s (the pipe speed of eq 5.27).
    pub speed: f64,
    /// About the axis, rad/s.
    pub roll_rate: f64,
    pub contact_radius: f64,
    /// False when a pipe is given and the spiral does not reach its wall (E0024).
    pub contact: bool,
}

fn in_pipe(d: &Design, s: &Spiral, screw: &Screw, enc: &Encapsulation, pipe: Option<&PipeFit>) -> InPipe {
    let (sign, period) = (d.waveform.phase.sign(), d.waveform.period);
    let travel = travel_angle(screw);
    let speed = pipe_speed(screw, s.radius, period, d.waveform.phase);
    let u = TAU * s.radius / period;
    let (a, p) = (screw.axis, screw.point);
    // Tail origin relative to the axis (p is the axis point nearest the tail origin).
    let rho = [-p[0], -p[1], -p[2]];
    // Σ_x = e_x; its part across the axis, and that part's sense about the axis.
    let perp = [1.0 - a[0] * a[0], -a[0] * a[1], -a[0] * a[2]];
    let cross =
        [rho[1] * perp[2] - rho[2] * perp[1], rho[2] * perp[0] - rho[0] * perp[2], rho[0] * perp[1] - rho[1] * perp[0]];
    let sense = (cross[0] * a[0] + cross[1] * a[1] + cross[2] * a[2]).signum();
    let encl = enc.max_over_arcs;
    let (contact_radius, contact) = match pipe {
        Some(pf) => (encl.min(0.5 * pf.diameter), pf.touches),
        None => (encl, true),
    };
    InPipe {
        speed,
        roll_rate: sign * sense * u * travel.sin() / contact_radius.max(f64::MIN_POSITIVE),
        contact_radius,
        contact,
    }
}

/// Intervals per section of [`SpiralModel::centerline`].
pub const CENTERLINE_SAMPLES: usize = 24;

/// A point at arc length `s` of section `i` (1-based) in the global frame.
fn global_point(shape: &Shape, i: usize, s: f64) -> Vector3<f64> {
    shape.frame.from_base.transform_point(&point(&shape.frames, shape.kappa, i, s).into()).coords
}

/// EI from the design: the calibrated value, or E·πr⁴/4 of the body when only the
/// material is known (a rough first estimate for a solid section).
pub fn flexural_rigidity(d: &Design, s: &Spiral) -> Option<f64> {
    s.ei.or_else(|| d.material.youngs_modulus.map(|e| e * PI * s.radius.powi(4) / 4.0))
}

/// How the design's spiral sits in its pipe (`environment.pipe_diameter`), with the
/// encapsulating radius of eq 5.25 in closed form.
pub fn pipe_fit(d: &Design, s: &Spiral) -> Option<PipeFit> {
    let dia = d.environment.pipe_diameter?;
    let r_enc = encapsulating_radius(d.waveform.bend.unwrap_or(0.0), signed_twist(s), s.section_length, s.radius);
    Some(PipeFit {
        diameter: dia,
        fits: 2.0 * s.radius < dia,
        touches: r_enc >= dia / 2.0,
        interference: r_enc - dia / 2.0,
    })
}

pub fn build(d: &Design, s: &Spiral) -> SpiralModel {
    let bend = d.waveform.bend.unwrap_or(0.0);
    let gamma = signed_twist(s);
    let l = s.section_length;
    let statics = flexural_rigidity(d, s).map(|ei| SectionStatics {
        r1: s.chamber_inner_radius,
        r2: s.chamber_outer_radius,
        span: s.chamber_span,
        length: l,
        ei,
    });
    let shape = shape(bend, gamma, l, s.sections);
    let scr = screw(bend, gamma, l);
    let encapsulation = encapsulation(&shape, s.sections, l, s.radius);
    let properties = properties(&shape, s.sections);
    let pipe = pipe_fit(d, s);
    let motion = in_pipe(d, s, &scr, &encapsulation, pipe.as_ref());
    let contact_points = (1..=s.sections).map(|i| global_point(&shape, i, l / 2.0)).collect();
    let centerline = (1..=s.sections)
        .map(|i| {
            (0..=CENTERLINE_SAMPLES)
                .map(|k| global_point(&shape, i, l * k as f64 / CENTERLINE_SAMPLES as f64))
                .collect()
        })
        .collect();
    let r_vs_bend = (0..=36)
        .map(|k| {
            let b = (k as f64 * 5.0).to_radians();
            (b, encapsulating_radius(b, gamma, l, s.radius))
        })
        .collect();
    SpiralModel {
        sections: s.sections,
        section_length: l,
        radius: s.radius,
        bend,
        twist: gamma,
        statics,
        radius_closed_form: encapsulating_radius(bend, gamma, l, s.radius),
        shape,
        screw: scr,
        encapsulation,
        properties,
        travel_angle: travel_angle(&scr),
        pipe_speed: motion.speed,
        pipe,
        in_pipe: motion,
        pitch: pitch(&scr),
        contact_points,
        centerline,
        r_vs_bend,
    }
}
