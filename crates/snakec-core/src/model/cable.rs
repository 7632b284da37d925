//! Statics of one cable-driven arm section (chapter 6, eq 6.1-6.21), and the geometric
//! baseline (eq 6.28).
//!
//! For a bend φ_b (κ_c = φ_b/L) in a bending plane at γ, each cable i sits at
//! β_i = 2π(i−1)/n − γ (eq 6.14) and d_i = d·cos β_i (eq 6.15) from the neutral plane.
//! A taut cable's arc meets the endcaps at the same points as the baseline arc of
//! radius R_d = 1/κ_c − d_i, so with u = α − θ_0 (α = φ_b/2) the half-chord is
//! Δy = R_d sin α = R_g sin u (eq 6.10), and the cable's tension follows from how far
//! it sinks into the body (eq 6.11): T = K_c·R_g·Δh, Δh = R_d(1 − cos α) − Δy·tan(u/2).
//!
//! The moment balances of eq 6.21 are linear in F_i = T_i·cos θ_0,i:
//! Σ F_i d cos β_i = K_b κ_c and Σ F_i d sin β_i = 0. We load the two cables whose
//! angles bracket the bending direction (one when it points at a cable); the others
//! stay taut at zero tension, at their baseline length ("no slack"). Each loaded cable
//! then needs the root of T(u)·cos(α − u) = F_i on u ∈ (0, α], which is bracketed:
//! the left side is 0 at u = α and grows without bound as u → 0. Newton's method runs
//! inside the bracket and falls back to bisection; a root that is not found is an
//! error, never a NaN.
//!
//! Cable length is l_i = R_g(φ_b − 2θ_0) = 2u·R_g (the form of eq 6.21; the last line of
//! eq 6.13 has a sign slip).

use std::f64::consts::TAU;

/// One section's parameters.
#[derive(Clone, Copy, Debug)]
pub struct SectionParams {
    /// Backbone length L.
    pub length: f64,
    /// Cable offset d.
    pub offset: f64,
    pub cables: usize,
    /// Bending stiffness K_b (eq 6.12).
    pub k_b: f64,
    /// Immersion coefficient K_c (eq 6.11).
    pub k_c: f64,
}

/// The state of one cable.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CableState {
    pub tension: f64,
    /// Incident angle θ_0.
    pub incident: f64,
    /// Cable curvature κ_g.
    pub curvature: f64,
    pub length: f64,
    /// Sinking depth Δh at the middle.
    pub sink: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub enum StaticsError {
    /// κ_c·d_i ≥ 1: the cable would lie at or beyond the centre of curvature.
    TooCurved { bend: f64 },
    /// A bend beyond half a turn, where the cable arcs of eq 6.10 no longer exist.
    TooLarge { bend: f64 },
    /// The lateral balance cannot be met with these cables (one or two cables).
    Unbalanced { direction: f64 },
    /// The root finder did not converge (reported, never turned into a NaN).
    NoConvergence { cable: usize, residual: f64 },
}

impl std::fmt::Display for StaticsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StaticsError::TooCurved { bend } => {
                write!(
                    f,
                    "a bend of {:.1} deg puts a cable at or past the centre of curvature (κ·d ≥ 1)",
                    bend.to_degrees()
                )
            }
            StaticsError::TooLarge { bend } => {
                write!(f, "a bend of {:.1} deg is beyond the half turn the statics cover", bend.to_degrees())
            }
            StaticsError::Unbalanced { direction } => write!(
                f,
                "no cable tensions bend the section toward {:.1} deg without a sideways moment",
                direction.to_degrees()
            ),
            StaticsError::NoConvergence { cable, residual } => {
                write!(f, "the statics of cable {} did not converge (residual {residual:.3e})", cable + 1)
            }
        }
    }
}

/// The arm's cable layout, the one definition every model uses (statics, the firmware's
/// step tables, the MJCF tendons): cable i (0-based) of every section sits at
/// α_i = 2π·i/n around the backbone, measured counterclockwise from the x axis of the
/// section's base frame, which points at cable 1 (§6.2.2, the text above eq 6.14). The
/// section frames of eq 6.22 do not twist, so α is the same angle in the arm's base
/// frame. A cable runs in its guide only through its own section; through the sections
/// nearer the base it runs inside the backbone tubing, whose length is constant, so a
/// cable's length changes only with its own section's bend (Fig 6.1E, the decoupling of
/// §6.2.1).
pub fn layout_angle(i: usize, n: usize) -> f64 {
    TAU * i as f64 / n as f64
}

/// Angle β_i of cable i (0-based) from the bending direction, eq 6.14.
pub fn cable_angle(i: usize, n: usize, direction: f64) -> f64 {
    layout_angle(i, n) - direction
}

/// Eq 6.28: baseline length of a cable at offset d_i for a bend φ_b of a section of
/// backbone length L: l = (1/κ_c − d_i)·φ_b = L − d_i·φ_b.
pub fn baseline_length(length: f64, d_i: f64, bend: f64) -> f64 {
    length - d_i * bend
}

/// The sunk cable for a given F = T·cos θ_0 at offset d_i (eq 6.10-6.11, 6.16).
///
/// The unknown is θ_0 ∈ [0, α). With u = α − θ_0, the sinking depth
/// Δh = R_d(1 − cos α) − Δy·tan(u/2) is rewritten without cancellation as
/// Δh = Δy·sin(θ_0/2)/(cos(α/2)·cos(u/2)), so that stiff bodies (large K_c, tiny θ_0)
/// keep full precision.
pub fn sunk_cable(
    p: &SectionParams,
    d_i: f64,
    bend: f64,
    force: f64,
    cable: usize,
) -> Result<CableState, StaticsError> {
    let kappa = bend / p.length;
    let alpha = 0.5 * bend;
    if bend.abs() < 1e-12 || force <= 0.0 {
        let kg = if bend.abs() < 1e-12 { 0.0 } else { kappa / (1.0 - kappa * d_i) };
        return Ok(CableState {
            tension: 0.0,
            incident: 0.0,
            curvature: kg,
            length: baseline_length(p.length, d_i, bend),
            sink: 0.0,
        });
    }
    let r_d = 1.0 / kappa - d_i;
    let dy = r_d * alpha.sin();
    let inv_ca2 = 1.0 / (0.5 * alpha).cos();
    // f(t) = K_c R_g Δh cos t − F: −F at t = 0, rising without bound as t → α.
    let f = |t: f64| -> (f64, f64) {
        let u = alpha - t;
        let (su, cu) = u.sin_cos();
        let rg = dy / su;
        let drg = dy * cu / (su * su);
        let (st2, ct2) = (0.5 * t).sin_cos();
        let (su2, cu2) = (0.5 * u).sin_cos();
        let dh = dy * inv_ca2 * st2 / cu2;
        let ddh = 0.5 * dy * inv_ca2 / cu2 * (ct2 - st2 * su2 / cu2);
        let (sn, cs) = t.sin_cos();
        (p.k_c * rg * dh * cs - force, p.k_c * (drg * dh * cs + rg * ddh * cs - rg * dh * sn))
    };
    let (mut lo, mut hi) = (0.0f64, alpha);
    let mut t = 0.0;
    let mut residual = force;
    for _ in 0..300 {
        let (val, der) = f(t);
        residual = val.abs();
        if residual <= 1e-12 * force {
            break;
        }
        if val < 0.0 {
            lo = t;
        } else {
            hi = t;
        }
        if hi - lo <= 4.0 * f64::EPSILON * hi {
            break;
        }
        let newton = t - val / der;
        t = if der.is_finite() && der > 0.0 && newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
    }
    // NaN-safe: a NaN residual fails the comparison and is an error.
    let converged = residual <= 1e-7 * force && t.is_finite();
    if !converged {
        return Err(StaticsError::NoConvergence { cable, residual });
    }
    let u = alpha - t;
    let rg = dy / u.sin();
    let dh = dy * inv_ca2 * (0.5 * t).sin() / (0.5 * u).cos();
    Ok(CableState { tension: p.k_c * rg * dh, incident: t, curvature: 1.0 / rg, length: 2.0 * u * rg, sink: dh })
}

/// Eq 6.14-6.21: every cable of a section bent by φ_b toward γ.
pub fn section_statics(p: &SectionParams, bend: f64, direction: f64) -> Result<Vec<CableState>, StaticsError> {
    let n = p.cables;
    let (bend, direction) = if bend < 0.0 { (-bend, direction + std::f64::consts::PI) } else { (bend, direction) };
    let kappa = bend / p.length;
    if kappa * p.offset >= 1.0 {
        return Err(StaticsError::TooCurved { bend });
    }
    if bend > std::f64::consts::PI {
        return Err(StaticsError::TooLarge { bend });
    }
    let mut forces = vec![0.0; n];
    if bend > 1e-12 {
        let need = p.k_b * kappa / p.offset;
        // The cable at or just below the bending direction, and the next one.
        let step = TAU / n as f64;
        let g = direction.rem_euclid(TAU);
        let a = ((g / step).floor() as usize).min(n - 1);
        let b = (a + 1) % n;
        let beta_a = cable_angle(a, n, direction);
        let beta_b = cable_angle(b, n, direction);
        let on_cable = beta_a.sin().abs() < 1e-12;
        if on_cable {
            forces[a] = need / beta_a.cos();
        } else {
            // Solve [cos βa cos βb; sin βa sin βb]·[Fa Fb] = [need 0].
            let det = beta_a.cos() * beta_b.sin() - beta_b.cos() * beta_a.sin();
            if n < 3 || det.abs() < 1e-12 {
                return Err(StaticsError::Unbalanced { direction });
            }
            forces[a] = need * beta_b.sin() / det;
            forces[b] = -need * beta_a.sin() / det;
        }
        if forces.iter().any(|&f| f < 0.0) {
            return Err(StaticsError::Unbalanced { direction });
        }
    }
    (0..n).map(|i| sunk_cable(p, p.offset * cable_angle(i, n, direction).cos(), bend, forces[i], i)).collect()
}

/// Eq 6.28 for every cable of a section.
pub fn section_baseline(p: &SectionParams, bend: f64, direction: f64) -> Vec<f64> {
    (0..p.cables)
        .map(|i| baseline_length(p.length, p.offset * cable_angle(i, p.cables, direction).cos(), bend))
        .collect()
}

/// Contraction L − l_i of every cable of a section under the immersed-cable statics,
/// for a bend vector v = φ_b·(cos γ, sin γ).
pub fn section_contractions(p: &SectionParams, v: [f64; 2]) -> Result<Vec<f64>, StaticsError> {
    let bend = v[0].hypot(v[1]);
    let direction = if bend > 0.0 { v[1].atan2(v[0]) } else { 0.0 };
    Ok(section_statics(p, bend, direction)?.iter().map(|c| p.length - c.length).collect())
}

/// The inverse of the statics: the bend vector φ_b·(cos γ, sin γ) of a section whose
/// cable contractions ([`section_contractions`]) are closest, in least squares, to
/// `wanted`, and the rms misfit. Exact when the contractions are a pose's own; a
/// command no pose meets (a cable pulled against its neighbours) gets the nearest.
///
/// Levenberg–Marquardt on the two components with a central-difference Jacobian,
/// from `guess` or, without one, from eq 6.28 inverted: the baseline contractions
/// d·φ_b·cos(θ_i − γ) are a first harmonic in the layout angle θ_i, so
/// v = 2/(n·d)·Σ c_i·(cos θ_i, sin θ_i) for n ≥ 3. Bends stay below `max_bend`.
pub fn section_pose(
    p: &SectionParams,
    wanted: &[f64],
    guess: Option<[f64; 2]>,
    max_bend: f64,
) -> Result<([f64; 2], f64), StaticsError> {
    let n = p.cables;
    let cap = |v: [f64; 2]| {
        let b = v[0].hypot(v[1]);
        if b > max_bend {
            [v[0] * max_bend / b, v[1] * max_bend / b]
        } else {
            v
        }
    };
    let mut v = cap(guess.unwrap_or_else(|| {
        let k = 2.0 / (n as f64 * p.offset);
        (0..n).fold([0.0, 0.0], |a, i| {
            let (s, c) = layout_angle(i, n).sin_cos();
            [a[0] + k * wanted[i] * c, a[1] + k * wanted[i] * s]
        })
    }));
    let cost = |v: [f64; 2]| -> Result<(Vec<f64>, f64), StaticsError> {
        let r: Vec<f64> = section_contractions(p, v)?.iter().zip(wanted).map(|(m, w)| m - w).collect();
        let c = r.iter().map(|x| x * x).sum();
        Ok((r, c))
    };
    let (mut r, mut c) = cost(v)?;
    let mut lambda = 1e-3;
    let h = 1e-7;
    for _ in 0..50 {
        if c.sqrt() <= 1e-12 * p.length {
            break;
        }
        // J = ∂r/∂v by central differences.
        let mut jac = vec![[0.0; 2]; n];
        for k in 0..2 {
            let (mut a, mut b) = (v, v);
            a[k] += h;
            b[k] -= h;
            let (ra, rb) = (section_contractions(p, a)?, section_contractions(p, b)?);
            for i in 0..n {
                jac[i][k] = (ra[i] - rb[i]) / (2.0 * h);
            }
        }
        let (mut a11, mut a12, mut a22, mut g1, mut g2) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for i in 0..n {
            a11 += jac[i][0] * jac[i][0];
            a12 += jac[i][0] * jac[i][1];
            a22 += jac[i][1] * jac[i][1];
            g1 += jac[i][0] * r[i];
            g2 += jac[i][1] * r[i];
        }
        let mut improved = false;
        for _ in 0..20 {
            let (b11, b22) = (a11 * (1.0 + lambda) + 1e-30, a22 * (1.0 + lambda) + 1e-30);
            let det = b11 * b22 - a12 * a12;
            let step = [(b22 * g1 - a12 * g2) / det, (b11 * g2 - a12 * g1) / det];
            let trial = cap([v[0] - step[0], v[1] - step[1]]);
            if let Ok((rt, ct)) = cost(trial) {
                if ct < c {
                    (v, r, c) = (trial, rt, ct);
                    lambda = (lambda * 0.3).max(1e-12);
                    improved = true;
                    break;
                }
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    Ok((v, (c / n as f64).sqrt()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(k_c: f64) -> SectionParams {
        SectionParams { length: 0.1, offset: 0.01, cables: 3, k_b: 8e-4, k_c }
    }

    #[test]
    fn section_pose_inverts_the_statics() {
        // Poses all round the section, near and between cables, soft and stiff bodies.
        for (k_c, cables) in [(5e4, 3), (5e5, 4), (2e4, 6)] {
            let p = SectionParams { cables, ..params(k_c) };
            for &bend in &[0.05, 0.4, 1.0, 1.9] {
                for k in 0..12 {
                    let g = TAU * k as f64 / 12.0 + 0.013;
                    let v = [bend * g.cos(), bend * g.sin()];
                    let c = section_contractions(&p, v).unwrap();
                    let (got, misfit) = section_pose(&p, &c, None, 2.5).unwrap();
                    assert!(misfit < 1e-10, "{k_c} {cables} {bend} {g}: misfit {misfit}");
                    assert!((got[0] - v[0]).abs() < 1e-7 && (got[1] - v[1]).abs() < 1e-7, "{v:?} -> {got:?}");
                }
            }
        }
    }

    #[test]
    fn contractions_are_the_baseline_plus_the_sink() {
        // The unloaded cables sit at eq 6.28; the loaded ones are shorter (they sink in).
        let p = params(5e4);
        let (bend, g): (f64, f64) = (0.8, 0.3);
        let c = section_contractions(&p, [bend * g.cos(), bend * g.sin()]).unwrap();
        let base = section_baseline(&p, bend, g);
        let st = section_statics(&p, bend, g).unwrap();
        for i in 0..3 {
            let b = p.length - base[i];
            if st[i].tension > 0.0 {
                assert!(c[i] > b, "{i}: {} <= {b}", c[i]);
            } else {
                assert!((c[i] - b).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn one_cable_balances_eq_6_13() {
        let p = params(5e4);
        let bend = 1.0f64;
        let s = section_statics(&p, bend, 0.0).unwrap();
        let c = s[0];
        // K_b κ_c = T d cos θ_0 (first line of eq 6.13).
        assert!((p.k_b * bend / p.length - c.tension * p.offset * c.incident.cos()).abs() < 1e-9);
        // θ_0 = α − asin((1 − κ_c d)(κ_g/κ_c) sin α) (second line).
        let k = bend / p.length;
        let th = 0.5 * bend - ((1.0 - k * p.offset) * (c.curvature / k) * (0.5 * bend).sin()).asin();
        assert!((th - c.incident).abs() < 1e-9);
        // T = K_c/κ_g·{(1/κ_c − d)(1 − cos α) − (1 − cos(α − θ_0))/κ_g} (third line).
        let a = 0.5 * bend;
        let t = p.k_c / c.curvature
            * ((1.0 / k - p.offset) * (1.0 - a.cos()) - (1.0 - (a - c.incident).cos()) / c.curvature);
        assert!((t - c.tension).abs() < 1e-9 * t);
        // The unloaded cables keep their baseline length.
        assert!((s[1].length - baseline_length(p.length, p.offset * (TAU / 3.0).cos(), bend)).abs() < 1e-15);
    }

    #[test]
    fn two_cables_have_no_sideways_moment() {
        let p = params(5e4);
        let (bend, dir) = (0.8, 0.7);
        let s = section_statics(&p, bend, dir).unwrap();
        let (mut m, mut lat) = (0.0, 0.0);
        for (i, c) in s.iter().enumerate() {
            let b = cable_angle(i, 3, dir);
            m += c.tension * p.offset * c.incident.cos() * b.cos();
            lat += c.tension * p.offset * c.incident.cos() * b.sin();
        }
        assert!((m - p.k_b * bend / p.length).abs() < 1e-10);
        assert!(lat.abs() < 1e-10);
    }

    #[test]
    fn too_curved_is_an_error_not_a_nan() {
        let p = params(5e4);
        assert!(matches!(section_statics(&p, 11.0, 0.0), Err(StaticsError::TooCurved { .. })));
    }
}
