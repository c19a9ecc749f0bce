//! Writing files so that a reader never sees half of one: write to a temporary file in the
//! same folder, then rename it over the target.

use anyhow::{Context, Result};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// Write `path` through `fill`, atomically.
pub fn write_atomically(path: &Path, fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) -> Result<()> {
    let name = path
        .file_name()
        .context("output path has no file name")?
        .to_string_lossy();
    let tmp = path.with_file_name(format!(".{name}.tmp"));
    let result = (|| -> std::io::Result<()> {
        let mut w = BufWriter::new(File::create(&tmp)?);
        fill(&mut w)?;
        w.into_inner().map_err(|e| e.into_error())?.sync_all()
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(e).with_context(|| format!("writing {}", path.display()));
    }
    std::fs::rename(&tmp, path).with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))
}

/// Create the `--out` folder (and its parents) and check that files can be written in it,
/// before any work: a path that cannot be a folder, or a folder that cannot be written, is bad
/// input, named, with exit code 2 (not found when a long run ends). Returns whether the folder
/// is new.
pub fn create_out(dir: &Path) -> Result<bool> {
    let fresh = !dir.exists();
    let bad = |what: &str, e: std::io::Error| crate::UsageError(format!("--out = {}: {what}: {e}", dir.display()));
    std::fs::create_dir_all(dir).map_err(|e| bad("cannot create this folder", e))?;
    let probe = dir.join(".granseg-write-check");
    if let Err(e) = File::create(&probe) {
        if fresh {
            let _ = std::fs::remove_dir(dir);
        }
        return Err(bad("cannot write in this folder", e).into());
    }
    let _ = std::fs::remove_file(&probe);
    Ok(fresh)
}
