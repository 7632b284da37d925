//! Snakeskin friction (chapter 3).
//!
//! - scale friction μ_θ(θ) is the design's measured table per substrate, read with
//!   linear interpolation and the mirror symmetry μ(θ) = μ(360° − θ) of §3.2.1;
//! - a canvas substrate measured in its smooth and rough directions is averaged first
//!   (eq 3.12) when the design has tables `<substrate>-smooth` and `<substrate>-rough`;
//! - the skin is two mirrored rows whose scales point at ψ and −ψ from the skin's
//!   forward direction, with orientation difference 2ψ = 180°, 0°, 90° for RA, CA, OA
//!   measured from the backward direction: ψ = 90° (RA, scales point sideways),
//!   180° (CA, both point back), 135° (OA). Then μ^s_θ = (μ(θ − ψ) + μ(θ + ψ))/2
//!   (eq 3.11). This places the largest μ^s at 90° for RA and at 180° for CA, and
//!   makes OA nearly isotropic, as §3.2.3 reports for Fig 3.9;
//! - anisotropies: scale FA_⊥ = μ_0/μ_90 and FA_∥ = μ_0/μ_180 (eq 3.3); skin
//!   FA^s_⊥ = μ^s_90/μ^s_0 for RA and OA (eq 3.13, misprinted μ90/μ90) and, our reading
//!   of eq 3.14, FA^s_⊥ = μ^s_180/μ^s_90 for CA: the printed μ^s_180/μ^s_0 compares
//!   opposite directions, not orthogonal ones, while the text under eq 3.14 defines
//!   exactly μ^s_90 and μ^s_180 and calls the ratio orthotropic. The printed ratio is
//!   also reported, as `reversed`;
//! - effective coefficients for eq 4.7: μ_f = μ^s_0 (toward the head), μ_b = μ^s_180,
//!   μ_t = μ^s_90;
//! - direction of travel relative to the wave (§3.2.3): transverse-dominated friction
//!   (μ_t above the mean of μ_f and μ_b) drives the robot opposite to the wave, as in
//!   ordinary serpentine locomotion; longitudinal-dominated friction drives it with the
//!   wave; within ±10 % of isotropy it goes neither way efficiently.

use crate::design::{Arrangement, FrictionTable, Skin};
use std::f64::consts::PI;

/// The dead band around isotropy inside which no direction is predicted.
pub const ISOTROPY_BAND: f64 = 0.10;

/// A scale friction table, ready to evaluate.
#[derive(Clone, Debug)]
pub struct ScaleFriction {
    /// (θ in [0, π], μ), sorted by θ.
    points: Vec<(f64, f64)>,
}

impl ScaleFriction {
    /// From angles and coefficients; angles beyond 180° are folded by the mirror
    /// symmetry.
    pub fn new(theta: &[f64], mu: &[f64]) -> ScaleFriction {
        let mut points: Vec<(f64, f64)> = theta.iter().zip(mu).map(|(&t, &m)| (fold(t), m)).collect();
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        points.dedup_by(|a, b| (a.0 - b.0).abs() < 1e-12);
        ScaleFriction { points }
    }

    pub fn from_table(t: &FrictionTable) -> ScaleFriction {
        ScaleFriction::new(&t.theta, &t.mu)
    }

    /// Eq 3.12: the mean of two tables, sampled on the union of their angles.
    pub fn average(a: &ScaleFriction, b: &ScaleFriction) -> ScaleFriction {
        let mut th: Vec<f64> = a.points.iter().chain(&b.points).map(|p| p.0).collect();
        th.sort_by(f64::total_cmp);
        th.dedup_by(|x, y| (*x - *y).abs() < 1e-12);
        let mu: Vec<f64> = th.iter().map(|&t| 0.5 * (a.at(t) + b.at(t))).collect();
        ScaleFriction::new(&th, &mu)
    }

    /// μ_θ at any angle.
    pub fn at(&self, theta: f64) -> f64 {
        let t = fold(theta);
        let p = &self.points;
        if p.is_empty() {
            return 0.0;
        }
        if t <= p[0].0 {
            return p[0].1;
        }
        for w in p.windows(2) {
            if t <= w[1].0 {
                let f = (t - w[0].0) / (w[1].0 - w[0].0);
                return w[0].1 + f * (w[1].1 - w[0].1);
            }
        }
        p[p.len() - 1].1
    }
}

/// Folds an angle into [0, π] by periodicity and mirror symmetry.
fn fold(theta: f64) -> f64 {
    let t = theta.rem_euclid(2.0 * PI);
    if t > PI {
        2.0 * PI - t
    } else {
        t
    }
}

/// Row direction ψ of an arrangement (the second row is at −ψ).
pub fn row_angle(a: Arrangement) -> f64 {
    match a {
        Arrangement::Ra => PI / 2.0,
        Arrangement::Ca => PI,
        Arrangement::Oa => 3.0 * PI / 4.0,
    }
}

/// Eq 3.11: skin friction at direction θ from the skin's forward direction.
pub fn skin_mu(scale: &ScaleFriction, a: Arrangement, theta: f64) -> f64 {
    let psi = row_angle(a);
    0.5 * (scale.at(theta - psi) + scale.at(theta + psi))
}

/// Direction of travel relative to the traveling wave.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Travel {
    Opposite,
    With,
    Neither,
}

impl Travel {
    pub fn as_str(self) -> &'static str {
        match self {
            Travel::Opposite => "opposite-to-wave",
            Travel::With => "with-wave",
            Travel::Neither => "neither",
        }
    }
}

/// Predicts the direction of travel from the effective coefficients.
pub fn predict(mu_f: f64, mu_b: f64, mu_t: f64) -> Travel {
    let ratio = mu_t / (0.5 * (mu_f + mu_b));
    if ratio > 1.0 + ISOTROPY_BAND {
        Travel::Opposite
    } else if ratio < 1.0 - ISOTROPY_BAND {
        Travel::With
    } else {
        Travel::Neither
    }
}

/// Everything the skin model predicts.
#[derive(Clone, Debug)]
pub struct SkinModel {
    pub arrangement: Arrangement,
    pub substrate: String,
    pub placeholder: bool,
    /// True when eq 3.12 averaged a smooth and a rough table.
    pub averaged: bool,
    pub scale: ScaleFriction,
    /// Eq 3.3: (FA_⊥, FA_∥) of the scale.
    pub scale_fa: (f64, f64),
    /// Eq 3.13/3.14 (our reading) for the arrangement.
    pub skin_fa: f64,
    /// μ^s_180/μ^s_0, eq 3.14 as printed.
    pub reversed: f64,
    pub mu_f: f64,
    pub mu_b: f64,
    pub mu_t: f64,
    pub travel: Travel,
    /// μ^s_θ every 5°, for the polar plot and model.json.
    pub polar: Vec<(f64, f64)>,
}

/// Eq 3.13 (read as μ^s_90/μ^s_0) for RA and OA; eq 3.14 read as μ^s_180/μ^s_90 for CA.
pub fn skin_anisotropy(scale: &ScaleFriction, a: Arrangement) -> f64 {
    let m = |t: f64| skin_mu(scale, a, t.to_radians());
    match a {
        Arrangement::Ra | Arrangement::Oa => m(90.0) / m(0.0),
        Arrangement::Ca => m(180.0) / m(90.0),
    }
}

pub fn build(skin: &Skin) -> Option<SkinModel> {
    let find = |name: &str| skin.friction.iter().find(|(n, _)| n == name).map(|(_, t)| t);
    let smooth = find(&format!("{}-smooth", skin.substrate));
    let rough = find(&format!("{}-rough", skin.substrate));
    let (scale, averaged, placeholder) = match (smooth, rough) {
        (Some(s), Some(r)) => (
            ScaleFriction::average(&ScaleFriction::from_table(s), &ScaleFriction::from_table(r)),
            true,
            s.placeholder || r.placeholder,
        ),
        _ => {
            let t = skin.table()?;
            (ScaleFriction::from_table(t), false, t.placeholder)
        }
    };
    let a = skin.arrangement;
    let m = |deg: f64| skin_mu(&scale, a, deg.to_radians());
    let (mu_f, mu_b, mu_t) = (m(0.0), m(180.0), m(90.0));
    let scale_fa = (scale.at(0.0) / scale.at(PI / 2.0), scale.at(0.0) / scale.at(PI));
    Some(SkinModel {
        arrangement: a,
        substrate: skin.substrate.clone(),
        placeholder,
        averaged,
        scale_fa,
        skin_fa: skin_anisotropy(&scale, a),
        reversed: m(180.0) / m(0.0),
        mu_f,
        mu_b,
        mu_t,
        travel: predict(mu_f, mu_b, mu_t),
        polar: (0..72).map(|k| (k as f64 * 5.0).to_radians()).map(|t| (t, skin_mu(&scale, a, t))).collect(),
        scale,
    })
}

/// The ground friction every locomotion model uses (the serpentine simulator, its
/// model.json prediction, the MJCF/URDF floor): the skin's effective μ_f = μ^s_0,
/// μ_b = μ^s_180, μ_t = μ^s_90 when the design has a skin whose tables give a model,
/// else `[friction]`. One definition, so that every model moves on the same floor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundFriction {
    pub mu_f: f64,
    pub mu_b: f64,
    pub mu_t: f64,
    /// "skin" or "design" (the `[friction]` table).
    pub source: &'static str,
    /// True when the skin's μ table is marked as placeholder data.
    pub placeholder: bool,
}

pub fn ground(d: &crate::design::Design) -> GroundFriction {
    match d.skin.as_ref().and_then(build) {
        Some(s) => {
            GroundFriction { mu_f: s.mu_f, mu_b: s.mu_b, mu_t: s.mu_t, source: "skin", placeholder: s.placeholder }
        }
        None => GroundFriction {
            mu_f: d.friction.mu_f,
            mu_b: d.friction.mu_b,
            mu_t: d.friction.mu_t,
            source: "design",
            placeholder: false,
        },
    }
}
