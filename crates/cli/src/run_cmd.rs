//! `granseg run input.toml --out DIR`: one simulation, its profiles and its summary.

use crate::interrupt::Stop;
use crate::{Interrupted, Unwritten, UsageError};
use anyhow::Result;
use clap::Args;
use granseg_core::{output, Config, Parameters};
use granseg_sim::summary::Stamp;
use granseg_sim::{Checkpoint, Observer, Summary};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// The checkpoint's file name in the output folder.
pub const CHECKPOINT: &str = "checkpoint.bin";

pub const RUN_HELP: &str = "\
The input is a TOML file; unknown keys are errors. The keys, their meaning and allowed
ranges (a value outside is an error naming the key, the value and the range):

  engine = \"dsmc\"          required: \"dsmc\" or \"md\" (event-driven molecular dynamics)
  dim = 3                  2 (disks) or 3 (spheres); default 3
  case = \"I\"               required: \"I\" white noise, \"II\" boundary shear, \"none\" walls only
  seed = 1                 random seed; default 1. Same input and seed, same numbers
  [gas]       alpha        required: gas-gas restitution, (0, 1]
  [impurity]  alpha0       required: impurity-gas restitution, (0, 1]
              mu, omega    required: mass and diameter ratios m0/m [1e-3, 1e3], sigma0/sigma
                           [1e-2, 1e2]
  [geometry]  h            required: wall separation in mean free paths of the mean density,
                           [1, 1e4]
              t_ratio      required: T+/T- (top over bottom wall temperature), [1e-2, 1e2];
                           absent with [plates]
              u_plus, u_minus   Case II wall speeds, [-1e3, 1e3], both or neither; default:
                           found by the bulk energy balance
              gravity      acceleration along -y (towards the T- wall) in units of
                           T-/(m lambda), |g| <= 20/h; default 0
  [run]       particles    required: simulated gas particles per replica, [100, 1e8]
              warmup       required: collisions per gas particle before sampling, [0, 1e7]
              sample       required: collisions per gas particle while sampling, (0, 1e7]
              replicas     independent replicas run in parallel and merged, [1, 1024];
                           default 2
              target_lambda_err, target_chi_err   sample until the blocking error of
                           Lambda (chi) is at most this, (0, 10]; run.sample is then the
                           cap, output.blocks (at least 10) the fewest blocks
              block        with a target: collisions per gas particle in each sampling
                           block; default sample/100, at most sample/blocks

Optional tables (defaults in brackets, then the allowed range):
  [dsmc]    impurities [particles/2] [1, 1e8]  cells [10 per mean free path] [1, particles/2]
            time_step [0.05 mean free times at the mean density and T-] [1e-4, 1]
            forcing_memory [100 steps: running average behind the Case I noise] [1, 1e6]
  [md]      phi [0.0071 packing fraction] [1e-6, 0.45 (d = 3) or 0.6 (d = 2)], and low enough
            to place the particles at random
            impurities [2% of particles] [1, particles]
            impurity_alpha [none: impurities pass through each other] (0, 1]
            tc [1e-5 mean free times: TC model against inelastic collapse] [0, 1]
            cell_occupancy [0.6 particles per cell; below phi = 0.03 the engine's cubes
            register each particle in several cells 10 times as large] [0.01, 100]
            kick_interval [0.1 mean free times, Case I] [1e-4, 10]
            forcing_memory [10 kicks: running average behind the Case I noise] [1, 1e6]
            sample_interval [0.2 mean free times; Case I: from midway between two kicks]
            [1e-4, 100]
  [output]  bins [4 per mean free path, at least 8] [8, 1e5]
            bulk_exclusion [2 local mean free paths at each wall] [0, 1e3], leaving at least
            4 bins of bulk
            blocks [10: sampling blocks per replica, for the error bars; with a target,
            the fewest] [2, 1e4] ([10, 1e4] with a target)
            sample_every [4: DSMC time steps between samples of the moments] [1, 1e6]
            snapshots [false; MD only: DIR/snapshots.xyz, extended XYZ for OVITO, a frame
            of replica 0 at the start of sampling and after each block]
  [plates.bottom], [plates.top]   MD, case \"none\" or \"I\": vibrating plates instead of the
            thermal walls, each surface moving into the slab by A(1 + sin(2 pi f t + phase)):
            amplitude A (required, mean free paths) (0, h/8], frequency f (required, per
            mean free time) (0, 1e3], restitution [1: against the plate] (0, 1], phase [0]
            [0, 2 pi]; md.tc above 0. Temperatures are then in the unit the drive's units
            define (a plate's peak speed 2 pi f A is in mean free paths per mean free time),
            and the summary's `plates` gives the temperatures the plates make

Writes DIR/profiles.csv (one row per bin, # header lines with the input as given and with
every default filled in, seed, version and units) and DIR/summary.json (chi, lambda with errors, the theory's values, uniformity checks,
throughput). Reduced units: sigma = m = 1, temperatures in units of T-, lengths in mean free
paths. Examples: the examples/ folder holds one input per case.

Checkpoint and restart: while it runs, DIR/checkpoint.bin holds the whole state (saved at most
once a minute, at the end, and when stopped). Ctrl-C or SIGTERM stops the run at the end of
the current tenth of the warmup or sampling block (exit code 130; twice quits at once); one
stopped between the rounds of the Case II calibration keeps nothing of it. The same command
then resumes the run and ends with the numbers of an uninterrupted one. A finished run removes
the checkpoint; a checkpoint of another input in DIR is an error. SIGHUP is not caught, so
nohup keeps a run going.

Exit codes: 0 done; 2 bad input (nothing is run or written); 74 the outputs could not be
written (a full disk: the numbers are printed first, DIR is left as it was, and the checkpoint,
if it could be saved, holds the finished run for the same command to write); 130
interrupted; 1 any other failure.";

#[derive(Debug, Args)]
#[command(after_long_help = RUN_HELP)]
pub struct RunArgs {
    /// Input file (TOML); see --help for every key.
    pub input: PathBuf,
    /// Output folder, created if missing: profiles.csv and summary.json.
    #[arg(long, default_value = "granseg-out")]
    pub out: PathBuf,
    /// Worker threads, in [1, 1024] (default: all cores); the results do not depend on it.
    #[arg(long, allow_hyphen_values = true, value_parser = crate::values::count_in(1024))]
    pub threads: Option<usize>,
    /// No progress bar and no log lines.
    #[arg(long)]
    pub quiet: bool,
}

/// Read and validate an input file; every failure is a usage error (exit code 2).
pub fn load(path: &Path) -> Result<Parameters> {
    let name = path.display();
    let text = crate::output::read_input(path)?;
    let config = Config::from_toml(&text).map_err(|e| UsageError(format!("{name}: {e}")))?;
    Parameters::new(&config).map_err(|e| UsageError(format!("{name}: {e}")).into())
}

/// Progress on a terminal, log lines every 10% otherwise; stops the run when `stop` is set
/// (by a signal), saying so once.
struct Reporter {
    bar: Option<ProgressBar>,
    quiet: bool,
    start: Instant,
    decile: AtomicU64,
    /// The collisions done when this session started (a resumed run starts above 0), so
    /// that the rate is this session's.
    first: AtomicU64,
    stop: Stop,
}

impl Reporter {
    fn new(quiet: bool, stop: Stop) -> Self {
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let bar = ProgressBar::new(1);
            bar.set_style(
                ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {percent:>3}% collisions, eta {eta}")
                    .expect("valid template")
                    .progress_chars("=> "),
            );
            bar
        });
        Reporter {
            bar,
            quiet,
            start: Instant::now(),
            decile: AtomicU64::new(0),
            first: AtomicU64::new(u64::MAX),
            stop,
        }
    }
}

impl Observer for Reporter {
    fn progress(&self, done: u64, total: u64, _phase: &str) {
        self.cancelled();
        let first = match self
            .first
            .compare_exchange(u64::MAX, done, Ordering::Relaxed, Ordering::Relaxed)
        {
            Ok(_) => done,
            Err(first) => first,
        };
        if let Some(bar) = &self.bar {
            bar.set_length(total.max(1));
            bar.set_position(done.min(total));
            if done == first {
                bar.reset_eta();
            }
        } else if !self.quiet && total > 0 {
            let decile = 10 * done.min(total) / total;
            if decile > self.decile.load(Ordering::Relaxed) {
                self.decile.store(decile, Ordering::Relaxed);
                let seconds = self.start.elapsed().as_secs_f64();
                eprintln!(
                    "[granseg] {:>3}%  {done} collisions  {:.3e} collisions/s  {seconds:.1} s",
                    10 * decile,
                    done.saturating_sub(first) as f64 / seconds
                );
            }
        }
    }

    fn message(&self, line: &str) {
        match &self.bar {
            Some(bar) => bar.println(line),
            None if !self.quiet => eprintln!("[granseg] {line}"),
            None => {}
        }
    }

    /// Whether a signal asked to stop; the first time, says so (from the progress thread or
    /// from the run's own check, whichever sees it first).
    fn cancelled(&self) -> bool {
        self.stop.requested(|| {
            self.message(
                "interrupted: stopping at the end of the current stretch of the run (a tenth of the \
                 warmup, a Case II calibration round or a sampling block) to save its checkpoint; \
                 interrupt again to quit at once",
            )
        })
    }
}

pub fn run(args: &RunArgs) -> Result<()> {
    let params = load(&args.input)?;
    if let Some(t) = args.threads {
        rayon::ThreadPoolBuilder::new().num_threads(t).build_global().ok();
    }
    refuse_a_sweep_folder(&args.out)?;
    // Held to the end: no other run writes this folder meanwhile.
    let (_lock, fresh) = take_out(&args.out)?;
    let checkpoint = Checkpoint::at(args.out.join(CHECKPOINT));
    let prepared = match granseg_sim::Run::with_checkpoint(&params, checkpoint.clone()) {
        Ok(prepared) => prepared,
        Err(e) => {
            // Removed under the lock: nobody else can be using a folder this process made.
            if fresh {
                std::fs::remove_dir(&args.out).ok();
            }
            return Err(UsageError(format!("{}: {e}", args.input.display())).into());
        }
    };
    let kept = format!(
        "{} holds the run up to its last save (at most a minute before), and the same command goes on from it",
        checkpoint.path().display()
    );
    let stop = Stop::install_for_run(&kept, checkpoint.path(), fresh.then_some(args.out.as_path()))?;
    let reporter = Reporter::new(args.quiet, stop);
    if !args.quiet {
        let text = std::fs::read_to_string(&args.input).unwrap_or_default();
        reporter.message(&format!("input {}: {}", args.input.display(), compact(&text)));
    }
    if let Some(stage) = prepared.resumed_at() {
        reporter.message(&format!(
            "resuming from {}: {} done",
            checkpoint.path().display(),
            stage.describe(&params)
        ));
    }
    let warnings = params.warnings().into_iter().chain(other_results(&args.out, &params));
    for warning in warnings {
        // Shown also with --quiet: not a log line.
        match &reporter.bar {
            Some(bar) => bar.println(&warning),
            None => eprintln!("{warning}"),
        }
    }
    let result = prepared.execute(&reporter);
    if let Some(bar) = &reporter.bar {
        bar.finish_and_clear();
    }
    let outcome = match result {
        Ok(outcome) => outcome,
        // Samples that cannot be analysed (a bulk too thin for the measured profile, a bin
        // that saw no particle) follow from the input, as bad input; the run's profiles are
        // kept all the same.
        Err(granseg_sim::RunError::Analysis { error, profiles }) => {
            let path = args.out.join(output::PROFILES);
            // A set of one: what an earlier run left beside it would not belong to these
            // profiles.
            let mut set = output::OutputSet::begin(&args.out, &output::FileSystem)?;
            set.file(output::PROFILES, |w| {
                output::unanalysed_profiles(w, &params, &profiles, &error.to_string())
            })?;
            set.commit(&output::RUN_FILES)?;
            // The run is complete: resuming it would end the same way.
            checkpoint.remove()?;
            return Err(UsageError(format!(
                "{}: {error} (the unanalysed profiles are in {})",
                args.input.display(),
                path.display()
            ))
            .into());
        }
        Err(granseg_sim::RunError::Cancelled { not_kept }) => {
            let path = checkpoint.path().display();
            let kept = checkpoint.path().exists();
            let text = match (not_kept, kept) {
                (None, _) => {
                    format!("interrupted: the work done is kept in {path}; the same command goes on from there")
                }
                (Some(why), true) => {
                    format!("interrupted: {why}; {path} holds an earlier stage, and the same command goes on from it")
                }
                (Some(why), false) => format!("interrupted: {why}; nothing was kept"),
            };
            if fresh && !kept {
                std::fs::remove_dir(&args.out).ok();
            }
            return Err(Interrupted(text).into());
        }
        Err(other) => {
            if fresh {
                // Nothing was written into it: leave no empty folder behind.
                std::fs::remove_dir(&args.out).ok();
            }
            return Err(other.into());
        }
    };
    // The result reaches the terminal first: a disk that fails the files keeps no number
    // from the user.
    print_summary(&outcome.summary);
    if let Err(e) = outcome.write(&args.out, &params) {
        let path = checkpoint.path().display();
        let then = match (outcome.kept, checkpoint.path().exists()) {
            (true, _) => format!("{path} holds the finished run: make room and run the same command to write them"),
            (false, true) => format!(
                "{path} holds an earlier stage (the last save failed too): make room and the same command goes on from it"
            ),
            (false, false) => {
                if fresh {
                    // Nothing of this run is in it (a failed set leaves nothing behind).
                    std::fs::remove_dir(&args.out).ok();
                }
                "no checkpoint could be kept either: the run must be done again (its numbers are above)".into()
            }
        };
        return Err(Unwritten(format!("{e}; none of the outputs was written, and {then}")).into());
    }
    checkpoint.remove()?;
    let out = args.out.display();
    println!("wrote   {out}/profiles.csv, {out}/summary.json");
    Ok(())
}

/// A TOML input on one line, as written (comments and blank lines left out): `engine =
/// "dsmc"; case = "I"; [gas] alpha = 0.9; ...`.
fn compact(text: &str) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut table = None;
    for line in text
        .lines()
        .map(without_comment)
        .map(str::trim)
        .filter(|l| !l.is_empty())
    {
        if line.starts_with('[') {
            table = Some(line.to_string());
            continue;
        }
        parts.push(match table.take() {
            Some(t) => format!("{t} {line}"),
            None => line.to_string(),
        });
    }
    parts.join("; ")
}

/// A TOML line without its comment (a `#` outside a string).
fn without_comment(line: &str) -> &str {
    let mut quoted = None;
    for (i, c) in line.char_indices() {
        match (quoted, c) {
            (None, '#') => return &line[..i],
            (None, '"' | '\'') => quoted = Some(c),
            (Some(q), c) if c == q => quoted = None,
            _ => {}
        }
    }
    line
}

/// A run's folder is not a sweep's: `out` may not hold a sweep file or a sweep's points.
fn refuse_a_sweep_folder(out: &Path) -> Result<()> {
    if out.join("sweep.toml").is_file() || out.join("points").is_dir() {
        return Err(UsageError(format!(
            "--out = {}: this folder holds a sweep (sweep.toml, points/): give a run a folder of its own",
            out.display()
        ))
        .into());
    }
    Ok(())
}

/// The run's folder, created if missing, and its lock; whether this process created it. A
/// folder another process holds is a usage error, and is left as it is (this process never
/// removes what it did not create). A folder removed between its creation and the lock (by
/// a run that made it and failed) is made again.
fn take_out(out: &Path) -> Result<(output::Lock, bool)> {
    for _ in 0..10 {
        let fresh = crate::output::create_out(out)?;
        match output::Lock::folder(out) {
            Ok(Some(lock)) => return Ok((lock, fresh)),
            Ok(None) => {
                return Err(UsageError(format!(
                "--out = {}: another granseg run is writing this folder: wait for it to end, or give another folder",
                out.display()
            ))
                .into())
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
            Err(e) => return Err(UsageError(format!("--out = {}: {e}", out.display())).into()),
        }
    }
    Err(UsageError(format!(
        "--out = {}: the folder was removed again and again while this run tried to lock it",
        out.display()
    ))
    .into())
}

/// A warning if `out` holds the results of another input (its summary.json's resolved input
/// differs): they are replaced when this run ends.
fn other_results(out: &Path, params: &granseg_core::Parameters) -> Option<String> {
    let path = out.join("summary.json");
    let earlier: Stamp = serde_json::from_str(&std::fs::read_to_string(&path).ok()?).ok()?;
    let ours = serde_json::to_value(params.resolved()).ok()?;
    (earlier.resolved.as_ref() != Some(&ours)).then(|| {
        format!(
            "warning: {} holds the results of another input; this run replaces them when it ends",
            out.display()
        )
    })
}

/// The run's numbers on stdout, its warnings on stderr.
fn print_summary(s: &Summary) {
    // A value the run could not give (an error bar of too short a run) prints as "-".
    let show = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.5}"));
    let num = |v: Option<f64>| v.unwrap_or(f64::NAN);
    let theory = s.theory.as_ref();
    println!("case {}  d = {}  seed {}", s.case.name(), s.dim, s.seed);
    println!(
        "chi     = {} +- {}   theory {}",
        show(s.chi),
        show(s.chi_err),
        show(theory.map(|t| t.chi))
    );
    match &s.lambda_undefined {
        Some(why) => println!("Lambda  undefined: {why}"),
        None => println!(
            "Lambda  = {} +- {}   theory {}   (|bulk - whole| = {})",
            show(s.lambda),
            show(s.lambda_err),
            show(theory.and_then(|t| t.lambda)),
            show(s.lambda_bulk_minus_whole)
        ),
    }
    let u = &s.uniformity;
    println!(
        "spread  q_y {:.3e} (noise {:.1e})  P_yy {:.3e} (noise {:.1e})",
        num(u.heat_flux.spread),
        num(u.heat_flux.noise),
        num(u.pyy.spread),
        num(u.pyy.noise)
    );
    match &s.plates {
        Some(t) => println!(
            "plates  T by the bottom {:.5}  by the top {:.5}  bulk T ratio {:.5} (measured)",
            t.bottom, t.top, t.bulk_ratio
        ),
        None => println!("walls   U+ = {:.5}  U- = {:.5}", s.u_plus, s.u_minus),
    }
    if let Some(t) = &s.target {
        let asked = |name: &str, target: Option<f64>| target.map(|t| format!("{name} <= {t}"));
        let targets: Vec<String> = [asked("Lambda err", t.lambda_err), asked("chi err", t.chi_err)]
            .into_iter()
            .flatten()
            .collect();
        println!(
            "target  {}: {} after {} collisions per particle",
            targets.join(", "),
            if t.reached { "reached" } else { "not reached" },
            s.sampled
        );
    }
    let (rate, unit) = s.work.rate();
    println!(
        "loop    {:.2} s, {:.3e} {unit}, {:.3e} collisions/s",
        s.wall_seconds,
        num(rate),
        num(s.collisions_per_second)
    );
    for warning in &s.warnings {
        eprintln!("warning: {warning}");
    }
    if !s.has_error_bars() {
        eprintln!(
            "warning: no error bars: they need at least 4 sampling blocks in which every bulk bin saw an \
             impurity; sample longer, or give more output.blocks or impurities"
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_input_is_echoed_on_one_line_as_written() {
        let text = "# a comment\nengine = \"dsmc\"  # the engine\n\n[run]\nwarmup = 100\nsample = 4e2\n[md]\nphi = 0.01\nname = \"a # b\"\n";
        assert_eq!(
            compact(text),
            "engine = \"dsmc\"; [run] warmup = 100; sample = 4e2; [md] phi = 0.01; name = \"a # b\""
        );
    }
}
