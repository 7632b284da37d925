//! The resolution study behind `locomotion::Resolution::SWEEP`: the gait of a few snake6
//! variants at several resolutions, with the CPU time of each, beside the converged
//! reference. The figures go in docs/sweep.md.
//!
//! Usage: cargo run --release --example locomotion_resolution -- [ELEMENTS_PER_MODULE,STEPS,WARMUP ...]
use snakec_core::diag::Sources;
use snakec_core::model::locomotion::{self, Resolution};
use std::time::Instant;

fn design(file: &str, sets: &[&str]) -> snakec_core::design::Design {
    let path = format!("{}/designs/{file}", env!("CARGO_MANIFEST_DIR"));
    let mut sources = Sources::default();
    let file = sources.add(&path, std::fs::read_to_string(&path).expect("read the design"));
    let ov: Vec<_> = sets.iter().map(|s| sources.add("--set", s.to_string())).collect();
    let (d, diags) = snakec_core::design::load(&sources, file, &ov);
    d.unwrap_or_else(|| panic!("{sets:?}: {diags:?}"))
}

fn main() {
    let mut resolutions: Vec<Resolution> = std::env::args()
        .skip(1)
        .map(|a| {
            let f: Vec<&str> = a.split(',').collect();
            Resolution {
                elements_per_module: f[0].parse().expect("elements per module"),
                steps: f[1].parse().expect("steps"),
                warmup: f[2].parse().expect("warm-up periods"),
            }
        })
        .collect();
    if resolutions.is_empty() {
        resolutions.push(Resolution::SWEEP);
    }
    let cases: &[(&str, &[&str])] = &[
        ("snake6 lag RA", &[]),
        ("lead", &["waveform.phase=\"lead\""]),
        ("CA", &["skin.arrangement=\"CA\""]),
        ("10 modules", &["planar.modules=10"]),
        ("15 psi, T = 2 s", &["waveform.amplitude=\"15 psi\"", "waveform.period=\"2 s\""]),
        (
            "CA, 29 psi, 0.6 s",
            &["skin.arrangement=\"CA\"", "waveform.amplitude=\"29 psi\"", "waveform.period=\"0.6 s\""],
        ),
        (
            "sin 138 kPa, left 15 kPa",
            &[
                "waveform.kind=\"sinusoidal\"",
                "waveform.amplitude=\"138 kPa\"",
                "waveform.steer=\"left\"",
                "waveform.bias=\"15 kPa\"",
            ],
        ),
        (
            "sin 100 kPa, right 30 kPa",
            &[
                "waveform.kind=\"sinusoidal\"",
                "waveform.amplitude=\"100 kPa\"",
                "waveform.steer=\"right\"",
                "waveform.bias=\"30 kPa\"",
            ],
        ),
        ("quasi-static", &["simulation.inertia=\"quasi-static\""]),
        ("max-dissipation", &["simulation.friction_law=\"max-dissipation\""]),
    ];
    let cases = cases.iter().map(|(n, s)| ("snake6.toml", *n, *s)).chain([("hu2009.toml", "hu2009", &[][..])]);
    for (file, name, sets) in cases {
        let d = design(file, sets);
        let t = Instant::now();
        let reference = locomotion::gait(&d, &Resolution::CONVERGED).expect("gait");
        let ref_ms = t.elapsed().as_secs_f64() * 1e3;
        println!(
            "{name}: converged speed {:.6} m/s, turning {:+.5} rad/s, travel {:+.3} deg, work {:.4} J/cycle ({ref_ms:.0} ms)",
            reference.speed,
            reference.turning_rate,
            reference.travel_angle.to_degrees(),
            reference.work_per_cycle.unwrap_or(f64::NAN)
        );
        for r in &resolutions {
            let t = Instant::now();
            let reps = 5;
            let mut g = None;
            for _ in 0..reps {
                g = locomotion::gait(&d, r);
            }
            let ms = t.elapsed().as_secs_f64() * 1e3 / reps as f64;
            let g = g.expect("gait");
            println!(
                "  {:>3} el/module {:>5} steps warm-up {:.2}: speed {:.6} ({:+.3} %), turning {:+.5} ({:+.5}), {ms:.2} ms",
                r.elements_per_module,
                r.steps,
                r.warmup,
                g.speed,
                100.0 * (g.speed / reference.speed - 1.0),
                g.turning_rate,
                g.turning_rate - reference.turning_rate
            );
        }
    }
}
