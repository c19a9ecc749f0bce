use crate::checkpoint::{Checkpoint, CheckpointError, Progress, Stage};
use crate::summary::{Finished, Summary};
use granseg_core::analysis::{self, merge, Analysis, AnalysisError, BinProfile, Context, EnergyBalance};
use granseg_core::output;
use granseg_core::{Block, Geometry, Parameters, Replica, Snapshot, WallSpeeds};
use granseg_md::MdError;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// What a caller sees of a run in progress.
pub trait Observer: Sync {
    /// `done` of `total` gas–gas collisions (all replicas), in the named phase.
    fn progress(&self, done: u64, total: u64, phase: &str);
    /// A log line.
    fn message(&self, line: &str);
    /// Whether the caller wants the run stopped (checked between stretches of a tenth of the
    /// warmup or one sampling block, and between the rounds of the Case II calibration); the
    /// run then ends with [`RunError::Cancelled`].
    fn cancelled(&self) -> bool {
        false
    }
}

/// Why a run produced no result.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The samples cannot be analysed (a bulk region too thin, say); `profiles` are the bins'
    /// profiles all the same, so that the run's work is not lost.
    #[error("{error}")]
    Analysis {
        error: AnalysisError,
        profiles: Vec<BinProfile>,
    },
    /// The MD system cannot be built from these parameters (a bad input).
    #[error(transparent)]
    Setup(#[from] MdError),
    /// The checkpoint in the run's place cannot be resumed by it (another input or version,
    /// or a damaged file).
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// The observer asked to stop. A run that keeps a checkpoint has saved what it did,
    /// unless `not_kept` says why not (the checkpoint could not be written; the stop came
    /// during the Case II calibration, which is not saved).
    #[error("the run was cancelled{}", not_kept.as_ref().map_or(String::new(), |why| format!(" ({why})")))]
    Cancelled { not_kept: Option<String> },
    /// The replicas would not fit in the memory the process can have (see `memory_needed`
    /// and `granseg_core::memory::headroom`).
    #[error(
        "run.particles = {particles} with run.replicas = {replicas} needs about {} of memory ({per_particle} \
         bytes per simulated particle, impurities included, and replica for {engine}), more than the {} \
         that {} leaves: lower run.particles or run.replicas",
        bytes_text(*needed), bytes_text(*available), bound.describe()
    )]
    TooLarge {
        particles: usize,
        replicas: usize,
        engine: &'static str,
        per_particle: u64,
        needed: f64,
        available: f64,
        bound: granseg_core::memory::Bound,
    },
}

/// About how much memory the run's replicas hold at once, in bytes.
pub fn memory_needed(params: &Parameters) -> f64 {
    let e = params.engine;
    (e.bytes_per_particle() * (params.particles + e.impurities(params)) as u64) as f64 * params.replicas as f64
}

/// Refuse, before allocating, a run that would not fit in the memory the process can have
/// (instead of an abort in the allocator, or the machine swapping for everyone).
pub fn check_memory(params: &Parameters) -> Result<(), RunError> {
    let Some((available, bound)) = granseg_core::memory::headroom(rayon::current_num_threads()) else {
        return Ok(());
    };
    let needed = memory_needed(params);
    if needed <= available as f64 {
        return Ok(());
    }
    Err(RunError::TooLarge {
        particles: params.particles,
        replicas: params.replicas,
        engine: params.engine.label(),
        per_particle: params.engine.bytes_per_particle(),
        needed,
        available: available as f64,
        bound,
    })
}

/// Bytes in decimal units, three digits: "590 MB", "19.5 TB".
pub fn bytes_text(bytes: f64) -> String {
    let units = ["B", "kB", "MB", "GB", "TB", "PB", "EB"];
    let mut value = bytes;
    let mut unit = 0;
    while value >= 999.5 && unit + 1 < units.len() {
        value /= 1000.0;
        unit += 1;
    }
    let digits = if value >= 99.95 || unit == 0 {
        0
    } else if value >= 9.995 {
        1
    } else {
        2
    };
    format!("{value:.digits$} {}", units[unit])
}

/// Why a run stopped during its Case II calibration keeps nothing of it.
const CALIBRATION_NOT_KEPT: &str =
    "stopped during the Case II calibration, which is not saved: the warmup starts again";

/// A finished run.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub analysis: Analysis,
    pub summary: Summary,
    /// Frames of replica 0 for `snapshots.xyz` (if `output.snapshots`).
    pub snapshots: Vec<Snapshot>,
    /// Whether the run's checkpoint holds it finished (it was saved at the end, or the run
    /// resumed from such a file), so that outputs that could not be written can be written
    /// from it; false for a run without a checkpoint.
    pub kept: bool,
}

impl Outcome {
    /// Write the run's files into the folder `dir` as one set ([`output::OutputSet`]):
    /// profiles.csv, summary.json and (MD with `output.snapshots`) snapshots.xyz, or, if one
    /// cannot be written, none of them; an earlier run's snapshots.xyz, which would not belong
    /// to these results, is removed with the set.
    pub fn write(&self, dir: &std::path::Path, params: &Parameters) -> std::io::Result<()> {
        self.write_on(dir, params, &output::FileSystem)
    }

    /// [`Outcome::write`] through `disk`.
    pub fn write_on(&self, dir: &std::path::Path, params: &Parameters, disk: &dyn output::Disk) -> std::io::Result<()> {
        let mut set = output::OutputSet::begin(dir, disk)?;
        set.file(output::PROFILES, |w| output::profiles(w, params, &self.analysis))?;
        if !self.snapshots.is_empty() {
            set.file(output::SNAPSHOTS, |w| output::snapshots(w, params, &self.snapshots))?;
        }
        set.file(output::SUMMARY, |w| output::summary(w, &self.summary))?;
        set.commit(&output::RUN_FILES)
    }
}

/// One calibration round of the Case II wall speed.
#[derive(Debug, Clone, Copy, serde::Serialize, serde::Deserialize)]
pub(crate) struct Round {
    pub difference: f64,
    pub balance: EnergyBalance,
    pub error: f64,
}

struct Driver<'a> {
    params: &'a Parameters,
    engines: Vec<Box<dyn Replica>>,
    geometry: Geometry,
    ctx: Context,
    counter: &'a AtomicU64,
}

impl Driver<'_> {
    /// Every replica runs `per_particle` collisions per gas particle (no sampling).
    fn advance(&mut self, per_particle: f64) {
        let counter = self.counter;
        self.engines
            .par_iter_mut()
            .for_each(|e| e.run_collisions(per_particle, None, Some(counter)));
    }

    /// Every replica samples `per_particle` collisions per gas particle into a block of its
    /// own; the blocks are returned in replica order.
    fn sample(&mut self, per_particle: f64) -> Vec<Block> {
        let (counter, geometry) = (self.counter, self.geometry);
        self.engines
            .par_iter_mut()
            .map(|e| {
                let mut block = Block::new(geometry);
                e.run_collisions(per_particle, Some(&mut block), Some(counter));
                block
            })
            .collect()
    }

    /// Add a frame of replica 0 to `frames` if the input asks for snapshots.
    fn snapshot(&self, frames: &mut Vec<Snapshot>) {
        if self.params.output.snapshots {
            frames.extend(self.engines[0].snapshot());
        }
    }

    fn set_difference(&mut self, difference: f64) {
        let (u_plus, u_minus) = WallSpeeds::split(difference);
        for e in &mut self.engines {
            e.set_wall_speeds(u_plus, u_minus);
        }
    }

    /// Case II: relax 30% of the warmup at the theory's estimate of U+ − U−, then up to seven
    /// rounds of 10%: each lets the gas adapt for the first 40% of the round, measures the
    /// bulk heating H and cooling C over the rest (three sub-blocks give the error of H − C),
    /// and rescales U+ − U− by (C/H)^{3/4}. The exponent 3/4 (not the 1/2 of H ∝ (U+ − U−)²)
    /// allows for the bulk heating up as the walls speed up. The rounds stop once |H − C| is
    /// below both twice its error and 0.5% of C.
    /// `None` if the observer asked to stop (checked before each round).
    fn calibrate(&mut self, initial: f64, observer: &dyn Observer) -> Option<Vec<Round>> {
        let warmup = self.params.warmup;
        self.advance(0.3 * warmup);
        let mut used = 0.3;
        let mut difference = initial;
        let mut rounds = Vec::new();
        let mut converged = false;
        while used < 0.95 && warmup > 0.0 {
            if observer.cancelled() {
                return None;
            }
            self.advance(0.04 * warmup);
            let sub: Vec<Block> = (0..3).map(|_| merge(&self.sample(0.02 * warmup))).collect();
            used += 0.1;
            let whole = merge(&sub);
            let profiles = analysis::profiles(&whole, &self.ctx);
            let Ok(bulk) = analysis::bulk(&profiles, self.geometry.h, self.ctx.bulk_exclusion, self.ctx.strokes) else {
                break;
            };
            let balance = analysis::energy_balance(&whole, &self.ctx, &bulk);
            let diffs: Vec<f64> = sub
                .iter()
                .map(|b| {
                    let e = analysis::energy_balance(b, &self.ctx, &bulk);
                    e.heating - e.cooling
                })
                .collect();
            let error = analysis::mean_and_standard_error(&diffs).1;
            rounds.push(Round {
                difference,
                balance,
                error,
            });
            observer.message(&format!(
                "calibration round {}: U+ - U- = {difference:.4}, bulk heating {:.5e}, cooling {:.5e}, imbalance {:+.3}%",
                rounds.len(),
                balance.heating,
                balance.cooling,
                100.0 * balance.imbalance()
            ));
            let gap = (balance.heating - balance.cooling).abs();
            if gap <= 2.0 * error && gap <= 0.005 * balance.cooling {
                converged = true;
                break;
            }
            difference *= speed_factor(&balance);
            self.set_difference(difference);
        }
        if !converged {
            if let Some(last) = rounds.last() {
                observer.message(&format!(
                    "warning: the wall speed did not converge in {} rounds (imbalance {:+.3}% at U+ - U- = {:.4}); a longer run.warmup gives it more",
                    rounds.len(),
                    100.0 * last.balance.imbalance(),
                    last.difference
                ));
            }
        }
        if used < 1.0 {
            self.advance((1.0 - used) * warmup);
        }
        Some(rounds)
    }
}

/// The factor for U+ − U− after a calibration round: (C/H)^{3/4}, within [0.8, 1.25] per round.
/// A bulk heating that is not positive (noise in a small or barely sheared system) asks for
/// the largest speed-up; the ratio alone would be negative and its power NaN.
fn speed_factor(balance: &EnergyBalance) -> f64 {
    if balance.heating > 0.0 {
        (balance.cooling / balance.heating).max(0.0).powf(0.75).clamp(0.8, 1.25)
    } else {
        1.25
    }
}

/// A run whose replicas are built and ready to start (or to go on from a checkpoint).
pub struct Run<'a> {
    params: &'a Parameters,
    engines: Vec<Box<dyn Replica>>,
    progress: Progress,
    checkpoint: Option<Checkpoint>,
}

impl<'a> Run<'a> {
    /// Build every replica (replica r uses random stream r of the seed). Fails for replicas
    /// beyond the free memory, and for an MD system that cannot be set up (φ too high to place
    /// the particles, box too small).
    pub fn new(params: &'a Parameters) -> Result<Self, RunError> {
        check_memory(params)?;
        Self::build(params)
    }

    /// [`Run::new`] once the memory is checked.
    fn build(params: &'a Parameters) -> Result<Self, RunError> {
        let engines = (0..params.replicas)
            .into_par_iter()
            .map(|r| -> Result<Box<dyn Replica>, RunError> { Ok(crate::engines::build(params, r)?) })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Run {
            params,
            engines,
            progress: Progress::start(params.replicas),
            checkpoint: None,
        })
    }

    /// A run that keeps `checkpoint`: it goes on from the checkpoint if the file is there
    /// (and is of this input), else it starts afresh; either way it saves its state there as
    /// it goes (see [`crate::checkpoint`]).
    pub fn with_checkpoint(params: &'a Parameters, checkpoint: Checkpoint) -> Result<Self, RunError> {
        check_memory(params)?;
        let mut run = match checkpoint.load(params)? {
            Some((progress, engines)) => Run {
                params,
                engines,
                progress,
                checkpoint: None,
            },
            None => Run::build(params)?,
        };
        run.checkpoint = Some(checkpoint);
        Ok(run)
    }

    /// Where a run resumed from a checkpoint starts again (`None`: from the beginning).
    pub fn resumed_at(&self) -> Option<Stage> {
        (self.progress.stage != Stage::Warmup { tenths: 0 }).then_some(self.progress.stage)
    }

    /// Warm up, sample, analyse.
    pub fn execute(self, observer: &dyn Observer) -> Result<Outcome, RunError> {
        execute(self, observer)
    }
}

/// Saves a run's checkpoint: when asked to (`force`: cancelled, or at the end) or when the
/// checkpoint's interval has passed since the last save. A checkpoint that cannot be written
/// is a warning, not the end of the run (and the reason, for a cancelled run's error).
struct Saver<'a> {
    checkpoint: Option<&'a Checkpoint>,
    last: Instant,
}

impl Saver<'_> {
    fn save(
        &mut self,
        driver: &Driver,
        progress: &Progress,
        force: bool,
        observer: &dyn Observer,
    ) -> Result<(), String> {
        let Some(checkpoint) = self.checkpoint else {
            return Ok(());
        };
        if !force && self.last.elapsed() < checkpoint.interval() {
            return Ok(());
        }
        self.last = Instant::now();
        checkpoint.save(driver.params, progress, &driver.engines).map_err(|e| {
            let why = format!(
                "the checkpoint {} could not be written: {e}",
                checkpoint.path().display()
            );
            observer.message(&format!("warning: {why}"));
            why
        })
    }
}

/// Whether the sampling of a run at `progress` is over: after every block without a target;
/// with one, after the most blocks, or after the least and with the errors within the targets
/// (judged on the blocks so far, as the run's end would judge them) or with no bin of bulk.
fn sampled_enough(params: &Parameters, ctx: &Context, progress: &Progress) -> bool {
    let Stage::Sampling { blocks } = progress.stage else {
        return false;
    };
    match params.target {
        None => blocks == params.output.blocks,
        Some(t) if blocks >= t.max_blocks => true,
        Some(t) if blocks < t.min_blocks => false,
        Some(t) => {
            let by_replica = &progress.by_replica;
            let mut merged = Block::new(by_replica[0][0].geometry);
            for b in by_replica.iter().flatten() {
                merged.merge(b);
            }
            let max = |target: Option<f64>| target.unwrap_or(f64::INFINITY);
            // A state without a bulk ends after the fewest blocks: no sampling brings one.
            analysis::has_no_bulk(&merged, ctx)
                || analysis::errors_within(&merged, by_replica, ctx, max(t.chi_err), max(t.lambda_err))
        }
    }
}

/// Run `params` to the end and analyse it.
pub fn run(params: &Parameters, observer: &dyn Observer) -> Result<Outcome, RunError> {
    Run::new(params)?.execute(observer)
}

fn execute(run: Run, observer: &dyn Observer) -> Result<Outcome, RunError> {
    let Run {
        params,
        engines,
        mut progress,
        checkpoint,
    } = run;
    let start = Instant::now();
    let before = progress.wall_seconds;
    let geometry = Geometry {
        h: params.h,
        bins: params.output.bins,
    };
    let ctx = Context {
        dim: params.dim(),
        mu: params.mechanics.mu,
        bulk_exclusion: params.output.bulk_exclusion,
        gravity: params.gravity,
        strokes: params.plates.map_or([0.0; 2], |p| [p.bottom.stroke(), p.top.stroke()]),
    };
    let counter = AtomicU64::new(progress.counted);
    let mut driver = Driver {
        params,
        engines,
        geometry,
        ctx,
        counter: &counter,
    };
    let mut saver = Saver {
        checkpoint: checkpoint.as_ref(),
        last: Instant::now(),
    };
    let total = ((params.warmup + params.sample) * 0.5 * params.particles as f64 * params.replicas as f64) as u64;
    let done = AtomicBool::new(false);
    let mut cancelled = false;
    let mut not_kept = None;
    // Whether the sampling is over (so at the start of a run resumed from a finished one).
    let mut ended = sampled_enough(params, &ctx, &progress);
    let mut kept = checkpoint.is_some() && ended;
    std::thread::scope(|scope| {
        let (counter, done_flag) = (&counter, &done);
        // Woken at the end (`unpark`), so that a run does not wait out the last 200 ms.
        let reporter = scope.spawn(move || {
            while !done_flag.load(Ordering::Relaxed) {
                observer.progress(counter.load(Ordering::Relaxed), total, "running");
                std::thread::park_timeout(Duration::from_millis(200));
            }
        });
        // One stretch after another, each ending at a stage a checkpoint can resume from.
        let block = params.block_length();
        while !ended {
            let next = match progress.stage {
                _ if observer.cancelled() => {
                    cancelled = true;
                    break;
                }
                Stage::Warmup { tenths: 10 } => {
                    observer.message("warmup done, sampling");
                    driver.snapshot(&mut progress.snapshots);
                    Stage::Sampling { blocks: 0 }
                }
                Stage::Warmup { tenths } => {
                    if tenths == 0 {
                        observer.message(&format!(
                            "warming up: {} collisions per particle, in {}",
                            params.warmup,
                            match params.walls {
                                WallSpeeds::Calibrated { .. } => "the rounds of Case II's calibration",
                                _ => "tenths",
                            }
                        ));
                    }
                    match params.walls {
                        // The whole warmup in one stretch (from tenths = 0, the only stage
                        // before it).
                        WallSpeeds::Calibrated { initial_difference } => {
                            let Some(rounds) = driver.calibrate(initial_difference, observer) else {
                                // The replicas are part way through the calibration: nothing to save.
                                not_kept = checkpoint.as_ref().map(|_| CALIBRATION_NOT_KEPT.to_string());
                                cancelled = true;
                                break;
                            };
                            progress.rounds = rounds;
                            Stage::Warmup { tenths: 10 }
                        }
                        WallSpeeds::AtRest | WallSpeeds::Fixed { .. } => {
                            driver.advance(0.1 * params.warmup);
                            Stage::Warmup { tenths: tenths + 1 }
                        }
                    }
                }
                Stage::Sampling { blocks: b } => {
                    let sampled = driver.sample(block);
                    for (r, block) in sampled.into_iter().enumerate() {
                        progress.by_replica[r].push(block);
                    }
                    driver.snapshot(&mut progress.snapshots);
                    Stage::Sampling { blocks: b + 1 }
                }
            };
            progress.stage = next;
            progress.counted = counter.load(Ordering::Relaxed);
            progress.wall_seconds = before + start.elapsed().as_secs_f64();
            ended = sampled_enough(params, &ctx, &progress);
            // A failure is reported by the message; the run goes on.
            let saved = saver.save(&driver, &progress, ended, observer);
            kept = checkpoint.is_some() && ended && saved.is_ok();
        }
        if cancelled && not_kept.is_none() {
            progress.wall_seconds = before + start.elapsed().as_secs_f64();
            not_kept = saver.save(&driver, &progress, true, observer).err();
        }
        done.store(true, Ordering::Relaxed);
        reporter.thread().unpark();
    });
    if cancelled {
        return Err(RunError::Cancelled { not_kept });
    }
    observer.progress(total, total, "done");
    let by_replica = &progress.by_replica;
    let blocks: Vec<Block> = by_replica.iter().flatten().cloned().collect();
    let merged = merge(&blocks);
    let analysis = analysis::analyse(&merged, by_replica, &ctx).map_err(|error| RunError::Analysis {
        error,
        profiles: analysis::profiles(&merged, &ctx),
    })?;
    let wall_seconds = before + start.elapsed().as_secs_f64();
    let summary = Finished {
        params,
        replicas: &driver.engines,
        ctx: &ctx,
        analysis: &analysis,
        merged: &merged,
        blocks: &blocks,
        rounds: &progress.rounds,
        wall_seconds,
    }
    .summary();
    Ok(Outcome {
        analysis,
        summary,
        snapshots: progress.snapshots,
        kept,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bytes_read_in_decimal_units() {
        for (b, text) in [
            (512.0, "512 B"),
            (590e6, "590 MB"),
            (19.46e12, "19.5 TB"),
            (2.345e9, "2.35 GB"),
            (999.7e3, "1.00 MB"),
        ] {
            assert_eq!(bytes_text(b), text);
        }
    }

    /// The wall-speed factor follows (C/H)^{3/4} within a round's limits, and a bulk heating
    /// measured at or below zero (it was −6.6e-2 in a 1000-particle MD run, whose NaN speed then
    /// hung the run) speeds the walls up as much as a round may.
    #[test]
    fn speed_factor_is_finite_whatever_the_heating() {
        let factor = |heating, cooling| speed_factor(&EnergyBalance { heating, cooling });
        assert_eq!(factor(1.0, 1.0), 1.0);
        assert!((factor(1.0, 1.2) - 1.2f64.powf(0.75)).abs() < 1e-15);
        assert_eq!(factor(1.0, 10.0), 1.25);
        assert_eq!(factor(10.0, 1.0), 0.8);
        assert_eq!(factor(-6.6e-2, 5.6), 1.25);
        assert_eq!(factor(0.0, 5.6), 1.25);
        assert_eq!(factor(1.0, -1.0), 0.8);
    }
}
