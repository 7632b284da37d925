//! The gait metrics of planar sweeps (model/locomotion.rs): the sweep resolution against
//! a converged run, the symmetries the serpentine model must keep, the scaling laws of
//! the p·dV work, and the metrics through `snakec sweep` (§3.3's steering is held by
//! tests/simulate_cli.rs).

mod common;

use common::{root, scratch, snakec};
use snakec_core::design::Design;
use snakec_core::diag::Sources;
use snakec_core::model::locomotion::{self, Gait, Resolution};

fn design(file: &str, sets: &[&str]) -> Design {
    let path = root().join("designs").join(file);
    let mut sources = Sources::default();
    let id = sources.add(path.display().to_string(), std::fs::read_to_string(&path).unwrap());
    let ov: Vec<_> = sets.iter().map(|s| sources.add("--set", s.to_string())).collect();
    let (d, diags) = snakec_core::design::load(&sources, id, &ov);
    d.unwrap_or_else(|| panic!("{file} {sets:?}: {diags:?}"))
}

fn gait(file: &str, sets: &[&str]) -> Gait {
    locomotion::gait(&design(file, sets), &Resolution::SWEEP).expect("a planar design has a gait")
}

const SIN: &str = "waveform.kind=\"sinusoidal\"";

#[test]
fn the_sweep_resolution_is_within_one_percent_of_the_converged_speed() {
    // The check behind Resolution::SWEEP: every case a sweep is likely to cross (both
    // wave directions, both skins, more modules, a slow and a fast drive, steering
    // either way, no inertia, the other friction law, a prescribed curvature wave),
    // against 42 elements a module and 2048 steps a period after two periods.
    let cases: &[(&str, &[&str])] = &[
        ("snake6.toml", &[]),
        ("snake6.toml", &["waveform.phase=\"lead\""]),
        ("snake6.toml", &["skin.arrangement=\"CA\""]),
        ("snake6.toml", &["planar.modules=10"]),
        ("snake6.toml", &["waveform.amplitude=\"15 psi\"", "waveform.period=\"2 s\""]),
        ("snake6.toml", &["skin.arrangement=\"CA\"", "waveform.amplitude=\"29 psi\"", "waveform.period=\"0.6 s\""]),
        (
            "snake6.toml",
            &[SIN, "waveform.amplitude=\"138 kPa\"", "waveform.steer=\"left\"", "waveform.bias=\"15 kPa\""],
        ),
        (
            "snake6.toml",
            &[SIN, "waveform.amplitude=\"100 kPa\"", "waveform.steer=\"right\"", "waveform.bias=\"30 kPa\""],
        ),
        ("snake6.toml", &["simulation.inertia=\"quasi-static\""]),
        ("snake6.toml", &["simulation.friction_law=\"max-dissipation\""]),
        ("hu2009.toml", &[]),
    ];
    let mut worst: f64 = 0.0;
    for (file, sets) in cases {
        let d = design(file, sets);
        let sweep = locomotion::gait(&d, &Resolution::SWEEP).unwrap();
        let converged = locomotion::gait(&d, &Resolution::CONVERGED).unwrap();
        let err = (sweep.speed / converged.speed - 1.0).abs();
        worst = worst.max(err);
        assert!(err < 0.01, "{file} {sets:?}: speed {} vs converged {}", sweep.speed, converged.speed);
        // The turning rate within 2 % of itself, or of a turn of 1 % of the speed over
        // the body length for a gait that goes straight.
        let length = match &d.body {
            snakec_core::design::Body::Planar(p) => p.length(),
            _ => unreachable!(),
        };
        let scale = (0.02 * converged.turning_rate.abs()).max(0.01 * converged.speed / length);
        assert!(
            (sweep.turning_rate - converged.turning_rate).abs() < scale,
            "{file} {sets:?}: turning {} vs converged {}",
            sweep.turning_rate,
            converged.turning_rate
        );
        assert!((sweep.travel_angle - converged.travel_angle).abs() < 0.01, "{file} {sets:?}: travel angle");
    }
    eprintln!("largest speed error of the sweep resolution: {:.3} %", 100.0 * worst);
}

#[test]
fn lag_and_lead_mirror_each_other() {
    // Reversing the wave reverses the motion: the same speed, travel turned by π
    // (head first becomes tail first), and the same pressures, so the same work.
    let lag = gait("snake6.toml", &[]);
    let lead = gait("snake6.toml", &["waveform.phase=\"lead\""]);
    assert!((lag.speed / lead.speed - 1.0).abs() < 1e-6, "{} vs {}", lag.speed, lead.speed);
    let turned = (lag.travel_angle - lead.travel_angle).rem_euclid(std::f64::consts::TAU);
    assert!(
        (turned - std::f64::consts::PI).abs() < 1e-4,
        "travel angles {} and {}",
        lag.travel_angle,
        lead.travel_angle
    );
    assert!(lag.travel_angle.abs() < std::f64::consts::FRAC_PI_2, "lag goes head first: {}", lag.travel_angle);
    assert!((lag.work_per_cycle.unwrap() / lead.work_per_cycle.unwrap() - 1.0).abs() < 1e-12);
    // Without a bias the gait goes straight.
    assert!(lag.turning_rate.abs() < 1e-3 * lag.speed / 0.5, "turning {}", lag.turning_rate);
}

#[test]
fn the_work_scales_with_the_pressure_squared_and_with_k_b() {
    // ΔV ∝ K_b·Δp and p ∝ p_m, so W ∝ K_b·p_m² (the bias scaled with p_m).
    let w = |sets: &[&str]| {
        let d = design("snake6.toml", sets);
        let map = snakec_core::model::airpath::compile(&d).unwrap();
        locomotion::work_per_cycle(&d, &map).unwrap()
    };
    let base = w(&[SIN, "waveform.amplitude=\"60 kPa\"", "waveform.steer=\"left\"", "waveform.bias=\"10 kPa\""]);
    let double = w(&[SIN, "waveform.amplitude=\"120 kPa\"", "waveform.steer=\"left\"", "waveform.bias=\"20 kPa\""]);
    let stiff = w(&[
        SIN,
        "waveform.amplitude=\"60 kPa\"",
        "waveform.steer=\"left\"",
        "waveform.bias=\"10 kPa\"",
        "planar.k_b=\"0.116 1/(kPa m)\"",
    ]);
    assert!(base > 0.0);
    assert!((double / base - 4.0).abs() < 1e-9, "x2 pressure: {}", double / base);
    assert!((stiff / base - 2.0).abs() < 1e-9, "x2 K_b: {}", stiff / base);
    // The period does not enter the work per cycle.
    let slow = w(&[
        SIN,
        "waveform.amplitude=\"60 kPa\"",
        "waveform.steer=\"left\"",
        "waveform.bias=\"10 kPa\"",
        "waveform.period=\"3 s\"",
    ]);
    assert!((slow / base - 1.0).abs() < 1e-9);
}

#[test]
fn planar_sweeps_report_the_gait_by_default() {
    let dir = scratch("locomotion-sweep");
    let out = dir.join("gait.csv");
    let o = snakec()
        .args([
            "sweep",
            "designs/snake6.toml",
            "--vary",
            "waveform.bias=0kPa..20kPa:10kPa",
            "--set",
            "waveform.steer=\"left\"",
            "-o",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("waveform.bias,speed,turning_rate,travel_angle,lateral_drift,work_per_metre"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 3);
    // Each row is the gait of that design (no second model in the sweep).
    for r in &rows {
        let g = gait("snake6.toml", &["waveform.steer=\"left\"", &format!("waveform.bias=\"{} Pa\"", r[0])]);
        let want = [g.speed, g.turning_rate, g.travel_angle, g.lateral_drift, g.work_per_metre(1.0).unwrap()];
        for (got, want) in r[1..].iter().zip(want) {
            assert!((got - want).abs() <= 1e-12 * want.abs().max(1e-300), "{r:?}: {got} vs {want}");
        }
    }
    // hu2009 (a prescribed curvature wave) has a gait and no pneumatic work.
    let out = dir.join("hu.csv");
    let o = snakec()
        .args(["sweep", "designs/hu2009.toml", "--vary", "waveform.period=1s..2s:1s", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    for row in text.lines().skip(1) {
        let cells: Vec<&str> = row.split(',').collect();
        assert!(cells[1].parse::<f64>().unwrap() > 0.0, "{row}");
        assert_eq!(cells.last(), Some(&""), "{row}: no work without pressures");
    }
}
