//! The output folder, and files written so that a reader never sees half of one (core's
//! `write_atomically`: a temporary file in the same folder renamed over the target).

use anyhow::Result;
use std::fs::File;
use std::path::Path;

pub use granseg_core::output::write_atomically;

/// Create the `--out` folder (and its parents) and check that files can be written in it,
/// before any work: a path that cannot be a folder, or a folder that cannot be written, is bad
/// input, named, with exit code 2 (not found when a long run ends). Returns whether this
/// process created the folder (`create_dir`'s own answer: of two processes started together
/// into a new folder, exactly one is told so).
pub fn create_out(dir: &Path) -> Result<bool> {
    let bad = |what: &str, e: std::io::Error| crate::UsageError(format!("--out = {}: {what}: {e}", dir.display()));
    if let Some(parent) = dir.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|e| bad("cannot create this folder", e))?;
    }
    let fresh = match std::fs::create_dir(dir) {
        Ok(()) => true,
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && dir.is_dir() => false,
        Err(e) => return Err(bad("cannot create this folder", e).into()),
    };
    // A name of this process's own: two processes probing one folder do not meet.
    let probe = dir.join(format!(".granseg-write-check.{}", std::process::id()));
    if let Err(e) = File::create(&probe) {
        if fresh {
            let _ = std::fs::remove_dir(dir);
        }
        return Err(bad("cannot write in this folder", e).into());
    }
    let _ = std::fs::remove_file(&probe);
    Ok(fresh)
}

/// The text of an input file: one that cannot be read, or that is not UTF-8 text (a binary
/// file given by mistake), is bad input naming the file.
pub fn read_input(path: &Path) -> Result<String, crate::UsageError> {
    let name = path.display();
    let bytes = std::fs::read(path).map_err(|e| crate::UsageError(format!("{name}: {e}")))?;
    String::from_utf8(bytes).map_err(|e| {
        crate::UsageError(format!(
            "{name}: not a text file (byte {} is not UTF-8): the input is a TOML text file",
            e.utf8_error().valid_up_to()
        ))
    })
}
