//! Serpentine locomotion (chapter 4, eq 4.3–4.8): the centre-of-mass dynamics of Hu,
//! Nirody, Scott & Shelley (PNAS 2009) and Hu & Shelley (2012).
//!
//! The body is an inextensible curve of length L with a prescribed curvature κ(s, t),
//! s from the tail. With the mean-zero antiderivative I₀ (eq 4.4–4.5) the shape relative
//! to the COM is known at every instant; only the COM position X̄, the mean tangent
//! angle θ̄ and their rates are unknown. Newton's law (eq 4.8) summed over the body, with
//! the internal forces free of net force and torque, gives
//!
//! - m·dV/dt = ∫ f ds (net friction force), m = ρL;
//! - dJ/dt = ∫ (X − X̄) × f ds, J = I·Ω + J_shape the angular momentum about the COM,
//!   I = ρ∫|X − X̄|², J_shape = ρ∫(X − X̄) × I₀[I₀[κ_t] X_s^⊥] (the spin the shape
//!   change carries by itself), Ω = dθ̄/dt;
//!
//! with the friction of eq 4.7. ρ cancels: the motion depends on L, T and g only
//! through the Froude number Fr = L/(gT²) (times 1/μ). `Inertia::QuasiStatic` is the
//! limit Fr → 0, where the net force and torque vanish at every instant.
//!
//! Everything is written in the body frame (rotated by −θ̄), where the friction law
//! and the shape do not depend on θ̄ or X̄.
//!
//! Numerics, with their orders of accuracy:
//! - space: N equal elements; κ is averaged exactly over each element (so the
//!   piecewise-constant curvature of a pneumatic snake is integrated exactly), and the
//!   body integrals use the midpoint rule — second order in 1/N. Alternatively
//!   ([`Serpentine::on_pieces`], [`with_gauss`]) a pneumatic body as its pieces of
//!   constant curvature: each an exact arc (closed-form position and shape velocity at
//!   any arclength), its integrals by Gauss–Legendre nodes. The shape integrals are then
//!   exact, and the friction converges spectrally while the slip stays away from zero
//!   along the body; where it passes near zero (slow sliding, turning gaits) the
//!   regularised unit vector turns within δ, the integrand is nearly a kink, and a few
//!   nodes per piece do no better than equal elements (on the §4.2.3 robot, 3 nodes per
//!   segment misjudge a held turn by a few per cent, so the environment keeps equal
//!   elements);
//! - friction: the unit vector û = u/√(|u|² + δ²) and the Heaviside of eq 4.7 are
//!   regularised over δ = 10⁻³ L/T (a test shows the result does not depend on δ);
//! - quasi-static: at each stage time the 3×3 force/torque balance is solved by Newton
//!   with an analytic Jacobian; X̄, θ̄ are integrated by classical RK4 — fourth order in
//!   dt for a smooth drive;
//! - full inertia: BDF2 (implicit, second order in dt, started by one backward-Euler
//!   step) on the COM velocity and angular momentum, solved by the same Newton; both
//!   are stable however stiff the regularised friction is. The COM velocity relaxes to
//!   the friction balance within milliseconds, so where the drive's rate jumps (the
//!   navigation environment's period starts) it all but jumps too, and a multistep
//!   formula straddling that costs an error of first order in dt. [`Serpentine::restart`]
//!   forgets the history there, and with `variable_steps` BDF2 takes steps of changing
//!   size (the variable-step coefficients, [`Bdf2`]), so that a graded first step can
//!   resolve the relaxation.

use super::airpath::delta_p;
use crate::design::{Body, ChamberPos, Design, FrictionLaw, Inertia, WaveKind};
use std::f64::consts::TAU;

/// Moves the body's positions and shape velocities to the COM frame (subtracting their
/// means) and sets the inertia and J_shape, each point weighted by `weight(i)` (its
/// length along the body): the last pass of both shape updates.
#[inline(always)]
fn centre(sh: &mut Shape, [mx, my, mwx, mwy]: [f64; 4], weight: impl Fn(usize) -> f64) {
    let n = sh.rx.len();
    for v in sh.inc[..2].iter_mut() {
        v.resize(n, 0.0);
    }
    // The terms element-wise first (this loop vectorises), then their sums alone
    // (see `update_shape_elements`).
    let [ti, tj, ..] = &mut sh.inc;
    let (ti, tj) = (&mut ti[..n], &mut tj[..n]);
    let (rx, ry, wx, wy) = (&mut sh.rx[..n], &mut sh.ry[..n], &mut sh.wx[..n], &mut sh.wy[..n]);
    for i in 0..n {
        let (x, y, u, v) = (rx[i] - mx, ry[i] - my, wx[i] - mwx, wy[i] - mwy);
        (rx[i], ry[i], wx[i], wy[i]) = (x, y, u, v);
        let wgt = weight(i);
        ti[i] = wgt * (x * x + y * y);
        tj[i] = wgt * (x * v - y * u);
    }
    let (mut inertia, mut js) = (0.0, 0.0);
    for (a, b) in ti.iter().zip(tj.iter()) {
        inertia += a;
        js += b;
    }
    sh.inertia = inertia;
    sh.j_shape = js;
}

/// A curvature field on the element grid: κ and ∂κ/∂t of every element at time t.
pub trait Curvature {
    /// Fills `kappa[i]`, `kdot[i]` with the mean over element i (of length L/N) of κ
    /// (counterclockwise positive, 1/m) and of ∂κ/∂t (1/(m·s)) at time t.
    fn fill(&self, t: f64, kappa: &mut [f64], kdot: &mut [f64]);
}

/// The prescribed wave κ = (ε/L)·cos(2π(k·s/L + t/T)) of Hu et al. It runs from the
/// head to the tail (the phase is constant on s = −(L/k)·t/T + const).
#[derive(Clone, Debug)]
pub struct CurvatureWave {
    pub epsilon: f64,
    pub wavenumber: f64,
    pub length: f64,
    pub period: f64,
    /// Element means of cos and sin of 2πk·s/L, precomputed.
    cos_a: Vec<f64>,
    sin_a: Vec<f64>,
}

impl CurvatureWave {
    pub fn new(epsilon: f64, wavenumber: f64, length: f64, period: f64, elements: usize) -> Self {
        let ds = length / elements as f64;
        let q = TAU * wavenumber / length;
        let (mut cos_a, mut sin_a) = (Vec::with_capacity(elements), Vec::with_capacity(elements));
        for i in 0..elements {
            let (a, b) = (i as f64 * ds, (i + 1) as f64 * ds);
            if q.abs() < 1e-12 {
                cos_a.push(1.0);
                sin_a.push(0.0);
            } else {
                // Exact element means of cos(qs) and sin(qs).
                cos_a.push(((q * b).sin() - (q * a).sin()) / (q * ds));
                sin_a.push(((q * a).cos() - (q * b).cos()) / (q * ds));
            }
        }
        CurvatureWave { epsilon, wavenumber, length, period, cos_a, sin_a }
    }
}

impl Curvature for CurvatureWave {
    fn fill(&self, t: f64, kappa: &mut [f64], kdot: &mut [f64]) {
        let w = TAU / self.period;
        let (sb, cb) = (w * t).sin_cos();
        let amp = self.epsilon / self.length;
        for i in 0..kappa.len() {
            // cos(a + b) and its time derivative −w·sin(a + b).
            let c = self.cos_a[i] * cb - self.sin_a[i] * sb;
            let s = self.sin_a[i] * cb + self.cos_a[i] * sb;
            kappa[i] = amp * c;
            kdot[i] = -amp * w * s;
        }
    }
}

/// Curvature as a Fourier series in time at sample points along the body, linearly
/// interpolated in s (zero beyond the samples' ends, where a free end is straight).
/// Used to drive the model with a curvature wave measured elsewhere (e.g. PyElastica).
#[derive(Clone, Debug)]
pub struct CurvatureSeries {
    pub period: f64,
    /// coef[i] = [a0, a1, b1, a2, b2, ...] for element i: κ = a0 + Σ a_h cos hωt + b_h sin hωt.
    coef: Vec<Vec<f64>>,
}

impl CurvatureSeries {
    /// `s` are the sample arclengths (increasing), `harmonics[j]` their coefficients.
    pub fn new(s: &[f64], harmonics: &[Vec<f64>], length: f64, period: f64, elements: usize) -> Self {
        let ds = length / elements as f64;
        let width = harmonics.first().map_or(1, |h| h.len());
        let coef = (0..elements)
            .map(|i| {
                let x = (i as f64 + 0.5) * ds;
                let mut out = vec![0.0; width];
                if s.len() >= 2 && x >= s[0] && x <= s[s.len() - 1] {
                    let j = s.partition_point(|&v| v <= x).clamp(1, s.len() - 1);
                    let u = (x - s[j - 1]) / (s[j] - s[j - 1]);
                    for (k, o) in out.iter_mut().enumerate() {
                        *o = (1.0 - u) * harmonics[j - 1][k] + u * harmonics[j][k];
                    }
                }
                out
            })
            .collect();
        CurvatureSeries { period, coef }
    }
}

impl Curvature for CurvatureSeries {
    fn fill(&self, t: f64, kappa: &mut [f64], kdot: &mut [f64]) {
        let w = TAU / self.period;
        let harmonics = self.coef.first().map_or(0, |c| (c.len() - 1) / 2);
        // The time factors are shared by every element.
        let trig: Vec<(f64, f64, f64)> = (1..=harmonics)
            .map(|h| {
                let hw = h as f64 * w;
                let (s, c) = (hw * t).sin_cos();
                (hw, s, c)
            })
            .collect();
        for (i, c) in self.coef.iter().enumerate() {
            let (mut k, mut kd) = (c[0], 0.0);
            for (h, &(hw, s, co)) in trig.iter().enumerate() {
                let (a, b) = (c[2 * h + 1], c[2 * h + 2]);
                k += a * co + b * s;
                kd += hw * (-a * s + b * co);
            }
            kappa[i] = k;
            kdot[i] = kd;
        }
    }
}

/// How a pneumatic body turns path pressures into element curvatures: κ_e = Σ_k C[e][k]·p_k.
///
/// Eq 4.6 gives the curvature of each segment (half-module) as K_b·Δp with Δp the
/// left-minus-right chamber pressure, read off the air-path map. A pressurized chamber
/// lengthens its side, so the segment bends away from it: in our counterclockwise-
/// positive convention κ = −K_b·Δp. Links between modules do not bend.
#[derive(Clone, Debug)]
pub struct PressureCoupling {
    pub paths: usize,
    /// Elements × paths in columns (path by path), 1/(Pa·m): [`Self::apply`] then
    /// runs along the elements, which vectorises.
    c: Vec<f64>,
}

impl PressureCoupling {
    /// `chamber_paths[m][c]` is the 1-based path feeding chamber c of module m.
    pub fn new(
        layout: &[ChamberPos],
        chamber_paths: &[Vec<usize>],
        paths: usize,
        module_length: f64,
        link_length: f64,
        k_b: f64,
        elements: usize,
    ) -> Self {
        let modules = chamber_paths.len();
        let segs = layout.iter().map(|c| c.segment + 1).max().unwrap_or(1);
        let length = modules as f64 * module_length + modules.saturating_sub(1) as f64 * link_length;
        let ds = length / elements as f64;
        let mut c = vec![0.0; elements * paths];
        for (m, row) in chamber_paths.iter().enumerate() {
            let start = m as f64 * (module_length + link_length);
            for j in 0..segs {
                let (a, b) = (
                    start + j as f64 * module_length / segs as f64,
                    start + (j + 1) as f64 * module_length / segs as f64,
                );
                // Elements overlapping [a, b] get the overlap fraction of this segment.
                let first = ((a / ds).floor() as usize).min(elements - 1);
                let last = ((b / ds).ceil() as usize).min(elements);
                for e in first..last {
                    let (ea, eb) = (e as f64 * ds, (e + 1) as f64 * ds);
                    let frac = (eb.min(b) - ea.max(a)).max(0.0) / ds;
                    if frac == 0.0 {
                        continue;
                    }
                    for path in 0..paths {
                        // Δp is linear in the path pressures: this path's coefficient.
                        let unit = delta_p(layout, row, j, |k| if k == path + 1 { 1.0 } else { 0.0 });
                        c[e * paths + path] += -k_b * unit * frac;
                    }
                }
            }
        }
        PressureCoupling { paths, c: columns(&c, paths) }
    }

    /// The same coupling on the body's pieces of constant curvature instead of equal
    /// elements: each segment (half-module) is one row, each link a zero row. Returns
    /// the coupling and the pieces' lengths, tail first, each with whether it is a link.
    pub fn on_pieces(
        layout: &[ChamberPos],
        chamber_paths: &[Vec<usize>],
        paths: usize,
        module_length: f64,
        link_length: f64,
        k_b: f64,
    ) -> (Self, Vec<(f64, bool)>) {
        let segs = layout.iter().map(|c| c.segment + 1).max().unwrap_or(1);
        let (mut c, mut lengths) = (Vec::new(), Vec::new());
        for (m, row) in chamber_paths.iter().enumerate() {
            if m > 0 && link_length > 0.0 {
                c.extend(std::iter::repeat_n(0.0, paths));
                lengths.push((link_length, true));
            }
            for j in 0..segs {
                for path in 0..paths {
                    let unit = delta_p(layout, row, j, |k| if k == path + 1 { 1.0 } else { 0.0 });
                    c.push(-k_b * unit);
                }
                lengths.push((module_length / segs as f64, false));
            }
        }
        (PressureCoupling { paths, c: columns(&c, paths) }, lengths)
    }

    /// The same body with K_b multiplied by f (κ is linear in K_b).
    pub fn scaled(&self, f: f64) -> PressureCoupling {
        PressureCoupling { paths: self.paths, c: self.c.iter().map(|c| c * f).collect() }
    }

    /// κ and κ_t of every element from the path pressures and their rates: each
    /// element's sum 0 + c₁p₁ + c₂p₂ + …, path by path.
    #[inline(always)]
    pub fn apply(&self, p: &[f64], pdot: &[f64], kappa: &mut [f64], kdot: &mut [f64]) {
        // Four paths (every planar design so far) with the count known to the compiler,
        // which keeps each element's sums in registers; the same sums either way.
        if let (Ok(p), Ok(pdot)) = (<&[f64; 4]>::try_from(p), <&[f64; 4]>::try_from(pdot)) {
            return self.apply_paths(p, pdot, kappa, kdot);
        }
        kappa.fill(0.0);
        kdot.fill(0.0);
        let rows = self.c.len() / self.paths.max(1);
        for ((col, &pj), &pdj) in self.c.chunks_exact(rows).zip(p).zip(pdot) {
            for ((k, kd), &c) in kappa.iter_mut().zip(kdot.iter_mut()).zip(col) {
                *k += c * pj;
                *kd += c * pdj;
            }
        }
    }

    #[inline(always)]
    fn apply_paths<const N: usize>(&self, p: &[f64; N], pdot: &[f64; N], kappa: &mut [f64], kdot: &mut [f64]) {
        let rows = self.c.len() / N;
        let cols: [&[f64]; N] = std::array::from_fn(|j| &self.c[j * rows..(j + 1) * rows]);
        for e in 0..rows.min(kappa.len()).min(kdot.len()) {
            let (mut a, mut b) = (0.0, 0.0);
            for j in 0..N {
                a += cols[j][e] * p[j];
                b += cols[j][e] * pdot[j];
            }
            kappa[e] = a;
            kdot[e] = b;
        }
    }
}

/// Row-major `rows × paths` as columns, path by path.
fn columns(c: &[f64], paths: usize) -> Vec<f64> {
    let rows = c.len() / paths;
    (0..paths).flat_map(|j| (0..rows).map(move |e| c[e * paths + j])).collect()
}

/// A pneumatic body driven by any pressure law `f(t, p, pdot)`.
pub struct Pneumatic<F: Fn(f64, &mut [f64], &mut [f64])> {
    pub coupling: PressureCoupling,
    pub drive: F,
}

impl<F: Fn(f64, &mut [f64], &mut [f64])> Curvature for Pneumatic<F> {
    #[inline(always)]
    fn fill(&self, t: f64, kappa: &mut [f64], kdot: &mut [f64]) {
        let n = self.coupling.paths;
        if n <= 16 {
            // The language allows at most 16 paths: stack buffers, no allocation.
            let (mut p, mut pd) = ([0.0; 16], [0.0; 16]);
            (self.drive)(t, &mut p[..n], &mut pd[..n]);
            self.coupling.apply(&p[..n], &pd[..n], kappa, kdot);
        } else {
            let (mut p, mut pd) = (vec![0.0; n], vec![0.0; n]);
            (self.drive)(t, &mut p, &mut pd);
            self.coupling.apply(&p, &pd, kappa, kdot);
        }
    }
}

/// Friction and inertia parameters.
#[derive(Clone, Copy, Debug)]
pub struct Params {
    pub length: f64,
    pub period: f64,
    pub mu_f: f64,
    pub mu_b: f64,
    pub mu_t: f64,
    pub gravity: f64,
    pub inertia: Inertia,
    pub law: FrictionLaw,
    /// Regularisation speed δ as a fraction of L/T.
    pub delta_rel: f64,
}

impl Params {
    /// Fr = L/(gT²): inertia over gravity-scaled friction.
    pub fn froude(&self) -> f64 {
        self.length / (self.gravity * self.period * self.period)
    }
}

/// COM state in the lab frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct State {
    pub t: f64,
    pub x: f64,
    pub y: f64,
    /// Mean tangent angle θ̄ (the body's heading), rad, unwrapped.
    pub heading: f64,
    /// COM velocity in the body frame, m/s.
    pub vb: [f64; 2],
    /// dθ̄/dt, rad/s.
    pub omega: f64,
    /// Angular momentum about the COM per unit line density, m³/s.
    pub ang_mom: f64,
}

/// The body-frame shape at one instant, per element midpoint.
#[derive(Clone, Debug, Default)]
struct Shape {
    /// Tangent angle relative to θ̄.
    th: Vec<f64>,
    ct: Vec<f64>,
    st: Vec<f64>,
    /// Position relative to the COM.
    rx: Vec<f64>,
    ry: Vec<f64>,
    /// Shape velocity relative to the COM frame (I₀[I₀[κ_t] X_s^⊥]).
    wx: Vec<f64>,
    wy: Vec<f64>,
    /// ∫|r|² ds and ∫ r × w ds (per unit line density).
    inertia: f64,
    j_shape: f64,
    /// Quadrature weight of each node times g, on [`Pieces`]; empty on equal elements,
    /// whose weight ds is applied once to the sums (so their bits stay as they were).
    gw: Vec<f64>,
    /// Scratch for the increments of the shape's running sums.
    inc: [Vec<f64>; 4],
}

/// The body as pieces of constant curvature (a pneumatic body's segments and links),
/// each integrated by Gauss–Legendre nodes: the shape there is closed-form arcs, so
/// the only quadrature error left is that of the smooth friction integrand.
#[derive(Clone, Debug)]
struct Pieces {
    /// Piece lengths, tail first.
    len: Vec<f64>,
    /// Each piece's Gauss–Legendre nodes on (0, 1), increasing, and their weights (sum 1).
    rule: Vec<(Vec<f64>, Vec<f64>)>,
}

/// Everything a [`Serpentine`] carries from one step to the next (the shape is
/// recomputed from t before every use): restoring it continues the run bit for bit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimSnapshot {
    pub state: State,
    qs_cache: Option<(f64, [f64; 3])>,
    prev_z: Option<[f64; 3]>,
    prev_step: Option<Prev>,
}

/// The serpentine simulator of one body.
pub struct Serpentine<C: Curvature> {
    pub params: Params,
    pub curvature: C,
    /// Body points: equal elements, or the Gauss nodes of all pieces.
    pub elements: usize,
    pub state: State,
    /// Constant-curvature pieces with Gauss nodes, instead of equal elements.
    pieces: Option<Pieces>,
    /// Scratch for the pieces' arcs.
    arcs: ArcSeries,
    kappa: Vec<f64>,
    kdot: Vec<f64>,
    shape: Shape,
    delta: f64,
    /// Quasi-static body-frame velocity cached at the last solved time.
    qs_cache: Option<(f64, [f64; 3])>,
    /// The previous step's solution, for the Newton predictor.
    prev_z: Option<[f64; 3]>,
    /// The state one step back, for BDF2 (full inertia).
    prev_step: Option<Prev>,
    /// Newton iterations so far (for diagnostics and benchmarks).
    pub newton_iterations: u64,
    /// Full inertia: after a change of step size, BDF2 with the variable-step
    /// coefficients instead of a backward-Euler restart.
    pub variable_steps: bool,
}

/// The inertia terms added to the friction balance.
#[derive(Clone, Copy, Debug)]
enum Step {
    /// A backward-Euler step of dt from body-frame velocity vb0 and angular momentum j0.
    Physical { dt: f64, vb0: [f64; 2], j0: f64 },
    /// A pseudo-time step of dt from z0, towards the quasi-static balance.
    Pseudo { dt: f64, z0: [f64; 3] },
}

/// The lab-frame state one step back, for BDF2.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Prev {
    dt: f64,
    x: f64,
    y: f64,
    heading: f64,
    v: [f64; 2],
    omega: f64,
    ang_mom: f64,
}

/// The friction force per unit line density along the tangent and the normal for a
/// sliding velocity (a_t, a_n), and its derivatives [f_t, f_n, ∂f_t/∂a_t, ∂f_t/∂a_n,
/// ∂f_n/∂a_t, ∂f_n/∂a_n]. μ_l is the longitudinal coefficient at a_t and dμ_l its
/// derivative; the slip speed is regularised by `d2`: δ² for eq 4.7, and μ²δ² with μ
/// the smallest coefficient for maximum dissipation (so that neither direction is
/// smoothed over more than δ).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn local_friction<T: Lane>(law: FrictionLaw, g: T, mu_l: T, dmu_l: T, mu_t: T, at: T, an: T, d2: T) -> [T; 6] {
    match law {
        FrictionLaw::Hu => {
            // f = −g(μ_l a_t, μ_t a_n)/q, q = √(a_t² + a_n² + δ²).
            let iq = T::splat(1.0) / (at * at + an * an + d2).sqrt();
            let iq3 = iq * iq * iq;
            [
                -g * mu_l * at * iq,
                -g * mu_t * an * iq,
                -g * ((dmu_l * at + mu_l) * iq - mu_l * at * at * iq3),
                g * mu_l * at * an * iq3,
                g * mu_t * an * at * iq3,
                -g * mu_t * (iq - an * an * iq3),
            ]
        }
        FrictionLaw::MaxDissipation => {
            // f = −g(μ_l² a_t, μ_t² a_n)/Q, Q = √(μ_l² a_t² + μ_t² a_n² + μ²δ²): the
            // force of the ellipse (f_t/μ_l)² + (f_n/μ_t)² = g² whose normal is u.
            let (l, dl, t) = (mu_l * mu_l, T::splat(2.0) * mu_l * dmu_l, mu_t * mu_t);
            let q = (l * at * at + t * an * an + d2).sqrt();
            let (iq, iq3) = (T::splat(1.0) / q, T::splat(1.0) / (q * q * q));
            let (a, b) = (l * at, t * an);
            // ∂Q/∂a_t·Q and ∂Q/∂a_n·Q.
            let (qt, qn) = (T::splat(0.5) * dl * at * at + l * at, t * an);
            [
                -g * a * iq,
                -g * b * iq,
                -g * ((l + dl * at) * iq - a * qt * iq3),
                g * a * qn * iq3,
                g * b * qt * iq3,
                -g * (t * iq - b * qn * iq3),
            ]
        }
    }
}

/// sin x and cos x without a library call and without branches, so that a loop of
/// them vectorises: x = kπ/2 + r with |r| ≤ π/4 (π/2 in two parts, Cody–Waite, exact
/// for |x| < 10⁶), then the Taylor series of sin r to r¹⁷ and cos r to r¹⁸, whose
/// truncation is below 10⁻¹⁹ there; within 2 ulp of the correctly rounded values.
#[inline(always)]
fn sin_cos<T: Lane>(x: T) -> (T, T) {
    // 2^52 + 2^51: adding and subtracting it rounds to the nearest integer.
    let round = T::splat(6_755_399_441_055_744.0);
    let pio2_hi = T::splat(f64::from_bits(0x3FF9_21FB_5440_0000));
    let pio2_lo = T::splat(f64::from_bits(0x3DD0_B461_1A62_6331));
    let k = (x * T::splat(std::f64::consts::FRAC_2_PI) + round) - round;
    let r = (x - k * pio2_hi) - k * pio2_lo;
    let r2 = r * r;
    // Coefficients (−1)ⁿ/(2n+1)! and (−1)ⁿ/(2n)!.
    const S: [f64; 8] = [
        -1.0 / 6.0,
        1.0 / 120.0,
        -1.0 / 5040.0,
        1.0 / 362_880.0,
        -1.0 / 39_916_800.0,
        1.0 / 6_227_020_800.0,
        -1.0 / 1_307_674_368_000.0,
        1.0 / 355_687_428_096_000.0,
    ];
    const C: [f64; 9] = [
        -0.5,
        1.0 / 24.0,
        -1.0 / 720.0,
        1.0 / 40_320.0,
        -1.0 / 3_628_800.0,
        1.0 / 479_001_600.0,
        -1.0 / 87_178_291_200.0,
        1.0 / 20_922_789_888_000.0,
        -1.0 / 6_402_373_705_728_000.0,
    ];
    let mut ps = T::splat(S[7]);
    for &c in S[..7].iter().rev() {
        ps = ps * r2 + T::splat(c);
    }
    let mut pc = T::splat(C[8]);
    for &c in C[..8].iter().rev() {
        pc = pc * r2 + T::splat(c);
    }
    let (sr, cr) = (r + r * r2 * ps, T::splat(1.0) + r2 * pc);
    // The quadrant k mod 4 as m = k − 4·round(k/4) ∈ {−2, −1, 0, 1, 2}; then
    // sin(r + mπ/2): m = ±1 swaps sin and cos, and the signs follow m.
    let m = k - T::splat(4.0) * ((T::splat(0.25) * k + round) - round);
    let (m2, one) = (m * m, T::splat(1.0));
    let (s, c) = (T::pick(m2, one, cr, sr), T::pick(m2, one, sr, cr));
    let (four, minus) = (T::splat(4.0), -one);
    let sign_s = T::pick(m2, four, minus, T::pick(m, minus, minus, one));
    let sign_c = T::pick(m2, four, minus, T::pick(m, one, minus, one));
    (s * sign_s, c * sign_c)
}

/// st[i], ct[i] = sin th[i], cos th[i], [`LANES`] at a time ([`sin_cos`]); in AVX
/// registers where the processor has AVX, with the same bits.
fn sines_and_cosines(th: &[f64], st: &mut [f64], ct: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the processor has AVX, checked just above.
        return unsafe { sines_and_cosines_avx(th, st, ct) };
    }
    sines_and_cosines_in::<V4>(th, st, ct)
}

/// [`sines_and_cosines`] compiled for AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn sines_and_cosines_avx(th: &[f64], st: &mut [f64], ct: &mut [f64]) {
    sines_and_cosines_in::<x86::Avx>(th, st, ct)
}

#[inline(always)]
fn sines_and_cosines_in<V: Vector>(th: &[f64], st: &mut [f64], ct: &mut [f64]) {
    let n = th.len().min(st.len()).min(ct.len());
    // Whole groups are stored as arrays (a copy of a run-time length would be a
    // library call for every group); only the last, partial one is copied.
    let whole = n - n % LANES;
    let (st_w, ct_w) = (st[..whole].as_chunks_mut::<LANES>().0, ct[..whole].as_chunks_mut::<LANES>().0);
    for (i, (s_out, c_out)) in st_w.iter_mut().zip(ct_w.iter_mut()).enumerate() {
        let (s, c) = sin_cos(V::load(th, i * LANES));
        (*s_out, *c_out) = (s.lanes(), c.lanes());
    }
    if whole < n {
        let (s, c) = sin_cos(V::load(th, whole));
        st[whole..n].copy_from_slice(&s.lanes()[..n - whole]);
        ct[whole..n].copy_from_slice(&c.lanes()[..n - whole]);
    }
}

/// The smoothed Heaviside of eq 4.7: μ_l = μ_b + (μ_f − μ_b)·H(a_t), and dμ_l/da_t.
#[inline(always)]
fn heaviside_mu<T: Lane>(mu_f: T, mu_b: T, at: T, d2: T) -> (T, T) {
    let ih = T::splat(1.0) / (at * at + d2).sqrt();
    let hv = T::splat(0.5) * (T::splat(1.0) + at * ih);
    let dhv = T::splat(0.5) * d2 * ih * ih * ih;
    (mu_b + (mu_f - mu_b) * hv, (mu_f - mu_b) * dhv)
}

/// The arithmetic the friction formulas need, for one element (f64) or for [`LANES`]
/// elements at once ([`V4`]); both run the same operations in the same order, so they
/// round alike.
trait Lane:
    Copy
    + std::ops::Add<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::Div<Output = Self>
    + std::ops::Neg<Output = Self>
{
    fn splat(v: f64) -> Self;
    fn sqrt(self) -> Self;
    /// Lane by lane, a where x == y, else b.
    fn pick(x: Self, y: Self, a: Self, b: Self) -> Self;
}

impl Lane for f64 {
    #[inline(always)]
    fn splat(v: f64) -> f64 {
        v
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn pick(x: f64, y: f64, a: f64, b: f64) -> f64 {
        if x == y {
            a
        } else {
            b
        }
    }
}

/// Elements per lane group of the body sums.
const LANES: usize = 4;

/// [`LANES`] elements side by side. Every implementation does the same IEEE operation
/// on each lane, so all of them give the same bits: the target decides only the speed.
/// (The compiler does not vectorise the element loop by itself, since that would
/// reorder its float sums.)
trait Vector: Lane {
    /// Lanes from values, first lane first.
    fn new(a: [f64; LANES]) -> Self;
    /// The lanes, first lane first.
    fn lanes(self) -> [f64; LANES];

    /// Elements i..i + LANES of v, zero past its end.
    #[inline(always)]
    fn load(v: &[f64], i: usize) -> Self {
        Self::new(std::array::from_fn(|l| v.get(i + l).copied().unwrap_or(0.0)))
    }

    /// Sum of the lanes, in a fixed order.
    #[inline(always)]
    fn total(self) -> f64 {
        let a = self.lanes();
        (a[0] + a[1]) + (a[2] + a[3])
    }
}

/// Plain element-wise arithmetic, for targets without the vector types below.
#[cfg_attr(target_arch = "x86_64", allow(dead_code))]
#[derive(Clone, Copy, Debug)]
struct Plain([f64; LANES]);

macro_rules! plain_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl std::ops::$tr for Plain {
            type Output = Plain;
            #[inline(always)]
            fn $f(self, o: Plain) -> Plain {
                Plain(std::array::from_fn(|l| self.0[l] $op o.0[l]))
            }
        }
    };
}
plain_op!(Add, add, +);
plain_op!(Sub, sub, -);
plain_op!(Mul, mul, *);
plain_op!(Div, div, /);

impl std::ops::Neg for Plain {
    type Output = Plain;
    #[inline(always)]
    fn neg(self) -> Plain {
        Plain(self.0.map(|v| -v))
    }
}

impl Lane for Plain {
    #[inline(always)]
    fn splat(v: f64) -> Plain {
        Plain([v; LANES])
    }
    #[inline(always)]
    fn sqrt(self) -> Plain {
        Plain(self.0.map(f64::sqrt))
    }
    #[inline(always)]
    fn pick(x: Plain, y: Plain, a: Plain, b: Plain) -> Plain {
        Plain(std::array::from_fn(|l| if x.0[l] == y.0[l] { a.0[l] } else { b.0[l] }))
    }
}

impl Vector for Plain {
    #[inline(always)]
    fn new(a: [f64; LANES]) -> Plain {
        Plain(a)
    }
    #[inline(always)]
    fn lanes(self) -> [f64; LANES] {
        self.0
    }
}

/// The lanes on this target without run-time detection.
#[cfg(not(target_arch = "x86_64"))]
type V4 = Plain;
#[cfg(target_arch = "x86_64")]
type V4 = x86::Sse;

#[cfg(target_arch = "x86_64")]
mod x86 {
    //! Two SSE2 registers (every x86-64 has SSE2), and one AVX register where the
    //! processor has AVX (the caller checks, see `Serpentine::balance`).
    //!
    //! SAFETY, for every unsafe block here: SSE2 is part of x86-64; the AVX intrinsics
    //! run only inside functions compiled for AVX, which are called only after
    //! `is_x86_feature_detected!("avx")`; loads read in-bounds slices, and the
    //! transmutes are between types of the same size with no invalid bit patterns.
    use super::{Lane, Vector, LANES};
    use std::arch::x86_64::*;

    #[derive(Clone, Copy, Debug)]
    pub(super) struct Sse([__m128d; 2]);

    macro_rules! sse_op {
        ($tr:ident, $f:ident, $intr:ident) => {
            impl std::ops::$tr for Sse {
                type Output = Sse;
                #[inline(always)]
                fn $f(self, o: Sse) -> Sse {
                    unsafe { Sse([$intr(self.0[0], o.0[0]), $intr(self.0[1], o.0[1])]) }
                }
            }
        };
    }
    sse_op!(Add, add, _mm_add_pd);
    sse_op!(Sub, sub, _mm_sub_pd);
    sse_op!(Mul, mul, _mm_mul_pd);
    sse_op!(Div, div, _mm_div_pd);

    impl std::ops::Neg for Sse {
        type Output = Sse;
        #[inline(always)]
        fn neg(self) -> Sse {
            // Flips the sign bit, as f64's negation does.
            unsafe {
                let m = _mm_set1_pd(-0.0);
                Sse([_mm_xor_pd(self.0[0], m), _mm_xor_pd(self.0[1], m)])
            }
        }
    }

    impl Lane for Sse {
        #[inline(always)]
        fn splat(v: f64) -> Sse {
            unsafe { Sse([_mm_set1_pd(v); 2]) }
        }
        #[inline(always)]
        fn sqrt(self) -> Sse {
            unsafe { Sse([_mm_sqrt_pd(self.0[0]), _mm_sqrt_pd(self.0[1])]) }
        }
        #[inline(always)]
        fn pick(x: Sse, y: Sse, a: Sse, b: Sse) -> Sse {
            let one = |k: usize| unsafe {
                let m = _mm_cmpeq_pd(x.0[k], y.0[k]);
                _mm_or_pd(_mm_and_pd(m, a.0[k]), _mm_andnot_pd(m, b.0[k]))
            };
            Sse([one(0), one(1)])
        }
    }

    impl Vector for Sse {
        #[inline(always)]
        fn new(a: [f64; LANES]) -> Sse {
            unsafe { Sse([_mm_set_pd(a[1], a[0]), _mm_set_pd(a[3], a[2])]) }
        }
        #[inline(always)]
        fn lanes(self) -> [f64; LANES] {
            unsafe { std::mem::transmute::<[__m128d; 2], [f64; LANES]>(self.0) }
        }
        #[inline(always)]
        fn load(v: &[f64], i: usize) -> Sse {
            match v.get(i..i + LANES) {
                Some(w) => unsafe { Sse([_mm_loadu_pd(w.as_ptr()), _mm_loadu_pd(w.as_ptr().add(2))]) },
                None => Sse::new(std::array::from_fn(|l| v.get(i + l).copied().unwrap_or(0.0))),
            }
        }
    }

    #[derive(Clone, Copy, Debug)]
    pub(super) struct Avx(__m256d);

    macro_rules! avx_op {
        ($tr:ident, $f:ident, $intr:ident) => {
            impl std::ops::$tr for Avx {
                type Output = Avx;
                #[inline(always)]
                fn $f(self, o: Avx) -> Avx {
                    unsafe { Avx($intr(self.0, o.0)) }
                }
            }
        };
    }
    avx_op!(Add, add, _mm256_add_pd);
    avx_op!(Sub, sub, _mm256_sub_pd);
    avx_op!(Mul, mul, _mm256_mul_pd);
    avx_op!(Div, div, _mm256_div_pd);

    impl std::ops::Neg for Avx {
        type Output = Avx;
        #[inline(always)]
        fn neg(self) -> Avx {
            unsafe { Avx(_mm256_xor_pd(self.0, _mm256_set1_pd(-0.0))) }
        }
    }

    impl Lane for Avx {
        #[inline(always)]
        fn splat(v: f64) -> Avx {
            unsafe { Avx(_mm256_set1_pd(v)) }
        }
        #[inline(always)]
        fn sqrt(self) -> Avx {
            unsafe { Avx(_mm256_sqrt_pd(self.0)) }
        }
        #[inline(always)]
        fn pick(x: Avx, y: Avx, a: Avx, b: Avx) -> Avx {
            // Ordered, quiet equality: SSE2's cmpeq.
            unsafe { Avx(_mm256_blendv_pd(b.0, a.0, _mm256_cmp_pd::<_CMP_EQ_OQ>(x.0, y.0))) }
        }
    }

    impl Vector for Avx {
        #[inline(always)]
        fn new(a: [f64; LANES]) -> Avx {
            unsafe { Avx(_mm256_set_pd(a[3], a[2], a[1], a[0])) }
        }
        #[inline(always)]
        fn lanes(self) -> [f64; LANES] {
            unsafe { std::mem::transmute::<__m256d, [f64; LANES]>(self.0) }
        }
        #[inline(always)]
        fn load(v: &[f64], i: usize) -> Avx {
            match v.get(i..i + LANES) {
                Some(w) => unsafe { Avx(_mm256_loadu_pd(w.as_ptr())) },
                None => Avx::new(std::array::from_fn(|l| v.get(i + l).copied().unwrap_or(0.0))),
            }
        }
    }
}

/// The body sums of [`Balance`] without the factor ds: net force (x, y), torque, then the
/// Jacobian row by row, with `law(a_t, a_n)` the local friction of [`local_friction`].
/// Element i adds into lane i % LANES; a last, partial group is masked.
/// On [`Pieces`] (`WEIGHTED`), `law`'s g carries each node's weight. Without `JAC` only
/// the force and torque are summed (the Jacobian's nine stay zero); they come out with
/// the same bits, since they are the same operations in the same order.
#[inline(always)]
fn body_sums<V: Vector, const WEIGHTED: bool, const JAC: bool>(
    sh: &Shape,
    z: [f64; 3],
    g: f64,
    law: impl Fn(V, V, V) -> [V; 6],
) -> [f64; 12] {
    let n = sh.rx.len();
    let mut acc = [V::splat(0.0); 12];
    let (z0, z1, z2) = (V::splat(z[0]), V::splat(z[1]), V::splat(z[2]));
    let gs = V::splat(g);
    for base in (0..n).step_by(LANES) {
        let g = if WEIGHTED { V::load(&sh.gw, base) } else { gs };
        let (rx, ry) = (V::load(&sh.rx, base), V::load(&sh.ry, base));
        // u = V + Ω r^⊥ + w, r^⊥ = (−ry, rx).
        let ux = z0 - z2 * ry + V::load(&sh.wx, base);
        let uy = z1 + z2 * rx + V::load(&sh.wy, base);
        let (c, s) = (V::load(&sh.ct, base), V::load(&sh.st, base));
        let at = ux * c + uy * s;
        let an = -ux * s + uy * c;
        let [ft, fnn, dft_dat, dft_dan, dfn_dat, dfn_dan] = law(g, at, an);
        // Back to body-frame xy: f = ft·t + fn·n, t = (c, s), n = (−s, c).
        let fx = ft * c - fnn * s;
        let fy = ft * s + fnn * c;
        // ∂f/∂u = [t n] D [t n]^T.
        let m00 = c * (dft_dat * c - dft_dan * s) - s * (dfn_dat * c - dfn_dan * s);
        let m01 = c * (dft_dat * s + dft_dan * c) - s * (dfn_dat * s + dfn_dan * c);
        let m10 = s * (dft_dat * c - dft_dan * s) + c * (dfn_dat * c - dfn_dan * s);
        let m11 = s * (dft_dat * s + dft_dan * c) + c * (dfn_dat * s + dfn_dan * c);
        // ∂u/∂Ω = r^⊥.
        let dfx_dom = m00 * -ry + m01 * rx;
        let dfy_dom = m10 * -ry + m11 * rx;
        let mut terms = [
            fx,
            fy,
            rx * fy - ry * fx,
            m00,
            m01,
            dfx_dom,
            m10,
            m11,
            dfy_dom,
            rx * m10 - ry * m00,
            rx * m11 - ry * m01,
            rx * dfy_dom - ry * dfx_dom,
        ];
        // The unused terms are dead code once inlined, so the force alone costs about
        // a third of the whole.
        let used = if JAC { 12 } else { 3 };
        if base + LANES > n {
            // Lanes past the body's end.
            let mask = V::new(std::array::from_fn(|l| if base + l < n { 1.0 } else { 0.0 }));
            for t in terms[..used].iter_mut() {
                *t = *t * mask;
            }
        }
        for k in 0..used {
            acc[k] = acc[k] + terms[k];
        }
    }
    acc.map(V::total)
}

/// R(θ)·v.
fn rot(c: f64, s: f64, v: [f64; 2]) -> [f64; 2] {
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}

/// What Newton needs from the body at one instant.
struct Balance {
    /// Net friction force (x, y) and torque about the COM, per unit line density.
    f: [f64; 3],
    /// ∂f/∂(Vbx, Vby, Ω).
    jac: [[f64; 3]; 3],
}

impl<C: Curvature> Serpentine<C> {
    pub fn new(params: Params, curvature: C, elements: usize) -> Self {
        let n = elements.max(2);
        Self::build(params, curvature, n, None)
    }

    /// A body of pieces of constant curvature with `lengths` (tail first), piece j
    /// integrated by `nodes[j]` Gauss–Legendre nodes; `curvature` fills one κ per piece.
    pub fn on_pieces(params: Params, curvature: C, lengths: Vec<f64>, nodes: &[usize]) -> Self {
        assert_eq!(lengths.len(), nodes.len(), "one node count per piece");
        let rule: Vec<_> = nodes.iter().map(|&n| gauss_legendre(n.max(1))).collect();
        let n = rule.iter().map(|r| r.0.len()).sum();
        Self::build(params, curvature, n, Some(Pieces { len: lengths, rule }))
    }

    fn build(params: Params, curvature: C, n: usize, pieces: Option<Pieces>) -> Self {
        let k = pieces.as_ref().map_or(n, |p| p.len.len());
        let mut s = Serpentine {
            params,
            curvature,
            elements: n,
            state: State::default(),
            pieces,
            arcs: ArcSeries::default(),
            kappa: vec![0.0; k],
            kdot: vec![0.0; k],
            shape: Shape::default(),
            delta: params.delta_rel * params.length / params.period,
            qs_cache: None,
            prev_z: None,
            prev_step: None,
            newton_iterations: 0,
            variable_steps: false,
        };
        s.reset(0.0, 0.0, 0.0, 0.0);
        s
    }

    /// Puts the COM at (x, y) with heading θ̄ at time t, at rest (zero COM velocity and
    /// zero angular momentum; the quasi-static model ignores both).
    pub fn reset(&mut self, t: f64, x: f64, y: f64, heading: f64) {
        self.qs_cache = None;
        self.prev_z = None;
        self.prev_step = None;
        self.update_shape(t);
        let omega = -self.shape.j_shape / self.shape.inertia;
        self.state = State { t, x, y, heading, vb: [0.0; 2], omega, ang_mom: 0.0 };
    }

    /// Forgets the multistep history, so that the next full-inertia step starts afresh
    /// (backward Euler): call where the drive's rate jumps, which a multistep formula
    /// would smear over the steps that straddle it.
    pub fn restart(&mut self) {
        self.prev_step = None;
    }

    /// Forgets cached solutions; call after changing the curvature field in place.
    pub fn invalidate(&mut self) {
        self.qs_cache = None;
        self.prev_z = None;
    }

    /// The run's state, to [`restore`](Self::restore) later.
    pub fn snapshot(&self) -> SimSnapshot {
        SimSnapshot { state: self.state, qs_cache: self.qs_cache, prev_z: self.prev_z, prev_step: self.prev_step }
    }

    /// Continues from a snapshot of this simulator, exactly as the run it was taken from.
    pub fn restore(&mut self, s: &SimSnapshot) {
        self.state = s.state;
        self.qs_cache = s.qs_cache;
        self.prev_z = s.prev_z;
        self.prev_step = s.prev_step;
    }

    /// Takes the state of another body (a different resolution, say) as the start of a
    /// run: the COM state only, without this body's solver history.
    pub fn start_from(&mut self, state: State) {
        self.state = state;
        self.qs_cache = None;
        self.prev_z = None;
        self.prev_step = None;
    }

    /// Replaces the friction and inertia parameters (e.g. a perturbed plant).
    pub fn set_params(&mut self, params: Params) {
        self.params = params;
        self.delta = params.delta_rel * params.length / params.period;
        self.invalidate();
    }

    /// Body length per element.
    fn ds(&self) -> f64 {
        self.params.length / self.elements as f64
    }

    /// Computes the body-frame shape at time t (eq 4.4–4.5 with I₀).
    fn update_shape(&mut self, t: f64) {
        if self.pieces.is_some() {
            return self.update_shape_pieces(t);
        }
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2, checked just above.
            return unsafe { self.update_shape_avx2(t) };
        }
        self.update_shape_elements(t)
    }

    /// [`Self::update_shape_elements`] compiled for AVX2, so that its element-wise
    /// loops run four wide. The compiler keeps every float sum in its order, so the bits
    /// are the same.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn update_shape_avx2(&mut self, t: f64) {
        self.update_shape_elements(t)
    }

    #[inline(always)]
    fn update_shape_elements(&mut self, t: f64) {
        let n = self.elements;
        let ds = self.ds();
        self.curvature.fill(t, &mut self.kappa, &mut self.kdot);
        let sh = &mut self.shape;
        for v in [&mut sh.th, &mut sh.ct, &mut sh.st, &mut sh.rx, &mut sh.ry, &mut sh.wx, &mut sh.wy] {
            v.resize(n, 0.0);
        }
        // Every loop below runs over slices cut to n, so that the compiler drops the
        // bounds checks. The running sums are serial, and a float add takes 4 cycles,
        // so each loop of them holds nothing else: the element-wise work before them
        // vectorises.
        // Tangent angle and its rate at midpoints: exact for element-wise constant κ.
        let h = 0.5 * ds;
        for v in sh.inc.iter_mut() {
            v.resize(n, 0.0);
        }
        let [hk, dk, hkd, dkd] = &mut sh.inc;
        let (hk, dk, hkd, dkd) = (&mut hk[..n], &mut dk[..n], &mut hkd[..n], &mut dkd[..n]);
        let (kappa, kdot) = (&self.kappa[..n], &self.kdot[..n]);
        for i in 0..n {
            (hk[i], dk[i], hkd[i], dkd[i]) = (h * kappa[i], ds * kappa[i], h * kdot[i], ds * kdot[i]);
        }
        let (mut acc, mut accd) = (0.0, 0.0);
        let (mut mean, mut meand) = (0.0, 0.0);
        let (th, thd) = (&mut sh.th[..n], &mut sh.wx[..n]); // θ_t stashed in wx until the second pass
        for i in 0..n {
            (th[i], thd[i]) = (acc + hk[i], accd + hkd[i]);
            acc += dk[i];
            accd += dkd[i];
            mean += th[i];
            meand += thd[i];
        }
        mean /= n as f64;
        meand /= n as f64;
        // Angles about the mean, and their sines and cosines LANES at a time.
        for (th, thd) in sh.th.iter_mut().zip(sh.wx.iter_mut()) {
            *th -= mean;
            *thd -= meand;
        }
        sines_and_cosines(&sh.th, &mut sh.st, &mut sh.ct);
        // Positions and shape velocities: midpoint-rule antiderivatives, then mean zero.
        let [ix, iy, iqx, iqy] = &mut sh.inc;
        let (ix, iy, iqx, iqy) = (&mut ix[..n], &mut iy[..n], &mut iqx[..n], &mut iqy[..n]);
        let (c, s, thd) = (&sh.ct[..n], &sh.st[..n], &sh.wx[..n]);
        for i in 1..n {
            ix[i] = h * (c[i - 1] + c[i]);
            iy[i] = h * (s[i - 1] + s[i]);
            // θ_t · X_s^⊥ with X_s^⊥ = (−sin θ, cos θ).
            iqx[i] = h * (-thd[i - 1] * s[i - 1] + -thd[i] * s[i]);
            iqy[i] = h * (thd[i - 1] * c[i - 1] + thd[i] * c[i]);
        }
        let (mut p, mut m) = ([0.0; 4], [0.0; 4]);
        let (rx, ry, wx, wy) = (&mut sh.rx[..n], &mut sh.ry[..n], &mut sh.wx[..n], &mut sh.wy[..n]);
        (rx[0], ry[0], wx[0], wy[0]) = (0.0, 0.0, 0.0, 0.0);
        for i in 1..n {
            p = [p[0] + ix[i], p[1] + iy[i], p[2] + iqx[i], p[3] + iqy[i]];
            (rx[i], ry[i], wx[i], wy[i]) = (p[0], p[1], p[2], p[3]);
            m = [m[0] + p[0], m[1] + p[1], m[2] + p[2], m[3] + p[3]];
        }
        let inv = 1.0 / n as f64;
        centre(sh, m.map(|v| v * inv), |_| ds);
    }

    /// [`Self::update_shape`] on [`Pieces`]: θ is linear along each piece, so the
    /// position and the shape velocity at every node are closed-form arcs (see
    /// [`ArcSeries`]), exact but for rounding; the means, the inertia and J_shape are
    /// the nodes' weighted sums, the same quadrature as the friction's.
    fn update_shape_pieces(&mut self, t: f64) {
        let Some(pc) = self.pieces.as_ref() else { return };
        let n = self.elements;
        self.curvature.fill(t, &mut self.kappa, &mut self.kdot);
        let sh = &mut self.shape;
        for v in [&mut sh.th, &mut sh.ct, &mut sh.st, &mut sh.rx, &mut sh.ry, &mut sh.wx, &mut sh.wy, &mut sh.gw] {
            v.resize(n, 0.0);
        }
        // y = κσ at each node and at each piece's end, then the arc integrals there.
        let arcs = &mut self.arcs;
        arcs.y.clear();
        for (j, &l) in pc.len.iter().enumerate() {
            let kl = self.kappa[j] * l;
            let start = arcs.y.len();
            arcs.y.extend(pc.rule[j].0.iter().map(|&x| kl * x));
            arcs.y.push(kl);
            if kl.abs() > ArcSeries::Y_MAX {
                arcs.exact.push(start..arcs.y.len());
            }
        }
        arcs.evaluate();
        let length: f64 = pc.len.iter().sum();
        // Mean tangent angle and its rate, exactly: θ is linear on each piece.
        let (mut th0, mut thd0, mut mean, mut meand) = (0.0, 0.0, 0.0, 0.0);
        for (j, &l) in pc.len.iter().enumerate() {
            mean += l * (th0 + 0.5 * l * self.kappa[j]);
            meand += l * (thd0 + 0.5 * l * self.kdot[j]);
            th0 += l * self.kappa[j];
            thd0 += l * self.kdot[j];
        }
        let (mean, meand) = (mean / length, meand / length);
        // Walk the pieces from the tail with angles about the mean: X and W (the shape
        // velocity I₀[(θ_t − mean) X_s^⊥] before its mean is removed) at each node.
        // With M₀ = ∫₀^σ e^{iκσ'} dσ' and M₁ = ∫₀^σ σ' e^{iκσ'} dσ':
        // X(σ) = X₀ + e^{iθ₀}·M₀, W(σ) = W₀ + i·e^{iθ₀}·(θ_t0·M₀ + κ_t·M₁).
        let (mut th0, mut thd0) = (-mean, -meand);
        let (mut x0, mut y0, mut wx0, mut wy0) = (0.0, 0.0, 0.0, 0.0);
        let (mut mx, mut my, mut mwx, mut mwy) = (0.0, 0.0, 0.0, 0.0);
        let g = self.params.gravity;
        let (mut a, mut i) = (0, 0);
        for (j, &l) in pc.len.iter().enumerate() {
            let (k, kd) = (self.kappa[j], self.kdot[j]);
            let (sa, ca) = sin_cos(th0);
            let (xs, ws) = &pc.rule[j];
            let nodes = xs.len();
            for q in 0..=nodes {
                let (y, sig) = (arcs.y[a], l * if q < nodes { xs[q] } else { 1.0 });
                let m0 = [sig * arcs.a[a], sig * y * arcs.b[a]];
                let m1 = [sig * sig * arcs.c[a], sig * sig * y * arcs.d[a]];
                let (ex, ey) = (ca * m0[0] - sa * m0[1], sa * m0[0] + ca * m0[1]);
                let w = [thd0 * m0[0] + kd * m1[0], thd0 * m0[1] + kd * m1[1]];
                // i·e^{iθ₀}·w = (−Im, Re) of e^{iθ₀}·w.
                let (wx, wy) = (-(sa * w[0] + ca * w[1]), ca * w[0] - sa * w[1]);
                // e^{iy} = 1 + iy·∫₀¹ e^{iyu} du.
                let (cy, sy) = (1.0 - y * y * arcs.b[a], y * arcs.a[a]);
                a += 1;
                if q == nodes {
                    x0 += ex;
                    y0 += ey;
                    wx0 += wx;
                    wy0 += wy;
                    break;
                }
                let wgt = l * ws[q];
                sh.th[i] = th0 + k * sig;
                sh.ct[i] = ca * cy - sa * sy;
                sh.st[i] = sa * cy + ca * sy;
                sh.rx[i] = x0 + ex;
                sh.ry[i] = y0 + ey;
                sh.wx[i] = wx0 + wx;
                sh.wy[i] = wy0 + wy;
                sh.gw[i] = wgt;
                mx += wgt * sh.rx[i];
                my += wgt * sh.ry[i];
                mwx += wgt * sh.wx[i];
                mwy += wgt * sh.wy[i];
                i += 1;
            }
            th0 += k * l;
            thd0 += kd * l;
        }
        let inv = 1.0 / length;
        // The weights leave the shape while it is centred (no copy), then come back
        // scaled by g for the friction sums.
        let mut w = std::mem::take(&mut sh.gw);
        centre(sh, [mx * inv, my * inv, mwx * inv, mwy * inv], |i| w[i]);
        for v in w.iter_mut() {
            *v *= g;
        }
        sh.gw = w;
    }

    /// Net friction force and torque (per unit line density) for body-frame COM velocity
    /// (vx, vy) and rotation rate om, with the analytic Jacobian. The same bits on every
    /// x86-64, with or without AVX (see [`Vector`]).
    fn balance(&self, z: [f64; 3]) -> Balance {
        self.balance_with(z, true)
    }

    /// [`Self::balance`], or without `jac` its net force and torque alone (the same
    /// bits, for about a third of the work) with the Jacobian left zero.
    fn balance_with(&self, z: [f64; 3], jac: bool) -> Balance {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the processor has AVX, checked just above.
            return unsafe {
                if jac {
                    self.balance_avx::<true>(z)
                } else {
                    self.balance_avx::<false>(z)
                }
            };
        }
        if jac {
            self.balance_in::<V4, true>(z)
        } else {
            self.balance_in::<V4, false>(z)
        }
    }

    /// [`Self::balance`] compiled for AVX.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn balance_avx<const JAC: bool>(&self, z: [f64; 3]) -> Balance {
        self.balance_in::<x86::Avx, JAC>(z)
    }

    /// The balance in vectors `V`; without `JAC` its Jacobian is left zero.
    #[inline(always)]
    fn balance_in<V: Vector, const JAC: bool>(&self, z: [f64; 3]) -> Balance {
        if self.pieces.is_some() {
            let s = self.balance_sums::<V, true, JAC>(z);
            return Balance {
                f: [s[0], s[1], s[2]],
                jac: [[s[3], s[4], s[5]], [s[6], s[7], s[8]], [s[9], s[10], s[11]]],
            };
        }
        let ds = self.ds();
        let s = self.balance_sums::<V, false, JAC>(z).map(|v| ds * v);
        Balance { f: [s[0], s[1], s[2]], jac: [[s[3], s[4], s[5]], [s[6], s[7], s[8]], [s[9], s[10], s[11]]] }
    }

    /// The body sums of [`Self::balance_in`] (without ds on equal elements).
    #[inline(always)]
    fn balance_sums<V: Vector, const WEIGHTED: bool, const JAC: bool>(&self, z: [f64; 3]) -> [f64; 12] {
        let p = &self.params;
        let d2 = V::splat(self.delta * self.delta);
        let zero = V::splat(0.0);
        let (mu_f, mu_b, mu_t) = (V::splat(p.mu_f), V::splat(p.mu_b), V::splat(p.mu_t));
        let (sh, g) = (&self.shape, p.gravity);
        // One loop per (law, symmetry) pair, so that no branch is left in the element loop.
        match (p.law, p.mu_f == p.mu_b) {
            (FrictionLaw::Hu, true) => body_sums::<V, WEIGHTED, JAC>(sh, z, g, |g, at, an| {
                local_friction(FrictionLaw::Hu, g, mu_f, zero, mu_t, at, an, d2)
            }),
            (FrictionLaw::Hu, false) => body_sums::<V, WEIGHTED, JAC>(sh, z, g, |g, at, an| {
                let (mu_l, dmu_l) = heaviside_mu(mu_f, mu_b, at, d2);
                local_friction(FrictionLaw::Hu, g, mu_l, dmu_l, mu_t, at, an, d2)
            }),
            (FrictionLaw::MaxDissipation, sym) => {
                let d2_law = d2 * V::splat(p.mu_f.min(p.mu_b).min(p.mu_t).powi(2));
                body_sums::<V, WEIGHTED, JAC>(sh, z, g, |g, at, an| {
                    let (mu_l, dmu_l) = if sym { (mu_f, zero) } else { heaviside_mu(mu_f, mu_b, at, d2) };
                    local_friction(FrictionLaw::MaxDissipation, g, mu_l, dmu_l, mu_t, at, an, d2_law)
                })
            }
        }
    }

    /// Solves R(z) = inertia terms − friction = 0 for z = (Vbx, Vby, Ω) by damped Newton.
    /// With `inert = None` the balance is quasi-static; with Some((dt, vb0, j0)) it is a
    /// backward-Euler step from body-frame velocity vb0 and angular momentum j0.
    fn solve(&mut self, z: [f64; 3], inert: Option<(f64, [f64; 2], f64)>) -> [f64; 3] {
        let step = inert.map(|(dt, vb0, j0)| Step::Physical { dt, vb0, j0 });
        let (z1, converged) = self.solve_once(z, step);
        if converged || inert.is_some() {
            return z1;
        }
        self.pseudo_transient(z)
    }

    /// The quasi-static balance by pseudo-transient continuation, for when Newton from
    /// the guess does not converge: a very anisotropic law can make the residual shrink
    /// towards infinite velocity, so Newton runs away. Relaxing instead along
    /// m·dV/dτ = F, IdΩ/dτ = τ_f by implicit steps (no Coriolis terms, so the rest
    /// point is F = 0 itself), with growing dτ, reaches the root's basin first.
    fn pseudo_transient(&mut self, mut z: [f64; 3]) -> [f64; 3] {
        let mut tau = 1e-3 * self.params.period;
        for k in 0..400 {
            let (zt, ok) = self.solve_once(z, Some(Step::Pseudo { dt: tau, z0: z }));
            if ok {
                z = zt;
                tau *= 2.0;
            } else {
                tau *= 0.25;
            }
            if k % 4 == 3 {
                let (zq, done) = self.solve_once(z, None);
                if done {
                    return zq;
                }
            }
        }
        z
    }

    /// One damped-Newton solve of [`Self::solve`]'s residual, with the inertia terms of
    /// `step` if any, and whether it converged.
    fn solve_once(&mut self, z: [f64; 3], step: Option<Step>) -> ([f64; 3], bool) {
        let m = self.params.length;
        let (inertia, js) = (self.shape.inertia, self.shape.j_shape);
        let residual = |b: &Balance, z: &[f64; 3]| -> ([f64; 3], [[f64; 3]; 3]) {
            let mut r = [-b.f[0], -b.f[1], -b.f[2]];
            let mut j = b.jac.map(|row| row.map(|x| -x));
            if let Some(Step::Pseudo { dt, z0 }) = step {
                // m(V − V0)/dτ and I(Ω − Ω0)/dτ alone.
                r[0] += m * (z[0] - z0[0]) / dt;
                r[1] += m * (z[1] - z0[1]) / dt;
                r[2] += inertia * (z[2] - z0[2]) / dt;
                j[0][0] += m / dt;
                j[1][1] += m / dt;
                j[2][2] += inertia / dt;
            } else if let Some(Step::Physical { dt, vb0, j0 }) = step {
                // m(V − V0)/dt + m Ω V^⊥, V^⊥ = (−Vy, Vx); (IΩ + Js − J0)/dt.
                r[0] += m * (z[0] - vb0[0]) / dt - m * z[2] * z[1];
                r[1] += m * (z[1] - vb0[1]) / dt + m * z[2] * z[0];
                r[2] += (inertia * z[2] + js - j0) / dt;
                j[0][0] += m / dt;
                j[0][1] += -m * z[2];
                j[0][2] += -m * z[1];
                j[1][0] += m * z[2];
                j[1][1] += m / dt;
                j[1][2] += m * z[0];
                j[2][2] += inertia / dt;
            }
            (r, j)
        };
        self.damped_newton(z, |this, z, jac| {
            let (r, j) = residual(&this.balance_with(*z, jac), z);
            (r, jac.then_some(j))
        })
    }

    /// Quasi-static body-frame (Vbx, Vby, Ω) at time t.
    fn quasi_static_at(&mut self, t: f64, guess: [f64; 3]) -> [f64; 3] {
        if let Some((tc, z)) = self.qs_cache {
            if tc == t {
                return z;
            }
        }
        self.update_shape(t);
        let z = self.solve(guess, None);
        self.qs_cache = Some((t, z));
        z
    }

    /// Advances the state by dt.
    pub fn step(&mut self, dt: f64) {
        match self.params.inertia {
            Inertia::QuasiStatic => self.step_quasi_static(dt),
            Inertia::Full => self.step_full(dt),
        }
    }

    fn step_quasi_static(&mut self, dt: f64) {
        let s0 = self.state;
        let guess = [s0.vb[0], s0.vb[1], s0.omega];
        let z1 = self.quasi_static_at(s0.t, guess);
        // Newton guesses extrapolated from the previous step's start.
        let lin = |a: [f64; 3], b: [f64; 3], f: f64| {
            [a[0] + f * (a[0] - b[0]), a[1] + f * (a[1] - b[1]), a[2] + f * (a[2] - b[2])]
        };
        let g2 = self.prev_z.map_or(z1, |p| lin(z1, p, 0.5));
        let z2 = self.quasi_static_at(s0.t + 0.5 * dt, g2);
        let z4 = self.quasi_static_at(s0.t + dt, lin(z2, z1, 1.0));
        self.prev_z = Some(z1);
        // RK4 on (x, y, θ̄) with dX̄/dt = R(θ̄)·Vb(t), dθ̄/dt = Ω(t).
        let lab = |th: f64, z: &[f64; 3]| {
            let (s, c) = th.sin_cos();
            [c * z[0] - s * z[1], s * z[0] + c * z[1], z[2]]
        };
        let k1 = lab(s0.heading, &z1);
        let k2 = lab(s0.heading + 0.5 * dt * k1[2], &z2);
        let k3 = lab(s0.heading + 0.5 * dt * k2[2], &z2);
        let k4 = lab(s0.heading + dt * k3[2], &z4);
        let inc = |a: usize| dt / 6.0 * (k1[a] + 2.0 * k2[a] + 2.0 * k3[a] + k4[a]);
        self.state = State {
            t: s0.t + dt,
            x: s0.x + inc(0),
            y: s0.y + inc(1),
            heading: s0.heading + inc(2),
            vb: [z4[0], z4[1]],
            omega: z4[2],
            ang_mom: self.shape.inertia * z4[2] + self.shape.j_shape,
        };
    }

    fn step_full(&mut self, dt: f64) {
        let s0 = self.state;
        let t1 = s0.t + dt;
        let (sn0, cs0) = s0.heading.sin_cos();
        let v0 = rot(cs0, sn0, s0.vb);
        // ω = dt / (the step behind): 1 for equal steps, where the coefficients below
        // are BDF2's 3, 4, 1 and 2dt exactly.
        let omega = self.prev_step.and_then(|p| {
            if (p.dt - dt).abs() <= 1e-12 * dt {
                Some(1.0)
            } else {
                self.variable_steps.then_some(dt / p.dt)
            }
        });
        self.update_shape(t1);
        self.qs_cache = None;
        self.state = match (self.prev_step, omega) {
            // BDF2 once a step is behind us (second order).
            (Some(p), Some(om)) => {
                let guess = if om == 1.0 {
                    [2.0 * v0[0] - p.v[0], 2.0 * v0[1] - p.v[1], 2.0 * s0.omega - p.omega]
                } else {
                    [v0[0] + om * (v0[0] - p.v[0]), v0[1] + om * (v0[1] - p.v[1]), s0.omega + om * (s0.omega - p.omega)]
                };
                let c = Bdf2::new(om, dt);
                let w = self.solve_bdf2(guess, &c, &s0, v0, &p);
                let heading = c.advance(s0.heading, p.heading, w[2]);
                let (sn, cs) = heading.sin_cos();
                State {
                    t: t1,
                    x: c.advance(s0.x, p.x, w[0]),
                    y: c.advance(s0.y, p.y, w[1]),
                    heading,
                    vb: rot(cs, -sn, [w[0], w[1]]),
                    omega: w[2],
                    ang_mom: self.shape.inertia * w[2] + self.shape.j_shape,
                }
            }
            // Backward Euler to start (and after a change of step or a restart).
            _ => {
                let cur = [s0.vb[0], s0.vb[1], s0.omega];
                let guess = match self.prev_z {
                    Some(p) => [2.0 * cur[0] - p[0], 2.0 * cur[1] - p[1], 2.0 * cur[2] - p[2]],
                    None => cur,
                };
                self.prev_z = Some(cur);
                let z = self.solve(guess, Some((dt, s0.vb, s0.ang_mom)));
                let heading = s0.heading + dt * z[2];
                let (s, c) = heading.sin_cos();
                State {
                    t: t1,
                    x: s0.x + dt * (c * z[0] - s * z[1]),
                    y: s0.y + dt * (s * z[0] + c * z[1]),
                    heading,
                    vb: [z[0], z[1]],
                    omega: z[2],
                    ang_mom: self.shape.inertia * z[2] + self.shape.j_shape,
                }
            }
        };
        self.prev_step =
            Some(Prev { dt, x: s0.x, y: s0.y, heading: s0.heading, v: v0, omega: s0.omega, ang_mom: s0.ang_mom });
    }

    /// One BDF2 step in the lab frame: solves for w = (V₁, Ω₁) with
    /// m(3V₁ − 4V₀ + V₋₁)/(2dt) = R(θ₁)F_b, (3J₁ − 4J₀ + J₋₁)/(2dt) = τ,
    /// θ₁ = (4θ₀ − θ₋₁ + 2dt·Ω₁)/3 (with equal steps; [`Bdf2`] in general), by damped
    /// Newton with the analytic Jacobian.
    // Matrix entries read best as j[i][k], as in the equations.
    #[allow(clippy::needless_range_loop)]
    fn solve_bdf2(&mut self, w: [f64; 3], c: &Bdf2, s0: &State, v0: [f64; 2], p: &Prev) -> [f64; 3] {
        let m = self.params.length;
        let (inertia, js) = (self.shape.inertia, self.shape.j_shape);
        let ct = c.h2 / c.a1;
        let eval = |this: &Self, w: &[f64; 3], want_jac: bool| -> ([f64; 3], Option<[[f64; 3]; 3]>) {
            let th = c.advance(s0.heading, p.heading, w[2]);
            let (sn, cs) = th.sin_cos();
            let vb = rot(cs, -sn, [w[0], w[1]]);
            let b = this.balance_with([vb[0], vb[1], w[2]], want_jac);
            let fl = rot(cs, sn, [b.f[0], b.f[1]]);
            let mut r = [0.0; 3];
            for k in 0..2 {
                r[k] = m * c.difference(w[k], v0[k], p.v[k]) / c.h2 - fl[k];
            }
            r[2] = c.difference(inertia * w[2] + js, s0.ang_mom, p.ang_mom) / c.h2 - b.f[2];
            if !want_jac {
                return (r, None);
            }
            // R·M·Rᵀ for the velocity block.
            let mv = [[b.jac[0][0], b.jac[0][1]], [b.jac[1][0], b.jac[1][1]]];
            let rm = |i: usize, j: usize| -> f64 {
                // (R M)[i][j]
                let rrow = if i == 0 { [cs, -sn] } else { [sn, cs] };
                rrow[0] * mv[0][j] + rrow[1] * mv[1][j]
            };
            let rmrt = |i: usize, j: usize| -> f64 {
                let rtcol = if j == 0 { [cs, -sn] } else { [sn, cs] };
                rm(i, 0) * rtcol[0] + rm(i, 1) * rtcol[1]
            };
            // ∂G/∂θ with G = R F_b(Rᵀ V): R (Jr F_b − M_V Jr V_b), Jr v = (−v_y, v_x).
            let jf = [-b.f[1], b.f[0]];
            let jv = [-vb[1], vb[0]];
            let inner = [jf[0] - (mv[0][0] * jv[0] + mv[0][1] * jv[1]), jf[1] - (mv[1][0] * jv[0] + mv[1][1] * jv[1])];
            let dg_dth = rot(cs, sn, inner);
            let mo = rot(cs, sn, [b.jac[0][2], b.jac[1][2]]);
            // τ_V·Rᵀ and τ_V·(−Jr V_b).
            let tv = [b.jac[2][0], b.jac[2][1]];
            let tvr = [tv[0] * cs - tv[1] * sn, tv[0] * sn + tv[1] * cs];
            let dt_dth = -(tv[0] * jv[0] + tv[1] * jv[1]);
            let mut j = [[0.0; 3]; 3];
            for i in 0..2 {
                for k in 0..2 {
                    j[i][k] = -rmrt(i, k) + if i == k { c.a1 * m / c.h2 } else { 0.0 };
                }
                j[i][2] = -(mo[i] + ct * dg_dth[i]);
            }
            j[2][0] = -tvr[0];
            j[2][1] = -tvr[1];
            j[2][2] = c.a1 * inertia / c.h2 - (b.jac[2][2] + ct * dt_dth);
            (r, Some(j))
        };
        self.damped_newton(w, eval).0
    }

    /// Damped Newton on a residual of (V, Ω), shared by both integrators. Backtracking
    /// on the residual norm keeps it safe near the kinks of the (regularised) Coulomb
    /// law; a tiny step lands within its own square of the root and is taken without
    /// one more evaluation. `eval(z, jac)` gives the residual, and its Jacobian when
    /// `jac`. Counts iterations in `newton_iterations`.
    fn damped_newton(
        &mut self,
        mut z: [f64; 3],
        eval: impl Fn(&Self, &[f64; 3], bool) -> ([f64; 3], Option<[[f64; 3]; 3]>),
    ) -> ([f64; 3], bool) {
        let length = self.params.length;
        let scale = self.params.gravity * length * self.params.mu_f.max(self.params.mu_t).max(self.params.mu_b);
        let norm = |r: &[f64; 3]| (r[0] * r[0] + r[1] * r[1] + (r[2] / length).powi(2)).sqrt();
        let tiny_v = 1e-9 * length / self.params.period;
        let tiny_w = 1e-9 / self.params.period;
        // A full step below this all but always lands within the tolerance (on the
        // §4.2.3 robot 98.7 % of them did, and none above 10⁻³ L/T), so it
        // is tried without the Jacobian, which is then evaluated only if it is needed.
        // The iterates are the same either way; only the work differs.
        let (likely_v, likely_w) = (1e5 * tiny_v, 1e5 * tiny_w);
        let (mut r, mut j) = eval(self, &z, true);
        let mut rn = norm(&r);
        for _ in 0..60 {
            if rn <= 1e-8 * scale {
                return (z, true);
            }
            self.newton_iterations += 1;
            let jac = match j {
                Some(j) => j,
                None => match eval(self, &z, true) {
                    (_, Some(j)) => j,
                    _ => break,
                },
            };
            let Some(dz) = solve3(&jac, &r) else { break };
            if (dz[0].abs() + dz[1].abs()) <= tiny_v && dz[2].abs() <= tiny_w {
                return ([z[0] - dz[0], z[1] - dz[1], z[2] - dz[2]], true);
            }
            let likely = (dz[0].abs() + dz[1].abs()) <= likely_v && dz[2].abs() <= likely_w;
            let mut step = 1.0;
            let mut accepted = false;
            for _ in 0..30 {
                let trial = [z[0] - step * dz[0], z[1] - step * dz[1], z[2] - step * dz[2]];
                let (rt, jt) = eval(self, &trial, !(likely && step == 1.0));
                let tn = norm(&rt);
                if tn < rn || step < 1e-6 {
                    (z, r, j, rn) = (trial, rt, jt, tn);
                    accepted = true;
                    break;
                }
                step *= 0.5;
            }
            if !accepted {
                break;
            }
        }
        (z, rn <= 1e-8 * scale)
    }

    /// Runs `steps` steps of dt.
    pub fn run(&mut self, steps: usize, dt: f64) {
        for _ in 0..steps {
            self.step(dt);
        }
    }

    /// Lab-frame positions of the element midpoints at the current state.
    pub fn body_points(&mut self) -> Vec<[f64; 2]> {
        let st = self.state;
        self.update_shape(st.t);
        self.qs_cache = None;
        let (s, c) = st.heading.sin_cos();
        (0..self.elements)
            .map(|i| {
                let (rx, ry) = (self.shape.rx[i], self.shape.ry[i]);
                [st.x + c * rx - s * ry, st.y + s * rx + c * ry]
            })
            .collect()
    }

    /// Net friction force and torque at the current shape for a body-frame velocity z
    /// (exposed for the finite-difference Jacobian test).
    pub fn friction_and_jacobian(&mut self, t: f64, z: [f64; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
        self.update_shape(t);
        self.qs_cache = None;
        let b = self.balance(z);
        (b.f, b.jac)
    }
}

/// The coefficients of a BDF2 step of h after a step of h/ω: the derivative at the
/// new time is (a1·y₁ − a0·y₀ + am·y₋₁)/h2 with a1 = 1 + 2ω, a0 = (1 + ω)², am = ω²,
/// h2 = (1 + ω)h. With ω = 1 these are 3, 4, 1 and 2h exactly, so equal steps round
/// as the fixed-step formula did.
struct Bdf2 {
    a1: f64,
    a0: f64,
    am: f64,
    h2: f64,
}

impl Bdf2 {
    fn new(omega: f64, h: f64) -> Bdf2 {
        Bdf2 { a1: 1.0 + 2.0 * omega, a0: (1.0 + omega) * (1.0 + omega), am: omega * omega, h2: (1.0 + omega) * h }
    }

    /// h2 times the derivative at the new time.
    fn difference(&self, y1: f64, y0: f64, ym: f64) -> f64 {
        self.a1 * y1 - self.a0 * y0 + self.am * ym
    }

    /// y₁ from y₀, y₋₁ and its derivative at the new time.
    fn advance(&self, y0: f64, ym: f64, rate: f64) -> f64 {
        (self.a0 * y0 - self.am * ym + self.h2 * rate) / self.a1
    }
}

/// The integrals ∫₀¹ e^{iyu} du = a + i·y·b and ∫₀¹ u·e^{iyu} du = c + i·y·d of many
/// y at once (the arcs of [`Serpentine::update_shape_pieces`]): a, b, c, d are even in
/// y, so their Taylor series in y² (terms (−1)ⁿ/(2n+1)!, (−1)ⁿ/(2n+2)!,
/// (−1)ⁿ/((2n)!(2n+2)), (−1)ⁿ/((2n+1)!(2n+3))) have no cancellation at small y, and
/// with 13 terms their remainder is below 10⁻¹⁹ for |y| ≤ [`Self::Y_MAX`]; the loops
/// over the y have no dependence, so they vectorise. Beyond Y_MAX, [`Self::exact`].
#[derive(Clone, Debug, Default)]
struct ArcSeries {
    y: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    d: Vec<f64>,
    /// Ranges of y of pieces beyond Y_MAX, for [`Self::exact`]; emptied by `evaluate`.
    exact: Vec<std::ops::Range<usize>>,
}

/// Terms of [`ArcSeries`].
const ARC_TERMS: usize = 13;
const ARC_SERIES: [[f64; ARC_TERMS]; 4] = arc_series();

const fn arc_series() -> [[f64; ARC_TERMS]; 4] {
    let mut out = [[0.0; ARC_TERMS]; 4];
    let (mut n, mut fact_even, mut sign) = (0, 1.0, 1.0);
    while n < ARC_TERMS {
        // fact_even = (2n)!.
        let m = 2.0 * n as f64;
        let fact_odd = fact_even * (m + 1.0);
        out[0][n] = sign / fact_odd;
        out[1][n] = sign / (fact_odd * (m + 2.0));
        out[2][n] = sign / (fact_even * (m + 2.0));
        out[3][n] = sign / (fact_odd * (m + 3.0));
        fact_even = fact_odd * (m + 2.0);
        sign = -sign;
        n += 1;
    }
    out
}

impl ArcSeries {
    /// Largest |y| of the series.
    const Y_MAX: f64 = 2.0;

    /// a, b, c, d of every y by the series.
    fn evaluate(&mut self) {
        let n = self.y.len();
        for (out, coef) in [&mut self.a, &mut self.b, &mut self.c, &mut self.d].into_iter().zip(&ARC_SERIES) {
            out.resize(n, 0.0);
            for (o, &y) in out.iter_mut().zip(&self.y) {
                let y2 = y * y;
                let mut acc = coef[ARC_TERMS - 1];
                for &k in coef[..ARC_TERMS - 1].iter().rev() {
                    acc = acc * y2 + k;
                }
                *o = acc;
            }
        }
        for r in std::mem::take(&mut self.exact) {
            for i in r {
                self.exact(i);
            }
        }
    }

    /// Entry i by the closed forms where |y| ≥ 1 (below, the series is exact).
    fn exact(&mut self, i: usize) {
        let y = self.y[i];
        if y.abs() < 1.0 {
            return;
        }
        let (sy, cy) = sin_cos(y);
        let iy = 1.0 / y;
        let iy2 = iy * iy;
        self.a[i] = sy * iy;
        self.b[i] = (1.0 - cy) * iy2;
        self.c[i] = (cy + y * sy - 1.0) * iy2;
        self.d[i] = (sy - y * cy) * iy2 * iy;
    }
}

/// Gauss–Legendre nodes on (0, 1), increasing, and their weights (summing to 1): the
/// roots of P_n by Newton from Tricomi's estimate, to rounding.
fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let (mut x, mut w) = (vec![0.0; n], vec![0.0; n]);
    for i in 0..n {
        let mut r = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            // P_n(r) and P_n'(r) by the three-term recurrence.
            let (mut p0, mut p1) = (1.0, r);
            for k in 2..=n {
                let kf = k as f64;
                (p0, p1) = (p1, ((2.0 * kf - 1.0) * r * p1 - (kf - 1.0) * p0) / kf);
            }
            dp = n as f64 * (r * p1 - p0) / (r * r - 1.0);
            let dr = p1 / dp;
            r -= dr;
            if dr.abs() < 1e-16 {
                break;
            }
        }
        // Roots come largest first; (1 − r)/2 on (0, 1) increases with i.
        x[i] = 0.5 * (1.0 - r);
        w[i] = 1.0 / ((1.0 - r * r) * dp * dp);
    }
    (x, w)
}

/// Solves the 3×3 system a·x = b by Gaussian elimination with partial pivoting.
// Gaussian elimination reads best with explicit row and column indices.
#[allow(clippy::needless_range_loop)]
fn solve3(a: &[[f64; 3]; 3], b: &[f64; 3]) -> Option<[f64; 3]> {
    let mut m =
        [[a[0][0], a[0][1], a[0][2], b[0]], [a[1][0], a[1][1], a[1][2], b[1]], [a[2][0], a[2][1], a[2][2], b[2]]];
    for col in 0..3 {
        let piv = (col..3).max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs()))?;
        if m[piv][col].abs() < 1e-300 {
            return None;
        }
        m.swap(col, piv);
        for row in col + 1..3 {
            let f = m[row][col] / m[col][col];
            for k in col..4 {
                m[row][k] -= f * m[col][k];
            }
        }
    }
    let mut x = [0.0; 3];
    for row in (0..3).rev() {
        let mut v = m[row][3];
        for k in row + 1..3 {
            v -= m[row][k] * x[k];
        }
        x[row] = v / m[row][row];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// The no-lateral-slip speed of a body carrying κ = (ε/L)cos(2π(k s/L + t/T)).
///
/// With no lateral slip every point moves along its own tangent, so (inextensible
/// body) the body slides along a fixed track at one speed U. A material point s then
/// sits at track arclength σ = s + σ₀(t) and keeps the track's curvature, so
/// κ(s, t) = K(s + σ₀(t)); the wave's phase k(s + σ₀)/L must then be k s/L + t/T, i.e.
/// σ₀ = (L/k)·t/T: the body advances one wavelength λ = L/k of arclength per period,
/// towards the head. The track's tangent angle is ψ(σ) = ψ₀ + A sin(2πσ/λ) with
/// A = ε/(2πk), so one wavelength of track spans the chord
/// ∫₀^λ (cos ψ, sin ψ) dσ = λ·J₀(A)·(cos ψ₀, sin ψ₀). After one period the body
/// sits one track period further on, so the COM advances λ·J₀(A) per period:
///
/// v = (L / (k T))·J₀(ε / (2πk)).
pub fn no_slip_speed(epsilon: f64, wavenumber: f64, length: f64, period: f64) -> f64 {
    length / (wavenumber * period) * bessel_j0(epsilon / (TAU * wavenumber))
}

/// J₀(x) by its power series (ample for |x| < 10).
pub fn bessel_j0(x: f64) -> f64 {
    let q = -0.25 * x * x;
    let (mut term, mut sum) = (1.0, 1.0);
    for m in 1..60 {
        term *= q / (m as f64 * m as f64);
        sum += term;
        if term.abs() < 1e-17 * sum.abs().max(1e-300) {
            break;
        }
    }
    sum
}

/// Elements used for a design: its `simulation.body_points`. An element that straddles
/// a segment boundary carries the overlap-weighted mean of the two curvatures, so the
/// tangent angle stays exact at element ends.
pub fn elements_for(d: &Design) -> usize {
    d.simulation.body_points.max(8)
}

/// Friction and inertia parameters of a design. The friction is the skin's effective
/// coefficients when the design has a skin, else `[friction]` ([`super::friction::ground`]).
pub fn params_for(d: &Design) -> Option<Params> {
    let Body::Planar(p) = &d.body else { return None };
    let g = super::friction::ground(d);
    Some(Params {
        length: p.length(),
        period: d.waveform.period,
        mu_f: g.mu_f,
        mu_b: g.mu_b,
        mu_t: g.mu_t,
        gravity: d.environment.gravity,
        inertia: d.simulation.inertia,
        law: d.simulation.friction_law,
        delta_rel: 1e-3,
    })
}

/// A pressure law: fills the path pressures (Pa) and their rates (Pa/s) at time t.
pub type PressureLaw = Box<dyn Fn(f64, &mut [f64], &mut [f64]) + Send + Sync>;

/// The curvature field of a planar design: either the prescribed wave, or the routing
/// table plus the pressure waveform plus K_b.
pub enum DesignCurvature {
    Wave(CurvatureWave),
    Pressure(Pneumatic<PressureLaw>),
}

impl Curvature for DesignCurvature {
    #[inline(always)]
    fn fill(&self, t: f64, kappa: &mut [f64], kdot: &mut [f64]) {
        match self {
            DesignCurvature::Wave(w) => w.fill(t, kappa, kdot),
            DesignCurvature::Pressure(p) => p.fill(t, kappa, kdot),
        }
    }
}

/// Builds the simulator of a planar design (`None` for other families, or a pressure
/// drive without an air-path map).
pub fn for_design(d: &Design, map: Option<&super::airpath::AirPathMap>) -> Option<Serpentine<DesignCurvature>> {
    with_elements(d, map, elements_for(d))
}

/// [`for_design`] on `n` elements instead of the design's `simulation.body_points`.
pub fn with_elements(
    d: &Design,
    map: Option<&super::airpath::AirPathMap>,
    n: usize,
) -> Option<Serpentine<DesignCurvature>> {
    let Body::Planar(p) = &d.body else { return None };
    let params = params_for(d)?;
    let n = n.max(8);
    let curvature = match d.waveform.kind {
        WaveKind::Curvature => DesignCurvature::Wave(CurvatureWave::new(
            d.waveform.epsilon?,
            d.waveform.wavenumber?,
            params.length,
            params.period,
            n,
        )),
        WaveKind::PiecewiseLinear | WaveKind::Sinusoidal => {
            let Some(super::airpath::AirPathMap::Planar(map)) = map else { return None };
            let drive = super::waveform::PressureDrive::planar(&d.waveform, p.paths)?;
            let rows: Vec<Vec<usize>> = map.modules.iter().map(|m| m.chamber_paths.clone()).collect();
            let coupling = PressureCoupling::new(&map.layout, &rows, p.paths, p.module_length, p.link_length, p.k_b, n);
            DesignCurvature::Pressure(Pneumatic { coupling, drive: pressure_law(drive) })
        }
        _ => return None,
    };
    Some(Serpentine::new(params, curvature, n))
}

/// [`for_design`] on the body's pieces of constant curvature: `nodes` Gauss–Legendre
/// nodes per segment and ⌈nodes/3⌉ per link (a link is short and straight; one node
/// there moves the §4.2.3 robot's pose by well under the segments' error). `None`
/// unless the body is driven by pressures (a curvature wave is not piecewise constant).
pub fn with_gauss(
    d: &Design,
    map: Option<&super::airpath::AirPathMap>,
    nodes: usize,
) -> Option<Serpentine<DesignCurvature>> {
    let Body::Planar(p) = &d.body else { return None };
    let params = params_for(d)?;
    if !matches!(d.waveform.kind, WaveKind::PiecewiseLinear | WaveKind::Sinusoidal) {
        return None;
    }
    let Some(super::airpath::AirPathMap::Planar(map)) = map else { return None };
    let drive = super::waveform::PressureDrive::planar(&d.waveform, p.paths)?;
    let rows: Vec<Vec<usize>> = map.modules.iter().map(|m| m.chamber_paths.clone()).collect();
    let (coupling, lengths) =
        PressureCoupling::on_pieces(&map.layout, &rows, p.paths, p.module_length, p.link_length, p.k_b);
    let counts: Vec<usize> = lengths.iter().map(|&(_, link)| if link { nodes.div_ceil(3) } else { nodes }).collect();
    let lengths = lengths.into_iter().map(|(l, _)| l).collect();
    let curvature = DesignCurvature::Pressure(Pneumatic { coupling, drive: pressure_law(drive) });
    Some(Serpentine::on_pieces(params, curvature, lengths, &counts))
}

/// The design's own pressure law: every path's pressure and rate at t.
fn pressure_law(drive: super::waveform::PressureDrive) -> PressureLaw {
    Box::new(move |t, pr, pd| {
        for (k, (p, r)) in pr.iter_mut().zip(pd.iter_mut()).enumerate() {
            (*p, *r) = drive.pressure_and_rate(k + 1, t);
        }
    })
}

/// Runs a planar design for its `simulation.periods` and summarizes the motion (`None`
/// for other families). The run is capped at 200 000 steps so that a build stays fast
/// whatever the design asks; `Summary::periods` says how many periods were used.
pub fn predict(d: &Design, map: Option<&super::airpath::AirPathMap>) -> Option<Summary> {
    let mut sim = for_design(d, map)?;
    let steps = d.simulation.steps_per_period.min(100_000);
    let periods = d.simulation.periods.min((200_000 / steps).max(2));
    Some(simulate(&mut sim, periods, steps).summary)
}

/// What a run predicts, for model.json and `snakec simulate`.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub periods: usize,
    pub froude: f64,
    /// COM speed over the last half of the run (whole periods), m/s.
    pub speed: f64,
    /// Mean turning rate dθ̄/dt over the same periods, rad/s (positive = left, CCW).
    pub turning_rate: f64,
    /// Direction of travel relative to the body's heading, rad (0 = head first).
    pub travel_vs_heading: f64,
}

/// Samples of one run: the state at each step.
pub struct Run {
    pub samples: Vec<State>,
    pub summary: Summary,
}

/// Runs a simulator for `periods` periods with `steps` steps each, recording every step.
pub fn simulate<C: Curvature>(sim: &mut Serpentine<C>, periods: usize, steps: usize) -> Run {
    let periods = periods.max(1);
    let steps = steps.max(1);
    let dt = sim.params.period / steps as f64;
    let mut samples = Vec::with_capacity(periods * steps + 1);
    samples.push(sim.state);
    let mut starts = vec![sim.state];
    for _ in 0..periods {
        for _ in 0..steps {
            sim.step(dt);
            samples.push(sim.state);
        }
        starts.push(sim.state);
    }
    let summary = summarize(&starts, sim.params);
    Run { samples, summary }
}

/// Speed and turning rate from the states at whole periods, over the last half of them
/// (the first half absorbs the start-up transient).
pub fn summarize(starts: &[State], p: Params) -> Summary {
    let n = starts.len() - 1;
    let first = n / 2;
    let (a, b) = (starts[first], starts[n]);
    let span = (n - first) as f64 * p.period;
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let mid_heading = 0.5 * (a.heading + b.heading);
    let dir = dy.atan2(dx) - mid_heading;
    Summary {
        periods: n,
        froude: p.froude(),
        speed: (dx * dx + dy * dy).sqrt() / span,
        turning_rate: (b.heading - a.heading) / span,
        travel_vs_heading: (dir + std::f64::consts::PI).rem_euclid(TAU) - std::f64::consts::PI,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::Side;

    fn params(mu: (f64, f64, f64), inertia: Inertia) -> Params {
        Params {
            length: 1.0,
            period: 1.0,
            mu_f: mu.0,
            mu_b: mu.1,
            mu_t: mu.2,
            gravity: 9.81,
            inertia,
            law: FrictionLaw::Hu,
            delta_rel: 1e-3,
        }
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        // Both laws, with μ_f ≠ μ_b so that the smoothed switch between them counts too.
        for law in [FrictionLaw::Hu, FrictionLaw::MaxDissipation] {
            let p = Params { law, ..params((1.0, 1.5, 2.0), Inertia::QuasiStatic) };
            let mut sim = Serpentine::new(p, CurvatureWave::new(6.0, 1.3, 1.0, 1.0, 48), 48);
            let z = [0.07, -0.03, 0.2];
            let (_, jac) = sim.friction_and_jacobian(0.17, z);
            for c in 0..3 {
                let h = 1e-7;
                let mut zp = z;
                let mut zm = z;
                zp[c] += h;
                zm[c] -= h;
                let (fp, _) = sim.friction_and_jacobian(0.17, zp);
                let (fm, _) = sim.friction_and_jacobian(0.17, zm);
                for r in 0..3 {
                    let fd = (fp[r] - fm[r]) / (2.0 * h);
                    assert!(
                        (fd - jac[r][c]).abs() <= 1e-5 * (1.0 + fd.abs()),
                        "{law:?}: J[{r}][{c}] = {} vs fd {fd}",
                        jac[r][c]
                    );
                }
            }
        }
    }

    #[test]
    fn the_avx2_shape_update_gives_the_same_bits() {
        // 45 elements, so that no loop's length is a multiple of the vector width.
        let mut plain =
            Serpentine::new(params((1.0, 1.5, 2.0), Inertia::Full), CurvatureWave::new(6.0, 1.3, 1.0, 1.0, 45), 45);
        plain.update_shape_elements(0.37);
        let bits = |sh: &Shape| {
            let arrays = [&sh.th, &sh.ct, &sh.st, &sh.rx, &sh.ry, &sh.wx, &sh.wy];
            let mut v: Vec<u64> = arrays.iter().flat_map(|a| a.iter().map(|x| x.to_bits())).collect();
            v.extend([sh.inertia.to_bits(), sh.j_shape.to_bits()]);
            v
        };
        let want = bits(&plain.shape);
        assert!(plain.shape.inertia > 0.0 && want.len() == 7 * 45 + 2);
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            let mut avx =
                Serpentine::new(params((1.0, 1.5, 2.0), Inertia::Full), CurvatureWave::new(6.0, 1.3, 1.0, 1.0, 45), 45);
            // SAFETY: the processor has AVX2.
            unsafe { avx.update_shape_avx2(0.37) };
            assert_eq!(bits(&avx.shape), want);
        }
    }

    #[test]
    fn the_vector_implementations_give_the_same_bits() {
        // Every law and symmetry, 45 elements so that the last group is partial.
        for law in [FrictionLaw::Hu, FrictionLaw::MaxDissipation] {
            for mu in [(1.0, 1.5, 2.0), (1.0, 1.0, 1.5)] {
                let p = Params { law, ..params(mu, Inertia::QuasiStatic) };
                let mut sim = Serpentine::new(p, CurvatureWave::new(6.0, 1.3, 1.0, 1.0, 45), 45);
                sim.update_shape(0.17);
                let z = [0.07, -0.03, 0.2];
                let bits = |b: Balance| [b.f, b.jac[0], b.jac[1], b.jac[2]].map(|r| r.map(f64::to_bits));
                let want = bits(sim.balance_in::<Plain, true>(z));
                assert_eq!(bits(sim.balance_in::<V4, true>(z)), want, "{law:?} {mu:?}");
                #[cfg(target_arch = "x86_64")]
                if std::arch::is_x86_feature_detected!("avx") {
                    // SAFETY: the processor has AVX.
                    assert_eq!(bits(unsafe { sim.balance_avx::<true>(z) }), want, "{law:?} {mu:?} (AVX)");
                }
                // The force alone has the same bits as with the Jacobian, and no Jacobian.
                let force = bits(Balance { jac: [[0.0; 3]; 3], f: sim.balance(z).f });
                assert_eq!(bits(sim.balance_in::<Plain, false>(z)), force, "{law:?} {mu:?}");
                assert_eq!(bits(sim.balance_with(z, false)), force, "{law:?} {mu:?}");
            }
        }
    }

    #[test]
    fn the_shape_sines_have_the_same_bits_everywhere() {
        let th: Vec<f64> = (0..45).map(|i| (i as f64 - 20.0) * 0.37).collect();
        type Fill<'a> = &'a dyn Fn(&[f64], &mut [f64], &mut [f64]);
        let run = |f: Fill| {
            let (mut s, mut c) = (vec![0.0; 45], vec![0.0; 45]);
            f(&th, &mut s, &mut c);
            (s.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), c.iter().map(|v| v.to_bits()).collect::<Vec<_>>())
        };
        let want = run(&|t, s, c| sines_and_cosines_in::<Plain>(t, s, c));
        assert_eq!(run(&|t, s, c| sines_and_cosines_in::<V4>(t, s, c)), want);
        assert_eq!(run(&|t, s, c| sines_and_cosines(t, s, c)), want);
    }

    #[test]
    fn the_two_laws_agree_along_the_axes_and_differ_between() {
        // Pure sliding along t̂ or n̂ meets μ_l or μ_t under both laws; at 45° the law of
        // maximum dissipation turns the force further towards the high-friction axis.
        let (g, ml, mt, d2) = (9.81, 0.3, 0.6, 0.0);
        for law in [FrictionLaw::Hu, FrictionLaw::MaxDissipation] {
            let along = local_friction(law, g, ml, 0.0, mt, 1.0, 0.0, d2);
            let across = local_friction(law, g, ml, 0.0, mt, 0.0, -2.0, d2);
            assert!((along[0] + g * ml).abs() < 1e-12 && along[1].abs() < 1e-12, "{law:?}");
            assert!((across[1] - g * mt).abs() < 1e-12 && across[0].abs() < 1e-12, "{law:?}");
        }
        let hu = local_friction(FrictionLaw::Hu, g, ml, 0.0, mt, 1.0, 1.0, d2);
        let md = local_friction(FrictionLaw::MaxDissipation, g, ml, 0.0, mt, 1.0, 1.0, d2);
        assert!((hu[1] / hu[0] - mt / ml).abs() < 1e-12);
        assert!((md[1] / md[0] - (mt / ml).powi(2)).abs() < 1e-12);
        // The max-dissipation force lies on the friction ellipse.
        assert!(((md[0] / ml).powi(2) + (md[1] / mt).powi(2) - g * g).abs() < 1e-9);
    }

    #[test]
    fn shape_has_zero_mean_position_and_angle() {
        let p = params((1.0, 1.0, 2.0), Inertia::QuasiStatic);
        let mut sim = Serpentine::new(p, CurvatureWave::new(7.0, 1.0, 1.0, 1.0, 64), 64);
        sim.update_shape(0.3);
        let n = 64.0;
        let sh = &sim.shape;
        assert!(sh.rx.iter().sum::<f64>().abs() / n < 1e-12);
        assert!(sh.ry.iter().sum::<f64>().abs() / n < 1e-12);
        assert!(sh.th.iter().sum::<f64>().abs() / n < 1e-12);
        // Inextensible: neighbouring midpoints are one element apart (chord ≤ arc).
        for i in 1..64 {
            let d = ((sh.rx[i] - sh.rx[i - 1]).powi(2) + (sh.ry[i] - sh.ry[i - 1]).powi(2)).sqrt();
            assert!(d <= 1.0 / n + 1e-12 && d > 0.95 / n);
        }
    }

    /// Chambers LP, LD, RP, RD and Table 2.1's first two rows: two modules.
    fn two_module_routing() -> ([ChamberPos; 4], Vec<Vec<usize>>) {
        let layout = [
            ChamberPos { side: Side::Left, segment: 0 },
            ChamberPos { side: Side::Left, segment: 1 },
            ChamberPos { side: Side::Right, segment: 0 },
            ChamberPos { side: Side::Right, segment: 1 },
        ];
        (layout, vec![vec![3, 2, 1, 4], vec![2, 1, 4, 3]])
    }

    #[test]
    fn routing_table_sets_each_segment_curvature() {
        // Table 2.1, chambers LP, LD, RP, RD; 2 modules of 80 mm with a 4 mm link, 4 mm
        // elements so every segment is whole elements.
        let (layout, rows) = two_module_routing();
        let kb = 5.8e-5;
        let c = PressureCoupling::new(&layout, &rows, 4, 0.080, 0.004, kb, 41);
        let p = [10e3, 20e3, 40e3, 80e3];
        let (mut k, mut kd) = (vec![0.0; 41], vec![0.0; 41]);
        c.apply(&p, &[0.0; 4], &mut k, &mut kd);
        // Module 1 proximal: left = path 3, right = path 1; distal: left 2, right 4.
        // Module 2 proximal: left 2, right 4; distal: left 1, right 3. The link is straight.
        let expect = |e: usize| match e {
            0..=9 => -kb * (p[2] - p[0]),
            10..=19 => -kb * (p[1] - p[3]),
            20 => 0.0,
            21..=30 => -kb * (p[1] - p[3]),
            _ => -kb * (p[0] - p[2]),
        };
        for (e, &ke) in k.iter().enumerate().take(41) {
            assert!((ke - expect(e)).abs() < 1e-9, "element {e}: {ke} vs {}", expect(e));
        }
    }

    /// A two-module pneumatic body (the layout and routing above, L = 164 mm) on equal
    /// elements or on its pieces with `nodes` Gauss nodes, with steady pressures whose
    /// rates are not zero, so that the shape velocity counts too.
    fn two_modules(elements: Option<usize>, nodes: usize, inertia: Inertia) -> Serpentine<Pneumatic<PressureLaw>> {
        let (layout, rows) = two_module_routing();
        let kb = 0.058e-3;
        let p = Params { length: 0.164, ..params((1.0, 1.0, 1.5), inertia) };
        let drive: PressureLaw = Box::new(|t, pr, pd| {
            for k in 0..4 {
                let ph = TAU * (t + k as f64 / 4.0);
                pr[k] = 200e3 * (1.0 + ph.sin());
                pd[k] = 200e3 * TAU * ph.cos();
            }
        });
        match elements {
            Some(n) => {
                let coupling = PressureCoupling::new(&layout, &rows, 4, 0.080, 0.004, kb, n);
                Serpentine::new(p, Pneumatic { coupling, drive }, n)
            }
            None => {
                let (coupling, pieces) = PressureCoupling::on_pieces(&layout, &rows, 4, 0.080, 0.004, kb);
                let counts: Vec<usize> = pieces.iter().map(|_| nodes).collect();
                let lengths = pieces.iter().map(|&(l, _)| l).collect();
                Serpentine::on_pieces(p, Pneumatic { coupling, drive }, lengths, &counts)
            }
        }
    }

    #[test]
    fn gauss_legendre_integrates_polynomials_to_degree_2n_minus_1() {
        for n in 1..=10 {
            let (x, w) = gauss_legendre(n);
            assert!(x.windows(2).all(|p| p[0] < p[1]) && x[0] > 0.0 && x[n - 1] < 1.0);
            for k in 0..2 * n {
                let q: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(k as i32)).sum();
                assert!((q - 1.0 / (k as f64 + 1.0)).abs() < 1e-14, "n {n}, x^{k}: {q}");
            }
        }
    }

    #[test]
    fn arc_series_is_the_closed_forms_and_the_limit() {
        // ∫₀¹ e^{iyu} du = (e^{iy} − 1)/(iy) and ∫₀¹ u e^{iyu} du = (e^{iy}(1 − iy) − 1)/y².
        let ys = [-2.0, -1.3, -0.4, 0.05, 0.7, 1.0, 1.9, 2.0];
        let mut arcs = ArcSeries { y: ys.to_vec(), ..ArcSeries::default() };
        arcs.evaluate();
        for (i, &y) in ys.iter().enumerate() {
            let (s, c) = (y.sin(), y.cos());
            let m0 = [s / y, (1.0 - c) / y];
            let m1 = [(c + y * s - 1.0) / (y * y), (s - y * c) / (y * y)];
            let tol = 1e-15 / (y * y).min(1.0);
            assert!((arcs.a[i] - m0[0]).abs() < tol && (y * arcs.b[i] - m0[1]).abs() < tol, "y {y}");
            assert!((arcs.c[i] - m1[0]).abs() < tol && (y * arcs.d[i] - m1[1]).abs() < tol, "y {y}");
        }
        // Beyond the series' range the closed forms take over; at y → 0 the limits
        // 1, 1/2, 1/2, 1/3 of a, b, c, d.
        let mut far = ArcSeries { y: vec![3.5, 1e-9], ..ArcSeries::default() };
        far.exact.push(0..1);
        far.evaluate();
        assert!((far.a[0] - 3.5f64.sin() / 3.5).abs() < 1e-15);
        assert!((far.d[0] - (3.5f64.sin() - 3.5 * 3.5f64.cos()) / 3.5f64.powi(3)).abs() < 1e-15);
        let lim = [far.a[1], far.b[1], far.c[1], far.d[1]];
        assert!(lim.iter().zip([1.0, 0.5, 0.5, 1.0 / 3.0]).all(|(v, w)| (v - w).abs() < 1e-15), "{lim:?}");
    }

    #[test]
    fn arcs_converge_to_fine_equal_elements() {
        // The same body on its pieces with Gauss nodes and on 3280 elements of 0.05 mm
        // (second order, so within ~1e-7 of the limit).
        let mut fine = two_modules(Some(3280), 0, Inertia::QuasiStatic);
        let t = 0.23;
        let (fs, ts) = (9.81 * 0.164, 9.81 * 0.164 * 0.05);
        let off = |a: [f64; 3], b: [f64; 3]| {
            ((a[0] - b[0]).abs() / fs).max((a[1] - b[1]).abs() / fs).max((a[2] - b[2]).abs() / ts)
        };
        // Sliding well away from zero slip everywhere, the friction integrand is smooth
        // on each piece: Gauss converges spectrally (8 and 16 nodes agree to 1e-10).
        let z = [0.3, 0.05, 0.5];
        let (ff, jf) = fine.friction_and_jacobian(t, z);
        let at = |n: usize| two_modules(None, n, Inertia::QuasiStatic).friction_and_jacobian(t, z);
        let ((f4, _), (f8, j8), (f16, _)) = (at(4), at(8), at(16));
        assert!(off(f16, f8) < 1e-10, "{f8:?} {f16:?}");
        assert!(off(f8, ff) < 1e-6 && off(f4, ff) < 1e-5, "{f4:?} {f8:?} vs {ff:?}");
        for r in 0..3 {
            let s = jf[r].iter().map(|v| v.abs()).fold(0.0, f64::max);
            assert!((0..3).all(|c| (j8[r][c] - jf[r][c]).abs() < 1e-5 * s), "{:?} vs {:?}", j8[r], jf[r]);
        }
        // Slow sliding, where the slip passes near zero somewhere along the body (the
        // regularised unit vector turns within δ): slower, but to the same limit.
        let z = [0.011, -0.004, 0.09];
        let (ff, _) = fine.friction_and_jacobian(t, z);
        let (f32, _) = two_modules(None, 32, Inertia::QuasiStatic).friction_and_jacobian(t, z);
        assert!(off(f32, ff) < 1e-4, "{f32:?} vs {ff:?}");
        // The shape integrals are exact arcs: 4 nodes meet the fine elements' limit.
        let arcs = two_modules(None, 4, Inertia::QuasiStatic);
        assert_eq!(arcs.elements, 5 * 4);
        // Both at t = 0, where the arcs body was reset.
        fine.friction_and_jacobian(0.0, z);
        let (sa, sf) = (&arcs.shape, &fine.shape);
        assert!((sa.inertia / sf.inertia - 1.0).abs() < 1e-6, "I {} vs {}", sa.inertia, sf.inertia);
        assert!((sa.j_shape / sf.j_shape - 1.0).abs() < 1e-5, "Js {} vs {}", sa.j_shape, sf.j_shape);
        // Zero weighted mean position and angle.
        let w: Vec<f64> = sa.gw.iter().map(|g| g / 9.81).collect();
        let mean = |v: &[f64]| v.iter().zip(&w).map(|(a, b)| a * b).sum::<f64>() / 0.164;
        assert!(mean(&sa.rx).abs() < 1e-15 && mean(&sa.ry).abs() < 1e-15 && mean(&sa.th).abs() < 1e-15);
    }

    #[test]
    fn arcs_jacobian_and_vector_bits() {
        let mut sim = two_modules(None, 3, Inertia::QuasiStatic);
        let z = [0.02, -0.01, 0.3];
        let (_, jac) = sim.friction_and_jacobian(0.41, z);
        for c in 0..3 {
            let h = 1e-7;
            let (mut zp, mut zm) = (z, z);
            zp[c] += h;
            zm[c] -= h;
            let (fp, _) = sim.friction_and_jacobian(0.41, zp);
            let (fm, _) = sim.friction_and_jacobian(0.41, zm);
            for r in 0..3 {
                let fd = (fp[r] - fm[r]) / (2.0 * h);
                assert!((fd - jac[r][c]).abs() <= 1e-5 * (1.0 + fd.abs()), "J[{r}][{c}] = {} vs fd {fd}", jac[r][c]);
            }
        }
        // 15 nodes: the last lane group is partial.
        let bits = |b: Balance| [b.f, b.jac[0], b.jac[1], b.jac[2]].map(|r| r.map(f64::to_bits));
        let want = bits(sim.balance_in::<Plain, true>(z));
        assert_eq!(bits(sim.balance_in::<V4, true>(z)), want);
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the processor has AVX.
            assert_eq!(bits(unsafe { sim.balance_avx::<true>(z) }), want);
        }
        assert_eq!(bits(sim.balance_with(z, false)), bits(Balance { jac: [[0.0; 3]; 3], f: sim.balance(z).f }));
    }

    #[test]
    fn variable_step_bdf2_is_second_order() {
        // Full inertia on a smooth drive, steps alternating h and h/2 (ω = 1/2 and 2)
        // after a restart: halving h must cut the error about fourfold.
        let run = |pairs: usize, variable: bool| {
            let mut sim = two_modules(None, 3, Inertia::Full);
            sim.variable_steps = variable;
            let h = 1.0 / (1.5 * pairs as f64);
            for _ in 0..pairs {
                sim.step(h);
                sim.step(0.5 * h);
            }
            sim.state
        };
        let reference = {
            let mut sim = two_modules(None, 3, Inertia::Full);
            sim.run(6000, 1.0 / 6000.0);
            sim.state
        };
        let err = |s: State| ((s.x - reference.x).powi(2) + (s.y - reference.y).powi(2)).sqrt();
        let (e1, e2, e3) = (err(run(20, true)), err(run(40, true)), err(run(80, true)));
        assert!(e1 / e2 > 3.0 && e2 / e3 > 3.0, "errors {e1:e}, {e2:e}, {e3:e}");
        // Without the variable-step formula every change of step restarts with backward
        // Euler: first order.
        let (b2, b3) = (err(run(40, false)), err(run(80, false)));
        assert!(b2 / b3 < 2.5 && b3 > 3.0 * e3, "restarting: {b2:e}, {b3:e}");
    }

    #[test]
    fn bessel_j0_known_values() {
        // Abramowitz & Stegun Table 9.1.
        assert!((bessel_j0(1.0) - 0.765_197_686_6).abs() < 1e-9);
        assert!((bessel_j0(2.0) - 0.223_890_779_1).abs() < 1e-9);
        assert!(bessel_j0(2.404_825_557_7).abs() < 1e-9);
    }

    #[test]
    fn sin_cos_matches_the_library() {
        // Across many quadrants, including their edges and both signs.
        let mut worst: f64 = 0.0;
        for i in -200_000..=200_000 {
            let x = i as f64 * 1.3e-4 + if i % 7 == 0 { 1e-9 } else { 0.0 };
            let (s, c) = sin_cos(x);
            let (se, ce) = x.sin_cos();
            worst = worst.max((s - se).abs()).max((c - ce).abs());
            // The lanes round as f64 does, bit for bit.
            let (vs, vc) = sin_cos(V4::splat(x));
            assert_eq!((vs.lanes()[3].to_bits(), vc.lanes()[3].to_bits()), (s.to_bits(), c.to_bits()), "{x}");
        }
        for &x in &[0.0, -0.0, std::f64::consts::FRAC_PI_4, std::f64::consts::PI, 1e3, -1e5] {
            let (s, c) = sin_cos(x);
            let (se, ce) = f64::sin_cos(x);
            worst = worst.max((s - se).abs()).max((c - ce).abs());
        }
        assert!(worst <= 4.5e-16, "{worst:e}");
    }

    #[test]
    fn solve3_solves() {
        let a = [[2.0, 1.0, 0.0], [1.0, 3.0, 1.0], [0.0, 1.0, 4.0]];
        let x = solve3(&a, &[3.0, 5.0, 5.0]).unwrap();
        for (v, e) in x.iter().zip([1.0, 1.0, 1.0]) {
            assert!((v - e).abs() < 1e-12);
        }
    }
}
