//! Writing a compiled folder: the one place in snakec-emit that touches the file system,
//! shared by the `snakec` binary and the Python package so that both write the same
//! bytes the same way.
//!
//! The files go to a temporary sibling folder, which replaces the output folder in one
//! rename, so a failed write leaves the previous output untouched. [`foreign_files`]
//! lists what a rebuild would delete that snakec did not write.

use crate::Artifact;
use std::fs;
use std::path::{Path, PathBuf};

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
pub fn foreign_files(out: &Path) -> Vec<PathBuf> {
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
