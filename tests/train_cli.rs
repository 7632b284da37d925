//! `snakec train` and `snakec evaluate RUN`: an interrupted run resumes to the very
//! bytes of a straight one, a run folder is never overwritten, bad settings name their
//! field, and a run folder is scored and its Fig 4.9 paths drawn.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// A quick task: a coarse simulator, 10 s trials, small batches.
const QUICK: &str = "batch = 32\nwarmup = 32\nupdates_per_epoch = 5\ncheckpoint_every = 2\n\n[env]\nelements = 32\nsteps_per_period = 20\ntime_limit = \"10 s\"\n";

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("snakec-train-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn train(dir: &Path, extra: &[&str]) -> Command {
    std::fs::write(dir.join("quick.toml"), QUICK).unwrap();
    let mut c = common::snakec();
    c.args(["train", "designs/nav2023.toml", "--config"]).arg(dir.join("quick.toml")).args(["-o"]).arg(dir.join("run"));
    c.args(extra);
    c
}

fn files(run: &Path) -> Vec<(String, Vec<u8>)> {
    ["log.csv", "checkpoint.safetensors", "policy.safetensors", "curves.svg", "config.toml"]
        .iter()
        .map(|f| (f.to_string(), std::fs::read(run.join(f)).unwrap()))
        .collect()
}

#[test]
fn an_interrupted_run_resumes_to_the_bytes_of_a_straight_run() {
    let a = scratch("straight");
    let out = train(&a, &["--algo", "ber", "--epochs", "30"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let b = scratch("stopped");
    let mut child = train(&b, &["--algo", "ber", "--epochs", "30"]).spawn().unwrap();
    // Stop it once its first checkpoint is on disk.
    let t0 = Instant::now();
    while !b.join("run/checkpoint.safetensors").exists() {
        assert!(t0.elapsed() < Duration::from_secs(120), "no checkpoint appeared");
        std::thread::sleep(Duration::from_millis(5));
    }
    terminate(child.id());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "SIGTERM checkpoints and exits 130");
    let rows = std::fs::read_to_string(b.join("run/log.csv")).unwrap().lines().count() - 1;
    assert!(rows < 30, "the run was stopped early ({rows} epochs)");
    let out = common::snakec().args(["train", "--resume", "-o"]).arg(b.join("run")).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for ((name, x), (_, y)) in files(&a.join("run")).iter().zip(files(&b.join("run"))) {
        assert!(*x == y, "{name} differs between the straight and the resumed run");
    }
    // A run folder is scored by its policy, and Fig 4.9's paths are drawn beside.
    let out = common::snakec()
        .args(["evaluate"])
        .arg(a.join("run"))
        .args(["--targets", "2", "--seeds", "0"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("| nominal | BER |"));
    let csv = std::fs::read_to_string(a.join("run/evaluate.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3, "{csv}");
    let svg = std::fs::read_to_string(a.join("run/evaluate-fig4_9.svg")).unwrap();
    for t in ["(-0.8, 0.1) m", "(0, 0.5) m", "(0.8, 0.1) m"] {
        assert!(svg.contains(t), "{t} is labelled");
    }
    let _ = std::fs::remove_dir_all(a);
    let _ = std::fs::remove_dir_all(b);
}

fn terminate(pid: u32) {
    let ok = Command::new("kill").args(["-TERM", &pid.to_string()]).status().unwrap().success();
    assert!(ok);
}

#[test]
fn a_run_folder_is_not_overwritten() {
    let d = scratch("twice");
    let out = train(&d, &["--epochs", "2"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let before = files(&d.join("run"));
    let out = train(&d, &["--epochs", "2"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("already holds a run; pass --resume"));
    assert!(files(&d.join("run")) == before, "nothing was touched");
    // --resume may extend the run, not change how it learns.
    let out = common::snakec().args(["train", "--resume", "--algo", "ppo", "-o"]).arg(d.join("run")).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("only the epochs and the checkpoint interval may change"));
    let _ = std::fs::remove_dir_all(d);
}

#[test]
fn bad_settings_name_their_field_and_write_nothing() {
    let d = scratch("bad");
    for (config, says) in [
        ("[ddpg]\nhiden = [64]\n", "hiden"),
        ("[env]\ntime_limit = \"150 m\"\n", "`env.time_limit` = \"150 m\" should be"),
        ("epochs = 0\n", "`epochs` must be at least 1"),
        ("[ber.sample]\np0 = 1.5\ndecay = 0.0\nuntil = 10\n", "is a probability"),
    ] {
        std::fs::write(d.join("bad.toml"), config).unwrap();
        let out = common::snakec()
            .args(["train", "designs/nav2023.toml", "--config"])
            .arg(d.join("bad.toml"))
            .arg("-o")
            .arg(d.join("run"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{config}: {err}");
        assert!(err.contains(says), "{config}: {err}");
        assert!(!d.join("run").exists(), "{config}: nothing is written");
    }
    let out = common::snakec().args(["train", "designs/spiral6.toml", "-o"]).arg(d.join("run")).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("navigation needs a planar design"));
    assert!(!d.join("run").exists());
    let _ = std::fs::remove_dir_all(d);
}
