//! `granseg`: kinetic theory and simulation of impurity segregation in a driven granular gas
//! (Vega Reyes, Garzó, Khalil, PRE 89, 052206 (2014)).

mod bench;
mod experiment;
mod experiment_sim;
mod figures;
mod interrupt;
mod output;
mod plot;
mod points;
mod reproduce;
mod run_cmd;
mod sweep_cmd;
mod table;
mod theory_cmd;
mod theory_gravity;
mod theory_profile;
mod values;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Large arrays on transparent huge pages (`granseg_core::memory`).
#[global_allocator]
static ALLOCATOR: granseg_core::memory::HugePages = granseg_core::memory::HugePages;

const LONG_ABOUT: &str = "\
granseg predicts and simulates the segregation of an impurity (intruder) in a dilute driven \
granular gas between two thermal walls at T- (bottom) and T+ (top), in the two uniform-heat-flux \
states of Vega Reyes, Garzo & Khalil, PRE 89, 052206 (2014):
  Case I   white-noise forcing, no shear;
  Case II  boundary shear, no volume forcing.

The thermal diffusion factor Lambda decides where the impurity goes: Lambda < 0, to the hot wall; \
Lambda > 0, to the cold wall; Lambda = 0 on the marginal curve.

Units: sigma = m = 1 for the gas, temperatures in units of the gas temperature T (T- for \
profiles), rates in units of nu = n sigma^(d-1) sqrt(2T/m).

Examples:
  granseg theory figures                       the theory tables of the paper's Figs. 1-4
  granseg theory lambda --alpha 0.5:1:11 --alpha0 0.9 --mu 2 --omega 1 --format json
  granseg theory marginal --alpha 0.9 --alpha0 0.7 --omega 0.5,1,2
  granseg theory profile --case I --t-ratio 5 --h 15
  granseg run examples/case_I.toml --out out/case_I   a DSMC run: profiles and summary
  granseg experiment --simulate --quick --out out/experiment   the lab set-up of sec. V by MD
  granseg bench dsmc                                  DSMC throughput on the reference workload";

#[derive(Debug, Parser)]
#[command(name = "granseg", version, about = "Granular impurity segregation: kinetic theory and simulation", long_about = LONG_ABOUT)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Kinetic theory: chi, Lambda, diffusion coefficients, marginal curve, profiles, figures.
    #[command(subcommand)]
    Theory(theory_cmd::TheoryCommand),
    /// Run one simulation from a TOML input: profiles.csv and summary.json in --out.
    Run(run_cmd::RunArgs),
    /// Reproduce the paper's Figs. 1-4: simulations (DSMC, and MD at the paper's point, at 11 points with --full) against the
    /// theory, as SVG/PNG figures, CSV data and REPORT.md/REPORT.html. Default: --quick.
    Reproduce(reproduce::ReproduceArgs),
    /// Many runs from one sweep file, on all cores, resumable: points/<id>/ and results.csv.
    Sweep(sweep_cmd::SweepArgs),
    /// The laboratory set-up of the paper's sec. V: dimensions, number of balls, wall
    /// acceleration and speed, with every formula and the paper's rounded numbers beside them;
    /// with --simulate, the set-up run by MD under gravity against the theory.
    Experiment(experiment::ExperimentArgs),
    /// Throughput benchmarks.
    #[command(subcommand)]
    Bench(bench::BenchCommand),
}

/// The user stopped the command (Ctrl-C or SIGTERM): what was kept, and exit code 130.
#[derive(Debug)]
pub struct Interrupted(pub String);

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Interrupted {}

/// The outputs could not be written (a full disk, a folder made read-only while running):
/// exit code [`UNWRITTEN`], after the result was printed.
#[derive(Debug)]
pub struct Unwritten(pub String);

impl std::fmt::Display for Unwritten {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Unwritten {}

/// The exit code of a run whose outputs could not be written: sysexits' EX_IOERR.
pub const UNWRITTEN: u8 = 74;

/// Bad input from the user: reported on one line with exit code 2.
#[derive(Debug)]
pub struct UsageError(pub String);

impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

/// The command line as typed, for the CSV headers.
pub fn command_line() -> String {
    let mut words: Vec<String> = std::env::args().skip(1).collect();
    words.insert(0, "granseg".into());
    words.join(" ")
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return usage_error(e),
    };
    let result = match &cli.command {
        Command::Theory(cmd) => theory_cmd::run(cmd, &command_line()),
        Command::Run(args) => run_cmd::run(args),
        Command::Reproduce(args) => reproduce::run(args),
        Command::Sweep(args) => sweep_cmd::run(args),
        Command::Experiment(args) => experiment::run(args),
        Command::Bench(cmd) => bench::run(cmd),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // The reader went away (`granseg theory ... | head`): not an error of ours.
        Err(e) if e.chain().any(broken_pipe) => ExitCode::SUCCESS,
        Err(e)
            if e.downcast_ref::<granseg_theory::TheoryError>().is_some()
                || e.downcast_ref::<UsageError>().is_some() =>
        {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
        Err(e) if e.downcast_ref::<Unwritten>().is_some() => {
            eprintln!("error: {e:#}");
            ExitCode::from(UNWRITTEN)
        }
        Err(e) if e.downcast_ref::<Interrupted>().is_some() => {
            eprintln!("{e:#}");
            ExitCode::from(130)
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// Whether `e` is, or wraps (as a CSV writer's error does), a write to a closed pipe.
fn broken_pipe(e: &(dyn std::error::Error + 'static)) -> bool {
    use std::io::ErrorKind::BrokenPipe;
    if let Some(csv) = e.downcast_ref::<csv::Error>() {
        // csv's errors name no source: look at their kind.
        return matches!(csv.kind(), csv::ErrorKind::Io(io) if io.kind() == BrokenPipe);
    }
    let inner = match e.downcast_ref::<std::io::Error>() {
        Some(io) if io.kind() == BrokenPipe => return true,
        Some(io) => io.get_ref().map(|inner| inner as &(dyn std::error::Error + 'static)),
        None => e.source(),
    };
    inner.is_some_and(broken_pipe)
}

/// Help and version go to stdout with success; every other parse error is one line on
/// stderr with exit code 2.
fn usage_error(e: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            let _ = e.print();
            if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            }
        }
        _ => {
            eprintln!("{} (see --help)", one_line(&e.render().to_string()));
            ExitCode::from(2)
        }
    }
}

/// Clap's message folded onto one line, without its usage and tip paragraphs.
fn one_line(rendered: &str) -> String {
    rendered
        .lines()
        .map(str::trim)
        .filter(|l| {
            !l.is_empty()
                && !l.starts_with("For more information")
                && !l.starts_with("Usage:")
                && !l.starts_with("tip:")
        })
        .collect::<Vec<_>>()
        .join(" ")
}
