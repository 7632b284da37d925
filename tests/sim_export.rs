//! The URDF/MJCF exports checked with the real tools: check_urdf, PyBullet and MuJoCo
//! (through tests/validators/sim_checks.py), against the dissertation's claims and
//! closed forms: the serpentine direction of travel and its reversal, the arm's
//! geometric cable lengths (eq 6.28), and the spiral's PCC shape (eq 5.25).

mod common;

use common::{build, have_cmd, root, scratch, snakec, validator_python};
use serde_json::Value;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::Command;

const DESIGNS: &[&str] = &["snake6", "spiral6", "arm2", "hu2009", "nav2023"];

fn design(name: &str) -> PathBuf {
    root().join("designs").join(format!("{name}.toml"))
}

/// Builds a design with `--set` overrides into a scratch folder.
fn build_with(name: &str, tag: &str, sets: &[&str]) -> PathBuf {
    let out = scratch(tag);
    let mut c = snakec();
    c.arg("build").arg(design(name)).arg("-o").arg(&out);
    for s in sets {
        c.arg("--set").arg(s);
    }
    let o = c.output().expect("run snakec");
    assert!(o.status.success(), "build failed: {}", String::from_utf8_lossy(&o.stderr));
    out
}

fn validator(py: &Path, args: &[&str]) -> Value {
    let o =
        Command::new(py).arg(root().join("tests/validators/sim_checks.py")).args(args).output().expect("run validator");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "validator {args:?} failed: {}{}", String::from_utf8_lossy(&o.stderr), stdout);
    serde_json::from_str(stdout.lines().last().unwrap_or("null")).expect("validator JSON")
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("read json")).expect("parse json")
}

#[test]
fn every_urdf_passes_check_urdf() {
    if !have_cmd("check_urdf") {
        return;
    }
    for d in DESIGNS {
        let out = build(&design(d), &format!("sim-checkurdf-{d}"));
        let o = Command::new("check_urdf").arg(out.join("robot.urdf")).output().expect("run check_urdf");
        assert!(o.status.success(), "{d}: check_urdf failed: {}", String::from_utf8_lossy(&o.stdout));
        let text = String::from_utf8_lossy(&o.stdout);
        // One root, and a child chain the size the simulator sidecar promises.
        let sim = json(&out.join("simulator.json"));
        assert!(text.contains("root Link: link1"), "{d}: {text}");
        assert!(sim["links"].as_u64().unwrap() >= 2);
    }
}

#[test]
fn arm_urdf_warns_and_routes_cables_in_a_sidecar() {
    let out = build(&design("arm2"), "sim-arm-sidecar");
    let urdf = std::fs::read_to_string(out.join("robot.urdf")).unwrap();
    assert!(urdf.contains("WARNING: URDF has no tendons"));
    let cables = json(&out.join("cables.json"));
    let cables = cables["cables"].as_array().unwrap();
    // arm2: 2 sections × 3 cables; each routed through a guide in every link it spans.
    assert_eq!(cables.len(), 6);
    let guides = |c: &Value| c["guides"].as_array().unwrap().len();
    assert!(cables.iter().filter(|c| c["section"] == 2).all(|c| guides(c) > guides(&cables[0])));
}

#[test]
fn every_urdf_loads_and_steps_in_pybullet() {
    let Some(py) = validator_python() else { return };
    for d in DESIGNS {
        let out = build(&design(d), &format!("sim-pybullet-{d}"));
        let dir = out.to_string_lossy().to_string();
        let mut args = vec!["urdf", dir.as_str()];
        if *d == "arm2" {
            args.push("--fixed");
        }
        let v = validator(&py, &args);
        assert!(v["joints"].as_u64().unwrap() > 0, "{d}: {v}");
    }
}

#[test]
fn every_mjcf_loads_and_runs_ten_seconds_in_mujoco() {
    let Some(py) = validator_python() else { return };
    for d in DESIGNS {
        let out = build(&design(d), &format!("sim-mujoco-{d}"));
        let v = validator(&py, &["mjcf", &out.to_string_lossy()]);
        assert!(v["seconds"].as_f64().unwrap() > 9.99, "{d}: {v}");
    }
}

#[test]
fn snake6_travels_as_the_serpentine_model_predicts_and_reverses() {
    let Some(py) = validator_python() else { return };
    for (phase, tag) in [("lag", "sim-travel-lag"), ("lead", "sim-travel-lead")] {
        let set = format!("waveform.phase=\"{phase}\"");
        let out = build_with("snake6", tag, &[&set]);
        // The wave's direction comes from the air-path map; with μ_t > μ_f the body
        // moves opposite to it (§3.2.3, Hu et al. 2009). Module 1 is the tail.
        let prop = json(&out.join("airpaths.json"))["wave"]["propagation"].as_str().unwrap().to_string();
        let sim = json(&out.join("simulator.json"));
        assert!(sim["friction_across"].as_f64().unwrap() > sim["friction_along"].as_f64().unwrap());
        let expected = match prop.as_str() {
            "head-to-tail" => 1.0,
            "tail-to-head" => -1.0,
            other => panic!("no traveling wave: {other}"),
        };
        // The floor is the skin's (snake6 wears an RA skin), and so is the serpentine
        // model's ground; both say so.
        let model = json(&out.join("model.json"));
        assert_eq!(sim["friction_source"], "skin");
        assert_eq!(model["serpentine"]["friction"]["source"], "skin");
        assert_eq!(sim["friction_across"], model["serpentine"]["friction"]["mu_t"]);
        // The skin model predicts RA moves opposite to the wave (§3.2.3).
        assert_eq!(model["skin"]["predicted_travel"], "opposite-to-wave");
        let v = validator(&py, &["travel", &out.to_string_lossy()]);
        let towards_head = v["towards_head"].as_f64().unwrap();
        // The serpentine model (eq 4.3-4.8) on the same floor agrees with MuJoCo:
        // head first (travel within 90° of the heading) exactly when MuJoCo moves
        // towards the head.
        let serp = model["serpentine"]["travel_vs_heading_deg"].as_f64().unwrap().to_radians().cos();
        // How fast is snake6_mujoco_speed_matches_the_max_dissipation_model's question.
        eprintln!("snake6 {phase}: wave {prop}; MuJoCo moved {towards_head:.3} m towards the head in 10 s");
        assert!(
            serp * expected > 0.5,
            "{phase}: the serpentine model does not move {} the head",
            if expected > 0.0 { "towards" } else { "away from" }
        );
        assert!(
            towards_head * expected > 0.02,
            "{phase}: wave {prop}, expected motion {} the head, got {towards_head} m",
            if expected > 0.0 { "towards" } else { "away from" }
        );
    }
}

/// `snakec simulate` of a design file for 20 periods with the given overrides; its
/// JSON summary (speed over the last 10).
fn simulate_file(file: &Path, sets: &[&str], tag: &str) -> Value {
    let csv = scratch(tag).join("traj.csv");
    let mut cmd = snakec();
    cmd.arg("simulate").arg(file).args(["--periods", "20", "-o"]).arg(&csv);
    for s in sets {
        cmd.args(["--set", s]);
    }
    let out = cmd.output().expect("run snakec");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    json(&csv.with_extension("json"))
}

/// snake6 without its skin, on the floor its MJCF has: μ_f = μ_b = friction_along
/// (MuJoCo's friction cannot differ forward and backward) and μ_t = friction_across.
fn snake6_on_mujocos_floor(sim: &Value, tag: &str) -> PathBuf {
    let text = std::fs::read_to_string(design("snake6")).unwrap();
    let (a, b) = (text.find("[skin]").unwrap(), text.find("[environment]").unwrap());
    let (along, across) = (sim["friction_along"].as_f64().unwrap(), sim["friction_across"].as_f64().unwrap());
    let text = format!("{}{}", &text[..a], &text[b..])
        .replace("mu_f = 1.0\nmu_b = 1.0\nmu_t = 1.5", &format!("mu_f = {along}\nmu_b = {along}\nmu_t = {across}"));
    assert!(text.contains(&format!("mu_t = {across}")));
    let file = scratch(tag).join("snake6.toml");
    std::fs::write(&file, text).unwrap();
    file
}

/// MuJoCo against the serpentine model under the friction law MuJoCo's elliptic cone
/// applies (max dissipation), on the same floor, converged (12 periods, the last 6
/// measured; the model 20, the last 10): snake6 with its RA skin and with a CA skin,
/// wave lag and lead, within 15 % (docs/mujoco.md has the table and the experiments
/// behind the MJCF's contacts and pitch hinges). Lag and lead agree with each other in
/// MuJoCo as they do in the model, and so does the direction of travel relative to
/// the heading.
#[test]
fn snake6_mujoco_speed_matches_the_max_dissipation_model() {
    let Some(py) = validator_python() else { return };
    let mut speeds = Vec::new();
    for arr in ["RA", "CA"] {
        for phase in ["lag", "lead"] {
            let tag = format!("sim-speed-{arr}-{phase}");
            let (a, p) = (format!("skin.arrangement=\"{arr}\""), format!("waveform.phase=\"{phase}\""));
            let out = build_with("snake6", &tag, &[&a, &p]);
            let sim = json(&out.join("simulator.json"));
            let floor = snake6_on_mujocos_floor(&sim, &format!("{tag}-model"));
            let model =
                simulate_file(&floor, &[&p, "simulation.friction_law=\"max-dissipation\""], &format!("{tag}-sim"));
            let mj = validator(&py, &["speed", &out.to_string_lossy()]);
            let (vm, vj) = (model["speed_m_per_s"].as_f64().unwrap(), mj["speed_m_per_s"].as_f64().unwrap());
            let (hm, hj) =
                (model["travel_vs_heading_deg"].as_f64().unwrap(), mj["travel_vs_heading_deg"].as_f64().unwrap());
            let dh = (hj - hm + 540.0).rem_euclid(360.0) - 180.0;
            eprintln!(
                "snake6 {arr} {phase}: model {vm:.4} m/s, MuJoCo {vj:.4} m/s, ratio {:.3}; travel vs heading model {hm:.1}°, MuJoCo {hj:.1}°",
                vj / vm
            );
            assert!((vj / vm - 1.0).abs() < 0.15, "{arr} {phase}: MuJoCo {vj} m/s, model {vm} m/s");
            assert!(dh.abs() < 5.0, "{arr} {phase}: travel vs heading MuJoCo {hj}°, model {hm}°");
            speeds.push(vj);
        }
    }
    for pair in speeds.chunks(2) {
        assert!((pair[0] / pair[1] - 1.0).abs() < 0.08, "lag and lead differ in MuJoCo: {pair:?}");
    }
}

/// The mirror image of snake6's drive (hinge angles negated, or air paths 1..4 played
/// as 3, 4, 1, 2) must move it the same way at nearly the same speed, starting with a
/// step of twice the command from the keyframe. Without the hinges' armature that step made MuJoCo unstable (it then
/// resets the state by itself, which the validator counts as a failure).
#[test]
fn snake6_mjcf_survives_a_step_command_and_mirrors_its_drive() {
    let Some(py) = validator_python() else { return };
    let out = build(&design("snake6"), "sim-mirror");
    let plain = validator(&py, &["travel", &out.to_string_lossy()])["towards_head"].as_f64().unwrap();
    let mirrored = validator(&py, &["travel", &out.to_string_lossy(), "--mirror"])["towards_head"].as_f64().unwrap();
    eprintln!("snake6 in MuJoCo: {plain:.3} m towards the head, mirrored drive {mirrored:.3} m");
    // On the stiff contacts the step costs the mirrored run about 6 cm once (measured:
    // the same 6 cm after 10 s and after 20 s), a sixth of its 10 s travel; after it,
    // both crawl equally fast.
    assert!(plain > 0.02 && (mirrored - plain).abs() < 0.2 * plain, "plain {plain} m, mirrored {mirrored} m");
}

/// §3.2.3: on a head-to-tail wave a reversely arranged (RA) skin travels head first
/// (opposite to the wave), a conventionally arranged (CA) one tail first (with it). The
/// skin model's prediction, the serpentine model driven by the skin's effective μ and
/// MuJoCo on the skin's floor must all agree. (MuJoCo runs for CA here; RA's run is
/// snake6_travels_as_the_serpentine_model_predicts_and_reverses.)
#[test]
fn snake6_skin_arrangement_sets_the_direction_in_every_model() {
    for (arr, predicted, sign) in [("RA", "opposite-to-wave", 1.0), ("CA", "with-wave", -1.0)] {
        let set = format!("skin.arrangement=\"{arr}\"");
        let out = build_with("snake6", &format!("sim-skin-{arr}"), &[&set]);
        let model = json(&out.join("model.json"));
        assert_eq!(json(&out.join("airpaths.json"))["wave"]["propagation"], "head-to-tail");
        assert_eq!(model["skin"]["predicted_travel"], predicted, "{arr}");
        assert_eq!(model["serpentine"]["friction"]["source"], "skin");
        let serp = model["serpentine"]["travel_vs_heading_deg"].as_f64().unwrap().to_radians().cos();
        assert!(serp * sign > 0.5, "{arr}: serpentine model cos(travel vs heading) = {serp}");
        if arr == "CA" {
            let Some(py) = validator_python() else { return };
            let v = validator(&py, &["travel", &out.to_string_lossy()]);
            let towards_head = v["towards_head"].as_f64().unwrap();
            eprintln!(
                "snake6 {arr}: MuJoCo travelled {towards_head:.3} m towards the head; serpentine cos = {serp:.3}"
            );
            assert!(towards_head * sign > 0.02, "{arr}: MuJoCo moved {towards_head} m towards the head");
        }
    }
}

/// A cable of section j at angle ψ runs inside the backbone tubing through sections
/// 1..j−1 (2h + L each, Fig 6.1E), steps out by d to its guide, and then follows eq 6.28
/// plus the straight endcaps in its own section: 2h + L − d·φ_j·cos(ψ − γ_j).
fn baseline(sec: usize, psi: f64, bends: &[f64], dirs: &[f64]) -> f64 {
    let (l, h, d) = (0.1, 0.005, 0.01);
    let j = sec - 1;
    (sec - 1) as f64 * (2.0 * h + l) + d + 2.0 * h + l - d * bends[j] * (psi - dirs[j]).cos()
}

fn tendon_errors(py: &Path, out: &Path) -> Vec<f64> {
    // arm2's poses (designs/arm2.toml), in radians.
    let poses: Vec<(Vec<f64>, Vec<f64>)> = vec![
        (vec![0.0, 0.0], vec![0.0, 0.0]),
        (vec![PI / 4.0, PI / 4.0], vec![0.0, 0.0]),
        (vec![40f64.to_radians(), 40f64.to_radians()], vec![0.0, PI]),
        (vec![PI / 6.0, PI / 3.0], vec![0.0, 2.0 * PI / 3.0]),
    ];
    let arg: Vec<Value> = poses
        .iter()
        .map(|(b, d)| serde_json::json!({"bend": b, "direction": d, "section_length": 0.1, "endcap": 0.005}))
        .collect();
    let v = validator(py, &["tendons", &out.to_string_lossy(), &Value::Array(arg).to_string()]);
    let mut errs = Vec::new();
    for (pose, got) in poses.iter().zip(v.as_array().unwrap()) {
        for (_, c) in got.as_object().unwrap() {
            let sec = c["section"].as_u64().unwrap() as usize;
            let psi = c["angle_deg"].as_f64().unwrap().to_radians();
            let want = baseline(sec, psi, &pose.0, &pose.1);
            errs.push((c["mujoco"].as_f64().unwrap() - want).abs());
        }
    }
    errs
}

#[test]
fn arm_tendon_lengths_match_the_geometric_baseline() {
    let Some(py) = validator_python() else { return };
    let out = build(&design("arm2"), "sim-tendons");
    let errs = tendon_errors(&py, &out);
    let worst = errs.iter().cloned().fold(0.0, f64::max);
    eprintln!("arm2 default K: worst tendon length error {:.3} mm", worst * 1e3);
    // The straight pose is exact; bent poses differ by the chain's discretization.
    assert!(errs[..6].iter().all(|&e| e < 1e-9), "{errs:?}");
    assert!(worst < 1.0e-3, "worst error {worst} m");
    // And the difference is discretization: doubling K cuts it about fourfold.
    let k = json(&out.join("simulator.json"))["links_per_arc"].as_u64().unwrap();
    let fine = build_with("arm2", "sim-tendons-fine", &[&format!("export.links_per_half_module={}", 2 * k)]);
    let worst_fine = tendon_errors(&py, &fine).iter().cloned().fold(0.0, f64::max);
    eprintln!("arm2 K = {}: worst tendon length error {:.3} mm", 2 * k, worst_fine * 1e3);
    assert!(worst_fine < worst / 3.0, "K {k}: {worst}, K {}: {worst_fine}", 2 * k);
}

#[test]
fn spiral_static_shape_matches_pcc() {
    let Some(py) = validator_python() else { return };
    // Six 40 mm sections bent by 60°, twist 120° (pinned here, whatever spiral6 holds).
    let out = build_with("spiral6", "sim-spiral-pcc", &["spiral.section_length=\"40 mm\"", "waveform.bend=\"60 deg\""]);
    let v = validator(
        &py,
        &[
            "spiral",
            &out.to_string_lossy(),
            "--bend",
            &(PI / 3.0).to_string(),
            "--length",
            "0.04",
            "--twist",
            &(2.0 * PI / 3.0).to_string(),
            "--sections",
            "6",
        ],
    );
    let got: Vec<f64> = v["mujoco"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    let want = v["pcc"][0].as_f64().unwrap();
    // Independent check of the PCC number: one section's midpoint radius is of the
    // order of the section's sagitta-scale offset, not zero and below the arc radius.
    assert!(want > 1e-3 && want < 0.04 / (PI / 3.0), "{want}");
    for g in &got {
        assert!(((g - want) / want).abs() < 0.02, "MuJoCo {got:?} vs PCC {want}");
    }
}

fn controls(out: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(out.join("controls.csv")).unwrap();
    let mut lines = text.lines();
    let head: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    (head, rows)
}

/// The per-hinge actuators instead of the air paths.
const JOINTS: &str = "export.actuators=\"joints\"";

/// The design's Instance, as the core builds it (for its DriveTables).
fn instance(name: &str, sets: &[&str]) -> snakec_core::model::Instance {
    let path = design(name);
    let mut sources = snakec_core::diag::Sources::default();
    let id = sources.add(path.display().to_string(), std::fs::read_to_string(&path).unwrap());
    let o: Vec<_> = sets.iter().map(|s| sources.add("--set", s.to_string())).collect();
    let (inst, diags) = snakec_core::check(&sources, id, &o);
    inst.unwrap_or_else(|| panic!("{name}: {diags:?}"))
}

/// The ADC counts of waveform.h's forward table, `[channel][sample]`.
fn firmware_counts(out: &Path, name: &str) -> Vec<Vec<f64>> {
    let h = std::fs::read_to_string(out.join(format!("firmware/{name}/waveform.h"))).unwrap();
    let body = &h[h.find("WAVE_FWD[").unwrap()..h.find("WAVE_BWD[").unwrap()];
    body.split('{')
        .skip(2)
        .map(|c| c[..c.find('}').unwrap()].split(',').map(|x| x.trim().parse().unwrap()).collect())
        .collect()
}

/// controls.csv has one column per air path, in kPa, and its rows are the firmware's
/// tables sample for sample: the core's DriveTables exactly (plus the steady steering
/// bias the firmware adds, clamped to the same limit), and waveform.h's ADC counts.
#[test]
fn path_controls_are_the_firmware_tables() {
    let bias = ["waveform.steer=\"left\"", "waveform.bias=\"30 kPa\""];
    for (name, sets, tag) in [
        ("snake6", &[][..], "sim-path-controls"),
        ("snake6", &bias[..], "sim-path-bias"),
        ("spiral6", &[][..], "sim-spiral-paths"),
    ] {
        let out = build_with(name, tag, sets);
        let inst = instance(name, sets);
        let tables = inst.tables.as_ref().unwrap();
        let (head, rows) = controls(&out);
        let paths: Vec<String> = (1..=tables.forward.len()).map(|k| format!("path{k}")).collect();
        assert_eq!(head[1..], paths[..], "{name}");
        assert_eq!(rows.len(), tables.samples, "{name}");
        let fw = inst.design.firmware.clone().unwrap();
        let max = fw.max_pressure.unwrap();
        let steady = inst.drive.as_ref().unwrap().steady_bias();
        let counts = firmware_counts(&out, name);
        let full_scale = 100.0 * 6894.757293168;
        for (i, row) in rows.iter().enumerate() {
            assert!((row[0] - i as f64 * tables.period / tables.samples as f64).abs() < 1e-9);
            for ch in 0..paths.len() {
                let table = tables.forward[ch][i];
                let bias = steady.filter(|&(c, _)| c == ch).map_or(0.0, |(_, b)| b);
                let want = (table + bias).min(max);
                let got = row[1 + ch] * 1e3;
                assert!((got - want).abs() <= 1e-6 * max, "{tag} row {i} path {}: {got} Pa, table {want} Pa", ch + 1);
                // The firmware's table holds the unbiased sample in whole ADC counts.
                let c = 1024.0 * (0.8 * (got - bias).max(0.0) / full_scale + 0.1);
                assert!(
                    (c - counts[ch][i]).abs() <= 0.5 + 1e-6,
                    "{tag} row {i} path {}: {c} counts vs {}",
                    ch + 1,
                    counts[ch][i]
                );
            }
        }
        if sets.len() == 2 {
            // Path 2 carries the 30 kPa left bias in every row.
            assert!(rows.iter().all(|r| r[2] >= 30.0 - 1e-6), "{tag}");
        }
    }
}

/// The hinge angles the four path pressures of one controls.csv row command, computed
/// here from airpaths.json: Δp = left − right chamber pressure of each half-module
/// (chambers fed by the paths of its row), κ = K_b·Δp, a hinge's angle κ·l with
/// l = 40 mm / K (snake6: K_b = 0.058 /(kPa·m)).
fn kb_dp_targets(airpaths: &Value, k: usize, row: &[f64]) -> Vec<f64> {
    let layout = airpaths["layout"].as_array().unwrap();
    let l = 0.040 / k as f64;
    let mut out = Vec::new();
    for m in airpaths["modules"].as_array().unwrap() {
        let paths: Vec<usize> =
            m["chamber_paths"].as_array().unwrap().iter().map(|p| p.as_u64().unwrap() as usize).collect();
        for seg in 1..=2 {
            let dp: f64 = layout
                .iter()
                .filter(|c| c["segment"] == seg)
                .map(|c| {
                    let side = if c["side"] == "left" { 1.0 } else { -1.0 };
                    side * row[1 + paths[c["chamber"].as_u64().unwrap() as usize - 1] - 1] * 1e3
                })
                .sum();
            out.extend(std::iter::repeat_n(0.058e-3 * dp * l, k));
        }
    }
    out
}

/// Playing the air-path controls in MuJoCo bends every hinge to its own share of κ =
/// K_b·Δp, although four actuators drive all 36 hinges: held still (no gravity or
/// contacts) within 0.1 % of the largest target, and played at the design's speed on
/// the floor within 15 % (the worst hinge and sample; the hinges' damping time
/// constant of 10 ms makes them lag a moving target by about a sample; measured 9.6 %).
#[test]
fn snake6_mujoco_hinges_track_kb_dp_from_the_air_paths() {
    let Some(py) = validator_python() else { return };
    let out = build(&design("snake6"), "sim-track");
    let k = json(&out.join("simulator.json"))["links_per_arc"].as_u64().unwrap() as usize;
    let airpaths = json(&out.join("airpaths.json"));
    let (_, rows) = controls(&out);
    let v = validator(&py, &["track", &out.to_string_lossy()]);
    let amp = kb_dp_targets(&airpaths, k, &rows[0]).iter().cloned().fold(0.0, |a: f64, b| a.max(b.abs()));
    assert!(amp > 0.1, "{amp}");
    let worst = |got: &Value, want: &[f64]| -> f64 {
        let got: Vec<f64> = got.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        assert_eq!(got.len(), want.len());
        got.iter().zip(want).map(|(g, w)| (g - w).abs()).fold(0.0, f64::max)
    };
    let mut still: f64 = 0.0;
    for (i, q) in v["static"].as_object().unwrap() {
        still = still.max(worst(q, &kb_dp_targets(&airpaths, k, &rows[i.parse::<usize>().unwrap()])));
    }
    let mut moving: f64 = 0.0;
    for (i, q) in v["dynamic"].as_array().unwrap().iter().enumerate() {
        moving = moving.max(worst(q, &kb_dp_targets(&airpaths, k, &rows[i])));
    }
    eprintln!(
        "snake6 hinges vs K_b·Δp·l (largest {amp:.4} rad): held {:.2e} rad ({:.3} %), on the floor {:.4} rad ({:.1} %)",
        still,
        100.0 * still / amp,
        moving,
        100.0 * moving / amp
    );
    assert!(still < 1e-3 * amp, "held: {still} rad");
    assert!(moving < 0.15 * amp, "moving: {moving} rad");
}

#[test]
fn snake6_joint_controls_are_kb_dp_times_link_length() {
    // The per-hinge form: every column a hinge's target angle.
    let out = build_with("snake6", "sim-controls", &[JOINTS]);
    let (head, rows) = controls(&out);
    assert_eq!(head[0], "t");
    // One period at the firmware's 64 samples.
    assert_eq!(rows.len(), 64);
    assert!((rows[1][0] - 1.0 / 64.0).abs() < 1e-12);
    let k = json(&out.join("simulator.json"))["links_per_arc"].as_u64().unwrap() as usize;
    let l = 0.040 / k as f64;
    // At t = 0 paths 1 and 4 are at p_m = 25 psi (Fig 2.9). In the default layout
    // chambers 1, 2 are on the right and 3, 4 on the left. Module 1 (row 3,2,1,4):
    // chambers 3 and 4, both left, are high, Δp = +p_m. Module 2 (row 2,1,4,3):
    // chamber 3, left-proximal, is high (+p_m), chamber 2, right-distal (−p_m).
    // κ = K_b·Δp, angle = κ·l.
    let q = 0.058e-3 * 25.0 * 6894.757 * l;
    let want: Vec<f64> = [vec![q; 2 * k], vec![q; k], vec![-q; k]].concat();
    for (i, w) in want.iter().enumerate() {
        let got = rows[0][1 + i];
        assert!((got - w).abs() < 1e-6, "{} = {got}, want {w}", head[1 + i]);
    }
}

/// Delay phase of the first harmonic of one column over the period.
fn phase(rows: &[Vec<f64>], col: usize) -> f64 {
    let n = rows.len() as f64;
    let (mut re, mut im) = (0.0, 0.0);
    for (i, r) in rows.iter().enumerate() {
        let a = 2.0 * PI * i as f64 / n;
        re += r[col] * a.cos();
        im += r[col] * a.sin();
    }
    im.atan2(re)
}

#[test]
fn reversing_the_phase_reverses_the_joint_wave() {
    let lag = build_with("snake6", "sim-rev-lag", &["waveform.phase=\"lag\"", JOINTS]);
    let lead = build_with("snake6", "sim-rev-lead", &["waveform.phase=\"lead\"", JOINTS]);
    let k = json(&lag.join("simulator.json"))["links_per_arc"].as_u64().unwrap() as usize;
    let step = |out: &Path| {
        let (_, rows) = controls(out);
        // First joint of module 1 and of module 2 (2 half-modules of K joints each).
        let d = phase(&rows, 1 + 2 * k) - phase(&rows, 1);
        (d + PI).rem_euclid(2.0 * PI) - PI
    };
    let (a, b) = (step(&lag), step(&lead));
    // Lag: the wave runs head-to-tail, so module 2 leads module 1 (negative delay step).
    assert!(a < -0.1 && b > 0.1, "phase steps lag {a}, lead {b}");
    assert!((a + b).abs() < 1e-6, "lead should mirror lag: {a} vs {b}");
}

#[test]
fn spiral_controls_turn_the_bending_plane_and_reverse_with_the_phase() {
    let lag = build_with("spiral6", "sim-spiral-lag", &["waveform.phase=\"lag\"", "waveform.bend=\"60 deg\"", JOINTS]);
    let lead =
        build_with("spiral6", "sim-spiral-lead", &["waveform.phase=\"lead\"", "waveform.bend=\"60 deg\"", JOINTS]);
    let (head, a) = controls(&lag);
    let (_, b) = controls(&lead);
    let n = a.len();
    assert_eq!(n, 96, "spiral6's firmware has 96 samples per period");
    // φ = +2πt/T versus −2πt/T: the lead drive at t is the lag drive at −t.
    for i in 0..n {
        for c in 1..head.len() {
            assert!((b[i][c] - a[(n - i) % n][c]).abs() < 1e-9, "row {i} {}", head[c]);
        }
    }
    // At t = 0 the bend lies along local +y (φ = 0): the first joint (z then y
    // hinges) turns about z only, by θ/K with θ = 60°.
    let k = json(&lag.join("simulator.json"))["links_per_arc"].as_u64().unwrap() as f64;
    assert_eq!(head[1], "act_j1z");
    assert!((a[0][1] - PI / 3.0 / k).abs() < 1e-6 && a[0][2].abs() < 1e-9, "{:?}", &a[0][..3]);
    // A quarter period later the bend lies along +z: the z hinge is idle.
    assert!(a[n / 4][1].abs() < 1e-6, "{:?}", &a[n / 4][..3]);
}

#[test]
fn arm_controls_are_baseline_cable_lengths_of_the_poses() {
    // Without [arm.trajectory] the arm holds its poses in turn: arm2 with that table cut.
    let text = std::fs::read_to_string(design("arm2")).unwrap();
    let (a, b) = text.split_at(text.find("[arm.trajectory]").unwrap());
    let rest = &b[b.find("\n[").unwrap() + 1..];
    let dir = scratch("sim-arm-poses-src");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("arm2.toml");
    std::fs::write(&file, format!("{a}{rest}")).unwrap();
    let out = build(&file, "sim-arm-controls");
    let (head, rows) = controls(&out);
    assert_eq!(head[1], "act_cable_s1_c1");
    // Four poses held in turn over 100 samples: the first is straight. From the base:
    // the tubing through the sections below (110 mm each), the hop of d = 10 mm out to
    // the guide, and its own section with endcaps (110 mm).
    let straight = [0.12, 0.12, 0.12, 0.23, 0.23, 0.23];
    for (c, w) in straight.iter().enumerate() {
        assert!((rows[0][1 + c] - w).abs() < 1e-9);
    }
    // The second (c-curve, both 45° towards cable 1) shortens cable 1 of section 1 by
    // d·φ_b = 10 mm·π/4 (eq 6.28).
    let c_curve = &rows[rows.len() / 4];
    assert!((c_curve[1] - (0.12 - 0.01 * PI / 4.0)).abs() < 1e-9, "{c_curve:?}");
}

/// With [arm.trajectory] the simulator plays the IK's path, as the firmware does. Each
/// row's cable lengths are inverted here for the bends (eq 6.28: three cables at 0°,
/// 120°, 240° of a section change by −d·φ·cos(ψ − γ), so φ·(cos γ, sin γ) =
/// −(2/3d)·Σ Δ_i (cos ψ_i, sin ψ_i)), and forward kinematics (eq 6.22-6.23) of those
/// bends must put the tip on arm2's circle (30 mm about the z axis at z = 200 mm).
#[test]
fn arm_controls_follow_the_ik_trajectory() {
    use nalgebra::{Matrix4, Vector3};
    let out = build(&design("arm2"), "sim-arm-controls-ik");
    let (_, rows) = controls(&out);
    let (l, h, d) = (0.1, 0.005, 0.01);
    let section = |phi: f64, g: f64| -> Matrix4<f64> {
        let cap = Matrix4::new_translation(&Vector3::new(0.0, 0.0, h));
        let rz = |a: f64| Matrix4::from_axis_angle(&Vector3::z_axis(), a);
        let mut arc = Matrix4::from_axis_angle(&Vector3::y_axis(), phi);
        if phi.abs() > 1e-12 {
            arc[(0, 3)] = (1.0 - phi.cos()) * l / phi;
            arc[(2, 3)] = phi.sin() * l / phi;
        } else {
            arc[(2, 3)] = l;
        }
        cap * rz(g) * arc * rz(-g) * cap
    };
    for row in &rows {
        let mut t: Matrix4<f64> = Matrix4::identity();
        for j in 0..2 {
            let straight = j as f64 * (2.0 * h + l) + d + 2.0 * h + l;
            let (mut bx, mut by) = (0.0, 0.0);
            for i in 0..3 {
                let psi = 2.0 * PI * i as f64 / 3.0;
                let dl = row[1 + 3 * j + i] - straight;
                bx -= 2.0 / (3.0 * d) * dl * psi.cos();
                by -= 2.0 / (3.0 * d) * dl * psi.sin();
            }
            t *= section(bx.hypot(by), by.atan2(bx));
        }
        let tip = Vector3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)]);
        // The lap is the circle's 10 s period and closes, so every row is on the circle.
        assert!((tip.z - 0.2).abs() < 2e-4 && (tip.x.hypot(tip.y) - 0.03).abs() < 2e-4, "t = {}: tip {tip:?}", row[0]);
    }
}

#[test]
fn a_very_fine_discretization_is_capped_so_mujoco_still_loads_it() {
    let Some(py) = validator_python() else { return };
    // K = 64 on snake6's 12 half-modules would nest 769 bodies; MuJoCo's XML parser
    // stops near 500, so K is capped and the cap is reported.
    let out = build_with("snake6", "sim-fine-k", &["export.links_per_half_module=64"]);
    let sim = json(&out.join("simulator.json"));
    let links = sim["links"].as_u64().unwrap();
    assert!(links <= 481, "{links}");
    assert!(sim["limitations"].as_array().unwrap().iter().any(|l| l.as_str().unwrap().contains("MuJoCo's XML parser")));
    let v = validator(&py, &["load", &out.to_string_lossy()]);
    assert_eq!(v["bodies"].as_u64().unwrap(), links);
}
