//! `snakec evaluate FILE [--controller mpc|random ...] [--targets N] [--seeds S,...]
//! [--mismatch P=F,... | --mismatch-levels L,...] [-o results.csv] [--markdown table.md]`:
//! the Table 4.1 protocol ([`snakec_core::model::evaluation`]) for each controller, on
//! the nominal plant or on plants that differ from the model the planner uses. Prints
//! the table, and writes one CSV row per episode and, on request, the Markdown table.
//!
//! FILE may be a run folder of `snakec train`: then its policy is the controller, on
//! its design, and the COM paths to Fig 4.9's three targets are drawn beside the CSV.

use super::navigate::{checked_instance, PlannerOpts};
use super::{progress_bar, usage_error, DesignOpts, Exit};
use snakec_core::model::evaluation::{self, Controller, Episode, RandomPolicy, Scores, TABLE_4_1};
use snakec_core::model::mpc::Mpc;
use snakec_core::model::navigation::{Mismatch, NavEnv, NavSettings, Parameter};
use snakec_emit::learning_svg::{paths, Path};
use snakec_rl::policy::Policy;
use snakec_rl::store::Store;
use std::fmt::Write;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct EvaluateArgs {
    /// Design file (e.g. designs/nav2023.toml), or a run folder of `snakec train` (its policy is then the controller)
    pub file: PathBuf,
    /// A controller to score (repeatable): the model-predictive planner, or uniformly random actions
    #[arg(long = "controller", value_enum, default_values = ["mpc"])]
    pub controllers: Vec<ControllerKind>,
    /// Targets drawn from the half ring (d in [0.3, 1] m, α in [0, π])
    #[arg(long, default_value_t = 50)]
    pub targets: usize,
    /// Seed of the targets (the same set for every controller and seed)
    #[arg(long, default_value_t = 2023)]
    pub target_seed: u64,
    /// Controller seeds, comma-separated; every seed meets every target
    #[arg(long, value_delimiter = ',', default_values = ["0", "1", "2"])]
    pub seeds: Vec<u64>,
    /// One perturbed plant: factors on the nominal model, e.g. --mismatch mu_t=0.8,k_b=1.2
    /// (mu_f, mu_b, mu_t, k_b, period, gain)
    #[arg(long, value_delimiter = ',', value_name = "PARAM=FACTOR", conflicts_with = "mismatch_levels")]
    pub mismatch: Vec<String>,
    /// The robustness study: every parameter at 1 ± each level, one at a time, e.g. 0.1,0.2,0.3
    #[arg(long, value_delimiter = ',', value_name = "LEVEL")]
    pub mismatch_levels: Vec<f64>,
    /// One CSV row per episode (default: <design file stem>-evaluate.csv in the current folder)
    #[arg(short = 'o', long = "out")]
    pub out: Option<PathBuf>,
    /// Also write the results as a Markdown table
    #[arg(long, value_name = "TABLE.md")]
    pub markdown: Option<PathBuf>,
    #[command(flatten)]
    pub planner: PlannerOpts,
    #[command(flatten)]
    pub design: DesignOpts,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControllerKind {
    Mpc,
    Random,
}

impl ControllerKind {
    fn name(self) -> &'static str {
        match self {
            ControllerKind::Mpc => "MPC",
            ControllerKind::Random => "random",
        }
    }
}

fn parse_mismatch(items: &[String]) -> Result<Mismatch, String> {
    let pairs = items
        .iter()
        .map(|it| {
            let (p, f) = it.split_once('=').ok_or_else(|| format!("--mismatch `{it}`: expected PARAM=FACTOR"))?;
            let f: f64 = f.trim().parse().map_err(|_| format!("--mismatch `{it}`: the factor is not a number"))?;
            Ok((p.trim(), f))
        })
        .collect::<Result<Vec<_>, String>>()?;
    Mismatch::parse(pairs).map_err(|e| format!("--mismatch: {e}"))
}

pub fn run(a: EvaluateArgs) -> Exit {
    if a.targets == 0 || a.seeds.is_empty() {
        return usage_error("--targets and --seeds must not be empty");
    }
    if (1..a.controllers.len()).any(|i| a.controllers[..i].contains(&a.controllers[i])) {
        return usage_error("--controller: name each controller once");
    }
    // Every episode seeds the planner itself, from --seeds.
    let settings = match a.planner.settings(0) {
        Ok(s) => s,
        Err(e) => return usage_error(e),
    };
    let plants: Vec<Mismatch> = if !a.mismatch_levels.is_empty() {
        if let Some(l) = a.mismatch_levels.iter().find(|l| !(l.is_finite() && **l > 0.0 && **l < 1.0)) {
            return usage_error(format!("--mismatch-levels: {l} is not a fraction in (0, 1)"));
        }
        let mut v = vec![Mismatch::default()];
        for p in Parameter::ALL {
            for l in &a.mismatch_levels {
                v.push(Mismatch::of(p, 1.0 - l));
                v.push(Mismatch::of(p, 1.0 + l));
            }
        }
        v
    } else {
        match parse_mismatch(&a.mismatch) {
            Ok(m) => vec![m],
            Err(e) => return usage_error(e),
        }
    };
    let run_dir = a.file.is_dir();
    let inst = match if run_dir {
        super::train::run_instance(&a.file)
    } else {
        checked_instance(&a.file, &a.design, "evaluated")
    } {
        Ok(i) => i,
        Err(exit) => return exit,
    };
    let task = NavSettings::for_design(&inst.design);
    let mut plant = match NavEnv::from_instance(&inst, task.clone()) {
        Ok(p) => p,
        Err(e) => return usage_error(format!("{e}; see docs/rl.md for what navigation needs")),
    };
    let mut controllers: Vec<(String, Box<dyn Controller>)> = Vec::new();
    if run_dir {
        match load_policy(&a.file) {
            Ok(p) => controllers.push((p.algo.clone(), Box::new(p))),
            Err(e) => return usage_error(e),
        }
    } else {
        for &c in &a.controllers {
            let ctrl: Box<dyn Controller> = match c {
                ControllerKind::Mpc => match Mpc::new(&inst, settings, &task) {
                    Ok(m) => Box::new(m),
                    Err(e) => return usage_error(e),
                },
                ControllerKind::Random => Box::new(RandomPolicy::new()),
            };
            controllers.push((c.name().to_string(), ctrl));
        }
    }
    let targets = evaluation::half_ring_targets(a.targets, a.target_seed);
    let total = (plants.len() * controllers.len() * targets.len() * a.seeds.len()) as u64;
    let bar = progress_bar(total, "episodes");
    // (plant, controller, scores, planning seconds per step) and every episode.
    let mut rows: Vec<(String, String, Scores, f64)> = Vec::new();
    let mut csv =
        String::from("plant,controller,seed,target_x,target_y,success,time,v_avg,distance,deflection,steps,return\n");
    for m in &plants {
        for (name, ctrl) in controllers.iter_mut() {
            let t0 = std::time::Instant::now();
            let eps =
                evaluation::evaluate(&mut plant, ctrl.as_mut(), &targets, &a.seeds, *m, &|_| bar.inc(1), &|| true)
                    .expect("never stopped");
            let wall = t0.elapsed().as_secs_f64();
            let steps: usize = eps.iter().map(|e| e.steps).sum();
            write_episodes(&mut csv, &m.label(), name, &a.seeds, &eps);
            let s = evaluation::score(&eps);
            let line = format!(
                "{:<14} {:<7} success {:6.2} %  v_avg {:.4} m/s  distance {:.4}  deflection {:.4} rad",
                m.label(),
                name,
                s.success_rate,
                s.v_avg,
                s.distance,
                s.deflection
            );
            // A hidden bar (not a terminal) prints nothing: the log still gets the rows.
            if bar.is_hidden() {
                eprintln!("{line}");
            } else {
                bar.println(line);
            }
            rows.push((m.label(), name.clone(), s, wall / steps.max(1) as f64));
        }
    }
    bar.finish_and_clear();
    let what = if run_dir { format!("policy of {}", a.file.display()) } else { settings_line(&a.planner) };
    let table = markdown(&rows, a.targets, a.seeds.len(), &what);
    print!("{table}");
    let out = a.out.clone().unwrap_or_else(|| {
        if run_dir {
            return a.file.join("evaluate.csv");
        }
        let stem = a.file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "design".into());
        PathBuf::from(format!("{stem}-evaluate.csv"))
    });
    let fig =
        out.with_file_name(format!("{}-fig4_9.svg", out.file_stem().map(|s| s.to_string_lossy()).unwrap_or_default()));
    let mut files = vec![(&out, csv)];
    if run_dir {
        let (name, ctrl) = &mut controllers[0];
        match fig4_9(&mut plant, ctrl.as_mut(), name, a.seeds[0]) {
            Ok(svg) => files.push((&fig, svg)),
            Err(e) => return usage_error(e),
        }
    }
    if let Some(md) = &a.markdown {
        files.push((md, table));
    }
    if let Err(exit) = super::simulate::write_all(&files) {
        return exit;
    }
    eprintln!("{}: {total} episodes; wrote {}", inst.design.name, out.display());
    Exit::Ok
}

/// Fig 4.9's targets: backward, lateral and forward of the start, m.
const FIG_4_9: [[f64; 2]; 3] = [[-0.8, 0.1], [0.0, 0.5], [0.8, 0.1]];

fn load_policy(dir: &std::path::Path) -> Result<Policy, String> {
    let path = dir.join("policy.safetensors");
    let bytes = std::fs::read(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    Store::from_bytes(&bytes).and_then(|s| Policy::from_store(&s)).map_err(|e| format!("{}: {e}", path.display()))
}

/// The COM paths of one controller to Fig 4.9's three targets.
fn fig4_9(plant: &mut NavEnv, ctrl: &mut dyn Controller, name: &str, seed: u64) -> Result<String, String> {
    let runs: Vec<Path> = FIG_4_9
        .iter()
        .enumerate()
        .map(|(i, &g)| {
            let e = evaluation::episode(plant, ctrl, g, evaluation::episode_seed(seed, i), true);
            let outcome = if e.success { format!("reached in {:.0} s", e.time) } else { "not reached".into() };
            Path {
                label: format!("({}, {}) m: {outcome}", g[0], g[1]),
                xy: e.path.iter().map(|p| (p[1], p[2])).collect(),
                target: (g[0], g[1]),
                radius: plant.settings.target_radius,
            }
        })
        .collect();
    paths(&format!("{name}: COM paths to Fig 4.9's targets"), &runs)
}

fn write_episodes(csv: &mut String, plant: &str, ctrl: &str, seeds: &[u64], eps: &[Episode]) {
    let per_seed = eps.len() / seeds.len().max(1);
    for (i, e) in eps.iter().enumerate() {
        let seed = seeds[(i / per_seed.max(1)).min(seeds.len() - 1)];
        let _ = writeln!(
            csv,
            "{plant},{ctrl},{seed},{},{},{},{},{},{},{},{},{}",
            e.target[0], e.target[1], e.success as u8, e.time, e.v_avg, e.distance, e.deflection, e.steps, e.ret
        );
    }
}

fn settings_line(p: &PlannerOpts) -> String {
    format!(
        "planner {:?} (candidates {}), horizon {} periods, model {} elements × {} steps/period{}",
        p.planner,
        p.candidates.map_or("default".into(), |c| c.to_string()),
        p.horizon,
        p.model_elements,
        p.model_steps,
        if p.adapt { ", K_b and μ_t re-fitted online" } else { "" }
    )
}

/// The results as Markdown: one row per (plant, controller), then Table 4.1's rows.
fn markdown(rows: &[(String, String, Scores, f64)], targets: usize, seeds: usize, planner: &str) -> String {
    let mut t = format!(
        "{targets} half-ring targets × {seeds} seeds; {planner}.\n\n\
         | plant | controller | success (%) | v_avg (m/s) | distance (m/m) | deflection (rad) | wall per step (ms) |\n\
         |---|---|---:|---:|---:|---:|---:|\n"
    );
    for (plant, c, s, per_step) in rows {
        let _ = writeln!(
            t,
            "| {plant} | {c} | {:.2} | {:.4} | {:.4} | {:.4} | {:.1} |",
            s.success_rate,
            s.v_avg,
            s.distance,
            s.deflection,
            per_step * 1e3
        );
    }
    for (name, v, d, th, sr) in TABLE_4_1 {
        let _ = writeln!(t, "| Table 4.1 | {name} | {sr:.2} | {v:.4} | {d:.4} | {th:.4} | |");
    }
    t
}
