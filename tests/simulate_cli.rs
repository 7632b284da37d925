//! `snakec simulate`: the planar pipeline from routing table to trajectory, through the
//! binary as a user runs it.

mod common;

use common::{scratch, snakec};

fn simulate(design: &str, extra: &[&str], name: &str) -> (String, serde_json::Value) {
    let dir = scratch(name);
    let csv = dir.join("traj.csv");
    let out =
        snakec().args(["simulate", design, "--periods", "4", "-o"]).arg(&csv).args(extra).output().expect("run snakec");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let svg = std::fs::read_to_string(csv.with_extension("svg")).expect("svg written");
    assert!(
        svg.starts_with("<svg") && (svg.contains("polyline") || svg.contains("<path")),
        "{name}: no curve in the SVG"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(csv.with_extension("json")).expect("json")).expect("valid json");
    (std::fs::read_to_string(&csv).expect("csv written"), json)
}

fn last_xy(csv: &str) -> (f64, f64) {
    let last = csv.lines().last().unwrap();
    let v: Vec<f64> = last.split(',').map(|x| x.parse().unwrap()).collect();
    (v[1], v[2])
}

#[test]
fn snake6_trajectory_csv_has_one_row_per_step() {
    let (csv, json) = simulate("designs/snake6.toml", &[], "sim-snake6");
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("t,x,y,heading,vb_x,vb_y,omega"));
    // 4 periods of the design's 400 steps, plus the initial state.
    assert_eq!(lines.count(), 4 * 400 + 1);
    assert!(json["speed_m_per_s"].as_f64().unwrap() > 1e-3);
}

#[test]
fn phase_lead_reverses_the_direction_of_travel() {
    // Lag vs lead (§2.2, §3.2.3): the wave, and with it the robot, reverses.
    let (lag, _) = simulate("designs/snake6.toml", &[], "sim-lag");
    let (lead, _) = simulate("designs/snake6.toml", &["--set", "waveform.phase=\"lead\""], "sim-lead");
    let (a, b) = (last_xy(&lag), last_xy(&lead));
    assert!(a.0 * b.0 + a.1 * b.1 < 0.0, "lag ended at {a:?}, lead at {b:?}");
}

#[test]
fn prescribed_curvature_design_simulates() {
    let (_, json) = simulate("designs/hu2009.toml", &["--set", "simulation.inertia=\"quasi-static\""], "sim-hu");
    assert_eq!(json["inertia"], "quasi-static");
    // Head first (μ_t dominates): travel within 30° of the heading.
    assert!(json["travel_vs_heading_deg"].as_f64().unwrap().abs() < 30.0);
}

#[test]
fn hu2009_uniform_weight_snake_is_slower_than_the_observed_snakes() {
    // Hu et al. 2009 report their milk snakes on flat cloth at 0.22 ± 0.08 body lengths
    // per period (as read by third parties; see designs/hu2009.toml). The paper's point is
    // that real snakes lift their bends, and that a snake pressing with uniform weight, as
    // this model does, goes forward but slower. Our prediction must agree on both counts.
    let (_, json) = simulate("designs/hu2009.toml", &[], "sim-hu-observed");
    let (l, t) = (6.0 * 0.0467 + 5.0 * 0.004, 2.0);
    let per_period = json["speed_m_per_s"].as_f64().unwrap() * t / l;
    assert!(json["travel_vs_heading_deg"].as_f64().unwrap().abs() < 10.0, "not head first: {json}");
    assert!(per_period > 0.0 && per_period < 0.22, "{per_period} L/T");
}

#[test]
fn arm_simulation_tracks_its_trajectory_lap_after_lap() {
    use nalgebra::{Matrix4, Vector3};
    let dir = scratch("sim-arm");
    let csv_path = dir.join("traj.csv");
    let out = snakec().args(["simulate", "designs/arm2.toml", "--periods", "3", "-o"]).arg(&csv_path).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = std::fs::read_to_string(&csv_path).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(&header[..8], ["t", "target_x", "target_y", "target_z", "tip_x", "tip_y", "tip_z", "error"]);
    assert_eq!(header.len(), 8 + 2 * 2 + 2 * 3, "bend and direction per section, a length per cable");
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    // arm2: a 10 s circle of 100 samples, 3 laps, each lap's first sample not repeated.
    assert_eq!(rows.len(), 3 * 99 + 1);
    assert!((rows.last().unwrap()[0] - 30.0).abs() < 1e-9);
    // Forward kinematics written here (eq 6.22-6.23, L = 100 mm, h = 5 mm) of each row's
    // bends gives its tip; the target is on arm2's circle and the tip follows it.
    let (l, h) = (0.1, 0.005);
    let section = |phi: f64, g: f64| -> Matrix4<f64> {
        let cap = Matrix4::new_translation(&Vector3::new(0.0, 0.0, h));
        let rz = |a: f64| Matrix4::from_axis_angle(&Vector3::z_axis(), a);
        let mut arc = Matrix4::from_axis_angle(&Vector3::y_axis(), phi);
        arc[(0, 3)] = if phi.abs() > 1e-12 { (1.0 - phi.cos()) * l / phi } else { 0.0 };
        arc[(2, 3)] = if phi.abs() > 1e-12 { phi.sin() * l / phi } else { l };
        cap * rz(g) * arc * rz(-g) * cap
    };
    for row in &rows {
        let t = section(row[8], row[9]) * section(row[10], row[11]);
        let tip = Vector3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)]);
        assert!(
            (tip - Vector3::new(row[4], row[5], row[6])).norm() < 1e-8,
            "t = {}: tip column is not the FK of the bends",
            row[0]
        );
        assert!(
            ((row[1].hypot(row[2]) - 0.03).abs() < 1e-9) && (row[3] - 0.2).abs() < 1e-9,
            "t = {}: target off the circle",
            row[0]
        );
        assert!(row[7] < 1e-4, "t = {}: error {} m", row[0], row[7]);
        assert!(row[12..].iter().all(|c| *c > 0.05 && *c < 0.25), "t = {}: cable lengths {:?}", row[0], &row[12..]);
    }
    // The lap closes, so the laps repeat: the arm is in the same pose one period later.
    for i in 0..99 {
        let (a, b) = (&rows[i], &rows[i + 99]);
        let same = (8..12).step_by(2).all(|k| {
            (a[k] * a[k + 1].cos() - b[k] * b[k + 1].cos()).abs() < 1e-6
                && (a[k] * a[k + 1].sin() - b[k] * b[k + 1].sin()).abs() < 1e-6
        });
        assert!(same, "t = {} and {}: different poses", a[0], b[0]);
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(csv_path.with_extension("json")).unwrap()).unwrap();
    assert_eq!(json["periods"], 3);
    assert!(std::fs::read_to_string(csv_path.with_extension("svg")).unwrap().contains("polyline"));
}

#[test]
fn an_arm_without_a_trajectory_is_refused_with_a_hint() {
    // arm2 without its [arm.trajectory] table: a valid design with nothing to track.
    let text = std::fs::read_to_string("designs/arm2.toml").unwrap();
    let start = text.find("[arm.trajectory]").unwrap();
    let end = start + text[start..].find("\n[material]").unwrap();
    let path = scratch("sim-arm-none").join("arm.toml");
    std::fs::write(&path, format!("{}{}", &text[..start], &text[end..])).unwrap();
    assert!(snakec().arg("check").arg(&path).output().unwrap().status.success());
    let out = snakec().arg("simulate").arg(&path).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("no [arm.trajectory] to track"), "{err}");
}

/// snake6's turning rate under the sinusoidal drive of the experiments of §3.2.4 (p_m = 138 kPa,
/// T = 1 s) with a bias on the path `steer` names, over 4 periods.
fn turning_rate(steer: &str, bias_kpa: f64, skin: &str) -> f64 {
    let sets = [
        "waveform.kind=\"sinusoidal\"".to_string(),
        "waveform.amplitude=\"138 kPa\"".to_string(),
        format!("waveform.steer=\"{steer}\""),
        format!("waveform.bias=\"{bias_kpa} kPa\""),
        format!("skin.arrangement=\"{skin}\""),
    ];
    let args: Vec<String> = sets.iter().flat_map(|s| ["--set".to_string(), s.clone()]).collect();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let (_, json) = simulate("designs/snake6.toml", &args, &format!("sim-steer-{skin}-{steer}-{bias_kpa}"));
    json["turning_rate_rad_per_s"].as_f64().unwrap()
}

#[test]
fn steering_turns_as_in_fig_3_13() {
    // §3.2.4 (Fig 3.13) and §4.2.1: a bias on path 2 (steer = left) turns the robot with
    // the RA skin left, one on path 4 (right) turns it right, and the turning rate
    // grows with the bias over the experiments' range, here 0..30 % of p_m. Positive ω
    // is a left turn here (docs/design-language.md; Fig 3.13 counts the other way).
    assert!(turning_rate("left", 0.0, "RA").abs() < 1e-6, "no bias, no turn");
    let biases = [10.0, 20.0, 30.0, 0.3 * 138.0];
    let mut last = 0.0;
    for b in biases {
        let (left, right) = (turning_rate("left", b, "RA"), turning_rate("right", b, "RA"));
        assert!(left > 0.0, "path-2 bias {b} kPa turns right: ω = {left}");
        assert!(right < 0.0, "path-4 bias {b} kPa turns left: ω = {right}");
        assert!(left > last, "the turn does not grow with the bias: {left} after {last} rad/s");
        last = left;
    }
}

#[test]
fn unreasonable_run_lengths_are_usage_errors() {
    for periods in ["0", "1000000"] {
        let out = snakec()
            .args(["simulate", "designs/snake6.toml", "--periods", periods, "-o"])
            .arg(scratch("sim-bad").join("t.csv"))
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "--periods {periods}");
        assert!(String::from_utf8_lossy(&out.stderr).contains("periods"));
    }
}

fn parse_rows(csv: &str) -> Vec<Vec<f64>> {
    csv.lines().skip(1).map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect()
}

/// Eq 5.26-5.27 for spiral6, computed here from its design numbers: a section is the
/// arc of eq 5.9 (bend 90° over l = 65 mm, in the x-y plane) followed by the right-handed
/// twist of 120° about x. The chain of equal sections is a screw whose axis is the
/// rotation axis of Rz(90°)·Rx(120°) (nalgebra's), oriented along the advance; θ is its
/// angle to the tail tangent x, and v = 2πr/T·cos θ with r = 10 mm, T = 6 s.
#[test]
fn spiral6_moves_along_the_pipe_at_the_speed_of_eq_5_27() {
    use nalgebra::{Rotation3, Vector3};
    use std::f64::consts::{FRAC_PI_2, PI, TAU};
    let (l, bend, twist, r, period) = (0.065, FRAC_PI_2, 2.0 * PI / 3.0, 0.010, 6.0);
    let rot =
        Rotation3::from_axis_angle(&Vector3::z_axis(), bend) * Rotation3::from_axis_angle(&Vector3::x_axis(), twist);
    let k = bend / l;
    let chord = Vector3::new(bend.sin() / k, (1.0 - bend.cos()) / k, 0.0);
    let mut axis = rot.axis().expect("a rotation").into_inner();
    if axis.dot(&chord) < 0.0 {
        axis = -axis;
    }
    let theta = axis.x.acos();
    let v = TAU * r / period * theta.cos();
    let u_perp = TAU * r / period * theta.sin();

    let (csv, json) = simulate("designs/spiral6.toml", &[], "sim-spiral6");
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("t,x,y,heading,roll"));
    let rows = parse_rows(&csv);
    assert_eq!(rows.len(), 4 * 400 + 1, "4 periods of 400 steps plus the start");
    let last = rows.last().unwrap();
    assert!((last[0] - 4.0 * period).abs() < 1e-9);
    // Along the pipe (x), never across it, heading along the axis.
    assert!(rows.iter().all(|row| row[2] == 0.0 && row[3] == 0.0));
    let speed = last[1] / last[0];
    eprintln!(
        "spiral6: {speed:.6} m/s along the pipe; eq 5.27 gives {v:.6} m/s (theta = {:.3} deg)",
        theta.to_degrees()
    );
    assert!((speed - v).abs() < 1e-6 * v.abs(), "speed {speed} vs eq 5.27 {v}");
    assert!((json["travel_angle_deg"].as_f64().unwrap() - theta.to_degrees()).abs() < 1e-4);
    // The rotation about the axis: the across-axis part of the contact speed over the
    // contact radius, here the 2-inch pipe's wall (spiral6 is pressed against it).
    assert_eq!(json["pipe_contact"], true);
    let rc = json["contact_radius_m"].as_f64().unwrap();
    assert!((rc - 0.0254).abs() < 1e-9, "contact at the pipe wall, D/2 = 25.4 mm: {rc}");
    let roll_rate = last[4] / last[0];
    assert!((roll_rate.abs() - u_perp / rc).abs() < 1e-6 * u_perp / rc, "roll rate {roll_rate}");

    // The lead drive reverses both (Fig 5.19-5.20).
    let (back, _) = simulate("designs/spiral6.toml", &["--set", "waveform.phase=\"lead\""], "sim-spiral6-lead");
    let b = parse_rows(&back);
    let bl = b.last().unwrap();
    assert!((bl[1] + last[1]).abs() < 1e-9 && (bl[4] + last[4]).abs() < 1e-9, "lead: {bl:?} vs lag {last:?}");
}

/// The ground friction comes from the skin when the design has one, else from
/// `[friction]`, and the summary says which.
#[test]
fn the_skin_sets_the_ground_friction_when_there_is_one() {
    // snake6 wears a skin: its [friction] table no longer matters...
    let (a, ja) = simulate("designs/snake6.toml", &[], "sim-skin-a");
    let (b, _) = simulate("designs/snake6.toml", &["--set", "friction.mu_t=5.0"], "sim-skin-b");
    assert_eq!(ja["friction"]["source"], "skin");
    assert_eq!(a, b, "[friction] changed a skinned snake's trajectory");
    // ...but the skin's table does (here its μ at 90° is lowered to μ at 0°).
    let (c, jc) = simulate(
        "designs/snake6.toml",
        &["--set", "skin.friction.canvas.mu=[0.62, 0.62, 0.62, 0.62, 0.62, 0.62, 0.62]"],
        "sim-skin-c",
    );
    assert_ne!(a, c);
    assert_eq!(jc["friction"]["mu_t"], jc["friction"]["mu_f"], "an isotropic table gives isotropic friction");
    // hu2009 has no skin: designs/hu2009.toml's [friction] mu_f = 0.11, mu_b = 0.14, mu_t = 0.20.
    let (_, jh) = simulate("designs/hu2009.toml", &["--set", "simulation.inertia=\"quasi-static\""], "sim-skin-hu");
    assert_eq!(jh["friction"]["source"], "design");
    for (k, v) in [("mu_f", 0.11), ("mu_b", 0.14), ("mu_t", 0.20)] {
        assert!((jh["friction"][k].as_f64().unwrap() - v).abs() < 1e-12, "{k}");
    }
}

/// Issue 15, item 3: the simulate plots have labelled axes with units, and the arm's
/// error is in the unit its size reads best in (mm for a miss of half a metre, not
/// "612695.86 µm").
#[test]
fn simulate_plots_label_their_axes_with_units() {
    for (design, extra, labels) in [
        ("designs/nav2023.toml", &["--periods", "2"][..], &["x (m)", "y (m)"][..]),
        ("designs/spiral6.toml", &["--periods", "2"][..], &["t (s)", "x (mm)", "roll (deg)"][..]),
        ("designs/arm2.toml", &["--periods", "1"][..], &["x (mm)", "y (mm)", "error (µm)"][..]),
        (
            "designs/arm2.toml",
            &[
                "--periods",
                "1",
                "--set",
                r#"arm.trajectory.center=["0 mm","0 mm","500 mm"]"#,
                "--set",
                r#"arm.trajectory.tolerance="900 mm""#,
            ][..],
            &["error (mm)"][..],
        ),
    ] {
        let name = format!("plot-{}", labels.last().unwrap().replace(['(', ')', ' '], ""));
        let dir = scratch(&name);
        let csv = dir.join("t.csv");
        let o = snakec().args(["simulate", design]).args(extra).arg("-o").arg(&csv).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let svg = std::fs::read_to_string(csv.with_extension("svg")).unwrap();
        for l in labels {
            assert!(svg.contains(l), "{design} {extra:?}: no axis label {l}");
        }
        // Tick labels: numbers in <text> elements, not only lines.
        assert!(svg.matches("<text").count() > 8, "{design}: no tick labels");
    }
}
