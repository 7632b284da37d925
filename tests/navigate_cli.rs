//! `snakec navigate` and `snakec evaluate` through the binary, as a user runs them: the
//! planner reaches a target and says so in three files that agree with each other; the
//! Table 4.1 protocol scores it above a random baseline; bad arguments and designs that
//! cannot navigate are refused with a reason and write nothing.

mod common;

use common::{scratch, snakec};

fn rows(csv: &str) -> Vec<Vec<f64>> {
    csv.lines().skip(1).map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect()
}

#[test]
fn navigate_reaches_the_fixed_target_and_its_files_agree() {
    let dir = scratch("navigate-fixed");
    let csv = dir.join("path.csv");
    let out = snakec()
        .args(["navigate", "designs/nav2023.toml", "--target", "0 m,500 mm", "-o"])
        .arg(&csv)
        .output()
        .expect("run snakec");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("reached"), "{err}");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().next(), Some("t,x,y,heading,b_a1,b_a2,c"));
    let r = rows(&text);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(csv.with_extension("json")).unwrap()).unwrap();
    assert_eq!(json["success"], true);
    assert_eq!(json["target_m"], serde_json::json!([0.0, 0.5]));
    // The last row is within the 0.03 m neighbourhood, at the summary's time.
    let last = r.last().unwrap();
    assert!((last[1].powi(2) + (last[2] - 0.5).powi(2)).sqrt() <= 0.03);
    assert!((last[0] - json["time_s"].as_f64().unwrap()).abs() < 1e-9);
    // One row per simulator step, plus the start: the design's 60 per period, the first
    // split into its restart_steps = 3, so 62.
    let steps = json["steps"].as_u64().unwrap() as usize;
    assert!(r.len() > 62 * (steps - 1) + 1 && r.len() <= 62 * steps + 1, "{} rows, {steps} steps", r.len());
    // v_avg = ΔL₀/t_ep, and the biases are fractions of b_m.
    assert!((json["v_avg_m_per_s"].as_f64().unwrap() - 0.5 / last[0]).abs() < 1e-8);
    assert!(r.iter().all(|x| x[4].abs() <= 1.0 && x[5].abs() <= 1.0 && x[6].abs() == 1.0));
    let svg = std::fs::read_to_string(csv.with_extension("svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("reached") && svg.contains("target"));
}

#[test]
fn evaluate_scores_the_planner_above_random_actions() {
    let dir = scratch("evaluate-small");
    let csv = dir.join("episodes.csv");
    let md = dir.join("table.md");
    let out = snakec()
        .args(["evaluate", "designs/nav2023.toml", "--controller", "mpc", "--controller", "random"])
        .args(["--targets", "2", "--seeds", "0", "-o"])
        .arg(&csv)
        .arg("--markdown")
        .arg(&md)
        .output()
        .expect("run snakec");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "plant,controller,seed,target_x,target_y,success,time,v_avg,distance,deflection,steps,return");
    assert_eq!(lines.len(), 1 + 2 * 2);
    let field = |l: &str, k: usize| l.split(',').nth(k).unwrap().to_string();
    for l in &lines[1..3] {
        assert_eq!(field(l, 1), "MPC");
        assert_eq!(field(l, 5), "1", "the planner reaches every target: {l}");
    }
    // Both controllers met the same targets.
    assert_eq!((field(lines[1], 3), field(lines[1], 4)), (field(lines[3], 3), field(lines[3], 4)));
    let table = std::fs::read_to_string(&md).unwrap();
    assert!(
        table.contains("| nominal | MPC | 100.00 |") && table.contains("| Table 4.1 | BER | 100.00 | 0.0169 |"),
        "{table}"
    );
    assert_eq!(String::from_utf8_lossy(&out.stdout), table, "the printed table is the written one");
}

#[test]
fn bad_arguments_and_designs_are_refused_and_write_nothing() {
    let dir = scratch("navigate-refused");
    let csv = dir.join("p.csv");
    let cases: [(&[&str], &str); 8] = [
        (&["navigate", "designs/nav2023.toml", "--target", "0.5"], "expected X,Y"),
        (&["navigate", "designs/nav2023.toml", "--target", "0,500 kPa"], "is not a length"),
        (&["navigate", "designs/nav2023.toml", "--target", "0.01,0"], "inside the 30 mm neighbourhood"),
        (&["navigate", "designs/spiral6.toml", "--target", "0,0.5"], "navigation needs a planar design"),
        (&["navigate", "designs/nav2023.toml", "--target", "0,0.5", "--horizon", "0"], "horizon"),
        (&["evaluate", "designs/nav2023.toml", "--mismatch", "mu_x=1.1"], "unknown parameter; known: mu_f"),
        (&["navigate", "designs/nav2023.toml", "--target", "0,0.5", "--elites", "2"], "belong to the cem planner"),
        (&["evaluate", "designs/nav2023.toml", "--controller", "mpc", "--controller", "mpc"], "each controller once"),
    ];
    for (args, why) in cases {
        let out = snakec().args(args).arg("-o").arg(&csv).output().expect("run snakec");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(why), "{args:?}: {err}");
        assert!(!csv.exists(), "{args:?} wrote {}", csv.display());
    }
    // A design error is the design's exit code, with its diagnostics.
    let out = snakec()
        .args(["navigate", "designs/nav2023.toml", "--target", "0,0.5", "--set", "waveform.period=\"-1 s\"", "-o"])
        .arg(&csv)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(!csv.exists());
}
