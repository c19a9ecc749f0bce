//! `granseg sweep sweep.toml --out DIR`: many runs, in parallel, resumable.

use crate::interrupt::Stop;
use crate::{Interrupted, UsageError};
use anyhow::Result;
use clap::Args;
use granseg_sim::sweep::{self, SweepFile, SweepOptions};
use std::path::PathBuf;

pub const SWEEP_HELP: &str = "\
A sweep file holds a [sweep] table and a [base] table; [base] is a whole `granseg run` input
(see `granseg run --help`). In [sweep]:

  seed = 1                   each point's seed is derived from this and the point itself,
                             so adding points never changes the others
  cases = [\"I\", \"II\"]        default: base.case
  engines = [\"dsmc\", \"md\"]   default: base.engine
  [sweep.vary]               the product of every list or range start:end:count
  \"impurity.mu\" = [0.5, 2.0]
  \"gas.alpha\" = \"0.7:0.9:3\"
  points = [{ \"gas.alpha\" = 0.9, \"impurity.alpha0\" = 0.9 }, ...]   instead of [sweep.vary]

Every point is checked before anything runs. Each finished point is written atomically to
DIR/points/<id>/ (profiles.csv, summary.json); rerunning the same sweep skips them, so an
interrupted sweep loses only the points in flight. DIR/results.csv merges every finished point.
A DIR with points finished (or checkpoints left) by another granseg version is refused.
`--shard I/N` runs only the points with index = I (mod N), for a batch scheduler's job array.";

#[derive(Debug, Args)]
#[command(after_long_help = SWEEP_HELP)]
pub struct SweepArgs {
    /// Sweep file (TOML); see --help.
    pub input: PathBuf,
    /// Output folder.
    #[arg(long, default_value = "granseg-sweep")]
    pub out: PathBuf,
    /// Points run at the same time, in [1, 1024] (default: all cores); results do not depend on it.
    #[arg(long, allow_hyphen_values = true, value_parser = crate::values::count_in(granseg_sim::sweep::MOST_JOBS))]
    pub jobs: Option<usize>,
    /// Run only shard I of N (points with index = I mod N), e.g. 0/4.
    #[arg(long)]
    pub shard: Option<String>,
    /// No progress bar and no log lines.
    #[arg(long)]
    pub quiet: bool,
}

fn parse_shard(text: &str) -> Result<(usize, usize)> {
    let bad = || UsageError(format!("--shard = '{text}' must be I/N with 0 <= I < N"));
    let (i, n) = text.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || i >= n {
        return Err(bad().into());
    }
    Ok((i, n))
}

pub fn run(args: &SweepArgs) -> Result<()> {
    let name = args.input.display();
    let text = crate::output::read_input(&args.input)?;
    let file = SweepFile::from_toml(&text).map_err(|e| UsageError(format!("{name}: {e}")))?;
    let points = file.points().map_err(|e| UsageError(format!("{name}: {e}")))?;
    let shard = args.shard.as_deref().map(parse_shard).transpose()?;
    let reporter = crate::points::Points::new(
        points.len(),
        args.jobs,
        args.quiet,
        "point",
        Stop::install(crate::interrupt::SWEEP_KEPT)?,
    );
    let ranks = Ranks::start();
    if ranks.size > 1 && shard.is_some() {
        return Err(UsageError("--shard cannot be combined with mpirun: the ranks are the shards".into()).into());
    }
    let mut warnings: Vec<String> = points.iter().flat_map(|p| p.params.warnings()).collect();
    warnings.sort();
    warnings.dedup();
    if ranks.rank == 0 {
        for warning in &warnings {
            eprintln!("{warning} (in the sweep's points)");
        }
    }
    sweep::check_memory(&points, args.jobs).map_err(|e| UsageError(e.0))?;
    sweep::refuse_other_versions(&points, &args.out).map_err(|e| UsageError(e.0))?;
    crate::output::create_out(&args.out)?;
    if ranks.rank == 0 {
        crate::output::write_atomically(&args.out.join("sweep.toml"), |w| w.write_all(text.as_bytes()))?;
    }
    let options = SweepOptions {
        jobs: args.jobs,
        shard: if ranks.size > 1 {
            Some((ranks.rank, ranks.size))
        } else {
            shard
        },
        skip_merge: ranks.size > 1,
    };
    let mut report = sweep::execute(&points, &args.out, options, &reporter).map_err(execute_error)?;
    reporter.finish();
    ranks.barrier();
    let stopped = report.stopped;
    if ranks.size > 1 {
        if ranks.rank != 0 {
            return if stopped > 0 {
                Err(Interrupted(format!("interrupted: {stopped} points of rank {} stopped", ranks.rank)).into())
            } else if report.failures.is_empty() {
                Ok(())
            } else {
                anyhow::bail!("{} points failed on rank {}", report.failures.len(), ranks.rank)
            };
        }
        report.summaries = sweep::merge(&points, &args.out)?;
    }
    let finished = report.summaries.iter().filter(|s| s.is_some()).count();
    println!(
        "{finished} of {} points finished; wrote {}/results.csv",
        points.len(),
        args.out.display()
    );
    if report.elsewhere > 0 {
        eprintln!(
            "note: {} points were being run by another process (their locks were held) and were left to it",
            report.elsewhere
        );
    }
    if stopped > 0 {
        for f in &report.failures {
            eprintln!("error: {f}");
        }
        return Err(Interrupted(format!(
            "interrupted: {stopped} points stopped or not started; the points in flight keep their \
             checkpoints, and the same command goes on from them"
        ))
        .into());
    }
    if !report.failures.is_empty() {
        for f in &report.failures {
            eprintln!("error: {f}");
        }
        anyhow::bail!(
            "{} points failed (rerun the sweep to retry them)",
            report.failures.len()
        );
    }
    Ok(())
}

/// The MPI ranks this process is one of (one rank without MPI).
struct Ranks {
    rank: usize,
    size: usize,
    #[cfg(feature = "mpi")]
    world: Option<(mpi::environment::Universe, mpi::topology::SimpleCommunicator)>,
}

impl Ranks {
    /// With the `mpi` feature and a launcher's environment (mpirun sets OMPI_COMM_WORLD_SIZE
    /// or PMI_SIZE), initialise MPI; otherwise a single rank.
    fn start() -> Self {
        #[cfg(feature = "mpi")]
        {
            let launched = std::env::var_os("OMPI_COMM_WORLD_SIZE").is_some() || std::env::var_os("PMI_SIZE").is_some();
            if launched {
                if let Some(universe) = mpi::initialize() {
                    use mpi::traits::Communicator;
                    let world = universe.world();
                    let (rank, size) = (world.rank() as usize, world.size() as usize);
                    return Ranks {
                        rank,
                        size,
                        world: Some((universe, world)),
                    };
                }
            }
            Ranks {
                rank: 0,
                size: 1,
                world: None,
            }
        }
        #[cfg(not(feature = "mpi"))]
        Ranks { rank: 0, size: 1 }
    }

    /// Wait for every rank.
    fn barrier(&self) {
        #[cfg(feature = "mpi")]
        if let Some((_, world)) = &self.world {
            use mpi::traits::CommunicatorCollectives;
            world.barrier();
        }
    }
}

/// An error of `sweep::execute`: a folder it refuses (another version's points) is a usage
/// error (exit code 2), anything else a failure.
pub fn execute_error(e: Box<dyn std::error::Error + Send + Sync>) -> anyhow::Error {
    match e.downcast::<sweep::SweepError>() {
        Ok(refused) => UsageError(refused.0).into(),
        Err(e) => anyhow::anyhow!("{e}"),
    }
}
