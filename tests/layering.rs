//! The crate graph is the pipeline, and its arrows point one way: `snakec-core` builds
//! with no C/C++ build, no CLI and no plotting (what the Python package and the
//! learners need), geometry depends only on core, emit on core and geometry, the
//! learners (`snakec-rl`) on core alone, and the Python bindings on the library
//! crates, not on the CLI. Read from
//! `cargo tree`, so a new dependency that breaks a layer fails here.

use std::collections::BTreeSet;
use std::process::Command;

mod common;

/// Every package a crate depends on (normal and build dependencies, not dev ones).
fn tree(package: &str) -> BTreeSet<String> {
    let out = Command::new(env!("CARGO"))
        .current_dir(common::root())
        .args(["tree", "--locked", "-p", package, "-e", "normal,build", "--prefix", "none", "--format", "{p}"])
        .output()
        .expect("run cargo tree");
    assert!(out.status.success(), "cargo tree failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .map(str::to_string)
        .filter(|name| name != package)
        .collect()
}

/// Crates that compile C or C++, or bind to it.
fn native(deps: &BTreeSet<String>) -> Vec<&String> {
    const BUILDERS: &[&str] = &["cc", "cmake", "cxx", "cxx-build", "bindgen", "pkg-config", "manifold-rs"];
    deps.iter().filter(|d| BUILDERS.contains(&d.as_str()) || d.ends_with("-sys")).collect()
}

fn forbid(package: &str, deps: &BTreeSet<String>, forbidden: &[&str]) {
    let found: Vec<&&str> = forbidden.iter().filter(|f| deps.contains(**f)).collect();
    assert!(found.is_empty(), "{package} must not depend on {found:?}");
}

#[test]
fn core_is_pure_rust_without_cli_or_plotting() {
    let deps = tree("snakec-core");
    // The probe must see the tree, or an empty answer would pass.
    assert!(deps.contains("nalgebra") && deps.contains("toml"), "{deps:?}");
    forbid(
        "snakec-core",
        &deps,
        &[
            "snakec-geometry",
            "snakec-emit",
            "snakec",
            "clap",
            "plotters",
            "indicatif",
            "minijinja",
            "urdf-rs",
            "stl_io",
        ],
    );
    assert!(native(&deps).is_empty(), "snakec-core must build without C/C++: {:?}", native(&deps));
}

#[test]
fn arrows_point_one_way() {
    let geometry = tree("snakec-geometry");
    assert!(geometry.contains("snakec-core"));
    forbid("snakec-geometry", &geometry, &["snakec-emit", "snakec", "clap", "plotters", "indicatif"]);
    let emit = tree("snakec-emit");
    assert!(emit.contains("snakec-core") && emit.contains("snakec-geometry"));
    forbid("snakec-emit", &emit, &["snakec", "clap", "indicatif"]);
    // The Python package binds the library crates, never the CLI.
    let py = tree("snakec-py");
    assert!(py.contains("snakec-core") && py.contains("snakec-emit") && py.contains("pyo3"), "{py:?}");
    forbid("snakec-py", &py, &["snakec", "clap", "indicatif"]);
    // The learners build on core alone: pure Rust, no plots, no CLI.
    let rl = tree("snakec-rl");
    assert!(rl.contains("snakec-core") && rl.contains("safetensors"), "{rl:?}");
    forbid("snakec-rl", &rl, &["snakec-geometry", "snakec-emit", "snakec", "clap", "plotters", "indicatif"]);
    assert!(native(&rl).is_empty(), "snakec-rl must build without C/C++: {:?}", native(&rl));
    for lib in ["snakec-core", "snakec-geometry", "snakec-emit", "snakec-rl"] {
        forbid(lib, &tree(lib), &["snakec-py", "pyo3", "numpy"]);
    }
}

#[test]
fn the_native_probe_sees_the_mesh_kernel() {
    // The check above can fail: geometry does build C++ (the Manifold kernel).
    assert!(!native(&tree("snakec-geometry")).is_empty());
}
