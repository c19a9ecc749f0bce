//! `granseg reproduce`: the sweeps behind VGK14 Figs. 1-4, the figures (theory lines, DSMC
//! squares, MD triangles; open symbols Case I, solid Case II; dashed lines Case I, solid Case
//! II), the data behind them, and a report of simulation against theory point by point.

use crate::interrupt::Stop;
use crate::plot::{self, Figure, Line, Marker};
use anyhow::Result;
use base64::Engine as _;
use clap::Args;
use granseg_core::grid::{linspace, logspace};
use granseg_core::Engine;
use granseg_sim::sweep::{self, SweepFile, SweepOptions};
use granseg_theory::{chi, lambda, marginal_mu, number_text, Case, Dim, MarginalScan, Mechanics};
use plotters::style::RGBColor;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Output folder: figures (SVG, PNG), CSV data, REPORT.md, REPORT.html, the sweep.
    #[arg(long, default_value = "reproduce")]
    pub out: PathBuf,
    /// Every point of the four figures by DSMC to a Λ error of 0.01, MD at 11 of them
    /// (1 h 20 min on 2 cores; resumable like any sweep).
    #[arg(long, conflicts_with = "quick")]
    pub full: bool,
    /// Fewer points and shorter runs, MD at the paper's point: minutes on 2 cores (the
    /// default).
    #[arg(long)]
    pub quick: bool,
    /// Minimal sizes, for tests (with --full: the full plan's points in tiny runs).
    #[arg(long, hide = true, conflicts_with = "quick")]
    pub smoke: bool,
    /// Points run at the same time, in [1, 1024] (default: all cores).
    #[arg(long, allow_hyphen_values = true, value_parser = crate::values::count_in(granseg_sim::sweep::MOST_JOBS))]
    pub jobs: Option<usize>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Level {
    Smoke,
    Quick,
    Full,
}

/// The mechanical parameters of one simulated point.
type Mech = (f64, f64, f64, f64);

struct Plan {
    alphas: Vec<f64>,
    fig3_mu: Vec<f64>,
    fig3_omega: Vec<f64>,
    fig4_omega: Vec<f64>,
    /// DSMC's `[base.run]` (and any later tables) of the sweep file.
    base: &'static str,
    /// The points MD runs beside DSMC (which runs every point), in both cases.
    md: Vec<Mech>,
    /// MD's `[base.run]` and later tables.
    md_base: &'static str,
    /// MD's impurities per replica at a second run of the paper's point, in both cases, that
    /// measures how much MD's impurities feed back on the gas (`None`: not run).
    md_more_impurities: Option<u64>,
}

/// The paper's point of Figs. 2 and 3 (α = α0 = 0.9, μ = 2, ω = 1), where Quick runs MD.
const PAPER_POINT: Mech = (0.9, 0.9, 2.0, 1.0);

/// The figures, as the report titles them, and the stem of their files.
const FIGURES: [(&str, &str); 4] = [
    ("Fig. 1", "fig1_chi"),
    ("Fig. 2", "fig2_lambda_alpha"),
    ("Fig. 3", "fig3_lambda_mu_omega"),
    ("Fig. 4", "fig4_marginal"),
];

const FIG1_MU: [f64; 4] = [0.25, 0.5, 2.0, 4.0];
const FIG2_MU: [f64; 2] = [0.5, 2.0];
/// Fig. 4 brackets the theory's μ_c by these factors; Λ(μ) is interpolated to zero.
const FIG4_FACTORS: [f64; 3] = [0.6, 1.0, 1.6];

/// Smoke's run tables: minimal runs that exercise every path, the target error's too (a
/// target so loose that the least number of blocks meets it).
const SMOKE_BASE: &str =
    "particles = 2000\nwarmup = 3\nsample = 6\nreplicas = 1\ntarget_lambda_err = 10.0\n[base.output]\nbins = 20\n";
/// Smoke's MD tables: enough impurities that every bin sees one in so short a run.
const SMOKE_MD_BASE: &str = "particles = 2000\nwarmup = 3\nsample = 6\nreplicas = 1\ntarget_lambda_err = 10.0\n\
                             [base.output]\nbins = 20\n[base.md]\nimpurities = 400\n";

/// The levels' points and run lengths. Quick and Full warm up for 600 collisions per
/// particle, what the Case II wall-speed calibration needs to balance the bulk's heating and
/// cooling (docs/VALIDATION.md). Full samples each point to a blocking error of Λ of 0.01
/// (DSMC) and 0.03 (MD), or to its cap, in blocks of a hundredth of the cap.
fn plan(level: Level) -> Plan {
    match level {
        Level::Smoke => Plan {
            alphas: vec![0.9],
            fig3_mu: vec![2.0],
            fig3_omega: vec![2.0],
            fig4_omega: vec![1.0],
            base: SMOKE_BASE,
            md: vec![PAPER_POINT],
            md_base: SMOKE_MD_BASE,
            md_more_impurities: None,
        },
        Level::Quick => Plan {
            alphas: vec![0.6, 0.75, 0.9],
            fig3_mu: vec![0.5, 2.0, 4.0],
            fig3_omega: vec![0.5, 2.0],
            fig4_omega: vec![1.0],
            base: "particles = 20000\nwarmup = 600\nsample = 500\nreplicas = 1\n",
            md: vec![PAPER_POINT],
            // Two replicas: MD's Λ, from 400 impurities, gets the 20 blocks of two replicas for
            // its error bar, as in the coverage study of docs/VALIDATION.md (10 blocks of one
            // are too few to estimate a correlated error).
            md_base: "particles = 20000\nwarmup = 600\nsample = 500\nreplicas = 2\n",
            md_more_impurities: None,
        },
        Level::Full => Plan {
            alphas: vec![0.5, 0.6, 0.7, 0.75, 0.8, 0.9, 0.95],
            fig3_mu: vec![0.25, 0.5, 2.0, 4.0, 8.0],
            fig3_omega: vec![0.5, 0.75, 1.5, 2.0, 3.0],
            fig4_omega: vec![0.5, 0.75, 1.0, 1.5, 2.0],
            base: "particles = 20000\nwarmup = 600\nsample = 2500\nreplicas = 1\ntarget_lambda_err = 0.01\n",
            md: full_md_points(),
            // MD with its default 2% impurities (400), two replicas as in Quick; the second run
            // at the paper's point has 10%.
            md_base: "particles = 20000\nwarmup = 600\nsample = 2000\nreplicas = 2\ntarget_lambda_err = 0.03\n",
            md_more_impurities: Some(2000),
        },
    }
}

/// `plan(level)`'s points at Smoke's run lengths (`reproduce --smoke --full`: the full plan's
/// every engine, case and figure path, in tiny runs).
fn at_smoke_size(p: Plan) -> Plan {
    Plan {
        base: SMOKE_BASE,
        md_base: SMOKE_MD_BASE,
        md_more_impurities: p.md_more_impurities.map(|_| 800),
        ..p
    }
}

/// Full's MD points: Fig. 2's (α = α0 in {0.6, 0.75, 0.9}, μ in {0.5, 2}), Fig. 3's μ = 4
/// and ω = 2, and Fig. 4's three at ω = 1 (Fig. 1 shows those of Fig. 2).
fn full_md_points() -> Vec<Mech> {
    let mut md: Vec<Mech> = [0.6, 0.75, 0.9]
        .iter()
        .flat_map(|&a| FIG2_MU.map(|mu| (a, a, mu, 1.0)))
        .collect();
    md.extend([(0.9, 0.9, 4.0, 1.0), (0.9, 0.9, 1.0, 2.0)]);
    md.extend(fig4_points(1.0));
    md
}

/// Fig. 4's points at `omega`: α = 0.9, α0 = 0.7 and μ the theory's μ_c times each of
/// `FIG4_FACTORS` (rounded to 6 digits; none where the theory has no μ_c).
fn fig4_points(omega: f64) -> Vec<Mech> {
    mu_c_theory(omega, Case::I).map_or(Vec::new(), |mu_c| {
        FIG4_FACTORS
            .iter()
            .map(|f| (0.9, 0.7, (mu_c * f * 1e6).round() / 1e6, omega))
            .collect()
    })
}

fn mu_c_theory(omega: f64, case: Case) -> Option<f64> {
    let base = Mechanics::new(0.9, 0.7, 1.0, omega, Dim::Three).ok()?;
    marginal_mu(&base, case, &MarginalScan::default())
        .ok()?
        .first()
        .copied()
}

/// Every simulated parameter set, without duplicates, in a stable order.
fn points(p: &Plan) -> Vec<Mech> {
    let mut set: Vec<Mech> = Vec::new();
    let mut add = |m: Mech| {
        if !set.contains(&m) {
            set.push(m);
        }
    };
    for &mu in &FIG1_MU {
        for &a in &p.alphas {
            add((a, a, mu, 1.0));
        }
    }
    for &mu in &p.fig3_mu {
        add((0.9, 0.9, mu, 1.0));
    }
    for &omega in &p.fig3_omega {
        add((0.9, 0.9, 1.0, omega));
    }
    for &omega in &p.fig4_omega {
        fig4_points(omega).into_iter().for_each(&mut add);
    }
    set
}

/// The seed of the reproduction sweep (each point's seed is hashed from it and the point).
const SWEEP_SEED: u64 = 2014;

/// The points `engine` runs: DSMC every point of the plan, MD those of `Plan::md`.
fn engine_points(p: &Plan, engine: Engine) -> Vec<Mech> {
    match engine {
        Engine::Md => p.md.clone(),
        Engine::Dsmc => points(p),
    }
}

/// The sweep file of `engine`'s points, and the file reproduce writes it to.
fn sweep_text(p: &Plan, engine: Engine) -> String {
    let mut t = format!(
        "[sweep]\nseed = {SWEEP_SEED}\ncases = [\"I\", \"II\"]\nengines = [\"{}\"]\npoints = [\n",
        engine.name()
    );
    let point = |(a, a0, mu, om): Mech| {
        format!("  {{ \"gas.alpha\" = {a:?}, \"impurity.alpha0\" = {a0:?}, \"impurity.mu\" = {mu:?}, \"impurity.omega\" = {om:?}")
    };
    for m in engine_points(p, engine) {
        t += &point(m);
        t += " },\n";
    }
    if let (Engine::Md, Some(impurities)) = (engine, p.md_more_impurities) {
        let _ = writeln!(t, "{}, \"md.impurities\" = {impurities} }},", point(PAPER_POINT));
    }
    t += "]\n[base]\nengine = \"dsmc\"\ncase = \"I\"\ndim = 3\n[base.gas]\nalpha = 0.9\n[base.impurity]\nalpha0 = 0.9\nmu = 1.0\nomega = 1.0\n";
    t += "[base.geometry]\nh = 15.0\nt_ratio = 5.0\n[base.run]\n";
    t += match engine {
        Engine::Dsmc => p.base,
        Engine::Md => p.md_base,
    };
    t
}

/// A finished simulation point.
#[derive(Debug, Clone)]
struct Sim {
    mech: Mech,
    case: Case,
    engine: Engine,
    /// Impurities per replica.
    impurities: usize,
    chi: (f64, f64),
    /// Λ with its error bar: the blocking error combined with the paper's |Λ_bulk − Λ_whole|.
    lambda: (f64, f64),
    /// Λ's blocking (statistical) error alone.
    lambda_blocking: f64,
    /// Relative spread of q_y over the bulk and the spread its noise alone would give (NaN
    /// for a derived value such as μ_c).
    heat_flux: (f64, f64),
    /// Whether the run found q_y flat (summary.json's `heat_flux_flat`; None: not judged).
    flat: Option<bool>,
    /// The run's warnings (summary.json).
    warnings: Vec<String>,
    /// A run with a target error: collisions per particle sampled, and whether the target
    /// was reached before the cap.
    target: Option<(f64, bool)>,
}

/// A value and its error bar (NaN where the run has none).
fn with_error(value: Option<f64>, err: Option<f64>) -> (f64, f64) {
    (value.unwrap_or(f64::NAN), err.unwrap_or(f64::NAN))
}

const PAPER_COLORS: [RGBColor; 4] = [
    RGBColor(0, 0, 0),
    RGBColor(0, 0, 200),
    RGBColor(200, 0, 0),
    RGBColor(140, 80, 20),
];

fn mech_of(m: Mech) -> Mechanics {
    Mechanics::new(m.0, m.1, m.2, m.3, Dim::Three).expect("valid plan")
}

/// What a row of the report measures.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Quantity {
    Chi,
    Lambda,
    MuC,
}

impl Quantity {
    /// As the report's rows name it.
    fn name(self) -> &'static str {
        match self {
            Quantity::Chi => "chi",
            Quantity::Lambda => "Lambda",
            Quantity::MuC => "mu_c",
        }
    }
}

/// A row of the report: one simulated value against the theory.
struct Row {
    figure: &'static str,
    quantity: Quantity,
    what: String,
    case: Case,
    engine: Engine,
    value: f64,
    err: f64,
    theory: f64,
    heat_flux: (f64, f64),
    /// The simulated point: a value shown in two figures is one value.
    point: (Mech, Case, Engine),
}

impl Row {
    /// Agreement: the difference within twice the error bar (statistical plus the paper's).
    fn agrees(&self) -> bool {
        (self.value - self.theory).abs() <= 2.0 * self.err
    }

    /// χ/χ_theory − 1: for χ, whose statistical error is far below the theory's model error,
    /// the measure of that model error.
    fn relative(&self) -> Option<f64> {
        (self.quantity == Quantity::Chi).then(|| self.value / self.theory - 1.0)
    }
}

/// How the distinct values compare with the theory, by kind: Λ and μ_c within two error
/// bars; χ by its relative difference in each case (the theory's approximation).
fn agreement(values: &[&Row]) -> String {
    let within = |q: Quantity| {
        let of: Vec<_> = values.iter().filter(|r| r.quantity == q).collect();
        (of.iter().filter(|r| r.agrees()).count(), of.len())
    };
    let (lambda, lambdas) = within(Quantity::Lambda);
    let (mu_c, mu_cs) = within(Quantity::MuC);
    let mut text = format!("Λ within two error bars of the theory: {lambda} of {lambdas}");
    if mu_cs > 0 {
        text += &format!("; μ_c: {mu_c} of {mu_cs}");
    }
    for case in [Case::I, Case::II] {
        let worst = values
            .iter()
            .filter(|r| r.case == case)
            .filter_map(|r| r.relative().map(|d| (d, r)))
            .max_by(|a, b| a.0.abs().total_cmp(&b.0.abs()));
        if let Some((d, r)) = worst {
            text += &format!(
                "; Case {case} χ within {:.1}% of the theory (largest: {} {} {:+.1}%)",
                100.0 * d.abs(),
                r.engine.label(),
                r.what,
                100.0 * d
            );
        }
    }
    text
}

fn marker(s: &Sim, x: f64, y: (f64, f64), color: RGBColor) -> Marker {
    Marker {
        color,
        filled: s.case == Case::II,
        triangle: s.engine == Engine::Md,
        x,
        y: y.0,
        err: y.1,
    }
}

/// The theory of one series in one case, at `xs`.
fn theory_line(series: &str, color: RGBColor, case: Case, xs: &[f64], f: impl Fn(f64) -> Option<f64>) -> Line {
    Line {
        series: series.into(),
        label: format!("{series}, Case {case}"),
        color,
        dashed: case == Case::I,
        points: xs.iter().map(|&x| (x, f(x).unwrap_or(f64::NAN))).collect(),
    }
}

fn chi_of(m: Mech, case: Case) -> Option<f64> {
    chi(&mech_of(m), case).ok()
}

fn lambda_of(m: Mech, case: Case) -> Option<f64> {
    lambda(&mech_of(m), case).ok()
}

pub fn run(args: &ReproduceArgs) -> Result<()> {
    let level = if args.full {
        Level::Full
    } else if args.smoke {
        Level::Smoke
    } else {
        Level::Quick
    };
    let start = std::time::Instant::now();
    let p = match (level, args.smoke) {
        (Level::Full, true) => at_smoke_size(plan(level)),
        _ => plan(level),
    };
    // One sweep per engine, run as one: MD's points, the longest, first.
    let files = [(Engine::Md, "sweep_md.toml"), (Engine::Dsmc, "sweep.toml")]
        .map(|(engine, name)| (name, sweep_text(&p, engine)));
    let mut sweep_points = Vec::new();
    for (_, text) in &files {
        let file = SweepFile::from_toml(text).map_err(|e| anyhow::anyhow!("internal sweep: {e}"))?;
        sweep_points.extend(file.points().map_err(|e| anyhow::anyhow!("internal sweep: {e}"))?);
    }
    let out = &args.out;
    sweep::refuse_other_versions(&sweep_points, &out.join("sweep")).map_err(|e| crate::UsageError(e.0))?;
    crate::output::create_out(out)?;
    for (name, text) in &files {
        let earlier = std::fs::read_to_string(out.join(name)).ok();
        if earlier.is_some_and(|t| t != *text) {
            eprintln!(
                "warning: {} holds another reproduction (its {name} differs: another level or version); its \
                 finished points stay in {}, and the figures and report are redrawn from this one's points",
                out.display(),
                out.join("sweep").join("points").display()
            );
        }
        crate::output::write_atomically(&out.join(name), |w| w.write_all(text.as_bytes()))?;
    }
    eprintln!(
        "[granseg] reproduce ({level:?}): {} simulation points in {}",
        sweep_points.len(),
        out.join("sweep").display()
    );
    let progress = crate::points::Points::new(
        sweep_points.len(),
        args.jobs,
        false,
        "point",
        Stop::install(crate::interrupt::SWEEP_KEPT)?,
    );
    let report = sweep::execute(
        &sweep_points,
        &out.join("sweep"),
        SweepOptions {
            jobs: args.jobs,
            shard: None,
            skip_merge: false,
        },
        &progress,
    )
    .map_err(crate::sweep_cmd::execute_error);
    progress.finish();
    let report = report?;
    if report.stopped > 0 {
        return Err(crate::Interrupted(format!(
            "interrupted: {} of {} simulation points stopped or not started; the points in flight keep \
             their checkpoints, and the same command goes on from them",
            report.stopped,
            sweep_points.len()
        ))
        .into());
    }
    let sims: Vec<Sim> = sweep_points
        .iter()
        .zip(&report.summaries)
        .filter_map(|(pt, s)| {
            let s = s.as_ref()?;
            let m = &pt.params.mechanics;
            let case = pt
                .params
                .case
                .theory_case(m.alpha)
                .expect("the reproduction runs Cases I and II");
            let q = s.uniformity.heat_flux;
            Some(Sim {
                mech: (m.alpha, m.alpha0, m.mu, m.omega),
                case,
                engine: pt.params.engine,
                impurities: pt.params.engine.impurities(&pt.params),
                chi: with_error(s.chi, s.chi_err),
                lambda: {
                    let (l, e) = with_error(s.lambda, s.lambda_err);
                    (l, e.hypot(s.lambda_bulk_minus_whole.unwrap_or(0.0)))
                },
                lambda_blocking: s.lambda_err.unwrap_or(f64::NAN),
                heat_flux: with_error(q.spread, q.noise),
                flat: q.flat,
                warnings: s.warnings.clone(),
                target: s.target.as_ref().map(|t| (s.sampled, t.reached)),
            })
        })
        .collect();
    // The second MD run at the paper's point, with more impurities, is not a figure's point.
    let (fraction, sims): (Vec<Sim>, Vec<Sim>) = sims
        .into_iter()
        .partition(|s| s.engine == Engine::Md && p.md_more_impurities == Some(s.impurities as u64));
    let mut rows = Vec::new();
    let figures = [
        figure1(&sims, &mut rows),
        figure2(&sims, &mut rows),
        figure3(&sims, &mut rows),
        figure4(&sims, &p, &mut rows),
    ];
    let setting = setting(&p, &sweep_points);
    for ((fig, data), (_, stem)) in figures.iter().zip(FIGURES) {
        plot::write(fig, &out.join(stem))?;
        write_figure_csv(&out.join(format!("{stem}.csv")), level, &setting, fig, data)?;
    }
    let seconds = start.elapsed().as_secs_f64();
    // The points' own run times: a resumed reproduction took them in earlier invocations.
    let compute: f64 = report.summaries.iter().flatten().map(|s| s.wall_seconds).sum();
    let input = ReportInput {
        setting: &setting,
        sims: &sims,
        fraction: &fraction,
        failures: &report.failures,
        seconds: (compute, seconds),
    };
    write_report(out, level, &input, &rows)?;
    println!(
        "reproduce ({level:?}): {} of {} points; {}; {:.0} s; wrote {}/REPORT.md",
        sims.len() + fraction.len(),
        sweep_points.len(),
        agreement(&distinct(&rows)),
        seconds,
        out.display()
    );
    Ok(())
}

/// The simulated points of one figure, for its CSV: (series, case, engine, x, y, err, theory).
type Data = Vec<(String, Case, Engine, f64, f64, f64, f64)>;

/// The Λ axis of Figs. 2 and 3, with the meaning of the sign (VGK14's definition of Λ,
/// −Λ ∂y ln T = ∂y ln(n0/n): for Λ > 0, n0/n falls where T rises).
const LAMBDA_AXIS: &str = "Λ   (> 0: impurity to the cold wall; < 0: to the hot wall)";

/// Figs. 1 and 2: one quantity against α = α0 (ω = 1) for several mass ratios.
struct AlphaFigure {
    figure: &'static str,
    title: &'static str,
    y_label: &'static str,
    quantity: Quantity,
    mus: &'static [f64],
    first_color: usize,
    theory: fn(Mech, Case) -> Option<f64>,
    value: fn(&Sim) -> (f64, f64),
}

/// Add one simulated value to the figure's data and to the report.
#[allow(clippy::too_many_arguments)]
fn record(
    rows: &mut Vec<Row>,
    data: &mut Data,
    (figure, quantity): (&'static str, Quantity),
    what: String,
    series: String,
    s: &Sim,
    x: f64,
    value: (f64, f64),
    theory: f64,
) {
    data.push((series, s.case, s.engine, x, value.0, value.1, theory));
    rows.push(Row {
        figure,
        quantity,
        what,
        case: s.case,
        engine: s.engine,
        value: value.0,
        err: value.1,
        theory,
        heat_flux: s.heat_flux,
        point: (s.mech, s.case, s.engine),
    });
}

fn versus_alpha(sims: &[Sim], rows: &mut Vec<Row>, f: &AlphaFigure) -> (Figure, Data) {
    let xs = linspace(0.5, 1.0, 51);
    let mut lines = Vec::new();
    let mut markers = Vec::new();
    let mut data = Data::new();
    for (k, &mu) in f.mus.iter().enumerate() {
        let color = PAPER_COLORS[k + f.first_color];
        let series = format!("μ = {mu}");
        for case in Case::ALL {
            lines.push(theory_line(&series, color, case, &xs, |a| {
                (f.theory)((a, a, mu, 1.0), case)
            }));
        }
        for s in sims
            .iter()
            .filter(|s| s.mech.2 == mu && s.mech.3 == 1.0 && s.mech.0 == s.mech.1)
        {
            let theory = (f.theory)(s.mech, s.case).unwrap_or(f64::NAN);
            let value = (f.value)(s);
            markers.push(marker(s, s.mech.0, value, color));
            let what = format!("{} at alpha = alpha0 = {}, mu = {mu}", f.quantity.name(), s.mech.0);
            record(
                rows,
                &mut data,
                (f.figure, f.quantity),
                what,
                series.clone(),
                s,
                s.mech.0,
                value,
                theory,
            );
        }
    }
    let fig = Figure {
        title: f.title.into(),
        x_label: "α = α0".into(),
        y_label: f.y_label.into(),
        x_log: false,
        lines,
        markers,
        marker_legend: plot::paper_legend,
    };
    (fig, data)
}

fn figure1(sims: &[Sim], rows: &mut Vec<Row>) -> (Figure, Data) {
    versus_alpha(
        sims,
        rows,
        &AlphaFigure {
            figure: "Fig. 1",
            title: "Fig. 1: temperature ratio χ, ω = 1",
            y_label: "χ = T0/T",
            quantity: Quantity::Chi,
            mus: &FIG1_MU,
            first_color: 0,
            theory: chi_of,
            value: |s| s.chi,
        },
    )
}

fn figure2(sims: &[Sim], rows: &mut Vec<Row>) -> (Figure, Data) {
    versus_alpha(
        sims,
        rows,
        &AlphaFigure {
            figure: "Fig. 2",
            title: "Fig. 2: thermal diffusion factor Λ, ω = 1",
            y_label: LAMBDA_AXIS,
            quantity: Quantity::Lambda,
            mus: &FIG2_MU,
            first_color: 1,
            theory: lambda_of,
            value: |s| s.lambda,
        },
    )
}

fn figure3(sims: &[Sim], rows: &mut Vec<Row>) -> (Figure, Data) {
    let xs = logspace(0.125, 4.0, 61);
    let (blue, red) = (PAPER_COLORS[1], PAPER_COLORS[2]);
    let mut lines = Vec::new();
    let (against_mu, against_omega) = ("against μ (ω = 1)", "against ω (μ = 1)");
    for case in Case::ALL {
        lines.push(theory_line(against_mu, blue, case, &xs, |mu| {
            lambda_of((0.9, 0.9, mu, 1.0), case)
        }));
        lines.push(theory_line(against_omega, red, case, &xs, |om| {
            lambda_of((0.9, 0.9, 1.0, om), case)
        }));
    }
    let mut markers = Vec::new();
    let mut data = Data::new();
    for s in sims.iter().filter(|s| s.mech.0 == 0.9 && s.mech.1 == 0.9) {
        let theory = lambda_of(s.mech, s.case).unwrap_or(f64::NAN);
        // Drawn 4% left (against μ) or right (against ω) of its x, so that the points of the
        // two series at the same x (μ = 2 and ω = 2, ...) do not hide each other; the data keep
        // the true x.
        let (series, x, color, dodge) = if s.mech.3 == 1.0 {
            (against_mu, s.mech.2, blue, 1.0 / 1.04)
        } else if s.mech.2 == 1.0 {
            (against_omega, s.mech.3, red, 1.04)
        } else {
            continue;
        };
        markers.push(marker(s, x * dodge, s.lambda, color));
        let what = format!("Lambda at mu = {}, omega = {}", s.mech.2, s.mech.3);
        record(
            rows,
            &mut data,
            ("Fig. 3", Quantity::Lambda),
            what,
            series.to_string(),
            s,
            x,
            s.lambda,
            theory,
        );
    }
    let fig = Figure {
        title: "Fig. 3: Λ against μ (ω = 1, blue) and ω (μ = 1, red), α = α0 = 0.9".into(),
        x_label: "μ, ω".into(),
        y_label: LAMBDA_AXIS.into(),
        x_log: true,
        lines,
        markers,
        marker_legend: plot::paper_legend,
    };
    (fig, data)
}

/// μ where the simulated Λ(μ) crosses zero (linear interpolation between the bracketing
/// points), with the error from the two Λ error bars.
fn crossing(points: &[(f64, f64, f64)]) -> Option<(f64, f64)> {
    points.windows(2).find_map(|w| {
        let ((m1, l1, e1), (m2, l2, e2)) = (w[0], w[1]);
        if l1 * l2 > 0.0 || l1 == l2 {
            return None;
        }
        let slope = (l2 - l1) / (m2 - m1);
        Some((m1 - l1 / slope, e1.max(e2) / slope.abs()))
    })
}

fn figure4(sims: &[Sim], p: &Plan, rows: &mut Vec<Row>) -> (Figure, Data) {
    let omegas = linspace(0.5, 2.0, 31);
    let color = PAPER_COLORS[0];
    let lines = Case::ALL
        .iter()
        .map(|&case| theory_line("μ_c", color, case, &omegas, |om| mu_c_theory(om, case)))
        .collect();
    let mut markers = Vec::new();
    let mut data = Data::new();
    for &omega in &p.fig4_omega {
        for case in Case::ALL {
            for engine in &[Engine::Dsmc, Engine::Md] {
                let mut pts: Vec<(f64, f64, f64)> = sims
                    .iter()
                    .filter(|s| {
                        s.mech.0 == 0.9 && s.mech.1 == 0.7 && s.mech.3 == omega && s.case == case && s.engine == *engine
                    })
                    .map(|s| (s.mech.2, s.lambda.0, s.lambda.1))
                    .collect();
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                let Some((mu_c, err)) = crossing(&pts) else { continue };
                let theory = mu_c_theory(omega, case).unwrap_or(f64::NAN);
                let s = Sim {
                    mech: (0.9, 0.7, mu_c, omega),
                    case,
                    engine: *engine,
                    impurities: 0,
                    chi: (f64::NAN, f64::NAN),
                    lambda: (mu_c, err),
                    lambda_blocking: err,
                    heat_flux: (f64::NAN, f64::NAN),
                    flat: None,
                    warnings: Vec::new(),
                    target: None,
                };
                markers.push(marker(&s, omega, (mu_c, err), color));
                let what = format!("mu_c at omega = {omega}");
                record(
                    rows,
                    &mut data,
                    ("Fig. 4", Quantity::MuC),
                    what,
                    "μ_c".into(),
                    &s,
                    omega,
                    (mu_c, err),
                    theory,
                );
            }
        }
    }
    let fig = Figure {
        title: "Fig. 4: marginal segregation curve Λ = 0, α = 0.9, α0 = 0.7".into(),
        x_label: "ω".into(),
        y_label: "μ_c".into(),
        x_log: false,
        lines,
        markers,
        marker_legend: plot::paper_legend,
    };
    (fig, data)
}

/// The data behind one figure: every theory line point and every simulated point.
fn write_figure_csv(path: &Path, level: Level, setting: &Setting, fig: &Figure, data: &Data) -> Result<()> {
    crate::output::write_atomically(path, |w| {
        writeln!(
            w,
            "# {} (granseg {}, reproduce {level:?})",
            fig.title,
            env!("CARGO_PKG_VERSION")
        )?;
        writeln!(
            w,
            "# x = {}, y = {}; theory rows: the kinetic theory (case I dashed, case II solid in the figure)",
            fig.x_label, fig.y_label
        )?;
        writeln!(w, "# simulation rows: {}", setting.runs)?;
        writeln!(w, "# {}", setting.coverage)?;
        writeln!(
            w,
            "# err: the statistical (blocking) error, for Lambda combined in quadrature with |Lambda_bulk - Lambda_whole|, \
             for mu_c the larger of the two bracketing Lambda errors over the slope of Lambda(mu); theory: at the simulated point"
        )?;
        writeln!(w, "# {}", granseg_core::UNITS)?;
        let mut csv = csv::Writer::from_writer(w);
        csv.write_record(["kind", "series", "case", "engine", "x", "y", "err", "theory"])?;
        for line in &fig.lines {
            // The paper's convention: Case I dashed, Case II solid.
            let case = if line.dashed { Case::I } else { Case::II }.name();
            for &(x, y) in &line.points {
                csv.write_record([
                    "theory",
                    &line.series,
                    case,
                    "",
                    &number_text(x),
                    &number_text(y),
                    "",
                    "",
                ])?;
            }
        }
        for (series, case, engine, x, y, err, theory) in data {
            csv.write_record([
                "simulation",
                series,
                case.name(),
                engine.name(),
                &number_text(*x),
                &number_text(*y),
                &number_text(*err),
                &number_text(*theory),
            ])?;
        }
        csv.flush()
    })?;
    Ok(())
}

/// What a reproduction simulated, for the report and the figures' CSV headers.
struct Setting {
    /// The engines, run sizes and seed.
    runs: String,
    /// The parameters of each figure that were simulated, and what the level leaves out.
    coverage: String,
    /// MD's packing fraction, impurities and points (empty without MD).
    md: String,
}

/// How a point's runs sample: "sampling N" collisions per particle, or to a target error.
fn sampling(params: &granseg_core::Parameters) -> String {
    match params.target {
        None => format!("sampling {}", params.sample),
        Some(t) => {
            let mut targets = Vec::new();
            if let Some(e) = t.lambda_err {
                targets.push(format!("Λ's blocking error is at most {e}"));
            }
            if let Some(e) = t.chi_err {
                targets.push(format!("χ's is at most {e}"));
            }
            format!(
                "sampling in blocks of {} collisions per particle until {} (at least {} blocks, at most {})",
                t.block,
                targets.join(" and "),
                t.min_blocks,
                params.sample
            )
        }
    }
}

fn setting(p: &Plan, points: &[sweep::Point]) -> Setting {
    let of = |engine: Engine| {
        points
            .iter()
            .map(|pt| &pt.params)
            .find(|params| params.engine == engine)
    };
    let first = of(Engine::Dsmc).expect("DSMC runs every point");
    let md_text = of(Engine::Md).map_or(String::new(), |md| {
        let at =
            p.md.iter()
                .map(|(a, a0, mu, om)| format!("α = {a}, α0 = {a0}, μ = {mu}, ω = {om}"))
                .collect::<Vec<_>>()
                .join("; ");
        let impurities = md.engine.impurities(md);
        format!(
            "MD (packing fraction φ = {}, {} particles and {impurities} impurities: {:.0}% of the gas, real \
             particles that collide with it; warmup {} and {}, {} replica(s)) at {at}, both cases",
            md.md.phi,
            md.particles,
            100.0 * impurities as f64 / md.particles as f64,
            md.warmup,
            sampling(md),
            md.replicas
        )
    });
    let md = if md_text.is_empty() {
        String::new()
    } else {
        format!("; {md_text}")
    };
    let runs = format!(
        "{}, d = 3, T+/T- = {}, h = {} mean free paths, {} particles, warmup {} collisions per particle \
         and {}, {} replica(s) per point, at every point{md}; sweep seed {SWEEP_SEED} (each \
         point's seed in sweep/results.csv)",
        first.engine.label(),
        first.t_ratio,
        first.h,
        first.particles,
        first.warmup,
        sampling(first),
        first.replicas
    );
    let list = |v: &[f64]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(", ");
    // Fig. 3 shows every simulated α = α0 = 0.9, ω = 1 point, Fig. 1's mass ratios among them.
    let mut fig3_mu: Vec<f64> = FIG1_MU.iter().chain(&p.fig3_mu).copied().collect();
    fig3_mu.sort_by(f64::total_cmp);
    fig3_mu.dedup();
    let mut coverage = format!(
        "Simulated: α = α0 in {{{}}} (Figs. 1-2); μ in {{{}}} at ω = 1 and ω in {{{}}} at μ = 1 (Fig. 3); \
         ω in {{{}}} (Fig. 4)",
        list(&p.alphas),
        list(&fig3_mu),
        list(&p.fig3_omega),
        list(&p.fig4_omega)
    );
    if p.fig4_omega == [1.0] {
        coverage += ". At ω = 1 (the mimicry point) both cases' theories give the same μ_c, so \
                     Fig. 4's one point does not tell them apart";
    }
    if p.fig4_omega.len() == 1 {
        coverage += " (reproduce --full simulates more of each figure, with MD)";
    }
    Setting {
        runs,
        coverage,
        md: md_text,
    }
}

/// The rows of distinct values: a value shown in two figures (Λ at α = α0 = 0.9, ω = 1 in
/// Figs. 2 and 3) once.
fn distinct(rows: &[Row]) -> Vec<&Row> {
    let mut unique: Vec<&Row> = Vec::new();
    for r in rows {
        if !unique.iter().any(|u| u.point == r.point && u.quantity == r.quantity) {
            unique.push(r);
        }
    }
    unique
}

/// The report's opening paragraphs (the same in REPORT.md and REPORT.html).
fn report_intro(setting: &Setting, rows: &[Row], sims: &[Sim], seconds: (f64, f64)) -> Vec<String> {
    let unique = distinct(rows);
    let chis: Vec<_> = unique.iter().filter(|r| r.quantity == Quantity::Chi).collect();
    let chi = (chis.iter().filter(|r| r.agrees()).count(), chis.len());
    // Every simulated point, also those behind a derived value (Fig. 4's μ_c).
    let name = |s: &Sim| {
        let (a, a0, mu, omega) = s.mech;
        format!(
            "Case {} {} at α = {a}, α0 = {a0}, μ = {mu}, ω = {omega}",
            s.case,
            s.engine.name()
        )
    };
    let uneven: Vec<String> = sims.iter().filter(|s| s.flat == Some(false)).map(name).collect();
    let unknown = sims.iter().filter(|s| s.flat.is_none()).count();
    let mut intro = vec![
        format!(
            "granseg {}. {}. {}.",
            env!("CARGO_PKG_VERSION"),
            setting.runs,
            setting.coverage
        ),
        "Lines: the kinetic theory (dashed Case I, solid Case II). Points: squares DSMC, triangles MD; open \
         Case I, filled Case II. Error bars: statistical (blocking), for Λ combined with the paper's \
         |Λ_bulk − Λ_whole|, for μ_c the larger of the two bracketing Λ errors over the slope of Λ(μ)."
            .to_string(),
        format!(
            "{}. Two kinds of difference: Λ and μ_c, measured to a few hundredths, test the theory \
             within their statistical error bars; χ, measured to ~0.1%, is far finer than the theory's own \
             approximation (the Maxwellian of eq. 3.3 in Case I, linear Grad in Case II), so its \
             difference is that model error, given in % (the column \"χ/theory − 1\"); its \"agrees\" (within \
             two error bars, {} of {} χ values) is \"no\" wherever the model error is larger. A value shown in \
             two figures is counted once. The sign of Λ: Λ > 0, the impurity gathers at the cold wall; Λ < 0, \
             at the hot wall.",
            agreement(&unique),
            chi.0,
            chi.1
        ),
    ];
    let mut flux = format!(
        "q_y spread: the rms spread of the heat flux over the bulk bins relative to its mean, which the \
         theory assumes uniform, and in brackets the spread its noise alone would give; not flat (above 5% \
         and three times its noise) at {} of the {} points",
        uneven.len(),
        sims.len()
    );
    if !uneven.is_empty() {
        flux += &format!(" ({})", uneven.join("; "));
    }
    if unknown > 0 {
        flux += &format!("; not judged at {unknown}");
    }
    flux += ".";
    intro.push(flux);
    let capped: Vec<String> = sims
        .iter()
        .filter(|s| s.target.is_some_and(|(_, reached)| !reached))
        .map(|s| format!("{} (Λ error {:.3})", name(s), s.lambda_blocking))
        .collect();
    let targeted = sims.iter().filter(|s| s.target.is_some()).count();
    if targeted > 0 {
        let mut line = format!(
            "Target errors reached at {} of the {targeted} points that sampled to one",
            targeted - capped.len()
        );
        if !capped.is_empty() {
            line += &format!("; the others sampled to their cap: {}", capped.join("; "));
        }
        intro.push(line + ".");
    }
    for s in sims {
        for warning in &s.warnings {
            intro.push(format!("Warning, {}: {warning}.", name(s)));
        }
    }
    intro.push(format!(
        "Run time: the points' runs add up to {:.0} s (several run at once); the last invocation of \
         reproduce took {:.0} s.",
        seconds.0, seconds.1
    ));
    intro
}

/// The report's inputs beside the rows: what was simulated, every simulated point, the
/// failed points and the run times (the points' sum, this invocation).
struct ReportInput<'a> {
    setting: &'a Setting,
    sims: &'a [Sim],
    /// MD's runs with more impurities (`Plan::md_more_impurities`).
    fraction: &'a [Sim],
    failures: &'a [String],
    seconds: (f64, f64),
}

/// The columns of the report's MD-against-DSMC table.
const MD_HEADER: [&str; 8] = [
    "quantity",
    "case",
    "MD",
    "DSMC",
    "MD − DSMC",
    "combined error",
    "in units of it",
    "agrees",
];

/// The report's comparison of MD with DSMC at every point both simulated: a paragraph and
/// the table's rows (χ and Λ with their blocking errors, combined in quadrature; agreement
/// within two combined errors). `None` without MD points.
fn md_against_dsmc(sims: &[Sim], fraction: &[Sim], setting: &Setting) -> Option<(String, Vec<[String; 8]>)> {
    let pairs: Vec<(&Sim, &Sim)> = sims
        .iter()
        .filter(|s| s.engine == Engine::Md)
        .filter_map(|md| {
            let dsmc = sims
                .iter()
                .find(|d| d.engine == Engine::Dsmc && d.mech == md.mech && d.case == md.case)?;
            Some((md, dsmc))
        })
        .collect();
    if pairs.is_empty() {
        return None;
    }
    let mut rows = Vec::new();
    let mut departures = Vec::new();
    for (md, dsmc) in &pairs {
        let (a, a0, mu, omega) = md.mech;
        let values = [
            ("chi", md.chi, dsmc.chi),
            (
                "Lambda",
                (md.lambda.0, md.lambda_blocking),
                (dsmc.lambda.0, dsmc.lambda_blocking),
            ),
        ];
        for (name, m, d) in values {
            let what = format!("{name} at alpha = {a}, alpha0 = {a0}, mu = {mu}, omega = {omega}");
            let difference = m.0 - d.0;
            let combined = m.1.hypot(d.1);
            let agrees = difference.abs() <= 2.0 * combined;
            if !agrees {
                departures.push(format!(
                    "{what}, Case {}: {difference:+.4} ({:+.1} combined errors)",
                    md.case,
                    difference / combined
                ));
            }
            rows.push([
                what,
                md.case.to_string(),
                format!("{:.4} ± {:.4}", m.0, m.1),
                format!("{:.4} ± {:.4}", d.0, d.1),
                format!("{difference:+.4}"),
                format!("{combined:.4}"),
                format!("{:+.1}", difference / combined),
                if agrees { "yes" } else { "no" }.into(),
            ]);
        }
    }
    let agree = rows.len() - departures.len();
    // The chance that at least one of the values lies beyond two errors by chance alone.
    let chance = 1.0 - 0.9545f64.powi(rows.len() as i32);
    let verdict = if departures.is_empty() {
        "MD does not depart from DSMC at these points: the Boltzmann description (molecular chaos) holds \
         there within the errors"
            .to_string()
    } else {
        format!(
            "Beyond two combined errors: {} (with {} values compared, one or more lie beyond two errors by \
             chance alone in {:.0}% of reproductions)",
            departures.join("; "),
            rows.len(),
            100.0 * chance
        )
    };
    let paragraph = format!(
        "MD solves no kinetic equation: it tests the Boltzmann description itself, which DSMC assumes. \
         {agree} of {} values agree within two combined errors (MD's and DSMC's blocking errors in \
         quadrature). {verdict}. {}. {}",
        rows.len(),
        setting.md,
        feedback(sims, fraction)
    );
    Some((paragraph, rows))
}

/// What MD's impurities do to the gas: the runs with more impurities (`fraction`) against
/// those at the figures' fraction, at the same point and case.
fn feedback(sims: &[Sim], fraction: &[Sim]) -> String {
    let compared: Vec<String> = fraction
        .iter()
        .filter_map(|more| {
            let base = sims
                .iter()
                .find(|s| s.engine == Engine::Md && s.mech == more.mech && s.case == more.case)?;
            let difference = |m: (f64, f64), b: (f64, f64)| format!("{:+.4} ± {:.4}", m.0 - b.0, m.1.hypot(b.1));
            Some(format!(
                "Case {}: χ {}, Λ {} (q_y's spread over the bulk {:.3} against {:.3})",
                more.case,
                difference(more.chi, base.chi),
                difference(
                    (more.lambda.0, more.lambda_blocking),
                    (base.lambda.0, base.lambda_blocking)
                ),
                more.heat_flux.0,
                base.heat_flux.0
            ))
        })
        .collect();
    match (fraction.first(), sims.iter().find(|s| s.engine == Engine::Md)) {
        (Some(more), Some(base)) if !compared.is_empty() && more.impurities > base.impurities => {
            let (a, a0, mu, omega) = more.mech;
            format!(
                "Those impurities feed back on the gas, as tracers do not. Measured here at α = {a}, α0 = {a0}, \
                 μ = {mu}, ω = {omega} by a second MD run with {} impurities instead of {}, its values minus \
                 the figures' (with their combined blocking errors): {}. The impurities' effect on the figures' \
                 runs, taken as linear in their number, is {:.0}% of these differences.",
                more.impurities,
                base.impurities,
                compared.join("; "),
                100.0 * base.impurities as f64 / (more.impurities - base.impurities) as f64
            )
        }
        _ => "Those impurities feed back on the gas, as tracers do not; this reproduction does not measure by \
              how much (reproduce --full does, by a second run at the paper's point with 10% impurities; \
              docs/VALIDATION.md has the measurement at this point)."
            .to_string(),
    }
}

fn write_report(out: &Path, level: Level, input: &ReportInput, rows: &[Row]) -> Result<()> {
    let simulated: Vec<Sim> = input.sims.iter().chain(input.fraction).cloned().collect();
    let intro = report_intro(input.setting, rows, &simulated, input.seconds);
    let md_section = md_against_dsmc(input.sims, input.fraction, input.setting);
    let failures = input.failures;
    // Every figure, in order, with its image, even one without simulated values.
    let by_figure: Vec<(&str, &str, Vec<&Row>)> = FIGURES
        .iter()
        .map(|&(fig, stem)| (fig, stem, rows.iter().filter(|r| r.figure == fig).collect()))
        .collect();
    let cells = |r: &Row| {
        let spread = match r.heat_flux {
            (spread, noise) if spread.is_finite() && noise.is_finite() => format!("{spread:.3} ({noise:.3})"),
            (spread, _) if spread.is_finite() => format!("{spread:.3} (-)"),
            _ => "-".into(),
        };
        [
            r.what.clone(),
            r.case.to_string(),
            r.engine.name().to_string(),
            format!("{:.4}", r.value),
            format!("{:.4}", r.err),
            format!("{:.4}", r.theory),
            format!("{:+.4}", r.value - r.theory),
            r.relative().map_or("-".into(), |d| format!("{:+.1}%", 100.0 * d)),
            if r.agrees() { "yes" } else { "no" }.to_string(),
            spread,
        ]
    };
    const HEADER: [&str; 10] = [
        "quantity",
        "case",
        "engine",
        "simulation",
        "error",
        "theory",
        "difference",
        "χ/theory − 1",
        "agrees",
        "q_y spread",
    ];
    let mut md = String::new();
    let _ = writeln!(md, "# granseg reproduction of VGK14 Figs. 1-4 ({level:?})\n");
    for paragraph in &intro {
        let _ = writeln!(md, "{paragraph}\n");
    }
    for f in failures {
        let _ = writeln!(md, "- failed: {f}");
    }
    for (fig, stem, rs) in &by_figure {
        let _ = writeln!(md, "## {fig}\n\n![{fig}]({stem}.png)\n");
        let _ = writeln!(md, "| {} |", HEADER.join(" | "));
        let _ = writeln!(md, "|{}", "---|".repeat(HEADER.len()));
        for r in rs {
            let _ = writeln!(md, "| {} |", cells(r).join(" | "));
        }
        let _ = writeln!(md);
    }
    if let Some((paragraph, md_rows)) = &md_section {
        let _ = writeln!(md, "## MD against DSMC\n\n{paragraph}\n");
        let _ = writeln!(md, "| {} |", MD_HEADER.join(" | "));
        let _ = writeln!(md, "|{}", "---|".repeat(MD_HEADER.len()));
        for r in md_rows {
            let _ = writeln!(md, "| {} |", r.join(" | "));
        }
        let _ = writeln!(md);
    }
    crate::output::write_atomically(&out.join("REPORT.md"), |w| w.write_all(md.as_bytes()))?;
    let mut html =
        String::from("<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>granseg reproduction</title>");
    html.push_str("<style>body{font-family:sans-serif} td,th{padding:2px 8px;border-bottom:1px solid #ccc}</style></head><body>\n");
    let _ = writeln!(html, "<h1>granseg reproduction of VGK14 Figs. 1-4 ({level:?})</h1>");
    for paragraph in &intro {
        let _ = writeln!(html, "<p>{}</p>", escape(paragraph));
    }
    for f in failures {
        let _ = writeln!(html, "<p>failed: {}</p>", escape(f));
    }
    for (fig, stem, rs) in &by_figure {
        let bytes = std::fs::read(out.join(format!("{stem}.png"))).unwrap_or_default();
        let _ = writeln!(
            html,
            "<h2>{fig}</h2><img alt=\"{fig}\" src=\"data:image/png;base64,{}\">",
            base64::engine::general_purpose::STANDARD.encode(bytes)
        );
        let _ = writeln!(html, "<table><tr><th>{}</th></tr>", HEADER.join("</th><th>"));
        for r in rs {
            let row: Vec<String> = cells(r).iter().map(|c| escape(c)).collect();
            let _ = writeln!(html, "<tr><td>{}</td></tr>", row.join("</td><td>"));
        }
        html.push_str("</table>\n");
    }
    if let Some((paragraph, md_rows)) = &md_section {
        let _ = writeln!(html, "<h2>MD against DSMC</h2><p>{}</p>", escape(paragraph));
        let _ = writeln!(html, "<table><tr><th>{}</th></tr>", MD_HEADER.join("</th><th>"));
        for r in md_rows {
            let row: Vec<String> = r.iter().map(|c| escape(c)).collect();
            let _ = writeln!(html, "<tr><td>{}</td></tr>", row.join("</td><td>"));
        }
        html.push_str("</table>\n");
    }
    html.push_str("</body></html>\n");
    crate::output::write_atomically(&out.join("REPORT.html"), |w| w.write_all(html.as_bytes()))?;
    Ok(())
}

/// Text for HTML: the three characters that are markup.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}
