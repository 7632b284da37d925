//! `snakec navigate FILE --target X,Y [planner options] [-o path.csv]`: drives the
//! design's robot to a target with the model-predictive planner
//! ([`snakec_core::model::mpc`]) on the chapter 4 task, and writes the closed-loop
//! trajectory CSV, an SVG of the path and a JSON summary beside it
//! ([`snakec_emit::navigation`]). Only arguments and files here.

use super::{load_sources, print_diagnostics, progress_bar, usage_error, DesignOpts, Exit};
use snakec_core::design::units::{parse_quantity, Dim};
use snakec_core::model::mpc::{self, CandidateKind, Candidates, MpcSettings};
use snakec_core::model::navigation::NavSettings;
use snakec_core::model::Instance;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct NavigateArgs {
    /// Design file (a planar design driven by sinusoids on four paths, e.g. designs/nav2023.toml)
    pub file: PathBuf,
    /// Target of the COM, from the start at the origin heading along +x: X,Y in m, or with units ("0,500 mm")
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true)]
    pub target: String,
    /// Trajectory CSV (default: <design file stem>-navigate.csv in the current folder)
    #[arg(short = 'o', long = "out")]
    pub out: Option<PathBuf>,
    /// Seed of the planner's draws (random, cem)
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    #[command(flatten)]
    pub planner: PlannerOpts,
    #[command(flatten)]
    pub design: DesignOpts,
}

/// The planner's options, shared by `navigate` and `evaluate`.
#[derive(clap::Args, Debug, Clone)]
pub struct PlannerOpts {
    /// Candidate actions: a grid over the two biases (both wave directions), random shooting, or the cross-entropy method
    #[arg(long, value_enum, default_value = "grid")]
    pub planner: PlannerKind,
    /// grid: values per bias axis (2k² actions); random and cem: draws per round
    #[arg(long)]
    pub candidates: Option<usize>,
    /// Periods each candidate is rolled out for
    #[arg(long, default_value_t = MpcSettings::default().horizon)]
    pub horizon: usize,
    /// cem: rounds per decision [default: 3]
    #[arg(long)]
    pub iterations: Option<usize>,
    /// cem: elites refitted per round [default: 5]
    #[arg(long)]
    pub elites: Option<usize>,
    /// Body elements of the planning model
    #[arg(long, default_value_t = MpcSettings::default().model_elements)]
    pub model_elements: usize,
    /// Simulator steps per period of the planning model
    #[arg(long, default_value_t = MpcSettings::default().model_steps)]
    pub model_steps: usize,
    /// Re-fit the model's K_b and μ_t online from the plant's observed motion
    #[arg(long)]
    pub adapt: bool,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlannerKind {
    Grid,
    Random,
    Cem,
}

impl PlannerOpts {
    /// The planner's settings; `seed` seeds its draws.
    pub fn settings(&self, seed: u64) -> Result<MpcSettings, String> {
        if self.model_elements < 8 || self.model_steps < 1 {
            return Err("the planning model needs at least 8 elements and 1 step per period".into());
        }
        let kind = match self.planner {
            PlannerKind::Grid => CandidateKind::Grid,
            PlannerKind::Random => CandidateKind::Random,
            PlannerKind::Cem => CandidateKind::Cem,
        };
        let candidates = Candidates::new(kind, self.candidates, self.elites, self.iterations)?;
        Ok(MpcSettings {
            candidates,
            horizon: self.horizon,
            seed,
            model_elements: self.model_elements,
            model_steps: self.model_steps,
            adapt: self.adapt,
            ..MpcSettings::default()
        })
    }
}

/// Reads a design that must pass its checks, printing its diagnostics.
pub fn checked_instance(file: &Path, opts: &DesignOpts, what: &str) -> Result<Instance, Exit> {
    let (sources, id, overrides) = load_sources(file, opts).map_err(usage_error)?;
    let (inst, diags) = snakec_core::check(&sources, id, &overrides);
    print_diagnostics(&sources, &diags);
    inst.ok_or_else(|| {
        eprintln!("{}: {}; nothing {what}", file.display(), snakec_core::diag::render::summary(&diags));
        Exit::DesignErrors
    })
}

/// "X,Y": metres, or quantities with a length unit.
fn parse_target(text: &str) -> Result<[f64; 2], String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let [x, y] = parts[..] else {
        return Err(format!("--target `{text}`: expected X,Y, for example --target 0,0.5 or --target \"0 m,500 mm\""));
    };
    let one = |s: &str| -> Result<f64, String> {
        if let Ok(v) = s.parse::<f64>() {
            return Ok(v);
        }
        match parse_quantity(s) {
            Ok(q) if q.dim == Dim::LENGTH => Ok(q.si),
            _ => Err(format!(
                "--target `{text}`: `{s}` is not a length (a number in m, or one with a unit such as 500 mm)"
            )),
        }
    };
    let g = [one(x)?, one(y)?];
    if !g.iter().all(|v| v.is_finite()) {
        return Err(format!("--target `{text}` is not finite"));
    }
    Ok(g)
}

pub fn run(a: NavigateArgs) -> Exit {
    let target = match parse_target(&a.target) {
        Ok(g) => g,
        Err(e) => return usage_error(e),
    };
    let settings = match a.planner.settings(a.seed) {
        Ok(s) => s,
        Err(e) => return usage_error(e),
    };
    let inst = match checked_instance(&a.file, &a.design, "navigated") {
        Ok(i) => i,
        Err(exit) => return exit,
    };
    let bar = progress_bar(
        (NavSettings::for_design(&inst.design).time_limit / inst.design.waveform.period) as u64,
        "periods",
    );
    let cpu = std::time::Instant::now();
    let tick = || {
        bar.inc(1);
        true
    };
    let nav = match mpc::navigate(&inst, settings, target, &tick) {
        Ok(n) => n.expect("never stopped"),
        Err(e) => return usage_error(e),
    };
    let wall = cpu.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let name = inst.design.name.clone();
    let files = match snakec_emit::navigation::files(&snakec_emit::navigation::NavRun::of(&name, &nav)) {
        Ok(f) => f,
        Err(e) => return usage_error(format!("cannot draw the path: {e}")),
    };
    let csv_path = a.out.unwrap_or_else(|| {
        let stem = a.file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "design".into());
        PathBuf::from(format!("{stem}-navigate.csv"))
    });
    let (svg_path, json_path) = (csv_path.with_extension("svg"), csv_path.with_extension("json"));
    if let Err(exit) =
        super::simulate::write_all(&[(&csv_path, files.csv), (&svg_path, files.svg), (&json_path, files.json)])
    {
        return exit;
    }
    let outcome = if nav.episode.success { "reached" } else { "not reached" };
    eprintln!(
        "{name}: target ({:.3}, {:.3}) m {outcome} in {:.1} s ({} periods), v_avg {:.4} m/s (Table 4.1's BER: {}); \
         planning {:.2} s wall for {} model periods; wrote {}, {}, {}",
        target[0],
        target[1],
        nav.episode.time,
        nav.episode.steps,
        nav.episode.v_avg,
        snakec_emit::navigation::TABLE_4_1_BER_V_AVG,
        wall,
        nav.model_periods,
        csv_path.display(),
        svg_path.display(),
        json_path.display()
    );
    Exit::Ok
}
