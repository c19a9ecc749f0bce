//! Runs a simulation: the replicas of the engine on all cores, the Case II wall-speed
//! calibration, the sampling blocks, the merge, the analysis and the summary.
//!
//! Reproducible: replica r always uses random stream r of the seed and replicas are merged
//! in order, so the numbers do not depend on the number of threads.

pub mod checkpoint;
mod engines;
mod run;
pub mod summary;
pub mod sweep;

pub use checkpoint::{Checkpoint, CheckpointError, Stage};
pub use run::{run, Observer, Outcome, Run, RunError};
pub use summary::Summary;
