//! `granseg bench ...`: throughput measurements (never timed tests).

use crate::figures;
use crate::table::{Cell, Format, Table};
use anyhow::Result;
use clap::{Args, Subcommand};
use granseg_theory::temperature_ratio::{chi_case_i, chi_case_ii};
use granseg_theory::{lambda, lambda_at, marginal_mu, Case, Dim, MarginalScan, Mechanics};
use std::hint::black_box;
use std::time::Instant;

#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// Kinetic theory on one core: Lambda evaluations, chi solves, the `figures` tables and a
    /// 100 x 100 (omega, mu) map of Lambda.
    Theory(BenchArgs),
    /// DSMC on one core, reference workload: elastic Fourier flow, d = 3, h = 15 mean free
    /// paths, T+/T- = 5, 150 cells, time step 1/20 of the mean free time, one impurity, no
    /// sampling while timed. Reports particle steps and collisions per second.
    Dsmc(DsmcBenchArgs),
    /// Event-driven MD on one core: an elastic periodic cube of hard spheres at packing
    /// fraction phi. Reports events and collisions per second, and the growth of the time per
    /// collision with N (against the smallest N measured at that phi).
    Md(MdBenchArgs),
}

#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct MdBenchArgs {
    /// Packing fractions (a list measures several).
    #[arg(long, default_value = "0.0071", value_delimiter = ',')]
    pub phi: Vec<f64>,
    /// Particles, each in [100, 100000000]; a list (10000,100000,1000000) measures the growth
    /// of the cost with N.
    #[arg(long, default_value = "100000", value_delimiter = ',')]
    pub particles: Vec<u64>,
    /// Minimum timed seconds per point, in (0, 86400].
    #[arg(long, default_value_t = 3.0)]
    pub seconds: f64,
    /// Measure exactly this many collisions per point (at least 1) instead of a time (for
    /// profilers and instruction counters: the same work whatever the machine's speed).
    #[arg(long)]
    pub collisions: Option<u64>,
    /// Mean particles per cell of the cell lists, in [0.01, 100] (the engine's default,
    /// md.cell_occupancy); cube cells hold 10 times as many.
    #[arg(long, default_value_t = granseg_core::params::DEFAULT_CELL_OCCUPANCY)]
    pub cell_occupancy: f64,
    /// How partners are found: auto (the engine's choice: cubes below phi = 0.03, cell lists
    /// above), lists or cubes.
    #[arg(long, value_enum, default_value = "auto")]
    pub neighbourhood: NeighbourhoodArg,
    /// Output format (table, csv or json).
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
}

/// `--neighbourhood` of `bench md`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum NeighbourhoodArg {
    Auto,
    Lists,
    Cubes,
}

impl NeighbourhoodArg {
    fn at(self, phi: f64) -> granseg_md::Neighbourhood {
        match self {
            NeighbourhoodArg::Auto => granseg_md::Neighbourhood::for_phi(phi),
            NeighbourhoodArg::Lists => granseg_md::Neighbourhood::Lists,
            NeighbourhoodArg::Cubes => granseg_md::Neighbourhood::Cubes,
        }
    }
}

#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct DsmcBenchArgs {
    /// Gas particles; a list (10000,100000,1000000) measures the growth of the cost with N.
    #[arg(long, default_value = "100000", value_delimiter = ',')]
    pub particles: Vec<u64>,
    /// Minimum timed seconds per size, in (0, 86400].
    #[arg(long, default_value_t = 2.0)]
    pub seconds: f64,
    /// Output format (table, csv or json).
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
}

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Output format (table, csv or json).
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
}

pub fn run(cmd: &BenchCommand) -> Result<()> {
    match cmd {
        BenchCommand::Theory(args) => theory(args.format),
        BenchCommand::Dsmc(args) => dsmc(args),
        BenchCommand::Md(args) => md(args),
    }
}

/// Seconds taken by `f`.
fn seconds(f: impl FnOnce()) -> f64 {
    let start = Instant::now();
    f();
    start.elapsed().as_secs_f64()
}

/// 1000 parameter points spread over the paper's range (α = α0 ∈ [0.5, 1], μ ∈ [1/4, 4]).
fn grid() -> Vec<Mechanics> {
    let mut out = Vec::new();
    for i in 0..10 {
        for j in 0..10 {
            for k in 0..10 {
                let alpha = 0.5 + 0.05 * i as f64;
                let mu = 0.25 * 16f64.powf(j as f64 / 9.0);
                let omega = 0.5 + 0.15 * k as f64;
                out.push(Mechanics::new(alpha, alpha, mu, omega, Dim::Three).expect("valid grid"));
            }
        }
    }
    out
}

fn rate(count: usize, f: impl Fn()) -> f64 {
    let reps = 20;
    count as f64 * reps as f64 / seconds(|| (0..reps).for_each(|_| f()))
}

fn theory(format: Format) -> Result<()> {
    let points = grid();
    let lambda_rate = rate(points.len(), || {
        for m in &points {
            black_box(lambda_at(black_box(m), black_box(1.3)));
        }
    });
    let chi_i_rate = rate(points.len(), || {
        for m in &points {
            black_box(chi_case_i(black_box(m)).ok());
        }
    });
    let chi_ii_rate = rate(points.len(), || {
        for m in &points {
            black_box(chi_case_ii(black_box(m)).ok());
        }
    });
    let figures_seconds = seconds(|| {
        black_box(figures::tables().ok());
    });
    let map = |case: Case| {
        seconds(|| {
            for i in 0..100 {
                let omega = 0.5 + 1.5 * i as f64 / 99.0;
                for j in 0..100 {
                    let mu = 0.1 * 100f64.powf(j as f64 / 99.0);
                    let m = Mechanics::new(0.9, 0.7, mu, omega, Dim::Three).expect("valid map point");
                    black_box(lambda(&m, case).ok());
                }
            }
        })
    };
    let (map_i, map_ii) = (map(Case::I), map(Case::II));
    let curve_seconds = seconds(|| {
        for i in 0..100 {
            let omega = 0.5 + 1.5 * i as f64 / 99.0;
            let base = Mechanics::new(0.9, 0.7, 1.0, omega, Dim::Three).expect("valid");
            for case in Case::ALL {
                black_box(marginal_mu(&base, case, &MarginalScan::default()).ok());
            }
        }
    });
    // The loop that the Python binding's 10^6-point call is compared with (README).
    let million: Vec<Mechanics> = (0..1_000_000)
        .map(|i| Mechanics::new(0.5 + 0.5 * i as f64 / 1e6, 0.9, 2.0, 1.0, Dim::Three).expect("valid"))
        .collect();
    let million_seconds = seconds(|| {
        for m in &million {
            black_box(lambda(black_box(m), Case::I).ok());
        }
    });
    let mut t = Table::new("granseg theory benchmark (one core)", vec!["quantity", "value", "unit"]);
    let rows: [(&str, f64, &str); 8] = [
        (
            "lambda_evaluations_per_second",
            lambda_rate,
            "1/s (Lambda at fixed chi)",
        ),
        ("chi_i_solves_per_second", chi_i_rate, "1/s"),
        ("chi_ii_solves_per_second", chi_ii_rate, "1/s"),
        ("figures_seconds", figures_seconds, "s (all tables of `theory figures`)"),
        (
            "lambda_map_100x100_case_i_seconds",
            map_i,
            "s (Lambda on 100 omega x 100 mu, chi solved)",
        ),
        ("lambda_map_100x100_case_ii_seconds", map_ii, "s"),
        (
            "marginal_curve_100_omega_both_cases_seconds",
            curve_seconds,
            "s (400-point mu scan + Brent each)",
        ),
        (
            "lambda_case_i_1e6_points_seconds",
            million_seconds,
            "s (chi_I solve + Lambda, alpha = 0.5..1, mu = 2)",
        ),
    ];
    if format == Format::Json {
        let mut object: serde_json::Map<String, serde_json::Value> = rows
            .iter()
            .map(|(k, v, _)| (k.to_string(), serde_json::Value::from(*v)))
            .collect();
        object.insert("granseg_version".into(), env!("CARGO_PKG_VERSION").into());
        println!("{}", serde_json::to_string_pretty(&object)?);
    } else {
        for (k, v, u) in rows {
            t.push(vec![k.into(), Cell::from(v), u.into()]);
        }
        t.write(
            &mut std::io::stdout().lock(),
            format,
            "granseg bench theory",
            "see the unit column",
        )?;
    }
    Ok(())
}

fn reference_workload(particles: u64) -> Result<granseg_core::Parameters> {
    let text = format!(
        "engine = \"dsmc\"\ncase = \"none\"\n[gas]\nalpha = 1.0\n[impurity]\nalpha0 = 1.0\nmu = 1.0\nomega = 1.0\n\
         [geometry]\nh = 15.0\nt_ratio = 5.0\n[run]\nparticles = {particles}\nwarmup = 0\nsample = 1\nreplicas = 1\n\
         [dsmc]\ncells = 150\ntime_step = 0.05\nimpurities = 1\n"
    );
    let config = granseg_core::Config::from_toml(&text).map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok(granseg_core::Parameters::new(&config).map_err(|e| crate::UsageError(format!("--particles: {e}")))?)
}

fn dsmc(args: &DsmcBenchArgs) -> Result<()> {
    check_seconds(args.seconds)?;
    for &n in &args.particles {
        reference_workload(n)?;
    }
    let mut rows = Vec::new();
    for &n in &args.particles {
        let params = reference_workload(n)?;
        let mut engine = granseg_dsmc::Dsmc::new(&params, 0);
        for _ in 0..50 {
            engine.step(None);
        }
        let (c0, s0) = (engine.collisions(), engine.steps());
        let start = Instant::now();
        while start.elapsed().as_secs_f64() < args.seconds || engine.steps() - s0 < 20 {
            engine.step(None);
        }
        let seconds = start.elapsed().as_secs_f64();
        let steps = (engine.steps() - s0) as f64;
        let collisions = (engine.collisions() - c0) as f64;
        rows.push((
            n,
            steps * n as f64 / seconds,
            collisions / seconds,
            collisions / (steps * n as f64),
        ));
    }
    let mut t = Table::new(
        "granseg DSMC benchmark, reference workload (elastic Fourier flow, d = 3, 150 cells, dt = mft/20), one core",
        vec![
            "particles",
            "particle_steps_per_second",
            "collisions_per_second",
            "collisions_per_particle_per_step",
        ],
    );
    for (n, ps, cs, per) in rows {
        t.push(vec![Cell::Int(n as i64), ps.into(), cs.into(), per.into()]);
    }
    emit(&t, args.format, &crate::command_line())
}

/// Print a benchmark table: aligned text, or JSON (one object for one row, else an array;
/// each object names the granseg version).
fn emit(t: &Table, format: Format, command: &str) -> Result<()> {
    if format == Format::Json {
        let mut rows = t.json_rows();
        for row in &mut rows {
            row["granseg_version"] = env!("CARGO_PKG_VERSION").into();
        }
        let out = if rows.len() == 1 {
            rows.remove(0)
        } else {
            serde_json::Value::from(rows)
        };
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    t.write(&mut std::io::stdout().lock(), format, command, "per second of one core")?;
    Ok(())
}

/// `--seconds` within (0, 86400]: a day at most, and NaN or ∞ refused (the timing loop would
/// never end).
fn check_seconds(seconds: f64) -> Result<()> {
    if seconds > 0.0 && seconds <= 86400.0 {
        Ok(())
    } else {
        Err(usage(format!(
            "--seconds = {seconds} is outside the allowed range (0, 86400]"
        )))
    }
}

fn usage(message: String) -> anyhow::Error {
    crate::UsageError(message).into()
}

/// Every argument of `bench md` checked before the first point runs.
fn check_md(args: &MdBenchArgs) -> Result<()> {
    check_seconds(args.seconds)?;
    if let Some(&phi) = args.phi.iter().find(|&&phi| !(phi > 0.0 && phi <= 0.45)) {
        return Err(usage(format!("--phi = {phi} is outside the allowed range (0, 0.45]")));
    }
    if let Some(&n) = args.particles.iter().find(|&&n| !(100..=100_000_000).contains(&n)) {
        return Err(usage(format!(
            "--particles = {n} is outside the allowed range [100, 100000000]"
        )));
    }
    if args.collisions == Some(0) {
        return Err(usage("--collisions = 0 is outside the allowed range [1, inf)".into()));
    }
    let occupancy = args.cell_occupancy;
    if !(0.01..=100.0).contains(&occupancy) {
        return Err(usage(format!(
            "--cell-occupancy = {occupancy} is outside the allowed range [0.01, 100]"
        )));
    }
    Ok(())
}

fn md(args: &MdBenchArgs) -> Result<()> {
    use granseg_md::{Md, MdSetup};
    check_md(args)?;
    let mut rows = Vec::new();
    for &phi in &args.phi {
        for &n in &args.particles {
            let mut md = Md::new(MdSetup {
                gas: n as usize,
                phi,
                cell_occupancy: args.cell_occupancy,
                neighbourhood: args.neighbourhood.at(phi),
                ..MdSetup::default()
            })
            .map_err(|e| crate::UsageError(e.to_string()))?;
            // One collision per particle to forget the random initial placement.
            while md.collisions() < n / 2 {
                let t = md.time() + 1.0;
                md.advance_to(t, None);
            }
            let (c0, e0) = (md.collisions(), md.events());
            let start = Instant::now();
            let done = |md: &Md| match args.collisions {
                Some(c) => md.collisions() - c0 >= c,
                None => start.elapsed().as_secs_f64() >= args.seconds,
            };
            while !done(&md) {
                let t = md.time() + 0.2;
                md.advance_to(t, None);
            }
            let seconds = start.elapsed().as_secs_f64();
            let (c, e) = ((md.collisions() - c0) as f64, (md.events() - e0) as f64);
            rows.push((phi, n, md.setup().neighbourhood, e / seconds, c / seconds, e / c));
        }
    }
    let mut t = Table::new(
        "granseg event-driven MD benchmark, elastic periodic cube, one core",
        vec![
            "phi",
            "particles",
            "neighbourhood",
            "events_per_second",
            "collisions_per_second",
            "events_per_collision",
            "cost_growth",
        ],
    );
    // The time per collision against that at the smallest N of the same phi (the growth of
    // the cost with N: cache misses, as the event order visits particles at random).
    let smallest = |phi: f64| {
        rows.iter()
            .filter(|r| r.0 == phi)
            .min_by_key(|r| r.1)
            .map_or(f64::NAN, |r| r.4)
    };
    for &(phi, n, neighbourhood, es, cs, per) in &rows {
        let growth = smallest(phi) / cs;
        t.push(vec![
            phi.into(),
            Cell::Int(n as i64),
            Cell::Text(neighbourhood.to_string()),
            es.into(),
            cs.into(),
            per.into(),
            growth.into(),
        ]);
    }
    emit(&t, args.format, &crate::command_line())
}
