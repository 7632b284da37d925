//! The air-path facts of chapter 2: under Table 2.1, pressurizing paths 1 and 4 puts
//! the six modules of snake6 in modes A, B, C, D, A, B; the 1st module passes through
//! A, B, C, D at the quarter periods (Fig 2.10); a lead instead of a lag reverses the
//! wave; and `routing = "auto"` finds a traveling wave wherever one exists.

mod common;
use common::{scratch, snakec};
use serde_json::Value;
use std::fs;

fn airpaths(args: &[&str], name: &str) -> Value {
    let out = scratch(name).join("o");
    let o = snakec().arg("build").args(args).arg("-o").arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&fs::read(out.join("airpaths.json")).unwrap()).unwrap()
}

fn modes_at(map: &Value, quarter: usize) -> String {
    map["modules"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["modes"][quarter]["mode"].as_str().unwrap_or("-").to_string())
        .collect()
}

#[test]
fn snake6_is_in_modes_a_b_c_d_a_b_when_paths_1_and_4_are_high() {
    let map = airpaths(&["designs/snake6.toml"], "ap-snake6");
    // At t = 0 the piecewise-linear drive has paths 1 and 4 high (Fig 2.9).
    let m0 = &map["modules"][0]["modes"][0];
    let pressurized: Vec<u64> =
        m0["pressurized_chambers"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
    let paths: Vec<u64> =
        pressurized.iter().map(|&c| map["modules"][0]["chamber_paths"][(c - 1) as usize].as_u64().unwrap()).collect();
    let mut paths = paths;
    paths.sort();
    assert_eq!(paths, vec![1, 4]);
    assert_eq!(modes_at(&map, 0), "ABCDAB");
    // Fig 2.10: the 1st module goes A, B, C, D over the period.
    let first: String = (0..4).map(|q| map["modules"][0]["modes"][q]["mode"].as_str().unwrap().to_string()).collect();
    assert_eq!(first, "ABCD");
    assert_eq!(map["wave"]["traveling"], true);
    assert_eq!(map["wave"]["wavelength_modules"].as_f64().unwrap(), 4.0);
}

#[test]
fn lead_reverses_the_wave() {
    let lag = airpaths(&["designs/snake6.toml"], "ap-lag");
    let lead = airpaths(&["designs/snake6.toml", "--set", "waveform.phase=lead"], "ap-lead");
    assert_eq!(lag["wave"]["propagation"], "head-to-tail");
    assert_eq!(lead["wave"]["propagation"], "tail-to-head");
    let step = |m: &Value| m["wave"]["phase_step_deg"].as_f64().unwrap();
    assert_eq!(step(&lag), -step(&lead));
    // Under lead the 1st module runs through the modes backwards: A, D, C, B (cyclically).
    let first: String = (0..4).map(|q| lead["modules"][0]["modes"][q]["mode"].as_str().unwrap().to_string()).collect();
    assert!("ADCBADCB".contains(&first), "{first}");
}

#[test]
fn auto_routing_reproduces_table_2_1_and_travels_for_any_length() {
    let map = airpaths(&["designs/snake6.toml", "--set", "planar.routing=\"auto\""], "ap-auto");
    assert_eq!(map["routing_synthesized"], true);
    let table: Vec<Vec<u64>> = vec![vec![3, 2, 1, 4], vec![2, 1, 4, 3], vec![1, 4, 3, 2], vec![4, 3, 2, 1]];
    assert_eq!(serde_json::to_value(&table).unwrap(), map["routing"]);
    for n in [2, 3, 5, 7, 12] {
        let map = airpaths(
            &["designs/snake6.toml", "--set", "planar.routing=\"auto\"", "--set", &format!("planar.modules={n}")],
            &format!("ap-auto-{n}"),
        );
        assert_eq!(map["wave"]["traveling"], true, "{n} modules");
    }
}

#[test]
fn auto_routing_with_six_paths_and_three_segments() {
    let layout = "planar.layout=[\"left-1\",\"left-2\",\"left-3\",\"right-1\",\"right-2\",\"right-3\"]";
    let map = airpaths(
        &[
            "designs/snake6.toml",
            "--set",
            layout,
            "--set",
            "planar.paths=6",
            "--set",
            "planar.routing=\"auto\"",
            "--set",
            "firmware.valve_pins=[2,3,5,6,7,8]",
            "--set",
            "firmware.sensor_pins=[\"A0\",\"A1\",\"A2\",\"A3\",\"A4\",\"A5\"]",
            "--set",
            "firmware.loop_rate=\"100 Hz\"",
        ],
        "ap-six",
    );
    assert_eq!(map["wave"]["traveling"], true);
    assert!((map["wave"]["phase_step_deg"].as_f64().unwrap().abs() - 60.0).abs() < 1e-6);
}

#[test]
fn spiral_sections_turn_by_the_twist() {
    let map = airpaths(&["designs/spiral6.toml"], "ap-spiral");
    let secs = map["sections"].as_array().unwrap();
    assert_eq!(secs.len(), 6);
    for w in secs.windows(2) {
        let a = w[0]["path_angles_deg"][0].as_f64().unwrap();
        let b = w[1]["path_angles_deg"][0].as_f64().unwrap();
        assert!(((b - a).rem_euclid(360.0) - 120.0).abs() < 1e-6);
    }
}
