//! `snakec train FILE --algo ber|ddpg|her|ppo --task fixed|random --epochs N --seed S
//! -o runs/NAME [--config train.toml] [--resume]`: trains a controller for the chapter 4
//! task on the design's robot ([`snakec_rl::train`]).
//!
//! The run folder holds everything needed to continue or evaluate it: `config.toml`
//! (every training setting), `design.toml` and `run.json` (the design as read and its
//! `--set` overrides), `checkpoint.safetensors`, `policy.safetensors`, `log.csv` (one
//! row per epoch) and `curves.svg`. All are rewritten together at every checkpoint, so
//! the log and the checkpoint always agree; Ctrl-C or SIGTERM checkpoints and stops.

use super::staged::Staged;
use super::{load_sources, print_diagnostics, progress_bar, usage_error, DesignOpts, Exit};
use snakec_emit::training;
use snakec_rl::config::{Algo, Flags, TrainConfig};
use snakec_rl::nav::Targets;
use snakec_rl::store::Store;
use snakec_rl::train::Trainer;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

#[derive(clap::Args, Debug)]
pub struct TrainArgs {
    /// Design file (a planar design driven by sinusoids, e.g. designs/nav2023.toml); not needed with --resume
    pub file: Option<PathBuf>,
    /// Run folder
    #[arg(short = 'o', long = "out")]
    pub out: PathBuf,
    /// Continue the run in the folder from its last checkpoint, bit for bit
    #[arg(long)]
    pub resume: bool,
    /// Training settings (TOML; docs/rl.md lists every field); flags below override it
    #[arg(long, value_name = "TRAIN.toml")]
    pub config: Option<PathBuf>,
    #[arg(long, value_enum)]
    pub algo: Option<AlgoArg>,
    /// fixed: the target (0, 0.5 m); random: the half ring with the expanding-area curriculum
    #[arg(long, value_enum)]
    pub task: Option<TaskArg>,
    /// Epochs in all (with --resume: a new total, to train further)
    #[arg(long)]
    pub epochs: Option<usize>,
    #[arg(long)]
    pub seed: Option<u64>,
    /// Epochs between checkpoints
    #[arg(long)]
    pub checkpoint_every: Option<usize>,
    /// Body elements of the simulator (coarser trains faster; docs/rl.md says how far)
    #[arg(long)]
    pub elements: Option<usize>,
    /// Simulator steps per drive period
    #[arg(long)]
    pub steps_per_period: Option<usize>,
    #[command(flatten)]
    pub design: DesignOpts,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum AlgoArg {
    Ber,
    Ddpg,
    Her,
    Ppo,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum TaskArg {
    Fixed,
    Random,
}

fn read(path: &Path) -> Result<String, String> {
    std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))
}

/// Writes one file of the run folder whole (temporary sibling, then rename).
fn put(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let (staged, mut f) = Staged::create(path).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    f.write_all(bytes).and_then(|_| f.sync_all()).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    drop(f);
    staged.commit().map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// The design of a run: its text as read, checked again (with the run's overrides).
pub fn run_instance(dir: &Path) -> Result<snakec_core::model::Instance, Exit> {
    let path = dir.join("run.json");
    let info: serde_json::Value = read(&path)
        .and_then(|t| serde_json::from_str(&t).map_err(|e| format!("{}: {e}", path.display())))
        .map_err(usage_error)?;
    let set = info["set"].as_array().map(|v| v.iter().filter_map(|s| s.as_str().map(str::to_string)).collect());
    let opts = DesignOpts { set: set.ok_or_else(|| usage_error(format!("{}: no `set` list", path.display())))? };
    super::navigate::checked_instance(&dir.join("design.toml"), &opts, "trained")
}

impl TrainArgs {
    fn flags(&self) -> Flags {
        Flags {
            algo: self.algo.map(|x| match x {
                AlgoArg::Ber => Algo::Ber,
                AlgoArg::Ddpg => Algo::Ddpg,
                AlgoArg::Her => Algo::Her,
                AlgoArg::Ppo => Algo::Ppo,
            }),
            task: self.task.map(|t| match t {
                TaskArg::Fixed => Targets::Fixed,
                TaskArg::Random => Targets::Random,
            }),
            epochs: self.epochs,
            seed: self.seed,
            checkpoint_every: self.checkpoint_every,
            elements: self.elements,
            steps_per_period: self.steps_per_period,
        }
    }
}

/// Writes the state files of the run folder.
fn save(dir: &Path, name: &str, t: &Trainer, rows: &[String]) -> Result<(), String> {
    for (file, bytes) in training::state(name, t, rows)? {
        put(&dir.join(file), &bytes)?;
    }
    Ok(())
}

/// Starts a run: checks the design and the settings, and writes the folder's inputs.
fn start(a: &TrainArgs) -> Result<(Trainer, Vec<String>), Exit> {
    let Some(file) = &a.file else {
        return Err(usage_error("snakec train needs a design file (or --resume with an existing run folder)"));
    };
    if a.out.join("checkpoint.safetensors").exists() {
        return Err(usage_error(format!(
            "{} already holds a run; pass --resume to continue it, or choose another -o",
            a.out.display()
        )));
    }
    let mut cfg = match &a.config {
        Some(p) => read(p)
            .and_then(|t| TrainConfig::from_toml(&t).map_err(|e| format!("{}: {e}", p.display())))
            .map_err(usage_error)?,
        None => TrainConfig::default(),
    };
    a.flags().apply(&mut cfg);
    cfg.check().map_err(usage_error)?;
    let (sources, id, overrides) = load_sources(file, &a.design).map_err(usage_error)?;
    let (inst, diags) = snakec_core::check(&sources, id, &overrides);
    print_diagnostics(&sources, &diags);
    let Some(inst) = inst else {
        eprintln!("{}: {}; nothing trained", file.display(), snakec_core::diag::render::summary(&diags));
        return Err(Exit::DesignErrors);
    };
    let trainer = Trainer::new(cfg, &inst).map_err(usage_error)?;
    std::fs::create_dir_all(&a.out).map_err(|e| usage_error(format!("cannot create {}: {e}", a.out.display())))?;
    let text = read(file).map_err(usage_error)?;
    for (name, bytes) in training::inputs(&trainer, &file.display().to_string(), &text, &a.design.set) {
        put(&a.out.join(name), &bytes).map_err(usage_error)?;
    }
    Ok((trainer, Vec::new()))
}

/// Continues a run from its folder.
fn resume(a: &TrainArgs) -> Result<(Trainer, Vec<String>), Exit> {
    let dir = &a.out;
    let mut cfg = read(&dir.join("config.toml"))
        .and_then(|t| TrainConfig::from_toml(&t).map_err(|e| format!("{}: {e}", dir.join("config.toml").display())))
        .map_err(usage_error)?;
    a.flags()
        .apply_to_resumed(&mut cfg)
        .map_err(|e| usage_error(format!("--resume: {e} (--epochs, --checkpoint-every)")))?;
    let inst = run_instance(dir)?;
    let bytes = std::fs::read(dir.join("checkpoint.safetensors"))
        .map_err(|e| usage_error(format!("cannot read {}: {e}", dir.join("checkpoint.safetensors").display())))?;
    let store = Store::from_bytes(&bytes).map_err(usage_error)?;
    let trainer = Trainer::resume(cfg, &inst, &store).map_err(usage_error)?;
    let log = read(&dir.join("log.csv")).map_err(usage_error)?;
    let rows: Vec<String> = log.lines().skip(1).map(str::to_string).collect();
    if rows.len() != trainer.epoch() {
        return Err(usage_error(format!(
            "{}: the log has {} epochs and the checkpoint {}; the folder was changed by hand",
            dir.display(),
            rows.len(),
            trainer.epoch()
        )));
    }
    put(&dir.join("config.toml"), trainer.cfg.to_toml().as_bytes()).map_err(usage_error)?;
    Ok((trainer, rows))
}

pub fn run(a: TrainArgs) -> Exit {
    let (mut trainer, mut rows) = match if a.resume { resume(&a) } else { start(&a) } {
        Ok(t) => t,
        Err(exit) => return exit,
    };
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        let _ = signal_hook::flag::register(sig, Arc::clone(&stop));
    }
    let name = a.out.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "run".into());
    let total = trainer.cfg.epochs;
    let bar = progress_bar(total as u64, "epochs");
    bar.set_position(trainer.epoch() as u64);
    let started = std::time::Instant::now();
    let (mut steps, first) = (0usize, trainer.epoch());
    let mut window: std::collections::VecDeque<(f64, bool)> = Default::default();
    while !trainer.finished() && !stop.load(Ordering::Relaxed) {
        let rec = trainer.run_epoch();
        let r = &rec.log;
        steps += r.steps;
        window.push_back((r.ret, r.success));
        if window.len() > 50 {
            window.pop_front();
        }
        let n = window.len() as f64;
        let ret = window.iter().map(|w| w.0).sum::<f64>() / n;
        let wins = window.iter().filter(|w| w.1).count() as f64 / n;
        bar.set_message(format!("return {ret:.1}, success {:.0}%", 100.0 * wins));
        bar.set_position(r.epoch as u64);
        rows.push(training::log_row(&rec));
        if r.epoch.is_multiple_of(trainer.cfg.checkpoint_every) || trainer.finished() {
            if let Err(e) = save(&a.out, &name, &trainer, &rows) {
                bar.abandon();
                return usage_error(e);
            }
            if !bar.is_hidden() {
                continue;
            }
            eprintln!("{name}: epoch {}/{total}, return {ret:.1}, success {:.0}% (last 50)", r.epoch, 100.0 * wins);
        }
    }
    let interrupted = !trainer.finished();
    if let Err(e) = save(&a.out, &name, &trainer, &rows) {
        bar.abandon();
        return usage_error(e);
    }
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let mut msg = format!(
        "{name}: {} epochs of {} ({} environment steps in {wall:.1} s, {:.0} steps/s); wrote {}",
        trainer.epoch() - first,
        trainer.cfg.algo.name(),
        steps,
        steps as f64 / wall.max(1e-9),
        a.out.display()
    );
    if interrupted {
        let _ = write!(msg, "; stopped at epoch {} — continue with --resume", trainer.epoch());
        eprintln!("{msg}");
        return Exit::Interrupted;
    }
    eprintln!("{msg}");
    Exit::Ok
}
