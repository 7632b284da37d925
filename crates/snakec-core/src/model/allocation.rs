//! The spiral snake's pressure allocation (eq 5.28) in closed form.
//!
//! Chamber i (1-based) of a section spans the angle ψ ∈ [ψc_i − β/2, ψc_i + β/2] of
//! the annulus r1..r2, with ψc_i = (i−1)·2π/3 + π/3 (eq 5.2 has chamber 1 on
//! [0, 2π/3] for β = 120°). By eq 5.2-5.3 its moment is P_i·g·(sin ψc_i, cos ψc_i),
//! g = (r2³ − r1³)/3 · 2 sin(β/2): a vector at the angle φ_i = π/2 − ψc_i of the
//! (M_x, M_y) plane, the orientation φ of eq 5.7 that chamber alone gives.
//!
//! Eq 5.28 asks for a constant bend θ_tar (eq 5.6: |M| = θ_tar·EI/l) at the
//! orientation φ = 2πt/T with the least total pressure and every P_i ≥ 0. Since the
//! three unit vectors sum to zero, the solutions of the two moment equations are
//! P_i = (2m/3)·cos(φ − φ_i) + λ for any λ, m = θ_tar·EI/(l·g). The sum 3λ is least
//! when λ is as small as P ≥ 0 allows, so
//!
//!   P_i = (2m/3)·[cos(φ − φ_i) − min_j cos(φ − φ_j)],
//!
//! and one chamber is always at zero. Backward (`lead`, or the firmware's reverse
//! command) turns the orientation the other way: φ = −2πt/T (Fig 5.12 B).

use crate::design::{Design, Spiral, WaveKind};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_3, TAU};

/// The eq 5.28 allocation of one section (all sections share it: the twist turns the
/// chambers and the bending plane together).
#[derive(Clone, Debug)]
pub struct SpiralAllocation {
    /// Target bend angle θ_tar, rad.
    pub bend: f64,
    pub period: f64,
    /// +1 when the design's orientation rises with time (`lag`), −1 when it falls.
    pub sense: f64,
    /// Moment per pascal of one chamber, g, m³.
    pub moment_per_pa: f64,
    /// EI of eq 5.1, N·m².
    pub ei: f64,
    pub section_length: f64,
}

/// Orientation φ_i (eq 5.7) of the moment of chamber `i` (0-based).
pub fn chamber_orientation(i: usize) -> f64 {
    FRAC_PI_2 - (i as f64 * TAU / 3.0 + FRAC_PI_3)
}

/// g: the moment magnitude per pascal of one chamber (eq 5.2-5.3 integrated).
pub fn moment_per_pa(r1: f64, r2: f64, span: f64) -> f64 {
    (r2.powi(3) - r1.powi(3)) / 3.0 * 2.0 * (span / 2.0).sin()
}

/// EI of a section when the design gives none: the silicone annulus between the tube
/// and the body radius, less the three chamber sectors, times Young's modulus.
fn estimated_ei(d: &Design, s: &Spiral) -> Option<f64> {
    let e = d.material.youngs_modulus?;
    let quarter = |r: f64| r.powi(4) / 4.0;
    let solid = std::f64::consts::PI * (quarter(s.radius) - quarter(s.tube_radius));
    // A sector's second moment about a diameter averages to half its polar moment.
    let hollow = 3.0 * s.chamber_span * (quarter(s.chamber_outer_radius) - quarter(s.chamber_inner_radius)) / 2.0;
    Some(e * (solid - hollow).max(0.0))
}

impl SpiralAllocation {
    /// The allocation of a spiral design driven by `kind = "spiral"`, with the design's
    /// EI (or its estimate from the material).
    pub fn new(d: &Design, s: &Spiral) -> Option<SpiralAllocation> {
        Self::with_ei(d, s, s.ei.or_else(|| estimated_ei(d, s))?)
    }

    /// The same with a given EI.
    pub fn with_ei(d: &Design, s: &Spiral, ei: f64) -> Option<SpiralAllocation> {
        if d.waveform.kind != WaveKind::Spiral {
            return None;
        }
        Some(SpiralAllocation {
            bend: d.waveform.bend?,
            period: d.waveform.period,
            sense: d.waveform.phase.sign(),
            moment_per_pa: moment_per_pa(s.chamber_inner_radius, s.chamber_outer_radius, s.chamber_span),
            ei,
            section_length: s.section_length,
        })
    }

    /// Orientation φ at time `t` (eq 5.28), not wrapped.
    pub fn orientation(&self, t: f64, reverse: bool) -> f64 {
        let s = if reverse { -self.sense } else { self.sense };
        s * TAU * t / self.period
    }

    /// Pressures of chambers 1..3 at orientation `phi`, Pa.
    pub fn at_orientation(&self, phi: f64) -> [f64; 3] {
        let m = self.bend * self.ei / (self.section_length * self.moment_per_pa);
        let c: [f64; 3] = std::array::from_fn(|i| (phi - chamber_orientation(i)).cos());
        let lo = c.iter().cloned().fold(f64::INFINITY, f64::min);
        c.map(|ci| 2.0 * m / 3.0 * (ci - lo))
    }

    /// Pressures of chambers 1..3 at time `t`, Pa.
    pub fn pressures(&self, t: f64, reverse: bool) -> [f64; 3] {
        self.at_orientation(self.orientation(t, reverse))
    }

    /// Highest pressure over a period. Between two chambers the bracket is
    /// cos x − cos(x + 120°) = √3·sin(x + 60°), largest (√3) 30° away from a chamber,
    /// so the peak is (2m/3)·√3 = 2m/√3.
    pub fn peak(&self) -> f64 {
        2.0 / 3f64.sqrt() * self.bend * self.ei / (self.section_length * self.moment_per_pa)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const R1: f64 = 3.5e-3;
    const R2: f64 = 8.5e-3;
    const SPAN: f64 = 2.0 * PI / 3.0;

    fn alloc() -> SpiralAllocation {
        SpiralAllocation {
            bend: 60f64.to_radians(),
            period: 6.0,
            sense: 1.0,
            moment_per_pa: moment_per_pa(R1, R2, SPAN),
            ei: 5.5e-4,
            section_length: 0.04,
        }
    }

    /// Eq 5.2-5.3 by midpoint quadrature, independent of the closed form: the moment
    /// (M_x, M_y) of pressures on chambers spanning [(i−1)2π/3, i·2π/3].
    fn moments(p: [f64; 3]) -> (f64, f64) {
        let (nr, npsi) = (200, 600);
        let (mut mx, mut my) = (0.0, 0.0);
        for (i, pi) in p.iter().enumerate() {
            let psi0 = i as f64 * SPAN;
            for a in 0..nr {
                let r = R1 + (a as f64 + 0.5) * (R2 - R1) / nr as f64;
                for b in 0..npsi {
                    let psi = psi0 + (b as f64 + 0.5) * SPAN / npsi as f64;
                    let w = pi * r * r * (R2 - R1) / nr as f64 * SPAN / npsi as f64;
                    mx += w * psi.sin();
                    my += w * psi.cos();
                }
            }
        }
        (mx, my)
    }

    /// Bend angle (eq 5.4, 5.6) and orientation (eq 5.7) of a set of pressures.
    fn shape(a: &SpiralAllocation, p: [f64; 3]) -> (f64, f64) {
        let (mx, my) = moments(p);
        (a.section_length / a.ei * mx.hypot(my), my.atan2(mx))
    }

    fn wrap(x: f64) -> f64 {
        (x + PI).rem_euclid(TAU) - PI
    }

    #[test]
    fn constant_bend_and_linear_orientation() {
        let a = alloc();
        for j in 0..48 {
            let t = j as f64 * a.period / 48.0;
            let p = a.pressures(t, false);
            let (theta, phi) = shape(&a, p);
            assert!((theta - a.bend).abs() < 1e-4 * a.bend, "t={t}: bend {theta}");
            assert!(wrap(phi - TAU * t / a.period).abs() < 1e-5, "t={t}: φ {phi}");
            // Backward turns the other way.
            let (_, phi_b) = shape(&a, a.pressures(t, true));
            assert!(wrap(phi_b + TAU * t / a.period).abs() < 1e-5);
        }
    }

    #[test]
    fn peak_is_the_largest_pressure_of_the_period() {
        let a = alloc();
        let scan = (0..36_000).flat_map(|j| a.at_orientation(j as f64 * TAU / 36_000.0)).fold(0.0, f64::max);
        assert!((scan - a.peak()).abs() < 1e-6 * a.peak(), "{scan} vs {}", a.peak());
    }

    #[test]
    fn non_negative_with_one_chamber_at_zero() {
        let a = alloc();
        for j in 0..600 {
            let p = a.pressures(j as f64 * 0.01, false);
            assert!(p.iter().all(|&x| x >= 0.0));
            let zeros = p.iter().filter(|&&x| x.abs() < 1e-9).count();
            assert!(zeros >= 1, "{p:?}");
        }
    }

    /// Brute force over the feasible set: for each P3 on a fine grid, the two moment
    /// equations fix P1 and P2 (a 2x2 solve built from the quadrature); keep the least
    /// feasible sum.
    #[test]
    fn least_total_pressure_against_brute_force() {
        let a = alloc();
        let target_m = a.bend * a.ei / a.section_length;
        let e1 = moments([1.0, 0.0, 0.0]);
        let e2 = moments([0.0, 1.0, 0.0]);
        let e3 = moments([0.0, 0.0, 1.0]);
        for j in 0..12 {
            let phi = j as f64 * TAU / 12.0 + 0.1;
            let (tx, ty) = (target_m * phi.cos(), target_m * phi.sin());
            let det = e1.0 * e2.1 - e2.0 * e1.1;
            let mut best = f64::INFINITY;
            let pmax = 3.0 * a.peak();
            for s in 0..=30_000 {
                let p3 = pmax * s as f64 / 30_000.0;
                let (rx, ry) = (tx - p3 * e3.0, ty - p3 * e3.1);
                let p1 = (rx * e2.1 - e2.0 * ry) / det;
                let p2 = (e1.0 * ry - rx * e1.1) / det;
                if p1 >= -1e-9 && p2 >= -1e-9 {
                    best = best.min(p1 + p2 + p3);
                }
            }
            let closed: f64 = a.at_orientation(phi).iter().sum();
            // Along the feasible line the sum changes 3x as fast as P3, which bounds
            // how close the grid gets from above.
            assert!(closed <= best + 1e-6 * best, "φ={phi}: closed {closed} > brute {best}");
            assert!(best - closed < 3.0 * pmax / 30_000.0 + 1e-6 * best, "φ={phi}: {closed} vs {best}");
        }
    }

    #[test]
    fn channels_are_a_third_period_apart() {
        let a = alloc();
        for j in 0..60 {
            let t = j as f64 * 0.1;
            let p = a.pressures(t, false);
            let later = a.pressures(t + a.period / 3.0, false);
            // Chambers sit 120° apart, so chamber i+1 repeats chamber i a third of a
            // period earlier (its moment direction is 120° behind in φ).
            assert!((p[1] - later[0]).abs() < 1e-6 * a.peak());
            assert!((p[2] - later[1]).abs() < 1e-6 * a.peak());
        }
    }
}
