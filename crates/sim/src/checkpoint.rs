//! Checkpoints of a run: the whole state (every replica with its RNG, the finished sampling
//! blocks, the Case II calibration rounds, the snapshot frames) at the boundary between two
//! stretches of the run, so that an interrupted run goes on where it stopped and ends with the
//! numbers of an uninterrupted one, to the last digit.
//!
//! A run saves its checkpoint when it is cancelled, at the end, and between stretches at most
//! once per [`Checkpoint::every`] (a minute by default, so that a large MD system is not
//! written out after every block). The file is binary (postcard: every f64 to the bit) and
//! written atomically, with a CRC-32 of its contents in its last 4 bytes; it names the granseg
//! version and the run's resolved input, and only a run of the same version and input resumes
//! from it. A file whose checksum does not match (a flipped, lost or added byte) is refused
//! before anything is restored.

use crate::run::Round;
use granseg_core::{output, Block, Parameters, Replica, Snapshot};
use serde::{Deserialize, Serialize};
use std::io::{ErrorKind, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The layout of the saved state: raise it with every change to what an engine or the run
/// saves, so that an older checkpoint is refused by name rather than misread.
const FORMAT: u32 = 6;

/// The granseg version and checkpoint format a checkpoint is written with.
fn written_by() -> String {
    format!("{} (checkpoint format {FORMAT})", env!("CARGO_PKG_VERSION"))
}

/// How far a run has come: the stretches after which it can stop and resume.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Stage {
    /// `tenths` tenths of the warmup done (a Case II calibration is one stretch, 0 to 10:
    /// a run stopped during it keeps nothing of it).
    Warmup { tenths: u32 },
    /// The warmup done, and `blocks` sampling blocks.
    Sampling { blocks: usize },
}

impl Stage {
    /// For log lines: "3 of 10 tenths of the warmup", "the warmup and 4 of 10 sampling
    /// blocks".
    pub fn describe(&self, params: &Parameters) -> String {
        match *self {
            Stage::Warmup { tenths } => format!("{tenths} of 10 tenths of the warmup"),
            Stage::Sampling { blocks } => match params.target {
                None => format!("the warmup and {blocks} of {} sampling blocks", params.output.blocks),
                Some(t) => format!(
                    "the warmup and {blocks} sampling blocks (at least {}, at most {}, until the target errors)",
                    t.min_blocks, t.max_blocks
                ),
            },
        }
    }
}

/// What a run has done up to the end of a stretch, beside the replicas themselves.
#[derive(Debug, Serialize, Deserialize)]
pub(crate) struct Progress {
    pub stage: Stage,
    /// The finished sampling blocks, by replica.
    pub by_replica: Vec<Vec<Block>>,
    pub rounds: Vec<Round>,
    pub snapshots: Vec<Snapshot>,
    /// Gas–gas collisions counted for the progress report.
    pub counted: u64,
    /// Wall-clock seconds spent so far (in every session of the run).
    pub wall_seconds: f64,
}

impl Progress {
    pub fn start(replicas: usize) -> Self {
        Progress {
            stage: Stage::Warmup { tenths: 0 },
            by_replica: vec![Vec::new(); replicas],
            rounds: Vec::new(),
            snapshots: Vec::new(),
            counted: 0,
            wall_seconds: 0.0,
        }
    }
}

/// The replicas of a run.
pub(crate) type Replicas = Vec<Box<dyn Replica>>;

/// The file: what it belongs to, then the state.
#[derive(Deserialize)]
struct Saved {
    /// `written_by()` (read first, on its own, by `Checkpoint::load`).
    _version: String,
    /// The run's resolved input (TOML).
    input: String,
    progress: Progress,
    /// Each replica's [`Replica::save`].
    replicas: Vec<Vec<u8>>,
}

/// [`Saved`] as written: the same fields in the same order (postcard encodes by order), the
/// progress borrowed rather than copied (an MD run's snapshot frames can be large).
#[derive(Serialize)]
struct ToSave<'a> {
    version: String,
    input: String,
    progress: &'a Progress,
    replicas: Vec<Vec<u8>>,
}

/// A checkpoint that cannot be resumed by this run.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    #[error(
        "{path} is the checkpoint of a run of another input ({difference}); remove it to start \
         this run afresh, or give another output folder"
    )]
    OtherInput { path: PathBuf, difference: String },
    #[error(
        "{path} was written by granseg {found}, not by this granseg {ours}; remove it to start \
         the run afresh"
    )]
    OtherVersion { path: PathBuf, found: String, ours: String },
    #[error("{path} is not a readable checkpoint ({why}); remove it to start the run afresh")]
    Unreadable { path: PathBuf, why: String },
}

/// Where a run keeps its checkpoint, and how often it saves it.
#[derive(Debug, Clone)]
pub struct Checkpoint {
    path: PathBuf,
    every: Duration,
}

impl Checkpoint {
    /// A checkpoint file at `path`, saved at most once a minute between stretches.
    pub fn at(path: impl Into<PathBuf>) -> Self {
        Checkpoint {
            path: path.into(),
            every: Duration::from_secs(60),
        }
    }

    /// Save between stretches at most once per `every` (zero: after every stretch).
    pub fn every(self, every: Duration) -> Self {
        Checkpoint { every, ..self }
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    pub(crate) fn interval(&self) -> Duration {
        self.every
    }

    /// Delete the file (after the run's outputs are written); a missing file is fine.
    pub fn remove(&self) -> std::io::Result<()> {
        match std::fs::remove_file(&self.path) {
            Err(e) if e.kind() != ErrorKind::NotFound => Err(e),
            _ => Ok(()),
        }
    }

    /// Write the state atomically (a crash while writing leaves the previous checkpoint).
    pub(crate) fn save(
        &self,
        params: &Parameters,
        progress: &Progress,
        replicas: &[Box<dyn Replica>],
    ) -> std::io::Result<()> {
        let saved = ToSave {
            version: written_by(),
            input: params.resolved().to_toml(),
            progress,
            replicas: replicas.iter().map(|r| r.save()).collect(),
        };
        output::write_atomically(&self.path, |w| {
            let mut sum = Summing::new(w);
            let written = postcard::to_io(&saved, &mut sum).map(|_| ());
            // A failed write is the OS's error (a full disk), not postcard's "buffer full".
            if let Some(e) = sum.error.take() {
                return Err(e);
            }
            written.map_err(std::io::Error::other)?;
            let crc = sum.crc.finalize();
            sum.inner.write_all(&crc.to_le_bytes())
        })
    }

    /// The granseg version (and checkpoint format) the file was written by, if it is there and
    /// names one; `Some(ours)` for one this granseg wrote.
    pub fn version(&self) -> Option<String> {
        let bytes = std::fs::read(&self.path).ok()?;
        postcard::take_from_bytes::<String>(&bytes).ok().map(|(v, _)| v)
    }

    /// Whether the file is there and another granseg version (or checkpoint format) wrote it.
    pub fn of_another_version(&self) -> bool {
        self.version().is_some_and(|v| v != written_by())
    }

    /// The saved state of this run, or `None` if there is no checkpoint file.
    pub(crate) fn load(&self, params: &Parameters) -> Result<Option<(Progress, Replicas)>, CheckpointError> {
        let bytes = match std::fs::read(&self.path) {
            Ok(bytes) => bytes,
            // No such file, or a path that cannot hold one (the caller's own checks word that).
            Err(e) if matches!(e.kind(), ErrorKind::NotFound | ErrorKind::NotADirectory) => return Ok(None),
            Err(e) => return Err(self.unreadable(e)),
        };
        // The version first, on its own: another version's state need not even decode.
        let (version, _) = postcard::take_from_bytes::<String>(&bytes).map_err(|e| self.unreadable(e))?;
        let ours = written_by();
        if version != ours {
            return Err(CheckpointError::OtherVersion {
                path: self.path.clone(),
                found: version,
                ours,
            });
        }
        let body = checked_body(&bytes).ok_or_else(|| {
            self.unreadable("its checksum does not match its contents: the file is damaged or incomplete")
        })?;
        let saved: Saved = postcard::from_bytes(body).map_err(|e| self.unreadable(e))?;
        let input = params.resolved().to_toml();
        if saved.input != input {
            return Err(CheckpointError::OtherInput {
                path: self.path.clone(),
                difference: first_difference(&input, &saved.input),
            });
        }
        if saved.replicas.len() != params.replicas || saved.progress.by_replica.len() != params.replicas {
            return Err(self.unreadable("a replica count other than its input's"));
        }
        let replicas = saved
            .replicas
            .iter()
            .map(|bytes| crate::engines::restore(params.engine, bytes))
            .collect::<Result<Replicas, _>>()
            .map_err(|e| self.unreadable(e))?;
        Ok(Some((saved.progress, replicas)))
    }

    fn unreadable(&self, why: impl std::fmt::Display) -> CheckpointError {
        CheckpointError::Unreadable {
            path: self.path.clone(),
            why: why.to_string(),
        }
    }
}

/// A writer that passes bytes on, sums them (CRC-32) and keeps the first error it met.
struct Summing<'a> {
    inner: &'a mut dyn Write,
    crc: crc32fast::Hasher,
    error: Option<std::io::Error>,
}

impl<'a> Summing<'a> {
    fn new(inner: &'a mut dyn Write) -> Self {
        Summing {
            inner,
            crc: crc32fast::Hasher::new(),
            error: None,
        }
    }
}

impl Write for Summing<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self.inner.write(buf) {
            Ok(n) => {
                self.crc.update(&buf[..n]);
                Ok(n)
            }
            Err(e) => {
                let kind = e.kind();
                self.error.get_or_insert(e);
                Err(kind.into())
            }
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

/// The body of a checkpoint file (all but its last 4 bytes) if those bytes are its CRC-32.
fn checked_body(bytes: &[u8]) -> Option<&[u8]> {
    let split = bytes.len().checked_sub(4)?;
    let (body, sum) = bytes.split_at(split);
    (crc32fast::hash(body).to_le_bytes() == sum).then_some(body)
}

/// The first line in which two resolved inputs differ, with its table, for the error message.
fn first_difference(ours: &str, saved: &str) -> String {
    let (mut a, mut b) = (ours.lines(), saved.lines());
    let mut table = String::new();
    loop {
        match (a.next(), b.next()) {
            (Some(x), Some(y)) if x == y => {
                if x.starts_with('[') {
                    table = format!("{x} ");
                }
            }
            (x, y) => {
                let quote = |line: Option<&str>| line.map_or("(nothing)".to_string(), |l| format!("`{table}{l}`"));
                return format!("{} in this input, {} in the checkpoint's", quote(x), quote(y));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_difference_names_its_table() {
        let ours = "engine = \"md\"\n\n[gas]\nalpha = 0.9\n";
        let saved = "engine = \"md\"\n\n[gas]\nalpha = 0.8\n";
        assert_eq!(
            first_difference(ours, saved),
            "`[gas] alpha = 0.9` in this input, `[gas] alpha = 0.8` in the checkpoint's"
        );
        assert_eq!(
            first_difference("seed = 1\n", "seed = 1\nx = 2\n"),
            "(nothing) in this input, `x = 2` in the checkpoint's"
        );
    }
}
