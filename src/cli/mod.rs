//! The command line, one file per subcommand. This is the only code that reads or
//! writes files.

mod build;
mod check;
mod completions;
mod evaluate;
mod explain;
mod man;
mod monitor;
mod navigate;
mod schema;
mod simulate;
mod staged;
mod sweep;
mod sweep_parquet;
mod train;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use snakec_core::diag::{render, Diagnostic, FileId, Sources};
use std::path::{Path, PathBuf};

/// Outcome of a command, as an exit code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Exit {
    Ok = 0,
    DesignErrors = 1,
    Usage = 2,
    /// Stopped by Ctrl-C or SIGTERM, as shells count it (128 + SIGINT).
    Interrupted = 130,
}

#[derive(Parser, Debug)]
#[command(name = "snakec", version, about = "A compiler for modular soft robots", propagate_version = true)]
pub struct Args {
    #[command(subcommand)]
    pub command: Command,
}

/// Options every design-reading command takes.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct DesignOpts {
    /// Override a design field, validated like the file: --set waveform.period="2 s"
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Validate designs and print diagnostics
    Check(check::CheckArgs),
    /// Compile a design into its artifacts
    Build(build::BuildArgs),
    /// Print the JSON Schema of the design language (or its Markdown reference)
    Schema(schema::SchemaArgs),
    /// Explain a diagnostic code
    Explain(explain::ExplainArgs),
    /// Simulate a design over time (planar: serpentine COM dynamics; spiral: in-pipe kinematics; arm: IK tracking)
    Simulate(simulate::SimulateArgs),
    /// Sweep numeric design fields over a grid and write metrics as CSV
    Sweep(sweep::SweepArgs),
    /// Drive a planar design to a target with the model-predictive planner (chapter 4's task)
    Navigate(navigate::NavigateArgs),
    /// Score controllers with the Table 4.1 protocol, on the nominal plant or perturbed ones
    Evaluate(evaluate::EvaluateArgs),
    /// Train a controller for chapter 4's task (BER, DDPG, HER or PPO), with checkpoints and --resume
    Train(train::TrainArgs),
    /// Drive and record a board running snakec firmware over its serial port (docs/serial.md)
    Monitor(monitor::MonitorArgs),
    /// Print a shell completion script (bash, zsh, fish, elvish, powershell)
    Completions(completions::CompletionsArgs),
    /// Write the man pages (snakec.1 and one per subcommand)
    Man(man::ManArgs),
}

/// The command line as clap sees it, with the help texts computed at run time (the
/// metrics of each family under `sweep --help`).
pub fn command() -> clap::Command {
    Args::command().mut_subcommand("sweep", |c| c.after_help(sweep::metrics_help()))
}

/// Parses the process arguments against [`command`]; exits with clap's usage error.
pub fn parse() -> Args {
    let matches = command().get_matches();
    Args::from_arg_matches(&matches).unwrap_or_else(|e| e.exit())
}

pub fn run(args: Args) -> i32 {
    let exit = match args.command {
        Command::Check(a) => check::run(a),
        Command::Build(a) => build::run(a),
        Command::Schema(a) => schema::run(a),
        Command::Explain(a) => explain::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Navigate(a) => navigate::run(a),
        Command::Evaluate(a) => evaluate::run(a),
        Command::Train(a) => train::run(a),
        Command::Monitor(a) => return monitor::run(a),
        Command::Completions(a) => completions::run(a),
        Command::Man(a) => man::run(a),
    };
    exit as i32
}

/// Reads a design and registers it and its overrides as sources.
pub(crate) fn load_sources(path: &Path, opts: &DesignOpts) -> Result<(Sources, FileId, Vec<FileId>), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mut sources = Sources::default();
    let file = sources.add(path.display().to_string(), text);
    let overrides = opts.set.iter().map(|s| sources.add("--set", s.clone())).collect();
    Ok((sources, file, overrides))
}

pub(crate) fn print_diagnostics(sources: &Sources, diags: &[Diagnostic]) {
    if !diags.is_empty() {
        eprint!("{}", render::text(sources, diags));
    }
}

pub(crate) fn usage_error(msg: impl std::fmt::Display) -> Exit {
    eprintln!("error: {msg}");
    Exit::Usage
}

/// A progress bar of `len` `unit`s on stderr when it is a terminal, else a hidden one
/// (so logs and pipes get no control characters).
pub(crate) fn progress_bar(len: u64, unit: &str) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let b = indicatif::ProgressBar::new(len);
    b.set_style(
        indicatif::ProgressStyle::with_template(&format!("{{bar:40}} {{pos}}/{{len}} {unit} ({{per_sec}}, {{eta}})"))
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    b
}

/// The default output folder of a design: generated/<file stem>.
pub(crate) fn default_out(path: &Path) -> PathBuf {
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "design".into());
    PathBuf::from("generated").join(stem)
}
