//! The command-line contract: exit codes, overrides, explain, schema, determinism and
//! atomic output.

mod common;
use common::{root, scratch, snakec, validator_python};
use std::fs;

#[test]
fn exit_codes() {
    assert_eq!(snakec().args(["check", "designs/snake6.toml"]).status().unwrap().code(), Some(0));
    assert_eq!(snakec().args(["check", "tests/designs/err/missing_unit.toml"]).status().unwrap().code(), Some(1));
    assert_eq!(snakec().args(["check", "no/such/file.toml"]).output().unwrap().status.code(), Some(2));
    assert_eq!(snakec().args(["frobnicate"]).output().unwrap().status.code(), Some(2));
    assert_eq!(snakec().args(["explain", "E9998"]).output().unwrap().status.code(), Some(2));
}

#[test]
fn explain_prints_the_long_text() {
    let o = snakec().args(["explain", "E0004"]).output().unwrap();
    assert!(o.status.success());
    let s = String::from_utf8(o.stdout).unwrap();
    assert!(s.contains("missing-unit") && s.contains("25 psi"));
    let by_name = snakec().args(["explain", "missing-unit"]).output().unwrap();
    assert_eq!(by_name.stdout, s.as_bytes());
}

#[test]
fn overrides_are_validated_like_the_file() {
    // A valid override changes the build.
    let out = scratch("set-ok").join("o");
    let o =
        snakec().args(["build", "designs/snake6.toml", "--set", "planar.modules=8", "-o"]).arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let map: serde_json::Value = serde_json::from_slice(&fs::read(out.join("airpaths.json")).unwrap()).unwrap();
    assert_eq!(map["modules"].as_array().unwrap().len(), 8);

    // An override with a wrong unit is reported, located in the --set text.
    let o = snakec().args(["check", "designs/snake6.toml", "--set", "waveform.amplitude=\"20 mm\""]).output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8(o.stderr).unwrap();
    assert!(err.contains("error[E0005]") && err.contains("--> --set:1:"), "{err}");

    // A bare number needs a unit there too; an unknown path is an unknown field.
    let o = snakec().args(["check", "designs/snake6.toml", "--set", "waveform.period=2"]).output().unwrap();
    assert!(String::from_utf8_lossy(&o.stderr).contains("error[E0004]"));
    let o = snakec().args(["check", "designs/snake6.toml", "--set", "waveform.perod=\"2 s\""]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(err.contains("error[E0002]") && err.contains("did you mean `period`"), "{err}");
    // Unquoted text is taken as a string.
    let o = snakec().args(["check", "designs/snake6.toml", "--set", "waveform.amplitude=20psi"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = snakec().args(["check", "designs/snake6.toml", "--set", "nonsense"]).output().unwrap();
    assert!(String::from_utf8_lossy(&o.stderr).contains("error[E0014]"));
}

#[test]
fn builds_are_deterministic() {
    let a = scratch("det-a").join("o");
    let b = scratch("det-b").join("o");
    for d in [&a, &b] {
        assert!(snakec().args(["build", "designs/snake6.toml", "-o"]).arg(d).status().unwrap().success());
    }
    let names = |d: &std::path::Path| {
        let mut v: Vec<_> = fs::read_dir(d).unwrap().map(|e| e.unwrap().file_name()).collect();
        v.sort();
        v
    };
    assert_eq!(names(&a), names(&b));
    for n in names(&a) {
        if a.join(&n).is_file() {
            assert_eq!(fs::read(a.join(&n)).unwrap(), fs::read(b.join(&n)).unwrap(), "{n:?} differs");
        }
    }
}

#[test]
fn a_failed_build_leaves_the_previous_output_untouched() {
    let out = scratch("atomic").join("o");
    assert!(snakec().args(["build", "designs/snake6.toml", "-o"]).arg(&out).status().unwrap().success());
    let before = fs::read(out.join("manifest.json")).unwrap();
    let o =
        snakec().args(["build", "designs/snake6.toml", "--set", "planar.modules=0", "-o"]).arg(&out).output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(fs::read(out.join("manifest.json")).unwrap(), before);
}

#[test]
fn refuses_to_replace_a_folder_it_did_not_write() {
    let dir = scratch("foreign");
    fs::write(dir.join("precious.txt"), "keep me").unwrap();
    let o = snakec().args(["build", "designs/snake6.toml", "-o"]).arg(&dir).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(fs::read_to_string(dir.join("precious.txt")).unwrap(), "keep me");
}

#[test]
fn a_rebuild_refuses_to_delete_files_snakec_did_not_write() {
    let out = scratch("rebuild-foreign").join("o");
    assert!(snakec().args(["build", "designs/snake6.toml", "-o"]).arg(&out).status().unwrap().success());
    // A rebuild over snakec's own files replaces them.
    assert!(snakec().args(["build", "designs/snake6.toml", "-o"]).arg(&out).status().unwrap().success());
    fs::write(out.join("notes.txt"), "mine").unwrap();
    fs::write(out.join("meshes/tweaked.stl"), "mine too").unwrap();
    let o = snakec().args(["build", "designs/snake6.toml", "-o"]).arg(&out).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("notes.txt") && err.contains("meshes/tweaked.stl") && err.contains("--force"), "{err}");
    assert_eq!(fs::read_to_string(out.join("notes.txt")).unwrap(), "mine");
    // --force replaces the folder: only snakec's files remain.
    let o = snakec().args(["build", "designs/snake6.toml", "--force", "-o"]).arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!out.join("notes.txt").exists() && out.join("manifest.json").is_file());
}

#[test]
fn manifest_hashes_every_artifact() {
    let out = common::build(&root().join("designs/snake6.toml"), "manifest");
    let m: serde_json::Value = serde_json::from_slice(&fs::read(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(m["snakec_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(m["design_sha256"].as_str().unwrap().len(), 64);
    let arts = m["artifacts"].as_array().unwrap();
    assert!(arts.len() >= 3);
    for a in arts {
        let bytes = fs::read(out.join(a["path"].as_str().unwrap())).unwrap();
        assert_eq!(a["bytes"].as_u64().unwrap() as usize, bytes.len());
        assert_eq!(a["sha256"].as_str().unwrap(), snakec_emit::manifest::sha256_hex(&bytes));
    }
}

#[test]
fn the_schema_accepts_every_example_design() {
    let o = snakec().arg("schema").output().unwrap();
    assert!(o.status.success());
    let schema = scratch("schema").join("schema.json");
    fs::write(&schema, &o.stdout).unwrap();
    let Some(py) = validator_python() else { return };
    // jsonschema (a dependency of the validator venv) checks each design, parsed by tomllib.
    let script = r#"
import sys, json, tomllib, jsonschema, glob
schema = json.load(open(sys.argv[1]))
jsonschema.Draft202012Validator.check_schema(schema)
v = jsonschema.Draft202012Validator(schema)
for f in sorted(glob.glob("designs/*.toml")):
    errs = list(v.iter_errors(tomllib.load(open(f, "rb"))))
    assert not errs, (f, [e.message for e in errs])
bad = tomllib.loads('[robot]\nname = "x"\nfamily = "planar"\nmodlues = 3\n[waveform]\nkind = "sinusoidal"\n')
assert list(v.iter_errors(bad)), "schema must reject unknown fields"
print("ok")
"#;
    let o = std::process::Command::new(py).current_dir(root()).arg("-c").arg(script).arg(&schema).output().unwrap();
    assert!(o.status.success(), "{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
}

#[test]
fn docs_reference_is_fresh() {
    let o = snakec().args(["schema", "--markdown"]).output().unwrap();
    let reference = String::from_utf8(o.stdout).unwrap();
    let path = root().join("docs/design-language.md");
    let doc = fs::read_to_string(&path).unwrap();
    let (begin, end) = ("<!-- BEGIN FIELD REFERENCE (snakec schema --markdown) -->\n", "<!-- END FIELD REFERENCE -->");
    let start = doc.find(begin).expect("begin marker") + begin.len();
    let stop = doc.find(end).expect("end marker");
    if std::env::var("SNAKEC_BLESS").is_ok_and(|v| v == "1") {
        fs::write(&path, format!("{}{}{}", &doc[..start], reference, &doc[stop..])).unwrap();
    } else {
        assert_eq!(&doc[start..stop], reference, "docs/design-language.md is stale (SNAKEC_BLESS=1)");
    }
}

#[test]
fn the_manifest_lists_what_the_simulators_cannot_express() {
    // hu2009 has mu_f = 0.11 and mu_b = 0.14; MuJoCo's friction is symmetric.
    let out = common::build(&root().join("designs/hu2009.toml"), "manifest-limits");
    let m: serde_json::Value = serde_json::from_slice(&fs::read(out.join("manifest.json")).unwrap()).unwrap();
    let lims: Vec<&str> = m["simulator_limitations"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    assert!(lims.iter().any(|l| l.contains("mu_f") && l.contains("mu_b")), "{lims:?}");
    // With equal forward and backward friction there is nothing to say about it.
    let out = scratch("manifest-limits-sym").join("o");
    let o = snakec()
        .args(["build", "designs/hu2009.toml", "--set", "friction.mu_b=0.11", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success());
    let m: serde_json::Value = serde_json::from_slice(&fs::read(out.join("manifest.json")).unwrap()).unwrap();
    assert!(!m["simulator_limitations"].as_array().unwrap().iter().any(|l| l.as_str().unwrap().contains("mu_b")));
}

/// Issue 14, item 4: an arm path out of reach is refused by check and build, located at
/// the path's fields, and no firmware is written; a tolerance wide enough accepts it.
#[test]
fn an_unreachable_arm_trajectory_builds_nothing() {
    let out = common::scratch("arm-unreachable").join("out");
    let far = r#"arm.trajectory.center=["0 mm","0 mm","500 mm"]"#;
    let run = |args: &[&str]| common::snakec().args(args).output().expect("run snakec");
    let r = run(&["build", "designs/arm2.toml", "--set", far, "-o", out.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("error[E0026]") && stderr.contains("--set:1:"), "{stderr}");
    assert!(!out.exists(), "nothing may be written");
    assert_eq!(run(&["check", "designs/arm2.toml", "--set", far]).status.code(), Some(1));
    // The tolerance is the design's: a looser one accepts the nearer miss of the err case.
    assert_eq!(run(&["check", "tests/designs/err/arm_unreachable.toml"]).status.code(), Some(1));
    let loose =
        run(&["check", "tests/designs/err/arm_unreachable.toml", "--set", r#"arm.trajectory.tolerance="50 mm""#]);
    assert_eq!(loose.status.code(), Some(0), "{}", String::from_utf8_lossy(&loose.stderr));
}

/// Issue 15, item 4: shell completions, man pages, the metrics in `sweep --help`, and
/// `sweep --list-fields`.
#[test]
fn completions_man_pages_and_sweep_help() {
    let run = |args: &[&str]| common::snakec().args(args).output().expect("run snakec");
    let text = |o: &std::process::Output| String::from_utf8_lossy(&o.stdout).into_owned();
    for shell in ["bash", "zsh", "fish"] {
        let o = run(&["completions", shell]);
        assert!(o.status.success(), "{shell}");
        let script = text(&o);
        assert!(script.contains("snakec") && script.contains("sweep") && script.contains("list-fields"), "{shell}");
    }
    let dir = common::scratch("man");
    assert!(run(&["man", "-o", dir.to_str().unwrap()]).status.success());
    for page in ["snakec.1", "snakec-build.1", "snakec-sweep.1", "snakec-completions.1"] {
        let roff = std::fs::read_to_string(dir.join(page)).unwrap_or_else(|e| panic!("{page}: {e}"));
        assert!(roff.starts_with(".ie") || roff.contains(".TH"), "{page} is not a man page");
    }
    let sweep_man = std::fs::read_to_string(dir.join("snakec-sweep.1")).unwrap();
    assert!(sweep_man.contains("encapsulating_radius"), "the metrics belong in the sweep page");
    // Every metric appears in the help, under its family.
    let help = text(&run(&["sweep", "--help"]));
    for m in snakec_core::model::sweep::METRICS {
        assert!(help.contains(m.1), "{} missing from sweep --help", m.1);
    }
    // The listed fields are exactly what --vary accepts.
    let listed = text(&run(&["sweep", "designs/spiral6.toml", "--list-fields"]));
    assert!(listed.contains("waveform.bend") && listed.contains("an angle (deg)"), "{listed}");
    assert!(!listed.contains("arm.") && !listed.contains("planar."), "other families' fields: {listed}");
    for (path, field) in snakec_core::model::sweep::fields(snakec_core::design::Family::Spiral) {
        let path = path.replace(".N", ".0").replace(".M", ".0");
        // A field of words is varied over some of its words, any other over a range.
        let values = match field.ty {
            snakec_core::design::spec::Ty::Enum(words) => words[0].to_string(),
            _ => "1..2:1".to_string(),
        };
        snakec_core::model::sweep::parse_axis(&format!("{path}={values}"), snakec_core::design::Family::Spiral)
            .map(|_| ())
            .or_else(|e| if e.contains("needs a unit") || e.contains("whole number") { Ok(()) } else { Err(e) })
            .unwrap_or_else(|e| panic!("{path}: {e}"));
    }
    let arm = text(&run(&["sweep", "designs/arm2.toml", "--list-fields"]));
    assert!(arm.contains("poses.N.bend.M") && arm.contains("arm.trajectory.tolerance"), "{arm}");
}
