//! `snakec build FILE [-o DIR]`: compile a design and write its artifacts atomically.
//!
//! Everything is computed in memory first. The files are then written to a temporary
//! sibling folder, which replaces the output folder in one rename, so a failed build
//! leaves the previous output untouched.

use super::{default_out, load_sources, print_diagnostics, usage_error, DesignOpts, Exit};
use snakec_emit::Artifact;
use std::fs;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct BuildArgs {
    /// Design file
    pub file: PathBuf,
    /// Output folder (default: generated/<design file stem>)
    #[arg(short = 'o', long = "out")]
    pub out: Option<PathBuf>,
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
    match write_atomically(&out, &artifacts) {
        Ok(()) => {
            eprintln!("wrote {} artifacts to {}", artifacts.len(), out.display());
            Exit::Ok
        }
        Err(e) => usage_error(e),
    }
}

/// Replaces `out` with exactly `artifacts`.
pub fn write_atomically(out: &Path, artifacts: &[Artifact]) -> Result<(), String> {
    if out.exists() && !is_replaceable(out) {
        return Err(format!(
            "{} exists and is not a snakec output folder (no manifest.json); refusing to replace it",
            out.display()
        ));
    }
    let parent = out.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    fs::create_dir_all(parent).map_err(|e| format!("cannot create {}: {e}", parent.display()))?;
    let name = out.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    let tmp = parent.join(format!(".{name}.tmp-{}", std::process::id()));
    let old = parent.join(format!(".{name}.old-{}", std::process::id()));
    let _ = fs::remove_dir_all(&tmp);
    let result = (|| {
        for art in artifacts {
            let rel = Path::new(&art.path);
            // Artifact paths are relative and never climb out of the folder.
            if rel.is_absolute() || rel.components().any(|c| matches!(c, std::path::Component::ParentDir)) {
                return Err(format!("internal error: artifact path {} escapes the output folder", art.path));
            }
            let dest = tmp.join(rel);
            if let Some(dir) = dest.parent() {
                fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
            }
            fs::write(&dest, &art.bytes).map_err(|e| format!("cannot write {}: {e}", dest.display()))?;
        }
        if out.exists() {
            fs::rename(out, &old).map_err(|e| format!("cannot move {} aside: {e}", out.display()))?;
        }
        if let Err(e) = fs::rename(&tmp, out) {
            // Put the previous output back.
            let _ = fs::rename(&old, out);
            return Err(format!("cannot move the new output into {}: {e}", out.display()));
        }
        let _ = fs::remove_dir_all(&old);
        Ok(())
    })();
    if result.is_err() {
        let _ = fs::remove_dir_all(&tmp);
    }
    result
}

fn is_replaceable(out: &Path) -> bool {
    out.join("manifest.json").is_file() || fs::read_dir(out).map(|mut d| d.next().is_none()).unwrap_or(false)
}
