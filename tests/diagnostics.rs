//! Data-driven diagnostic cases, each with `# expect: CODE at `text`` header lines that
//! name a code and the line holding that text, and a .stderr snapshot of the rendered
//! output (SNAKEC_BLESS=1 rewrites the snapshots).
//!
//! tests/designs/err/*.toml must fail `snakec check` with exit 1, report each expected
//! error, and write nothing on `build`. tests/designs/warn/*.toml must pass `check`
//! with exit 0, report exactly the expected warnings and no error, and still build.
//! Every code that snakec can emit as a warning must have a warn case.

mod common;
use common::{root, scratch, snakec};
use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

const ERR: &str = "tests/designs/err";
const WARN: &str = "tests/designs/warn";

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Severity {
    Error,
    Warning,
}

impl Severity {
    /// The word the renderer and the JSON output use.
    fn word(self) -> &'static str {
        match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
        }
    }
}

/// One reported or expected diagnostic: its code and 1-based primary line.
type At = (String, usize);

/// The .toml cases of a folder, sorted so failures come in a stable order.
fn cases(dir: &str, at_least: usize) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = fs::read_dir(root().join(dir))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    assert!(v.len() >= at_least, "expected at least {at_least} cases in {dir}");
    v
}

/// The case's path relative to the repository root, as snakec prints it.
fn relative(case: &Path) -> String {
    case.strip_prefix(root()).unwrap().to_string_lossy().into_owned()
}

/// (code, 1-based line) pairs from the case's header.
fn expectations(text: &str) -> Vec<At> {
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

/// Each rendered diagnostic as (severity, code, primary line).
fn reported(stderr: &str, file: &str) -> Vec<(Severity, String, usize)> {
    let mut out = Vec::new();
    let mut head: Option<(Severity, String)> = None;
    for l in stderr.lines() {
        let start = [(Severity::Error, "error["), (Severity::Warning, "warning[")]
            .into_iter()
            .find_map(|(s, prefix)| l.strip_prefix(prefix).map(|rest| (s, rest)));
        if let Some((s, rest)) = start {
            head = Some((s, rest.split(']').next().unwrap().to_string()));
        } else if let (Some((s, c)), Some(pos)) = (&head, l.find("--> ")) {
            let loc = &l[pos + 4..];
            assert!(loc.starts_with(file), "span should point into {file}: {l}");
            let line: usize = loc[file.len() + 1..].split(':').next().unwrap().parse().unwrap();
            out.push((*s, c.clone(), line));
            head = None;
        }
    }
    out
}

/// The reported diagnostics of one severity, as (code, line).
fn of(got: &[(Severity, String, usize)], severity: Severity) -> Vec<At> {
    got.iter().filter(|d| d.0 == severity).map(|d| (d.1.clone(), d.2)).collect()
}

/// Every rendered diagnostic needs a span and a hint, whatever its severity.
fn spans_and_hints(rel: &str, stderr: &str, got: &[(Severity, String, usize)]) -> Vec<String> {
    let blocks = stderr.lines().filter(|l| l.starts_with("error[") || l.starts_with("warning[")).count();
    let mut failures = Vec::new();
    if blocks != got.len() {
        failures.push(format!("{rel}: every diagnostic needs a span ({blocks} rendered, {} with a span)", got.len()));
    }
    if stderr.matches("= help:").count() < blocks {
        failures.push(format!("{rel}: every diagnostic needs a hint"));
    }
    failures
}

/// Compares stderr with the case's .stderr snapshot, or rewrites it when blessing.
fn snapshot(case: &Path, rel: &str, stderr: &str) -> Option<String> {
    let snap = case.with_extension("stderr");
    if std::env::var("SNAKEC_BLESS").is_ok_and(|v| v == "1") {
        fs::write(&snap, stderr).unwrap();
        return None;
    }
    let want = fs::read_to_string(&snap).unwrap_or_default();
    (want != stderr)
        .then(|| format!("{rel}: rendered output differs from {} (SNAKEC_BLESS=1 to update)\n{stderr}", snap.display()))
}

fn sorted(mut v: Vec<At>) -> Vec<At> {
    v.sort();
    v
}

#[test]
fn every_bad_design_is_reported_where_it_is_wrong() {
    let mut failures = Vec::new();
    for case in cases(ERR, 15) {
        let rel = relative(&case);
        let text = fs::read_to_string(&case).unwrap();
        let o = snakec().args(["check", &rel]).output().unwrap();
        assert_eq!(o.status.code(), Some(1), "{rel} should fail with exit 1");
        let stderr = String::from_utf8(o.stderr).unwrap();
        let got = reported(&stderr, &rel);
        let errors = of(&got, Severity::Error);
        for exp in expectations(&text) {
            if !errors.contains(&exp) {
                failures.push(format!("{rel}: expected error {} at line {}, got {:?}", exp.0, exp.1, got));
            }
        }
        failures.extend(spans_and_hints(&rel, &stderr, &got));
        failures.extend(snapshot(&case, &rel, &stderr));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn every_warning_case_passes_check_with_exactly_its_warnings() {
    let mut failures = Vec::new();
    for case in cases(WARN, 1) {
        let rel = relative(&case);
        let text = fs::read_to_string(&case).unwrap();
        let o = snakec().args(["check", &rel]).output().unwrap();
        let stderr = String::from_utf8(o.stderr).unwrap();
        if o.status.code() != Some(0) {
            failures.push(format!("{rel}: warnings must not fail check, got {:?}\n{stderr}", o.status.code()));
        }
        let got = reported(&stderr, &rel);
        let errors = of(&got, Severity::Error);
        if !errors.is_empty() {
            failures.push(format!("{rel}: a warning case reported errors {errors:?}"));
        }
        // Compared as sorted lists, so a missing, an unexpected and a doubled warning all fail.
        let (want, warnings) = (sorted(expectations(&text)), sorted(of(&got, Severity::Warning)));
        if want.is_empty() {
            failures.push(format!("{rel}: a warning case needs `# expect:` lines"));
        }
        if want != warnings {
            failures.push(format!("{rel}: expected warnings {want:?}, got {warnings:?}"));
        }
        failures.extend(spans_and_hints(&rel, &stderr, &got));
        failures.extend(snapshot(&case, &rel, &stderr));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_failed_build_writes_nothing() {
    for case in cases(ERR, 15) {
        let out = scratch("err-build").join("out");
        let o = snakec().arg("build").arg(&case).arg("-o").arg(&out).output().unwrap();
        assert_eq!(o.status.code(), Some(1));
        assert!(!out.exists(), "{} left output behind", case.display());
        let leftovers: Vec<_> = fs::read_dir(out.parent().unwrap()).unwrap().collect();
        assert!(leftovers.is_empty(), "temporary files left behind");
    }
}

#[test]
fn a_design_with_warnings_still_builds() {
    for case in cases(WARN, 1) {
        let out = scratch("warn-build").join("out");
        let o = snakec().arg("build").arg(&case).arg("-o").arg(&out).output().unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(0), "{} should build: {stderr}", case.display());
        assert!(out.is_dir(), "{} wrote no output", case.display());
    }
}

#[test]
fn json_format_reports_the_same_places() {
    for (dir, exit, severity) in [(ERR, 1, Severity::Error), (WARN, 0, Severity::Warning)] {
        for case in cases(dir, 1) {
            let rel = relative(&case);
            let o = snakec().args(["check", "--format", "json", &rel]).output().unwrap();
            assert_eq!(o.status.code(), Some(exit), "{rel}");
            let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
            let diags = v[0]["diagnostics"].as_array().unwrap();
            let got: Vec<At> = diags
                .iter()
                .filter(|d| d["severity"] == severity.word())
                .map(|d| (d["code"].as_str().unwrap().to_string(), d["line"].as_u64().unwrap() as usize))
                .collect();
            for exp in expectations(&fs::read_to_string(&case).unwrap()) {
                assert!(got.contains(&exp), "{rel}: json lacks {} {exp:?}: {got:?}", severity.word());
            }
            assert!(diags.iter().all(|d| !d["hints"].as_array().unwrap().is_empty()));
        }
    }
}

/// The Rust sources of a folder, recursively, with `//` comment lines dropped so that a
/// comment mentioning a code does not count as emitting it.
fn sources(dir: &Path, out: &mut Vec<(PathBuf, String)>) {
    for e in fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            let text = fs::read_to_string(&p).unwrap();
            let code: Vec<&str> = text.lines().filter(|l| !l.trim_start().starts_with("//")).collect();
            out.push((p, code.join("\n")));
        }
    }
}

/// The variant names after each `Code::` in a text.
fn code_variants(text: &str) -> Vec<String> {
    text.match_indices("Code::")
        .map(|(i, m)| text[i + m.len()..].chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect())
        .collect()
}

/// The printed code of each `Code` variant, read from the `codes!` table's
/// `Variant = "E00NN"` lines.
fn code_table() -> BTreeMap<String, String> {
    let text = fs::read_to_string(root().join("crates/snakec-core/src/diag/codes.rs")).unwrap();
    let table: BTreeMap<String, String> = text
        .lines()
        .filter_map(|l| {
            let (variant, rest) = l.trim().split_once(" = \"")?;
            let code = rest.split('"').next()?;
            let ok = variant.chars().all(|c| c.is_alphanumeric()) && code.starts_with('E');
            ok.then(|| (variant.to_string(), code.to_string()))
        })
        .collect();
    assert!(table.get("TooThinToPrint").is_some_and(|c| c == "E0027"), "could not read the codes! table");
    table
}

/// Every code snakec can emit as a warning, found in the sources: the first argument of
/// each `Diagnostic::warning(...)`, where `p.code` stands for every code that the
/// printability problems (dims/printability.rs, all reported as warnings) use.
fn warning_codes() -> BTreeSet<String> {
    let mut files = Vec::new();
    for dir in ["crates", "src"] {
        sources(&root().join(dir), &mut files);
    }
    let printability = root().join("crates/snakec-core/src/dims/printability.rs");
    let mut variants = BTreeSet::new();
    for (path, text) in &files {
        let shown = path.strip_prefix(root()).unwrap().display();
        // A warning built by hand would escape the scan below, so only diag/ may do it.
        if text.contains("Severity::Warning") && !path.to_string_lossy().contains("snakec-core/src/diag/") {
            panic!("{shown} sets Severity::Warning directly; teach warning_codes() to find its codes");
        }
        for (i, m) in text.match_indices("Diagnostic::warning(") {
            let arg = text[i + m.len()..].trim_start();
            let arg = &arg[..arg.find([',', ')']).unwrap_or(arg.len())];
            if arg.is_empty() {
                // codespan's own `Diagnostic::warning()` in the renderer.
            } else if let Some(v) = arg.strip_prefix("Code::") {
                variants.insert(v.to_string());
            } else if arg == "p.code" && path.ends_with("design/checks/printable.rs") {
                let text = files.iter().find(|(p, _)| *p == printability).expect("dims/printability.rs").1.as_str();
                variants.extend(code_variants(text));
            } else {
                panic!("{shown}: cannot tell the code of Diagnostic::warning({arg}, ..); teach warning_codes()");
            }
        }
    }
    let table = code_table();
    variants
        .into_iter()
        .map(|v| table.get(&v).unwrap_or_else(|| panic!("Code::{v} is not in the codes! table")).clone())
        .collect()
}

#[test]
fn every_warning_code_has_a_case() {
    let emitted = warning_codes();
    // The printability codes and the pipe-contact warning, at the time of writing.
    assert!(emitted.len() >= 4, "the scan found too few warning codes: {emitted:?}");
    let covered: BTreeSet<String> = cases(WARN, 1)
        .iter()
        .flat_map(|c| expectations(&fs::read_to_string(c).unwrap()))
        .map(|(code, _)| code)
        .collect();
    let missing: Vec<_> = emitted.difference(&covered).collect();
    assert!(missing.is_empty(), "warning codes without a case in {WARN}: {missing:?}");
    let stray: Vec<_> = covered.difference(&emitted).collect();
    assert!(stray.is_empty(), "{WARN} expects codes the sources never emit as warnings: {stray:?}");
}
