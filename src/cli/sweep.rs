//! `snakec sweep FILE --vary PATH=START..END:STEP|PATH=WORD,... [--metric NAME ...] -o OUT.csv
//! [--plot OUT.svg] [--shard K/N] [--threads N]`: a design-space sweep as tidy CSV, or
//! as Parquet when OUT ends in `.parquet` ([`super::sweep_parquet`]).
//!
//! The computation is [`snakec_core::model::sweep`]; this file reads the design, writes the
//! output (through a temporary sibling, [`super::staged`]) and the plot, and shows a
//! progress bar when stderr is a terminal.

use super::staged::Staged;
use super::{load_sources, print_diagnostics, sweep_parquet, usage_error, DesignOpts, Exit};
use snakec_core::diag::{has_errors, render};
use snakec_core::model::sweep::{self, Plan};
use std::io::Write;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct SweepArgs {
    /// Design file
    pub file: PathBuf,
    /// A field to vary, by dotted path, with units: --vary waveform.bend=0deg..150deg:5deg,
    /// or a field of words over some of them: --vary skin.arrangement=RA,CA
    #[arg(long = "vary", value_name = "PATH=START..END:STEP|PATH=WORD,...", required_unless_present = "list_fields")]
    pub vary: Vec<String>,
    /// List every field this design's sweeps can vary, with its type and unit, and exit
    #[arg(long = "list-fields")]
    pub list_fields: bool,
    /// A metric to report (repeatable); default: the family's main metrics
    #[arg(long = "metric", value_name = "NAME")]
    pub metric: Vec<String>,
    /// Output CSV, or Parquet when the name ends in .parquet (default:
    /// <design file stem>-sweep.csv in the current folder)
    #[arg(short = 'o', long = "out", value_name = "OUT.csv|OUT.parquet")]
    pub out: Option<PathBuf>,
    /// Also write an SVG plot: lines for one varied field, a heatmap for two
    #[arg(long = "plot", value_name = "OUT.svg")]
    pub plot: Option<PathBuf>,
    /// Compute only shard K of N (1-based); the shards concatenate to the whole CSV
    #[arg(long = "shard", value_name = "K/N")]
    pub shard: Option<String>,
    /// Worker threads (default: all cores)
    #[arg(long = "threads")]
    pub threads: Option<usize>,
    /// Re-read every point through the design reader, as --set does, instead of the
    /// fast typed path (slower; gives the same rows)
    #[arg(long = "full-validation")]
    pub full_validation: bool,
    /// Largest number of points this run may compute; a larger grid is refused
    #[arg(long = "max-points", value_name = "N", default_value_t = DEFAULT_MAX_POINTS)]
    pub max_points: u64,
    #[command(flatten)]
    pub design: DesignOpts,
}

/// Points a sweep computes without `--max-points`: 10⁸, a few GB of CSV.
pub const DEFAULT_MAX_POINTS: u64 = 100_000_000;

/// Human-readable bytes.
fn size(bytes: f64) -> String {
    match bytes {
        b if b >= 1e9 => format!("{:.1} GB", b / 1e9),
        b if b >= 1e6 => format!("{:.1} MB", b / 1e6),
        b if b >= 1e3 => format!("{:.1} kB", b / 1e3),
        b => format!("{b:.0} B"),
    }
}

fn parse_shard(s: &str) -> Result<(u64, u64), String> {
    let (k, n) = s.split_once('/').ok_or_else(|| format!("--shard `{s}`: expected K/N, e.g. 1/4"))?;
    let (k, n): (u64, u64) = (
        k.trim().parse().map_err(|_| format!("--shard `{s}`: K is not a number"))?,
        n.trim().parse().map_err(|_| format!("--shard `{s}`: N is not a number"))?,
    );
    if n == 0 || k == 0 || k > n {
        return Err(format!("--shard `{s}`: need 1 <= K <= N"));
    }
    Ok((k, n))
}

pub fn run(a: SweepArgs) -> Exit {
    let (sources, file, overrides) = match load_sources(&a.file, &a.design) {
        Ok(x) => x,
        Err(e) => return usage_error(e),
    };
    let (base, diags) = snakec_core::design::load(&sources, file, &overrides);
    if has_errors(&diags) {
        print_diagnostics(&sources, &diags);
        eprintln!("{}: {}; no sweep", a.file.display(), render::summary(&diags));
        return Exit::DesignErrors;
    }
    let Some(base) = base else { return Exit::DesignErrors };
    if a.list_fields {
        print!("{}", list_fields(base.family));
        return Exit::Ok;
    }
    let mut axes = Vec::new();
    for v in &a.vary {
        match sweep::parse_axis(v, base.family) {
            Ok(ax) => axes.push(ax),
            Err(e) => return usage_error(format!("--vary {e}")),
        }
    }
    let metrics = match sweep::metrics_for(&a.metric, &base, "--metric") {
        Ok(m) => m,
        Err(e) => return usage_error(e),
    };
    if a.plot.is_some() && !(1..=2).contains(&axes.len()) {
        return usage_error("--plot needs one or two --vary fields");
    }
    let mut plan = Plan::new(sources.clone(), file, overrides, base, axes, metrics);
    if a.full_validation {
        plan.force_full_validation();
    }
    let Some(total) = plan.checked_total() else {
        return usage_error(format!("the grid has more than {} points", sweep::MAX_POINTS));
    };
    let (k, n) = match a.shard.as_deref().map(parse_shard).transpose() {
        Ok(s) => s.unwrap_or((1, 1)),
        Err(e) => return usage_error(e),
    };
    let range = sweep::shard_range(total, k, n);
    let out_path = a.out.clone().unwrap_or_else(|| {
        let stem = a.file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "design".into());
        PathBuf::from(format!("{stem}-sweep.csv"))
    });
    let parquet = out_path.extension().is_some_and(|e| e.eq_ignore_ascii_case("parquet"));
    // Say how big the run is before starting it, from a sample of its first rows.
    let points = range.end - range.start;
    let sample = points.min(256);
    let mut text = String::new();
    let stats = plan.rows(range.start..range.start + sample, &mut text, None, &mut None);
    let (estimate, kind) = if parquet {
        let valid = (sample - stats.invalid) as f64 / sample.max(1) as f64;
        (valid * points as f64 * sweep_parquet::bytes_per_row(&plan), "Parquet")
    } else {
        (text.len() as f64 / sample.max(1) as f64 * points as f64 + plan.header().len() as f64, "CSV")
    };
    eprintln!("sweep: {points} points, about {} of {kind}", size(estimate));
    if points > a.max_points {
        return usage_error(format!(
            "{points} points is more than --max-points {} (about {} of {kind}); \
             help: use coarser steps or fewer --vary fields, split it with --shard K/N, or raise --max-points",
            a.max_points,
            size(estimate)
        ));
    }
    let pool = match rayon::ThreadPoolBuilder::new().num_threads(a.threads.unwrap_or(0)).build() {
        Ok(p) => p,
        Err(e) => return usage_error(format!("cannot start worker threads: {e}")),
    };
    let bar = super::progress_bar(range.end - range.start, "points");
    let (staged, f) = match Staged::create(&out_path) {
        Ok(x) => x,
        Err(e) => return usage_error(format!("cannot write {}: {e}", out_path.display())),
    };
    // CSV chunks arrive as large strings; a buffer of 1 MB keeps the writes few. Parquet
    // writes its pages from where they are, with its own small buffer for the headers
    // ([`sweep_parquet::ParquetOut`]), so it writes to the file itself.
    let mut w = std::io::BufWriter::with_capacity(1 << 20, f);
    let started = std::time::Instant::now();
    let collect = a.plot.is_some();
    let progress = |d| bar.inc(d);
    let result = pool.install(|| {
        if parquet {
            let mut out = sweep_parquet::ParquetOut::new(w.get_mut(), &plan, (k, n), range.clone())?;
            // The writer makes the varied fields' columns from the grid rows.
            let encoder = out.encoder();
            let r = plan.run_columns(
                range.clone(),
                collect,
                false,
                &|t, e| encoder.prepare(t, e),
                &mut |t, e| out.write(t, e),
                &progress,
            )?;
            out.finish()?;
            Ok(r)
        } else {
            if k == 1 {
                w.write_all(plan.header().as_bytes())?;
            }
            plan.run(range.clone(), collect, &mut |text| w.write_all(text.as_bytes()), &progress)
        }
    });
    bar.finish_and_clear();
    let done = result.and_then(|r| {
        drop(w.into_inner().map_err(|e| e.into_error())?);
        staged.commit()?;
        Ok(r)
    });
    let (stats, data, first_error) = match done {
        Ok(r) => r,
        Err(e) => return usage_error(format!("cannot write {}: {e}", out_path.display())),
    };
    let secs = started.elapsed().as_secs_f64();
    eprintln!(
        "wrote {} rows of {} points to {} ({:.0} points/s, {} path)",
        stats.points - stats.invalid,
        stats.points,
        out_path.display(),
        stats.points as f64 / secs.max(1e-9),
        if plan.is_fast() { "fast" } else { "full re-validation" }
    );
    if stats.invalid > 0 {
        let (n, verb) = if stats.invalid == 1 {
            ("point is not a valid design", "it has")
        } else {
            ("points are not valid designs", "they have")
        };
        eprintln!("{} {n} (`snakec check --set` refuses it); {verb} no row. The first:", stats.invalid);
        if let Some(ds) = first_error {
            print_diagnostics(plan.sources(), &ds);
        }
    }
    if stats.no_value > 0 {
        eprintln!(
            "{} points have no value for some metric (e.g. no static solution); those cells are empty",
            stats.no_value
        );
    }
    if let Some(p) = &a.plot {
        let svg = snakec_emit::plots::sweep_svg(&plan, &data);
        if let Err(e) = std::fs::write(p, svg) {
            return usage_error(format!("cannot write {}: {e}", p.display()));
        }
    }
    Exit::Ok
}

/// The `--list-fields` table: path, type in words, description.
fn list_fields(family: snakec_core::design::Family) -> String {
    let rows: Vec<(String, String, &str)> = sweep::fields(family)
        .into_iter()
        .map(|(p, f)| {
            // A list item has the list's item type.
            let ty = match &f.ty {
                snakec_core::design::spec::Ty::List { item, .. } if p.ends_with(".M") => item,
                ty => ty,
            };
            // The schema's words are Markdown, with escaped bars.
            (p, snakec_core::design::schema::type_words(ty).replace("\\|", "|"), f.doc)
        })
        .collect();
    let w = rows.iter().map(|r| r.0.len()).max().unwrap_or(0);
    let name = family.as_str();
    let article = if name.starts_with(['a', 'e', 'i', 'o', 'u']) { "an" } else { "a" };
    let mut out = format!("Fields {article} {name} design's sweeps can vary (N, M: indices from 0):\n");
    for (p, ty, doc) in rows {
        let first = doc.split(". ").next().unwrap_or(doc).trim_end_matches('.');
        out.push_str(&format!("  {p:<w$}  {ty}: {first}\n"));
    }
    out
}

/// The metrics of each family, for `sweep --help`.
pub fn metrics_help() -> String {
    let mut out = String::from("Metrics (--metric NAME), by family:\n");
    for (label, family) in [
        ("planar (the serpentine model's gait, docs/sweep.md)", Some("planar")),
        ("spiral", Some("spiral")),
        ("arm", Some("arm")),
        ("any design with a skin", None),
    ] {
        out.push_str(&format!("  {label}:\n"));
        for m in sweep::METRICS.iter().filter(|m| m.3.map(|f| f.as_str()) == family) {
            out.push_str(&format!("    {:<28} {:>5}  {}\n", m.1, m.2, m.4));
        }
    }
    out.push_str("\nList the fields a design can vary with `snakec sweep DESIGN --list-fields`.");
    out
}
