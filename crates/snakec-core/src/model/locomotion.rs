//! Gait metrics of a planar design, for sweeps: how fast it goes, how it turns, how far
//! its travel strays from its heading, and the pneumatic work it costs per metre.
//!
//! The motion comes from the serpentine COM dynamics (chapter 4, [`super::serpentine`])
//! with the design's friction law and inertia, at a resolution of the sweep's own
//! ([`Resolution::SWEEP`]) rather than `[simulation]`'s: a sweep asks for thousands of
//! points, each within 1 % of the converged speed. Two things make that cheap:
//! - **one period, after a warm-up.** From rest, the inertial start-up transient dies
//!   within a fraction of a period (Fr ≈ 0.05 for snake6); the metrics are measured over
//!   the one whole period that follows the warm-up;
//! - **second order in time at the drive's kinks.** The implicit step ending at a kink
//!   of the piecewise-linear drive takes the slope of the ramp that ends there
//!   ([`PressureDrive::rate`]), so 64 steps a period are enough.
//!
//! `tests/locomotion.rs` checks the sweep resolution against [`Resolution::CONVERGED`],
//! and docs/sweep.md has the study behind both.
//!
//! Conventions: the heading θ̄ is the mean tangent angle, counter-clockwise from +x. A
//! positive turning rate is a left turn (counter-clockwise, seen from above); the
//! dissertation's Fig 3.13 counts right turns positive. The travel angle is the direction
//! of the COM's displacement relative to the heading (positive = to the left), and the
//! lateral drift is the COM velocity across the heading (positive = to the left).
//!
//! Work: the supply does p·dV work on a chamber while it expands. Air that leaves through
//! the exhaust as the chamber shrinks is not recovered, so the work per cycle is
//! W = Σ_chambers ∮ max(0, p·dV/dt) dt. Chamber volume model: the cavity of
//! [`ModuleGeometry::chamber_outline`] over the cavity height (module height less two
//! walls), V₀, with rigid cross-sections rotating about the centre line, so a chamber at
//! lateral centroid y_c changes volume as V = V₀·(1 − y_c·κ), κ = −K_b·Δp (eq 4.6) the
//! curvature of its segment. Work per metre is W over the distance of one period.

use super::airpath::{self, AirPathMap};
use super::serpentine::{self, State};
use super::waveform::PressureDrive;
use crate::design::{Body, Design};
use crate::dims::module::ModuleGeometry;
use crate::dims::polygon::signed_area;

/// How finely the gait is computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Resolution {
    /// Elements along the body, per module.
    pub elements_per_module: usize,
    /// Time steps per period.
    pub steps: usize,
    /// Periods run from rest before the measured one.
    pub warmup: f64,
}

impl Resolution {
    /// What sweeps use: within 1 % of [`Self::CONVERGED`] in speed (tests/locomotion.rs).
    pub const SWEEP: Resolution = Resolution { elements_per_module: 20, steps: 64, warmup: 1.0 };
    /// The reference the sweep resolution is checked against.
    pub const CONVERGED: Resolution = Resolution { elements_per_module: 42, steps: 2048, warmup: 2.0 };

    fn elements(&self, d: &Design) -> usize {
        let modules = match &d.body {
            Body::Planar(p) => p.modules,
            _ => 1,
        };
        (self.elements_per_module * modules).max(16)
    }
}

/// The gait of one design.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gait {
    /// COM speed over one period, m/s.
    pub speed: f64,
    /// Mean dθ̄/dt, rad/s (positive = left).
    pub turning_rate: f64,
    /// Direction of the COM's displacement relative to the mean heading, rad.
    pub travel_angle: f64,
    /// Mean COM velocity across the mean heading, m/s (positive = left).
    pub lateral_drift: f64,
    /// Supply p·dV work per period, J (pneumatic designs only).
    pub work_per_cycle: Option<f64>,
}

impl Gait {
    /// Supply work per metre travelled, J/m (`None` without pneumatics or without travel).
    pub fn work_per_metre(&self, period: f64) -> Option<f64> {
        let d = self.speed * period;
        self.work_per_cycle.filter(|_| d > 0.0).map(|w| w / d)
    }
}

/// The gait of a planar design (`None` for other families, or a design the serpentine
/// model cannot drive).
pub fn gait(d: &Design, res: &Resolution) -> Option<Gait> {
    let map = airpath::compile(d);
    let period = d.waveform.period;
    let [along, across, turn] = displacement(d, map.as_ref(), res.elements(d), res.steps, res.warmup)?;
    Some(Gait {
        speed: along.hypot(across) / period,
        turning_rate: turn / period,
        travel_angle: across.atan2(along),
        lateral_drift: across / period,
        work_per_cycle: map.as_ref().and_then(|m| work_per_cycle(d, m)),
    })
}

/// The COM's displacement over the period after the warm-up, in the frame of the mean
/// heading (along, across), and the heading change.
fn displacement(d: &Design, map: Option<&AirPathMap>, elements: usize, steps: usize, warmup: f64) -> Option<[f64; 3]> {
    let mut sim = serpentine::with_elements(d, map, elements)?;
    let steps = steps.max(4);
    let dt = d.waveform.period / steps as f64;
    sim.run((warmup * steps as f64).round() as usize, dt);
    let a: State = sim.state;
    sim.run(steps, dt);
    let b = sim.state;
    let mid = 0.5 * (a.heading + b.heading);
    let (s, c) = mid.sin_cos();
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let out = [c * dx + s * dy, -s * dx + c * dy, b.heading - a.heading];
    out.iter().all(|x| x.is_finite()).then_some(out)
}

/// Samples of the drive per period for the work integral: the piecewise-linear drive's
/// kinks fall on multiples of T/P, which are samples for every P that divides 720.
const WORK_SAMPLES: usize = 720;

/// One chamber of the robot, for the work integral.
struct Chamber {
    /// The path feeding it (0-based).
    path: usize,
    /// dV/dΔp = V₀·y_c·K_b, m³/Pa.
    dv_ddp: f64,
    /// The paths (0-based) and signs that make its segment's Δp.
    dp: Vec<(usize, f64)>,
}

/// The supply's p·dV work per period, J, under the chamber volume model above.
pub fn work_per_cycle(d: &Design, map: &AirPathMap) -> Option<f64> {
    let (Body::Planar(p), AirPathMap::Planar(map)) = (&d.body, map) else { return None };
    let drive = PressureDrive::planar(&d.waveform, p.paths)?;
    let g = ModuleGeometry::from_design(p);
    let cavity_height = (g.height - 2.0 * g.wall) * 1e-3;
    let mut chambers: Vec<Chamber> = Vec::new();
    for module in &map.modules {
        for (c, &(side, segment)) in g.layout.iter().enumerate() {
            let poly = g.chamber_outline(side, segment);
            let area = signed_area(&poly);
            let moment_y: f64 = (0..poly.len())
                .map(|i| {
                    let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
                    (a[1] + b[1]) * (a[0] * b[1] - b[0] * a[1])
                })
                .sum::<f64>()
                / 6.0;
            let (v0, yc) = (area * 1e-6 * cavity_height, moment_y / area * 1e-3);
            let dp: Vec<(usize, f64)> = p
                .layout
                .iter()
                .zip(&module.chamber_paths)
                .filter(|(pos, _)| pos.segment == segment)
                .map(|(pos, &k)| (k - 1, pos.side.sign()))
                .collect();
            chambers.push(Chamber { path: module.chamber_paths[c] - 1, dv_ddp: v0 * yc * p.k_b, dp });
        }
    }
    let n = WORK_SAMPLES;
    let dt = drive.period / n as f64;
    let pressures = |t: f64| -> Vec<f64> { (1..=p.paths).map(|k| drive.pressure(k, t)).collect() };
    let mut before = pressures(0.0);
    let mut work = 0.0;
    for i in 1..=n {
        let now = pressures(i as f64 * dt);
        for c in &chambers {
            // dV = −V₀·y_c·dκ with κ = −K_b·Δp, over the sample.
            let ddp: f64 = c.dp.iter().map(|&(j, sign)| sign * (now[j] - before[j])).sum();
            let pm = 0.5 * (now[c.path] + before[c.path]);
            work += (pm * c.dv_ddp * ddp).max(0.0);
        }
        before = now;
    }
    Some(work)
}
