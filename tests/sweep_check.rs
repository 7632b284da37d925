//! A sweep never answers where `check` refuses: for random points of every example
//! design's sweepable fields, the sweep writes a row exactly when `check --set` at that
//! point succeeds. Points are drawn around each field's value in the design (scaled,
//! negated, zeroed), so both sides of every range and check are visited.

use proptest::prelude::*;
use snakec_core::design::spec::{self, Ty};
use snakec_core::design::{typed, Design};
use snakec_core::diag::Sources;
use snakec_core::model::sweep::{default_metrics, parse_axis, Plan};

mod common;

/// A sweepable field of a design: its dotted path, its value there, and its unit.
struct Field {
    path: String,
    base: f64,
    unit: String,
    int: bool,
}

fn load(name: &str) -> (Sources, usize, Design) {
    let path = common::root().join("designs").join(name);
    let mut sources = Sources::default();
    let file = sources.add(path.display().to_string(), std::fs::read_to_string(&path).unwrap());
    let (design, diags) = snakec_core::design::load(&sources, file, &[]);
    (sources.clone(), file, design.unwrap_or_else(|| panic!("{name} is invalid: {diags:?}")))
}

/// The plain numbers the typed design holds for this design's family, and its whole
/// numbers that change its structure (the sweep's slow path).
fn fields(d: &Design) -> Vec<Field> {
    let mut out = Vec::new();
    for (path, set) in typed::NUMBERS {
        let Some(base) = typed::number_at(&d.tree, path) else { continue };
        if !set(&mut d.clone(), base) {
            continue;
        }
        let names: Vec<&str> = path.split('.').collect();
        let unit = match &spec::lookup(&names).expect("NUMBERS paths are spec fields").ty {
            Ty::Qty(dim, _) => dim.si_unit(),
            _ => String::new(),
        };
        out.push(Field { path: path.to_string(), base, unit, int: false });
    }
    for path in ["spiral.sections", "arm.sections", "planar.modules", "planar.bellows", "spiral.bellows"] {
        if let Some(base) = typed::number_at(&d.tree, path) {
            out.push(Field { path: path.to_string(), base, unit: String::new(), int: true });
        }
    }
    out
}

fn literal(f: &Field, v: f64) -> String {
    if f.int {
        format!("{}", v.round() as i64)
    } else if f.unit.is_empty() {
        format!("{v:e}")
    } else {
        format!("{v:e} {}", f.unit)
    }
}

/// Whether `check --set path=v` accepts the design, and whether a one-point sweep at v
/// writes a row.
fn both(name: &str, f: &Field, v: f64) -> (bool, bool) {
    let (mut sources, file, base) = load(name);
    let value = literal(f, v);
    let set =
        if f.int || f.unit.is_empty() { format!("{}={value}", f.path) } else { format!("{}=\"{value}\"", f.path) };
    let o = sources.add("--set", set);
    let (inst, _) = snakec_core::check(&sources, file, &[o]);
    let step = if f.int { "1".to_string() } else { literal(f, if v == 0.0 { 1.0 } else { v.abs() }) };
    let axis = parse_axis(&format!("{}={value}..{value}:{step}", f.path), base.family).expect("axis parses");
    assert_eq!(axis.count, 1);
    let metrics = default_metrics(&base);
    let plan = Plan::new(sources, file, Vec::new(), base, vec![axis], metrics);
    let mut csv = String::new();
    let mut first_error = None;
    plan.rows(0..1, &mut csv, None, &mut first_error);
    (inst.is_some(), !csv.is_empty())
}

fn scales() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(-1.0),
        Just(1.0),
        prop::sample::select(vec![0.1, 0.5, 0.9, 1.1, 1.5, 2.0, 3.0, 10.0]),
        -0.5f64..4.0,
    ]
}

fn agree(name: &str) {
    let (_, _, d) = load(name);
    let fs = fields(&d);
    assert!(fs.len() >= 5, "{name}: too few sweepable fields");
    let n = fs.len();
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig { cases: 96, ..ProptestConfig::default() });
    let (rows, refused) = (std::cell::Cell::new(0), std::cell::Cell::new(0));
    runner
        .run(&(0..n, scales()), |(i, k)| {
            let f = &fs[i];
            let v = if f.int { (f.base * k).round() } else { f.base * k };
            let (checked, row) = both(name, f, v);
            prop_assert_eq!(checked, row, "{}: {} = {} (check {}, sweep row {})", name, f.path, v, checked, row);
            let outcome = if row { &rows } else { &refused };
            outcome.set(outcome.get() + 1);
            Ok(())
        })
        .unwrap();
    // The points must visit both outcomes, or the property says nothing.
    let (rows, refused) = (rows.get(), refused.get());
    assert!(rows > 0 && refused > 0, "{name}: {rows} rows, {refused} refused");
}

/// The file names of designs/*.toml, sorted.
fn example_designs() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(common::root().join("designs"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    names.sort();
    names
}

#[test]
fn every_example_design_sweeps_where_check_accepts() {
    let names = example_designs();
    assert!(names.len() >= 4, "{names:?}");
    for name in &names {
        agree(name);
    }
}

/// Sweep points skip the checks that only warn; none of them may refuse a design, on
/// the example designs or on the warning cases (which trigger every warning).
#[test]
fn checks_marked_as_warning_only_never_refuse() {
    use snakec_core::design::checks::CHECKS;
    let mut files: Vec<std::path::PathBuf> = ["designs", "tests/designs/warn"]
        .iter()
        .flat_map(|d| std::fs::read_dir(common::root().join(d)).unwrap().map(|e| e.unwrap().path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() > 10);
    let mut warned = 0;
    for path in &files {
        let mut sources = Sources::default();
        let file = sources.add(path.display().to_string(), std::fs::read_to_string(path).unwrap());
        let (design, diags) = snakec_core::design::load(&sources, file, &[]);
        let design = design.unwrap_or_else(|| panic!("{} is invalid: {diags:?}", path.display()));
        for c in CHECKS.iter().filter(|c| !c.refuses) {
            let mut out = Vec::new();
            (c.run)(&design, &mut out);
            assert!(out.iter().all(|d| !d.is_error()), "{} refuses {}", c.name, path.display());
            warned += out.len();
        }
    }
    assert!(warned > 0, "the warning cases must trigger the warning-only checks");
}

/// A sweep keeps a check's verdict while the fields it does not `read` change, so each
/// check's `reads` must name every field its diagnostics depend on. For random pairs
/// of fields of every example design, one that the check reads is moved first (so the
/// check sits on both sides of its thresholds), then one it does not read: the check's
/// diagnostics must not change. Model-stage checks run only on designs the design
/// stage accepts, as in `check`.
#[test]
fn checks_depend_only_on_the_fields_they_read() {
    use snakec_core::design::checks::{Stage, CHECKS};
    let names = example_designs();
    let said = |c: &snakec_core::design::checks::Check, d: &Design| -> Vec<String> {
        let mut out = Vec::new();
        (c.run)(d, &mut out);
        out.iter().map(|x| format!("{x:?}")).collect()
    };
    let design_stage_passes = |d: &Design| {
        let mut out = Vec::new();
        for c in CHECKS.iter().filter(|c| c.stage == Stage::Design && c.refuses) {
            (c.run)(d, &mut out);
        }
        !snakec_core::diag::has_errors(&out)
    };
    let compared = std::cell::Cell::new(0);
    for name in &names {
        let (_, _, d) = load(name);
        let fs: Vec<Field> = fields(&d).into_iter().filter(|f| !f.int).collect();
        for c in CHECKS.iter().filter(|c| c.refuses) {
            let (read, other): (Vec<&Field>, Vec<&Field>) = fs.iter().partition(|f| c.reads(&f.path));
            if other.is_empty() {
                continue;
            }
            // The model stage's checks solve models (the arm's tracks its trajectory):
            // fewer cases there.
            let cases = if c.stage == Stage::Model { 4 } else { 16 };
            let mut runner =
                proptest::test_runner::TestRunner::new(ProptestConfig { cases, ..ProptestConfig::default() });
            let strategy = (0..read.len().max(1), scales(), 0..other.len(), scales());
            runner
                .run(&strategy, |(i, k, j, m)| {
                    let mut a = d.clone();
                    if let Some(f) = read.get(i) {
                        typed::setter(&f.path).unwrap()(&mut a, f.base * k);
                    }
                    let mut b = a.clone();
                    let g = other[j];
                    typed::setter(&g.path).unwrap()(&mut b, g.base * m);
                    if c.stage == Stage::Model && !(design_stage_passes(&a) && design_stage_passes(&b)) {
                        return Ok(());
                    }
                    prop_assert_eq!(
                        said(c, &a),
                        said(c, &b),
                        "{}: check `{}` changes with {}, which its `reads` leaves out",
                        name,
                        c.name,
                        g.path
                    );
                    compared.set(compared.get() + 1);
                    Ok(())
                })
                .unwrap();
        }
    }
    assert!(compared.get() > 300, "{} comparisons", compared.get());
}
