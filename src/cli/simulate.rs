//! `snakec simulate FILE [--periods N] [-o traj.csv]`: runs the family's model over time
//! ([`snakec_core::model::simulate`]) and writes the trajectory CSV, an SVG of it and a
//! JSON summary beside it ([`snakec_emit::simulation`]). Only arguments and files here.

use super::{load_sources, print_diagnostics, progress_bar, usage_error, DesignOpts, Exit};
use snakec_core::model::simulate::{self, Run};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct SimulateArgs {
    /// Design file
    pub file: PathBuf,
    /// Periods to simulate (default: the design's simulation.periods)
    #[arg(long)]
    pub periods: Option<usize>,
    /// Trajectory CSV (default: <design file stem>-trajectory.csv in the current folder)
    #[arg(short = 'o', long = "out")]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub design: DesignOpts,
}

pub fn run(a: SimulateArgs) -> Exit {
    let (sources, file, overrides) = match load_sources(&a.file, &a.design) {
        Ok(x) => x,
        Err(e) => return usage_error(e),
    };
    let (inst, diags) = snakec_core::check(&sources, file, &overrides);
    print_diagnostics(&sources, &diags);
    let Some(inst) = inst else {
        eprintln!("{}: {}; nothing simulated", a.file.display(), snakec_core::diag::render::summary(&diags));
        return Exit::DesignErrors;
    };
    let d = &inst.design;
    let bar = progress_bar(simulate::periods(d, a.periods) as u64, "periods");
    let run = simulate::run(&inst, a.periods, &|n| {
        bar.inc(n);
        true
    });
    bar.finish_and_clear();
    let run = match run {
        Ok(r) => r,
        Err(e) => return usage_error(e),
    };
    let files = match snakec_emit::simulation::files(&inst, &run) {
        Ok(f) => f,
        Err(e) => return usage_error(format!("cannot draw the trajectory: {e}")),
    };
    let csv_path = a.out.unwrap_or_else(|| default_csv(&a.file));
    let (svg_path, json_path) = (csv_path.with_extension("svg"), csv_path.with_extension("json"));
    if let Err(exit) = write_all(&[(&csv_path, files.csv), (&svg_path, files.svg), (&json_path, files.json)]) {
        return exit;
    }
    let what = match &run {
        Run::Planar(p) => format!(
            "{} periods, speed {:.4} m/s, turning {:+.4} rad/s, travel {:.0}° from the heading",
            p.periods,
            p.summary.speed,
            p.summary.turning_rate,
            p.summary.travel_vs_heading.to_degrees()
        ),
        // A spiral that misses the pipe wall has had warning E0024 printed above.
        Run::Spiral(s) => format!(
            "{} periods in the pipe, speed {:.4} m/s along the axis, rotation {:+.4} rad/s about it",
            s.periods, s.in_pipe.speed, s.in_pipe.roll_rate
        ),
        Run::Arm(r) => {
            let missing = r.samples_without_statics();
            if missing > 0 {
                eprintln!(
                    "{}: warning: the cable statics has no solution at {missing} samples; their cable columns are empty",
                    d.name
                );
            }
            format!(
                "{} periods of IK tracking, tip error up to {:.3} mm (rms {:.3} mm)",
                r.periods,
                r.max_error * 1e3,
                r.rms_error * 1e3
            )
        }
    };
    eprintln!("{}: {what}; wrote {}, {}, {}", d.name, csv_path.display(), svg_path.display(), json_path.display());
    Exit::Ok
}

/// `<stem>-trajectory.csv` in the current folder: beside, not inside, the build output,
/// which `snakec build` replaces as a whole.
fn default_csv(design: &std::path::Path) -> std::path::PathBuf {
    let stem = design.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "design".into());
    std::path::PathBuf::from(format!("{stem}-trajectory.csv"))
}

/// Writes the trajectory, its plot and its summary, creating folders as needed.
pub(crate) fn write_all(files: &[(&std::path::PathBuf, String)]) -> Result<(), Exit> {
    for (path, bytes) in files {
        if let Some(dir) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| usage_error(format!("cannot create {}: {e}", dir.display())))?;
        }
        std::fs::write(path, bytes).map_err(|e| usage_error(format!("cannot write {}: {e}", path.display())))?;
    }
    Ok(())
}
