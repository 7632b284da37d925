//! The serpentine model (chapter 4) against the dissertation's claims and independent
//! facts: convergence under refinement, the no-lateral-slip closed form, isotropic
//! friction and RA/CA reversal (§3.2.3). The §4.2.3 robot through the navigation
//! environment is in tests/navigation.rs.

use snakec_core::design::{FrictionLaw, Inertia};
use snakec_core::model::serpentine::{no_slip_speed, simulate, CurvatureWave, Params, Serpentine, Summary};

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

fn wave_run(eps: f64, k: f64, p: Params, n: usize, steps: usize, periods: usize) -> Summary {
    let mut s = Serpentine::new(p, CurvatureWave::new(eps, k, p.length, p.period, n), n);
    simulate(&mut s, periods, steps).summary
}

/// COM displacement (x, y) over the second period of a run.
fn displacement(inertia: Inertia, n: usize, steps: usize) -> [f64; 2] {
    let p = params((1.0, 1.5, 2.0), inertia);
    let mut s = Serpentine::new(p, CurvatureWave::new(6.0, 1.25, 1.0, 1.0, n), n);
    let run = simulate(&mut s, 2, steps);
    let (a, b) = (run.samples[steps], run.samples[2 * steps]);
    [b.x - a.x, b.y - a.y]
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

#[test]
fn displacement_per_period_converges_in_body_points() {
    for inertia in [Inertia::QuasiStatic, Inertia::Full] {
        let d: Vec<[f64; 2]> = [24, 48, 96, 192].iter().map(|&n| displacement(inertia, n, 400)).collect();
        let e: Vec<f64> = d.windows(2).map(|w| dist(w[0], w[1])).collect();
        // Second order: each halving of ds cuts the change by about 4.
        assert!(e[1] < e[0] / 2.5 && e[2] < e[1] / 2.5, "{inertia:?}: successive changes {e:?}");
        let size = (d[3][0].powi(2) + d[3][1].powi(2)).sqrt();
        assert!(e[2] < 2e-3 * size, "{inertia:?}: finest change {} of {size}", e[2]);
    }
}

#[test]
fn displacement_per_period_converges_in_time_step() {
    // Quasi-static: RK4 (fourth order for the smooth wave); full: BDF2 (second order).
    // Coarse steps for RK4, whose error is otherwise below the Newton tolerance.
    for (inertia, factor, steps) in
        [(Inertia::QuasiStatic, 4.0, [8, 16, 32, 64]), (Inertia::Full, 3.0, [50, 100, 200, 400])]
    {
        let d: Vec<[f64; 2]> = steps.iter().map(|&s| displacement(inertia, 64, s)).collect();
        let e: Vec<f64> = d.windows(2).map(|w| dist(w[0], w[1])).collect();
        eprintln!("{inertia:?}: successive changes {e:?}");
        assert!(e[1] < e[0] / factor && e[2] < e[1] / factor, "{inertia:?}: successive changes {e:?}");
        let size = (d[3][0].powi(2) + d[3][1].powi(2)).sqrt();
        assert!(e[2] < 1e-2 * size, "{inertia:?}: finest change {} of {size}", e[2]);
    }
}

#[test]
fn regularisation_does_not_set_the_answer() {
    let mut p = params((1.0, 1.5, 2.0), Inertia::QuasiStatic);
    let a = wave_run(6.0, 1.25, p, 64, 200, 4).speed;
    p.delta_rel = 1e-4;
    let b = wave_run(6.0, 1.25, p, 64, 200, 4).speed;
    assert!((a - b).abs() < 5e-3 * a, "δ 1e-3 → {a}, 1e-4 → {b}");
}

#[test]
fn no_lateral_slip_limit_matches_the_closed_form() {
    // v = (L/(kT))·J0(ε/(2πk)) as μ_t/μ_f → ∞ (derivation at serpentine::no_slip_speed).
    for (eps, k) in [(7.0, 1.0), (5.0, 1.5)] {
        let v0 = no_slip_speed(eps, k, 1.0, 1.0);
        let errs: Vec<f64> = [10.0, 100.0, 1000.0]
            .iter()
            .map(|&mt| {
                (wave_run(eps, k, params((1.0, 1.0, mt), Inertia::QuasiStatic), 96, 200, 4).speed - v0).abs() / v0
            })
            .collect();
        assert!(errs[1] < errs[0] && errs[2] < errs[1], "ε={eps} k={k}: relative errors {errs:?}");
        assert!(errs[2] < 0.01, "ε={eps} k={k}: μt/μf = 1000 is {:.2}% off {v0}", 100.0 * errs[2]);
    }
}

#[test]
fn both_friction_laws_meet_where_they_must() {
    // The two laws differ only at oblique slip. So with isotropic friction they are the
    // same model, and as μ_t/μ_f → ∞ (no lateral slip) both reach the closed form; in
    // between, maximum dissipation pushes harder across the body and goes faster.
    let run = |mu, law| wave_run(7.0, 1.0, Params { law, ..params(mu, Inertia::QuasiStatic) }, 96, 200, 4).speed;
    let (hu, md) = (FrictionLaw::Hu, FrictionLaw::MaxDissipation);
    let (a, b) = (run((1.0, 1.0, 1.0), hu), run((1.0, 1.0, 1.0), md));
    assert!((a - b).abs() < 1e-9, "isotropic: {a} vs {b}");
    let v0 = no_slip_speed(7.0, 1.0, 1.0, 1.0);
    let md_far = run((1.0, 1.0, 1000.0), md);
    assert!((md_far - v0).abs() / v0 < 0.01, "max dissipation at μt/μf = 1000: {md_far} vs {v0}");
    let (h2, m2) = (run((1.0, 1.0, 2.0), hu), run((1.0, 1.0, 2.0), md));
    assert!(m2 > h2 && m2 < v0, "1:1:2: eq 4.7 {h2}, max dissipation {m2}, no slip {v0}");
}

#[test]
fn isotropic_friction_gives_almost_no_progress() {
    for inertia in [Inertia::QuasiStatic, Inertia::Full] {
        let iso = wave_run(7.0, 1.0, params((1.0, 1.0, 1.0), inertia), 64, 200, 6).speed;
        let aniso = wave_run(7.0, 1.0, params((1.0, 1.0, 1.5), inertia), 64, 200, 6).speed;
        let no_slip = no_slip_speed(7.0, 1.0, 1.0, 1.0);
        assert!(iso < 0.15 * aniso && iso < 0.02 * no_slip, "{inertia:?}: isotropic {iso} vs 1:1:1.5 {aniso}");
    }
}

#[test]
fn ra_and_ca_like_friction_move_opposite_ways_relative_to_the_wave() {
    // The wave runs head to tail. RA skins have their largest μ^s at 90° (§3.2.3): μ_t
    // dominates. CA skins have it at 180°: a longitudinal anisotropy dominates, with the
    // low-friction direction being the wave's. Head first (travel ≈ heading) is against
    // the wave; tail first is with it.
    let ra = wave_run(7.0, 1.0, params((1.0, 1.0, 2.0), Inertia::QuasiStatic), 64, 200, 6);
    let ca = wave_run(7.0, 1.0, params((2.0, 1.0, 1.0), Inertia::QuasiStatic), 64, 200, 6);
    assert!(ra.travel_vs_heading.abs() < 0.3, "RA travels at {} rad from the heading", ra.travel_vs_heading);
    assert!(ca.travel_vs_heading.abs() > std::f64::consts::PI - 0.3, "CA travels at {} rad", ca.travel_vs_heading);
    assert!(ra.speed > 0.01 && ca.speed > 0.01);
}

#[test]
fn quasi_static_is_the_small_froude_limit() {
    let qs = wave_run(6.0, 1.25, params((1.0, 1.5, 2.0), Inertia::QuasiStatic), 64, 200, 4).speed;
    let mut full = params((1.0, 1.5, 2.0), Inertia::Full);
    let mut prev = f64::INFINITY;
    for g in [9.81, 98.1, 981.0] {
        full.gravity = g;
        let e = (wave_run(6.0, 1.25, full, 64, 400, 4).speed - qs).abs() / qs;
        assert!(e < prev, "g = {g}: {e} not below {prev}");
        prev = e;
    }
    assert!(prev < 0.02, "Fr = {:.1e}: {:.2}% from quasi-static", 1.0 / 981.0, 100.0 * prev);
}

#[test]
fn matches_an_independent_implementation_of_the_same_model() {
    // kinematic-snake 1.0.0 (Gazzola lab; Zhang et al., Nat. Commun. 2021) integrates
    // Hu & Shelley's COM equations with scipy's RK23 and unregularised friction. These
    // speeds (L/T, COM displacement over periods 2-6 from rest, ε = 7, k = 1) were
    // produced by bench/kinematic_snake_check.py in its own venv.
    let reference =
        [(0.1, (1.0, 1.5, 2.0), 0.15943), (1.0, (1.0, 1.5, 2.0), 0.15538), (0.1, (1.0, 1.0, 10.0), 0.52039)];
    for (fr, mu, v_ref) in reference {
        let mut p = params(mu, Inertia::Full);
        p.gravity = 1.0 / fr;
        let (n, steps) = (200, 800);
        let mut s = Serpentine::new(p, CurvatureWave::new(7.0, 1.0, 1.0, 1.0, n), n);
        let run = simulate(&mut s, 6, steps);
        let (a, b) = (run.samples[2 * steps], run.samples[6 * steps]);
        let v = ((b.x - a.x).powi(2) + (b.y - a.y).powi(2)).sqrt() / 4.0;
        assert!((v - v_ref).abs() < 0.01 * v_ref, "Fr {fr}, μ {mu:?}: {v} vs kinematic-snake {v_ref}");
    }
}
