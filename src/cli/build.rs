//! `snakec build FILE [-o DIR]`: compile a design and write its artifacts atomically.
//!
//! Everything is computed in memory first. The files are then written to a temporary
//! sibling folder, which replaces the output folder in one rename, so a failed build
//! leaves the previous output untouched. The folder is replaced only when everything in
//! it is snakec's: the files its manifest.json lists. Anything else (a user's notes, a
//! folder that is not a snakec output) makes the build refuse, naming the files, unless
//! `--force` is given.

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

/// Replaces `out` with exactly `artifacts`.
pub fn write_atomically(out: &Path, artifacts: &[Artifact]) -> Result<(), String> {
    if out.exists() && !out.is_dir() {
        return Err(format!("{} exists and is not a folder; refusing to replace it", out.display()));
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

/// Files under `out` (relative paths) that its manifest.json does not list: what a
/// rebuild would delete that snakec did not write. Every file, when there is no
/// readable manifest.
fn foreign_files(out: &Path) -> Vec<PathBuf> {
    let manifest: Option<serde_json::Value> =
        fs::read(out.join("manifest.json")).ok().and_then(|b| serde_json::from_slice(&b).ok());
    let mut listed: std::collections::BTreeSet<String> = manifest
        .as_ref()
        .and_then(|m| m["artifacts"].as_array())
        .map(|a| a.iter().filter_map(|x| x["path"].as_str().map(str::to_string)).collect())
        .unwrap_or_default();
    if manifest.is_some() {
        listed.insert("manifest.json".into());
    }
    let mut found = Vec::new();
    let mut stack = vec![out.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let Ok(entries) = fs::read_dir(&dir) else { continue };
        for e in entries.flatten() {
            let path = e.path();
            if path.is_dir() {
                stack.push(path);
            } else if let Ok(rel) = path.strip_prefix(out) {
                // Manifest paths use `/` on every platform.
                let key = rel.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/");
                if !listed.contains(&key) {
                    found.push(rel.to_path_buf());
                }
            }
        }
    }
    found.sort();
    found
}
