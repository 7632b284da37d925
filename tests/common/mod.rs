//! Shared helpers of the integration tests: the snakec binary, and the external
//! validators, which fail the run under CI=true when missing instead of skipping.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A command running the snakec binary built for this test run.
pub fn snakec() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_snakec"));
    c.current_dir(root());
    c
}

fn in_ci() -> bool {
    std::env::var("CI").map(|v| v == "true" || v == "1").unwrap_or(false)
}

/// Whether an external tool is usable. When it is not: panics under CI=true, else
/// prints why the test is skipped and returns false.
pub fn have(tool: &str, probe: &mut Command) -> bool {
    let ok = probe.output().map(|o| o.status.success()).unwrap_or(false);
    if !ok {
        let msg = format!("validator `{tool}` is not available (run scripts/setup.sh)");
        if in_ci() {
            panic!("{msg}");
        }
        eprintln!("SKIPPED: {msg}");
    }
    ok
}

/// Whether a command is on PATH (see [`have`]).
pub fn have_cmd(cmd: &str) -> bool {
    have(cmd, Command::new("sh").args(["-c", &format!("command -v {cmd}")]))
}

/// The validators' Python (the pinned venv made by scripts/setup.sh), if usable.
pub fn validator_python() -> Option<PathBuf> {
    let p = std::env::var("SNAKEC_VALIDATOR_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|_| root().join(".venv-validators/bin/python"));
    have("validator venv", Command::new(&p).args(["-c", "import mujoco, pybullet, trimesh, manifold3d"])).then_some(p)
}

/// The validators' Python if it can import `modules` (e.g. `"pyarrow, polars"`); see
/// [`have`] for what happens when it cannot.
pub fn python_with(modules: &str) -> Option<PathBuf> {
    let p = std::env::var("SNAKEC_VALIDATOR_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|_| root().join(".venv-validators/bin/python"));
    have(&format!("validator venv with {modules}"), Command::new(&p).args(["-c", &format!("import {modules}")]))
        .then_some(p)
}

/// A fresh scratch folder under target/, removed at the start of each use.
pub fn scratch(name: &str) -> PathBuf {
    let d = root().join("target").join("test-scratch").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create scratch dir");
    d
}

/// Builds a design into a scratch folder and returns the folder.
pub fn build(design: &Path, name: &str) -> PathBuf {
    let out = scratch(name);
    let o = snakec().arg("build").arg(design).arg("-o").arg(&out).output().expect("run snakec");
    assert!(o.status.success(), "build failed: {}", String::from_utf8_lossy(&o.stderr));
    out
}
