//! Data-driven diagnostic cases: every tests/designs/err/*.toml must fail `snakec check`
//! with exit 1, report each `# expect: CODE at `text`` header at the line holding that
//! text, write nothing on `build`, and render exactly as its .stderr snapshot
//! (SNAKEC_BLESS=1 rewrites the snapshots).

mod common;
use common::{root, scratch, snakec};
use std::fs;
use std::path::PathBuf;

fn cases() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = fs::read_dir(root().join("tests/designs/err"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    assert!(v.len() >= 15, "expected the diagnostic cases");
    v
}

/// (code, 1-based line) pairs from the case's header.
fn expectations(text: &str) -> Vec<(String, usize)> {
    let body_lines: Vec<&str> = text.lines().collect();
    text.lines()
        .filter_map(|l| l.strip_prefix("# expect: "))
        .map(|e| {
            let (code, rest) = e.split_once(" at `").expect("expect line: CODE at `text`");
            let needle = rest.trim_end_matches('`');
            let line = body_lines
                .iter()
                .position(|l| !l.starts_with('#') && l.contains(needle))
                .unwrap_or_else(|| panic!("`{needle}` not in the case"));
            (code.to_string(), line + 1)
        })
        .collect()
}

/// Each rendered diagnostic as (code, primary line).
fn reported(stderr: &str, file: &str) -> Vec<(String, usize)> {
    let mut out = Vec::new();
    let mut code: Option<String> = None;
    for l in stderr.lines() {
        if let Some(rest) = l.strip_prefix("error[") {
            code = Some(rest.split(']').next().unwrap().to_string());
        } else if let (Some(c), Some(pos)) = (&code, l.find("--> ")) {
            let loc = &l[pos + 4..];
            assert!(loc.starts_with(file), "span should point into {file}: {l}");
            let line: usize = loc[file.len() + 1..].split(':').next().unwrap().parse().unwrap();
            out.push((c.clone(), line));
            code = None;
        }
    }
    out
}

#[test]
fn every_bad_design_is_reported_where_it_is_wrong() {
    let bless = std::env::var("SNAKEC_BLESS").is_ok_and(|v| v == "1");
    let mut failures = Vec::new();
    for case in cases() {
        let rel = case.strip_prefix(root()).unwrap().to_string_lossy().into_owned();
        let text = fs::read_to_string(&case).unwrap();
        let o = snakec().args(["check", &rel]).output().unwrap();
        assert_eq!(o.status.code(), Some(1), "{rel} should fail with exit 1");
        let stderr = String::from_utf8(o.stderr).unwrap();
        let got = reported(&stderr, &rel);
        for exp in expectations(&text) {
            if !got.contains(&exp) {
                failures.push(format!("{rel}: expected {} at line {}, got {:?}", exp.0, exp.1, got));
            }
        }
        // Every diagnostic has a code, a span and a hint.
        let blocks = stderr.matches("error[").count();
        assert_eq!(blocks, got.len(), "{rel}: every error needs a span");
        assert!(stderr.matches("= help:").count() >= blocks, "{rel}: every error needs a hint");
        let snap = case.with_extension("stderr");
        if bless {
            fs::write(&snap, &stderr).unwrap();
        } else {
            let want = fs::read_to_string(&snap).unwrap_or_default();
            if want != stderr {
                failures.push(format!(
                    "{rel}: rendered output differs from {} (SNAKEC_BLESS=1 to update)\n{stderr}",
                    snap.display()
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_failed_build_writes_nothing() {
    for case in cases() {
        let out = scratch("err-build").join("out");
        let o = snakec().arg("build").arg(&case).arg("-o").arg(&out).output().unwrap();
        assert_eq!(o.status.code(), Some(1));
        assert!(!out.exists(), "{} left output behind", case.display());
        let leftovers: Vec<_> = fs::read_dir(out.parent().unwrap()).unwrap().collect();
        assert!(leftovers.is_empty(), "temporary files left behind");
    }
}

#[test]
fn json_format_reports_the_same_places() {
    for case in cases() {
        let rel = case.strip_prefix(root()).unwrap().to_string_lossy().into_owned();
        let o = snakec().args(["check", "--format", "json", &rel]).output().unwrap();
        assert_eq!(o.status.code(), Some(1));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let diags = v[0]["diagnostics"].as_array().unwrap();
        let got: Vec<(String, usize)> = diags
            .iter()
            .map(|d| (d["code"].as_str().unwrap().to_string(), d["line"].as_u64().unwrap() as usize))
            .collect();
        for exp in expectations(&fs::read_to_string(&case).unwrap()) {
            assert!(got.contains(&exp), "{rel}: json lacks {exp:?}: {got:?}");
        }
        assert!(diags.iter().all(|d| !d["hints"].as_array().unwrap().is_empty()));
    }
}
