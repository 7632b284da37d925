//! `snakec build FILE [-o DIR]`: compile a design and write its artifacts atomically.
//!
//! Everything is computed in memory first. The files are then written to a temporary
//! sibling folder, which replaces the output folder in one rename, so a failed build
//! leaves the previous output untouched. The folder is replaced only when everything in
//! it is snakec's: the files its manifest.json lists. Anything else (a user's notes, a
//! folder that is not a snakec output) makes the build refuse, naming the files, unless
//! `--force` is given.

use super::{default_out, load_sources, print_diagnostics, usage_error, DesignOpts, Exit};
use snakec_emit::output::{foreign_files, write_atomically};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct BuildArgs {
    /// Design file
    pub file: PathBuf,
    /// Output folder (default: generated/<design file stem>)
    #[arg(short = 'o', long = "out")]
    pub out: Option<PathBuf>,
    /// Replace the output folder even when it holds files snakec did not write
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub design: DesignOpts,
}

pub fn run(a: BuildArgs) -> Exit {
    let (sources, file, overrides) = match load_sources(&a.file, &a.design) {
        Ok(x) => x,
        Err(e) => return usage_error(e),
    };
    let (artifacts, diags) = snakec_emit::compile(&sources, file, &overrides);
    print_diagnostics(&sources, &diags);
    let Some(artifacts) = artifacts else {
        eprintln!("{}: {}; nothing written", a.file.display(), snakec_core::diag::render::summary(&diags));
        return Exit::DesignErrors;
    };
    let out = a.out.unwrap_or_else(|| default_out(&a.file));
    if !a.force {
        let foreign = foreign_files(&out);
        if !foreign.is_empty() {
            let shown: Vec<String> = foreign.iter().take(10).map(|p| format!("  {}", p.display())).collect();
            let more =
                if foreign.len() > 10 { format!("\n  … and {} more", foreign.len() - 10) } else { String::new() };
            return usage_error(format!(
                "{} holds {} file(s) that its manifest.json does not list, which a rebuild would delete:\n{}{more}\nhelp: move them out, build into another folder with -o, or pass --force to replace the folder anyway",
                out.display(),
                foreign.len(),
                shown.join("\n")
            ));
        }
    }
    match write_atomically(&out, &artifacts) {
        Ok(()) => {
            eprintln!("wrote {} artifacts to {}", artifacts.len(), out.display());
            Exit::Ok
        }
        Err(e) => usage_error(e),
    }
}
