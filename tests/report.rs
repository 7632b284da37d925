//! robot.glb and report.html of every example design, checked with the real tools:
//! the Khronos glTF-Validator (tests/browser/validate_gltf.mjs) with zero errors and
//! zero warnings; trimesh and yourdfpy (tests/validators/check_gltf.py) for the mesh
//! volumes against the STLs, the node names against the URDF, and the animation
//! against controls.csv; and headless Chromium (tests/browser/check_report.mjs) for the
//! page: no console error, no request outside the folder, a 3D canvas that is drawn and
//! moves, every section. A screenshot of each report is left in
//! target/report-screenshots/ for a person to look at.

mod common;

use common::{build, have, root, validator_python};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

const DESIGNS: &[&str] = &["snake6", "spiral6", "arm2", "hu2009", "nav2023"];
/// Issue 15's budget for the two files together.
const BUDGET: u64 = 2_000_000;

fn design(name: &str) -> PathBuf {
    root().join("designs").join(format!("{name}.toml"))
}

/// Node and the npm tools of package.json (scripts/setup.sh installs them), if usable.
fn have_node_tools() -> bool {
    have(
        "node with node_modules (gltf-validator, playwright-core)",
        Command::new("node")
            .current_dir(root())
            .args(["-e", "require.resolve('gltf-validator'); require.resolve('playwright-core')"]),
    )
}

fn node(script: &str, args: &[&Path]) -> (bool, Vec<Value>, String) {
    let o = Command::new("node").current_dir(root()).arg(root().join("tests/browser").join(script)).args(args).output();
    let o = o.expect("run node");
    let stdout = String::from_utf8_lossy(&o.stdout).to_string();
    let lines = stdout.lines().filter_map(|l| serde_json::from_str(l).ok()).collect();
    (o.status.success(), lines, format!("{stdout}{}", String::from_utf8_lossy(&o.stderr)))
}

#[test]
fn every_build_has_a_glb_and_a_report_within_the_size_budget() {
    for d in DESIGNS {
        let out = build(&design(d), &format!("report-size-{d}"));
        let glb = std::fs::metadata(out.join("robot.glb")).expect("robot.glb").len();
        let html = std::fs::read_to_string(out.join("report.html")).expect("report.html");
        assert!(glb + html.len() as u64 <= BUDGET, "{d}: robot.glb {glb} B + report.html {} B", html.len());
        // The page is one file: no script, style or image is loaded from elsewhere (the
        // SVGs' xmlns names a namespace, not a request; Chromium checks the rest).
        for needle in ["<script src", "<link ", "<img ", "src=\"http", "href=\"http", "url(http"] {
            assert!(!html.contains(needle), "{d}: report.html contains {needle:?}");
        }
        for id in ["viewer", "airpaths", "waveforms", "predictions", "parts", "firmware", "limitations", "manifest"] {
            assert!(html.contains(&format!("id=\"{id}\"")), "{d}: no section {id}");
        }
        // The manifest lists both, and the report lists the other files.
        let manifest: Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
        let files: Vec<&str> =
            manifest["artifacts"].as_array().unwrap().iter().map(|a| a["path"].as_str().unwrap()).collect();
        assert!(files.contains(&"robot.glb") && files.contains(&"report.html"), "{d}: {files:?}");
        // (minijinja's HTML escaping writes '/' as an entity, which browsers read back.)
        let unescaped = html.replace("&#x2f;", "/");
        for f in files.iter().filter(|f| **f != "report.html") {
            assert!(unescaped.contains(&format!("href=\"{f}\"")), "{d}: the report's manifest lacks {f}");
        }
    }
}

#[test]
fn the_bundled_three_js_is_the_pinned_one() {
    let lock: Value =
        serde_json::from_str(&std::fs::read_to_string(root().join("package-lock.json")).unwrap()).unwrap();
    let pinned = lock["packages"]["node_modules/three"]["version"].as_str().expect("three in package-lock.json");
    let out = build(&design("arm2"), "report-three");
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains(&format!("three.js {pinned} ")), "the report names another three.js than {pinned}");
}

#[test]
fn gltf_validator_finds_no_error_and_no_warning() {
    if !have_node_tools() {
        return;
    }
    let outs: Vec<PathBuf> = DESIGNS.iter().map(|d| build(&design(d), &format!("report-gltf-{d}"))).collect();
    let glbs: Vec<PathBuf> = outs.iter().map(|o| o.join("robot.glb")).collect();
    let args: Vec<&Path> = glbs.iter().map(|p| p.as_path()).collect();
    let (ok, lines, text) = node("validate_gltf.mjs", &args);
    assert!(ok, "glTF-Validator: {text}");
    assert_eq!(lines.len(), DESIGNS.len(), "{text}");
    for l in &lines {
        assert_eq!((l["errors"].as_u64(), l["warnings"].as_u64()), (Some(0), Some(0)), "{l}");
    }
}

#[test]
fn glb_meshes_links_and_animation_agree_with_the_stls_urdf_and_controls() {
    let Some(py) = validator_python() else { return };
    for d in DESIGNS {
        // The animation plays the chain's hinge angles whatever the MJCF's actuators
        // are; controls.csv holds those angles in its per-hinge form.
        let out = common::scratch(&format!("report-check-{d}"));
        let b = common::snakec()
            .arg("build")
            .arg(design(d))
            .arg("-o")
            .arg(&out)
            .args(["--set", "export.actuators=\"joints\""])
            .output()
            .unwrap();
        assert!(b.status.success(), "{d}: {}", String::from_utf8_lossy(&b.stderr));
        let o = Command::new(&py).arg(root().join("tests/validators/check_gltf.py")).arg(&out).output().unwrap();
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{d}: {}{stdout}", String::from_utf8_lossy(&o.stderr));
        let v: Value = serde_json::from_str(stdout.lines().last().unwrap_or("null")).unwrap();
        // Every assembled part with an STL was compared (the spiral has none: it is cast).
        let expect_volumes = *d != "spiral6";
        assert_eq!(!v["volumes_mm3"].as_object().unwrap().is_empty(), expect_volumes, "{d}: {v}");
        let clips: Vec<&str> = v["animations"].as_array().unwrap().iter().map(|c| c.as_str().unwrap()).collect();
        let want: &[&str] = if *d == "arm2" { &["trajectory"] } else { &["forward", "backward"] };
        assert_eq!(clips, want, "{d}");
        assert!(
            v.get("fk_error").or(v.get("cable_length_error_m")).is_some(),
            "{d}: the animation was not replayed: {v}"
        );
    }
}

#[test]
fn reports_load_offline_in_chromium_and_show_the_moving_robot() {
    if !have_node_tools() || !have("chromium", Command::new("/usr/bin/chromium").arg("--version")) {
        return;
    }
    let shots = root().join("target").join("report-screenshots");
    std::fs::create_dir_all(&shots).unwrap();
    for d in DESIGNS {
        let out = build(&design(d), &format!("report-browser-{d}"));
        let png = shots.join(format!("{d}.png"));
        let (ok, lines, text) = node("check_report.mjs", &[&out.join("report.html"), &png]);
        assert!(ok, "{d}: {text}");
        let r = &lines[0];
        assert_eq!(r["console_errors"].as_array().map(|a| a.len()), Some(0), "{d}: {r}");
        assert_eq!(r["blocked_requests"].as_array().map(|a| a.len()), Some(0), "{d}: {r}");
        assert_eq!(r["animation"]["checked"], Value::Bool(true), "{d}: every design has a drive: {r}");
        assert!(png.metadata().map(|m| m.len() > 10_000).unwrap_or(false), "{d}: no screenshot");
    }
}
