//! Helpers shared by the command-line tests (each test file uses some of them): the binary
//! run as a user runs it, scratch folders, and a run input turned into a sweep's base.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};

/// `granseg args`, its output collected; a panic inside prints its backtrace.
pub fn granseg(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_granseg"))
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("run granseg")
}

/// An empty folder of this test file and process: `granseg-<file>-<pid>-<name>` in the
/// system's temporary folder.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "granseg-{}-{}-{name}",
        env!("CARGO_CRATE_NAME"),
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A sweep file: `[sweep]` with `sweep` (its lines, e.g. a `[sweep.vary]` table), and the run
/// input `run` (top-level keys, then tables) as its `[base]`.
pub fn sweep_of(sweep: &str, run: &str) -> String {
    let (top, tables) = run.split_at(run.find("\n[").map_or(run.len(), |i| i + 1));
    let tables = tables.replace("\n[", "\n[base.");
    let tables = tables
        .strip_prefix('[')
        .map_or(tables.clone(), |t| format!("[base.{t}"));
    format!("[sweep]\n{sweep}\n[base]\n{top}{tables}")
}
