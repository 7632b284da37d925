//! An output file that appears whole or not at all: it is written to a temporary
//! sibling and renamed over the target at the end, so an error (a full disk, a target
//! that is a folder) leaves no half-written file behind. Targets that are not regular
//! files, such as `/dev/null` or a pipe, are written directly: they cannot be renamed
//! over and keep nothing anyway.

use std::fs::File;
use std::path::{Path, PathBuf};

pub struct Staged {
    target: PathBuf,
    /// The temporary sibling, while there is one.
    temp: Option<PathBuf>,
}

impl Staged {
    /// Creates the file to write: a hidden sibling `.NAME.PID.tmp`, or the target itself
    /// when it exists and is not a regular file.
    pub fn create(target: &Path) -> std::io::Result<(Staged, File)> {
        let special = std::fs::metadata(target).is_ok_and(|m| !m.is_file() && !m.is_dir());
        if special {
            let f = std::fs::OpenOptions::new().write(true).truncate(true).open(target)?;
            return Ok((Staged { target: target.to_path_buf(), temp: None }, f));
        }
        let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
        let temp = target.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
        let f = File::create(&temp)?;
        Ok((Staged { target: target.to_path_buf(), temp: Some(temp) }, f))
    }

    /// Puts the finished file in place (the caller has flushed and closed it).
    pub fn commit(mut self) -> std::io::Result<()> {
        if let Some(t) = self.temp.take() {
            if let Err(e) = std::fs::rename(&t, &self.target) {
                let _ = std::fs::remove_file(&t);
                return Err(e);
            }
        }
        Ok(())
    }
}

impl Drop for Staged {
    /// A file that was not committed is removed.
    fn drop(&mut self) {
        if let Some(t) = self.temp.take() {
            let _ = std::fs::remove_file(t);
        }
    }
}
