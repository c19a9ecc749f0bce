//! The output folder, and files written so that a reader never sees half of one (core's
//! `write_atomically`: a temporary file in the same folder renamed over the target).

use anyhow::Result;
use std::fs::File;
use std::path::Path;

pub use granseg_core::output::write_atomically;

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
