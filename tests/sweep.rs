//! `snakec sweep`: tidy CSV in SI, the same rows whatever the thread count or path,
//! shards that concatenate to the whole sweep, invalid points as empty cells, plots.

mod common;

use common::{scratch, snakec};
use std::path::Path;

fn sweep(dir: &Path, name: &str, args: &[&str]) -> String {
    let out = dir.join(name);
    let o = snakec().arg("sweep").args(args).arg("-o").arg(&out).output().expect("run snakec");
    assert!(o.status.success(), "sweep failed: {}", String::from_utf8_lossy(&o.stderr));
    std::fs::read_to_string(out).unwrap()
}

const GRID: [&str; 5] = [
    "designs/spiral6.toml",
    "--vary",
    "waveform.bend=10deg..150deg:7deg",
    "--vary",
    "spiral.twist=20deg..180deg:13deg",
];

#[test]
fn header_and_values_are_si() {
    let d = scratch("sweep-si");
    let csv = sweep(
        &d,
        "a.csv",
        &["designs/spiral6.toml", "--vary", "waveform.bend=30deg..90deg:30deg", "--metric", "encapsulating_radius"],
    );
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "waveform.bend,encapsulating_radius");
    assert_eq!(lines.len(), 4);
    let bend: f64 = lines[3].split(',').next().unwrap().parse().unwrap();
    assert!((bend - 90f64.to_radians()).abs() < 1e-12, "degrees are written in radians");
    // R grows with the bend (Fig 5.17) in the sweep output too.
    let r: Vec<f64> = lines[1..].iter().map(|l| l.split(',').nth(1).unwrap().parse().unwrap()).collect();
    assert!(r[0] < r[1] && r[1] < r[2], "{r:?}");
}

#[test]
fn rows_do_not_depend_on_threads_or_validation_path() {
    let d = scratch("sweep-threads");
    let one = sweep(&d, "1.csv", &[&GRID[..], &["--threads", "1"]].concat());
    let two = sweep(&d, "2.csv", &[&GRID[..], &["--threads", "3"]].concat());
    let full = sweep(&d, "f.csv", &[&GRID[..], &["--full-validation"]].concat());
    assert_eq!(one, two);
    assert_eq!(one, full, "the fast path must give exactly what re-validating every point gives");
    assert_eq!(one.lines().count(), 1 + 21 * 13);
    // The arm's setters too, including a pose entry.
    let arm = [
        "designs/arm2.toml",
        "--vary",
        "arm.cable_offset=5mm..12mm:1mm",
        "--vary",
        "poses.3.direction.1=0deg..300deg:60deg",
        "--metric",
        "tip_x",
        "--metric",
        "cable_contraction",
    ];
    let fast = sweep(&d, "af.csv", &arm);
    let full = sweep(&d, "al.csv", &[&arm[..], &["--full-validation"]].concat());
    assert_eq!(fast, full);
}

/// The fast path keeps each check's verdict while the fields it reads stay put, and
/// takes the encapsulating radius from per-value tables: over a grid where the pipe
/// check (radius, outermost), the drive limit (bend × EI) and the radius kernel all
/// change, for both handednesses, its rows are exactly the re-validated ones.
#[test]
fn kept_verdicts_and_radius_tables_give_the_re_validated_rows() {
    let d = scratch("sweep-kept-verdicts");
    for hand in ["right", "left"] {
        let grid = [
            "designs/spiral6.toml",
            "--vary",
            "spiral.radius=20mm..30mm:5mm",
            "--vary",
            "waveform.bend=30deg..330deg:60deg",
            "--vary",
            "spiral.ei=5.5e-4N*m^2..2.2e-3N*m^2:5.5e-4N*m^2",
            "--vary",
            "spiral.twist=0deg..180deg:45deg",
            "--metric",
            "encapsulating_radius",
            "--metric",
            "pitch",
            "--set",
            &format!("spiral.handedness=\"{hand}\""),
        ];
        let fast = sweep(&d, &format!("{hand}-fast.csv"), &grid);
        let full = sweep(&d, &format!("{hand}-full.csv"), &[&grid[..], &["--full-validation"]].concat());
        assert_eq!(fast, full, "{hand}");
        // Some points are refused (twist 0, the 30 mm body, bends over the drive limit)
        // and some are not, or the comparison says little.
        let rows = fast.lines().count() - 1;
        assert!(rows > 20 && rows < 3 * 6 * 4 * 5, "{hand}: {rows} rows");
    }
}

#[test]
fn shards_concatenate_to_the_whole_sweep() {
    let d = scratch("sweep-shards");
    let whole = sweep(&d, "w.csv", &GRID);
    let mut joined = String::new();
    for k in 1..=4 {
        joined.push_str(&sweep(&d, &format!("s{k}.csv"), &[&GRID[..], &["--shard", &format!("{k}/4")]].concat()));
    }
    assert_eq!(joined, whole);
}

#[test]
fn invalid_points_have_no_row() {
    let d = scratch("sweep-invalid");
    // A bend of 0 is outside (0°, 360°].
    let csv =
        sweep(&d, "a.csv", &["designs/spiral6.toml", "--vary", "waveform.bend=0deg..20deg:10deg", "--metric", "pitch"]);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 3, "{csv}");
    assert!(lines[1].starts_with("0.17453292519943295,") && !lines[1].ends_with(','), "{csv}");
    // A body wider than the pipe (E0023, a check that asks the spiral model) has no
    // row either: 30 mm is refused by `check --set`.
    let csv = sweep(&d, "b.csv", &["designs/spiral6.toml", "--vary", "spiral.radius=20mm..30mm:5mm"]);
    let radii: Vec<&str> = csv.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
    assert_eq!(radii, ["0.02", "0.025"], "{csv}");
}

#[test]
fn a_huge_sweep_is_refused_before_it_starts() {
    let d = scratch("sweep-huge");
    let out = d.join("big.csv");
    // 149 000 × 17 500 bends and twists: 2.6 × 10⁹ points.
    let args = ["designs/spiral6.toml", "--vary", "bend=1deg..150deg:0.001deg", "--vary", "twist=5deg..180deg:0.01deg"];
    let o = snakec().arg("sweep").args(args).arg("-o").arg(&out).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("2607666501 points") && err.contains("GB of CSV") && err.contains("--max-points"), "{err}");
    assert!(!out.exists(), "nothing is written");
    // A small limit refuses a small sweep too; the count is stated either way.
    let small = ["designs/spiral6.toml", "--vary", "bend=10deg..20deg:1deg", "--max-points", "5"];
    let o = snakec().arg("sweep").args(small).arg("-o").arg(&out).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("sweep: 11 points"));
}

#[test]
fn slow_path_covers_structural_fields() {
    let d = scratch("sweep-slow");
    let csv = sweep(&d, "a.csv", &["designs/spiral6.toml", "--vary", "spiral.sections=2..4:1"]);
    assert!(csv.starts_with("spiral.sections,encapsulating_radius,pitch,pipe_speed\n"));
    assert_eq!(csv.lines().count(), 4);
}

#[test]
fn arm_and_skin_metrics() {
    let d = scratch("sweep-arm");
    let csv = sweep(
        &d,
        "a.csv",
        &[
            "designs/arm2.toml",
            "--vary",
            "arm.k_c=1e3N/m^2..1e5N/m^2:4.95e4N/m^2",
            "--vary",
            "poses.1.bend.0=10deg..40deg:30deg",
            "--metric",
            "cable_contraction",
            "--metric",
            "cable_contraction_baseline",
            "--metric",
            "tip_z",
        ],
    );
    assert!(csv.starts_with("arm.k_c,poses.1.bend.0,cable_contraction,cable_contraction_baseline,tip_z\n"), "{csv}");
    let csv = sweep(
        &d,
        "b.csv",
        &["designs/snake6.toml", "--vary", "skin.opening_angle=20deg..40deg:10deg", "--metric", "skin_anisotropy"],
    );
    assert_eq!(csv.lines().count(), 4);
}

#[test]
fn usage_errors_exit_2() {
    for args in [
        vec!["designs/spiral6.toml", "--vary", "spiral.nonsense=1..2:1"],
        vec!["designs/spiral6.toml", "--vary", "waveform.bend=10..20:5"],
        vec!["designs/spiral6.toml", "--vary", "waveform.bend=10deg..20deg:5deg", "--metric", "tip_x"],
        vec!["designs/spiral6.toml", "--vary", "waveform.bend=10deg..20deg:5deg", "--shard", "3/2"],
        vec![
            "designs/spiral6.toml",
            "--vary",
            "waveform.bend=1deg..90deg:1e-12deg",
            "--vary",
            "spiral.twist=1deg..90deg:1e-9deg",
        ],
        vec!["designs/spiral6.toml", "--vary", "spiral.sections=1..5:0.5"],
        vec!["designs/spiral6.toml", "--vary", "arm.k_c=1N/m^2..3N/m^2:1N/m^2"],
        vec!["designs/snake6.toml", "--vary", "waveform.steer=left,up"],
        vec!["designs/snake6.toml", "--vary", "waveform.steer=left,left"],
        vec!["designs/snake6.toml", "--vary", "robot.family=spiral,planar"],
    ] {
        let o = snakec().arg("sweep").args(&args).args(["-o", "target/never.csv"]).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    }
}

#[test]
fn plots_for_one_and_two_fields() {
    let d = scratch("sweep-plot");
    for (name, args) in [("one", &["--vary", "waveform.bend=10deg..150deg:10deg"][..]), ("two", &GRID[1..])] {
        let svg = d.join(format!("{name}.svg"));
        let o = snakec()
            .arg("sweep")
            .arg("designs/spiral6.toml")
            .args(args)
            .arg("-o")
            .arg(d.join(format!("{name}.csv")))
            .arg("--plot")
            .arg(&svg)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.starts_with("<svg") && text.contains("</svg>"));
        // Axes in the units the user wrote (degrees), not radians.
        assert!(text.contains("waveform.bend (deg)"), "{name}: x axis unit");
        if name == "two" {
            assert!(text.matches("<rect").count() > 21 * 13, "a heatmap has a cell per point");
            assert!(text.contains("spiral.twist (deg)"), "y axis unit");
            // Viridis from end to end (the 1st..99th percentile clips to its ends), a
            // colour bar naming the quantity and its unit, and the design's own point.
            assert!(text.contains("#440154") && text.contains("#FEE825"), "viridis ends");
            assert!(text.matches("encapsulating_radius (m)").count() >= 2, "title and colour bar");
            assert!(text.contains("spiral6 design"), "the design's point");
        } else {
            // A legend entry per metric, with its unit, under the plot.
            for label in ["encapsulating_radius (m)", "pitch (m)", "pipe_speed (m/s)"] {
                assert!(text.contains(label), "legend: {label}");
            }
        }
    }
}

#[test]
fn bare_field_names_resolve_as_in_the_design_brief() {
    // DESIGN.md's first contact: `--vary bend=... --vary twist=...`.
    let d = scratch("sweep-bare");
    let csv = sweep(
        &d,
        "a.csv",
        &["designs/spiral6.toml", "--vary", "bend=0deg..150deg:50deg", "--vary", "twist=0deg..180deg:90deg"],
    );
    assert!(csv.starts_with("waveform.bend,spiral.twist,"), "{csv}");
    // A bend of 0 and a twist of 0 are outside their ranges: 3 × 2 of the 4 × 3 points.
    assert_eq!(csv.lines().count(), 1 + 3 * 2, "{csv}");
}

#[test]
fn a_field_of_words_is_varied_over_the_words_given() {
    // Each word is what `--set` would make of it: the same metrics as one run per word.
    let d = scratch("sweep-words");
    let csv = sweep(
        &d,
        "w.csv",
        &["designs/snake6.toml", "--vary", "skin.arrangement=CA,RA", "--metric", "mu_f", "--metric", "mu_b"],
    );
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("skin.arrangement,mu_f,mu_b"));
    for (line, word) in lines.zip(["CA", "RA"]) {
        let one = sweep(
            &d,
            &format!("{word}.csv"),
            &[
                "designs/snake6.toml",
                "--set",
                &format!("skin.arrangement=\"{word}\""),
                "--vary",
                "skin.pitch=6mm..6mm:1mm",
                "--metric",
                "mu_f",
                "--metric",
                "mu_b",
            ],
        );
        let want = one.lines().nth(1).unwrap().split_once(',').unwrap().1;
        assert_eq!(line, format!("{word},{want}"));
    }
}
