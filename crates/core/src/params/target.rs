//! Sampling to a target error (`[run] target_lambda_err`, `target_chi_err`): the run samples
//! block after block of `run.block` collisions per gas particle, at least `output.blocks`
//! (≥ 10) of them, until the blocking errors of χ and Λ are at most the targets asked for, or
//! until `run.sample`, which becomes the cap, is reached.

use super::{bad, ParameterError};
use crate::config::RunConfig;

/// The fewest blocks a run with a target samples: with fewer, the blocking error is itself
/// too uncertain to stop on (its relative error is ~1/√(2(n − 1)), 24% at 10 blocks).
pub const MIN_TARGET_BLOCKS: usize = 10;

/// The blocks a run with a target holds at most within `run.sample`, by default (or
/// `output.blocks`, if more).
const DEFAULT_BLOCKS_IN_CAP: f64 = 100.0;

/// How a run with a target error samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// The largest blocking error of Λ that ends the sampling (`None`: not asked).
    pub lambda_err: Option<f64>,
    /// The largest blocking error of χ that ends the sampling (`None`: not asked).
    pub chi_err: Option<f64>,
    /// Collisions per gas particle in each sampling block.
    pub block: f64,
    /// Blocks per replica sampled before the errors are looked at (`output.blocks`).
    pub min_blocks: usize,
    /// Blocks per replica at most: `run.sample / run.block`.
    pub max_blocks: usize,
}

impl Target {
    /// Whether errors `chi_err` and `lambda_err` meet every target asked for (a NaN, an
    /// error that could not be estimated, meets none).
    pub fn met(&self, chi_err: f64, lambda_err: f64) -> bool {
        let within = |target: Option<f64>, err: f64| target.is_none_or(|t| err <= t);
        within(self.chi_err, chi_err) && within(self.lambda_err, lambda_err)
    }
}

/// An error target: `None`, or a value in (0, 10].
fn error_target(key: &str, v: Option<f64>) -> Result<Option<f64>, ParameterError> {
    match v {
        Some(t) if !(t > 0.0 && t <= 10.0) => Err(bad(key, t, "(0, 10]")),
        _ => Ok(v),
    }
}

/// The target of `run` (`None` without one); `sample` is the validated `run.sample`, `blocks`
/// the validated `output.blocks`.
pub(super) fn target(run: &RunConfig, sample: f64, blocks: usize) -> Result<Option<Target>, ParameterError> {
    let lambda_err = error_target("run.target_lambda_err", run.target_lambda_err)?;
    let chi_err = error_target("run.target_chi_err", run.target_chi_err)?;
    if lambda_err.is_none() && chi_err.is_none() {
        return match run.block {
            Some(block) => Err(bad(
                "run.block",
                block,
                "unset without run.target_lambda_err or run.target_chi_err (a run without a target \
                 samples output.blocks blocks of run.sample/output.blocks)",
            )),
            None => Ok(None),
        };
    }
    if blocks < MIN_TARGET_BLOCKS {
        return Err(bad(
            "output.blocks",
            blocks,
            &format!(
                "[{MIN_TARGET_BLOCKS}, 10000] with a target error: the least number of blocks sampled \
                 before the errors are looked at (fewer would stop on too uncertain an error)"
            ),
        ));
    }
    let most = sample / blocks as f64;
    let block = run.block.unwrap_or(sample / DEFAULT_BLOCKS_IN_CAP.max(blocks as f64));
    if !(block > 0.0 && block <= most) {
        return Err(bad(
            "run.block",
            block,
            &format!(
                "(0, {most}]: run.sample/output.blocks = {sample}/{blocks}, since a run samples at least \
                 output.blocks blocks and at most run.sample collisions per particle"
            ),
        ));
    }
    // Whole blocks within the cap (the tolerance keeps 1000/10 at 10 blocks of 100).
    let max_blocks = (sample / block * (1.0 + 1e-12)).floor() as usize;
    Ok(Some(Target {
        lambda_err,
        chi_err,
        block,
        min_blocks: blocks,
        max_blocks,
    }))
}
