//! `granseg reproduce`: the sweeps behind VGK14 Figs. 1-4, the figures (theory lines, DSMC
//! squares, MD triangles; open symbols Case I, solid Case II; dashed lines Case I, solid Case
//! II), the data behind them, and a report of simulation against theory point by point.

use crate::interrupt::{Stop, SWEEP_STOPPING};
use crate::plot::{self, Figure, Line, Marker};
use crate::UsageError;
use anyhow::Result;
use base64::Engine as _;
use clap::Args;
use granseg_sim::sweep::{self, SweepFile, SweepObserver, SweepOptions};
use granseg_theory::{chi, lambda, marginal_mu, number_text, Case, Dim, MarginalScan, Mechanics};
use plotters::style::RGBColor;
use serde_json::Value;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Output folder: figures (SVG, PNG), CSV data, REPORT.md, REPORT.html, the sweep.
    #[arg(long, default_value = "reproduce")]
    pub out: PathBuf,
    /// The paper's resolution with DSMC and MD (hours; resumable like any sweep).
    #[arg(long, conflicts_with = "quick")]
    pub full: bool,
    /// DSMC only, fewer points and shorter runs: minutes on 2 cores (the default).
    #[arg(long)]
    pub quick: bool,
    /// Minimal sizes, for tests.
    #[arg(long, hide = true, conflicts_with_all = ["quick", "full"])]
    pub smoke: bool,
    /// Points run at the same time (default: all cores).
    #[arg(long)]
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
    base: &'static str,
    engines: &'static [&'static str],
}

const FIG1_MU: [f64; 4] = [0.25, 0.5, 2.0, 4.0];
const FIG2_MU: [f64; 2] = [0.5, 2.0];
/// Fig. 4 brackets the theory's μ_c by these factors; Λ(μ) is interpolated to zero.
const FIG4_FACTORS: [f64; 3] = [0.6, 1.0, 1.6];

fn plan(level: Level) -> Plan {
    match level {
        Level::Smoke => Plan {
            alphas: vec![0.9],
            fig3_mu: vec![2.0],
            fig3_omega: vec![2.0],
            fig4_omega: vec![1.0],
            base: "particles = 2000\nwarmup = 3\nsample = 6\nreplicas = 1\n[base.output]\nbins = 20\n",
            engines: &["dsmc"],
        },
        Level::Quick => Plan {
            alphas: vec![0.6, 0.75, 0.9],
            fig3_mu: vec![0.5, 2.0, 4.0],
            fig3_omega: vec![0.5, 2.0],
            fig4_omega: vec![1.0],
            base: "particles = 20000\nwarmup = 200\nsample = 500\nreplicas = 1\n",
            engines: &["dsmc"],
        },
        Level::Full => Plan {
            alphas: vec![0.5, 0.6, 0.7, 0.8, 0.9, 0.95],
            fig3_mu: vec![0.25, 0.5, 2.0, 4.0, 8.0],
            fig3_omega: vec![0.5, 0.75, 1.5, 2.0, 3.0],
            fig4_omega: vec![0.5, 0.75, 1.0, 1.5, 2.0],
            base: "particles = 20000\nwarmup = 300\nsample = 1000\nreplicas = 2\n[base.md]\nimpurities = 2000\n",
            engines: &["dsmc", "md"],
        },
    }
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
        if let Some(mu_c) = mu_c_theory(omega, Case::I) {
            for f in FIG4_FACTORS {
                add((0.9, 0.7, (mu_c * f * 1e6).round() / 1e6, omega));
            }
        }
    }
    set
}

fn sweep_text(p: &Plan, points: &[Mech]) -> String {
    let mut t = String::from("[sweep]\nseed = 2014\ncases = [\"I\", \"II\"]\nengines = [");
    t += &p
        .engines
        .iter()
        .map(|e| format!("\"{e}\""))
        .collect::<Vec<_>>()
        .join(", ");
    t += "]\npoints = [\n";
    for (a, a0, mu, om) in points {
        let _ = writeln!(t, "  {{ \"gas.alpha\" = {a:?}, \"impurity.alpha0\" = {a0:?}, \"impurity.mu\" = {mu:?}, \"impurity.omega\" = {om:?} }},");
    }
    t += "]\n[base]\nengine = \"dsmc\"\ncase = \"I\"\ndim = 3\n[base.gas]\nalpha = 0.9\n[base.impurity]\nalpha0 = 0.9\nmu = 1.0\nomega = 1.0\n";
    t += "[base.geometry]\nh = 15.0\nt_ratio = 5.0\n[base.run]\n";
    t += p.base;
    t
}

/// A finished simulation point.
#[derive(Debug, Clone)]
struct Sim {
    mech: Mech,
    case: Case,
    engine: String,
    chi: (f64, f64),
    lambda: (f64, f64),
}

fn read(v: &Value, key: &str) -> (f64, f64) {
    (
        v[key].as_f64().unwrap_or(f64::NAN),
        v[&format!("{key}_err")].as_f64().unwrap_or(f64::NAN),
    )
}

/// Log lines per point; stops the sweep when a signal asks to.
struct Log {
    stop: Stop,
}

impl SweepObserver for Log {
    fn point_done(&self, done: usize, running: usize, total: usize, label: &str, seconds: f64) {
        eprintln!("[granseg] point {done}/{total} ({running} running, {seconds:.1} s): {label}");
    }

    fn cancelled(&self) -> bool {
        self.stop.requested(|| eprintln!("{SWEEP_STOPPING}"))
    }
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

/// A row of the report: one simulated value against the theory.
struct Row {
    figure: &'static str,
    what: String,
    case: Case,
    engine: String,
    value: f64,
    err: f64,
    theory: f64,
}

impl Row {
    /// Agreement: the difference within twice the error bar (statistical plus the paper's).
    fn agrees(&self) -> bool {
        (self.value - self.theory).abs() <= 2.0 * self.err
    }
}

fn marker(s: &Sim, x: f64, y: (f64, f64), color: RGBColor) -> Marker {
    Marker {
        color,
        filled: s.case == Case::II,
        triangle: s.engine == "md",
        x,
        y: y.0,
        err: y.1,
    }
}

fn theory_line(label: String, color: RGBColor, case: Case, xs: &[f64], f: impl Fn(f64) -> Option<f64>) -> Line {
    Line {
        label,
        color,
        dashed: case == Case::I,
        points: xs.iter().map(|&x| (x, f(x).unwrap_or(f64::NAN))).collect(),
    }
}

fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n).map(|i| a + (b - a) * i as f64 / (n - 1) as f64).collect()
}

fn logspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    linspace(a.ln(), b.ln(), n).into_iter().map(f64::exp).collect()
}

fn chi_of(m: Mech, case: Case) -> Option<f64> {
    chi(&mech_of(m), case).ok()
}

fn lambda_of(m: Mech, case: Case) -> Option<f64> {
    lambda(&mech_of(m), case).ok()
}

pub fn run(args: &ReproduceArgs) -> Result<()> {
    let level = if args.smoke {
        Level::Smoke
    } else if args.full {
        Level::Full
    } else {
        Level::Quick
    };
    if args.jobs == Some(0) {
        return Err(UsageError("--jobs = 0 is outside the allowed range [1, inf)".into()).into());
    }
    let start = std::time::Instant::now();
    let p = plan(level);
    let mechs = points(&p);
    let text = sweep_text(&p, &mechs);
    let file = SweepFile::from_toml(&text).map_err(|e| anyhow::anyhow!("internal sweep: {e}"))?;
    let sweep_points = file.points().map_err(|e| anyhow::anyhow!("internal sweep: {e}"))?;
    let out = &args.out;
    crate::output::create_out(out)?;
    crate::output::write_atomically(&out.join("sweep.toml"), |w| w.write_all(text.as_bytes()))?;
    eprintln!(
        "[granseg] reproduce ({level:?}): {} simulation points in {}",
        sweep_points.len(),
        out.join("sweep").display()
    );
    let report = sweep::execute(
        &sweep_points,
        &out.join("sweep"),
        SweepOptions {
            jobs: args.jobs,
            shard: None,
            skip_merge: false,
        },
        &Log { stop: Stop::install()? },
    )
    .map_err(|e| anyhow::anyhow!("{e}"))?;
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
            let case = if pt.params.case.name() == "I" {
                Case::I
            } else {
                Case::II
            };
            Some(Sim {
                mech: (m.alpha, m.alpha0, m.mu, m.omega),
                case,
                engine: pt.params.engine.name().to_string(),
                chi: read(s, "chi"),
                lambda: {
                    let (l, e) = read(s, "lambda");
                    let paper = s["lambda_bulk_minus_whole"].as_f64().unwrap_or(0.0);
                    (l, e.hypot(paper))
                },
            })
        })
        .collect();
    let mut rows = Vec::new();
    let figures = [
        figure1(&sims, &mut rows),
        figure2(&sims, &mut rows),
        figure3(&sims, &mut rows),
        figure4(&sims, &p, &mut rows),
    ];
    let stems = ["fig1_chi", "fig2_lambda_alpha", "fig3_lambda_mu_omega", "fig4_marginal"];
    for ((fig, data), stem) in figures.iter().zip(stems) {
        plot::write(fig, &out.join(stem))?;
        write_figure_csv(&out.join(format!("{stem}.csv")), fig, data)?;
    }
    let seconds = start.elapsed().as_secs_f64();
    write_report(out, level, &rows, &stems, &report.failures, seconds)?;
    println!(
        "reproduce ({level:?}): {} of {} points, {} of {} values agree with the theory within 2 error bars; {:.0} s; wrote {}/REPORT.md",
        sims.len(),
        sweep_points.len(),
        rows.iter().filter(|r| r.agrees()).count(),
        rows.len(),
        seconds,
        out.display()
    );
    Ok(())
}

/// The simulated points of one figure, for its CSV: (series, case, engine, x, y, err, theory).
type Data = Vec<(String, Case, String, f64, f64, f64, f64)>;

/// Figs. 1 and 2: one quantity against α = α0 (ω = 1) for several mass ratios.
struct AlphaFigure {
    figure: &'static str,
    title: &'static str,
    y_label: &'static str,
    quantity: &'static str,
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
    figure: &'static str,
    what: String,
    series: String,
    s: &Sim,
    x: f64,
    value: (f64, f64),
    theory: f64,
) {
    data.push((series, s.case, s.engine.clone(), x, value.0, value.1, theory));
    rows.push(Row {
        figure,
        what,
        case: s.case,
        engine: s.engine.clone(),
        value: value.0,
        err: value.1,
        theory,
    });
}

fn versus_alpha(sims: &[Sim], rows: &mut Vec<Row>, f: &AlphaFigure) -> (Figure, Data) {
    let xs = linspace(0.5, 1.0, 51);
    let mut lines = Vec::new();
    let mut markers = Vec::new();
    let mut data = Data::new();
    for (k, &mu) in f.mus.iter().enumerate() {
        let color = PAPER_COLORS[k + f.first_color];
        for case in Case::ALL {
            lines.push(theory_line(format!("μ = {mu}, case {case}"), color, case, &xs, |a| {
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
            let what = format!("{} at alpha = alpha0 = {}, mu = {mu}", f.quantity, s.mech.0);
            record(
                rows,
                &mut data,
                f.figure,
                what,
                format!("mu = {mu}"),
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
    };
    (fig, data)
}

fn figure1(sims: &[Sim], rows: &mut Vec<Row>) -> (Figure, Data) {
    versus_alpha(
        sims,
        rows,
        &AlphaFigure {
            figure: "Fig. 1",
            title: "Fig. 1: temperature ratio, omega = 1",
            y_label: "χ = T0/T",
            quantity: "chi",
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
            title: "Fig. 2: thermal diffusion factor, omega = 1",
            y_label: "Λ",
            quantity: "Lambda",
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
    for case in Case::ALL {
        lines.push(theory_line(
            format!("vs mu (omega = 1), case {case}"),
            blue,
            case,
            &xs,
            |mu| lambda_of((0.9, 0.9, mu, 1.0), case),
        ));
        lines.push(theory_line(
            format!("vs omega (mu = 1), case {case}"),
            red,
            case,
            &xs,
            |om| lambda_of((0.9, 0.9, 1.0, om), case),
        ));
    }
    let mut markers = Vec::new();
    let mut data = Data::new();
    for s in sims.iter().filter(|s| s.mech.0 == 0.9 && s.mech.1 == 0.9) {
        let theory = lambda_of(s.mech, s.case).unwrap_or(f64::NAN);
        let (series, x, color) = if s.mech.3 == 1.0 {
            ("vs mu", s.mech.2, blue)
        } else if s.mech.2 == 1.0 {
            ("vs omega", s.mech.3, red)
        } else {
            continue;
        };
        markers.push(marker(s, x, s.lambda, color));
        let what = format!("Lambda at mu = {}, omega = {}", s.mech.2, s.mech.3);
        record(
            rows,
            &mut data,
            "Fig. 3",
            what,
            series.to_string(),
            s,
            x,
            s.lambda,
            theory,
        );
    }
    let fig = Figure {
        title: "Fig. 3: Lambda vs mu (omega = 1, blue) and vs omega (mu = 1, red), alpha = alpha0 = 0.9".into(),
        x_label: "μ, ω".into(),
        y_label: "Λ".into(),
        x_log: true,
        lines,
        markers,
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
        .map(|&case| theory_line(format!("case {case}"), color, case, &omegas, |om| mu_c_theory(om, case)))
        .collect();
    let mut markers = Vec::new();
    let mut data = Data::new();
    for &omega in &p.fig4_omega {
        for case in Case::ALL {
            for engine in p.engines {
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
                    engine: engine.to_string(),
                    chi: (f64::NAN, f64::NAN),
                    lambda: (mu_c, err),
                };
                markers.push(marker(&s, omega, (mu_c, err), color));
                let what = format!("mu_c at omega = {omega}");
                record(
                    rows,
                    &mut data,
                    "Fig. 4",
                    what,
                    "mu_c".into(),
                    &s,
                    omega,
                    (mu_c, err),
                    theory,
                );
            }
        }
    }
    let fig = Figure {
        title: "Fig. 4: marginal curve Lambda = 0, alpha = 0.9, alpha0 = 0.7".into(),
        x_label: "ω".into(),
        y_label: "μ".into(),
        x_log: false,
        lines,
        markers,
    };
    (fig, data)
}

/// The data behind one figure: every theory line point and every simulated point.
fn write_figure_csv(path: &Path, fig: &Figure, data: &Data) -> Result<()> {
    crate::output::write_atomically(path, |w| {
        writeln!(w, "# {} (granseg {})", fig.title, env!("CARGO_PKG_VERSION"))?;
        writeln!(
            w,
            "# x = {}, y = {}; theory rows: the kinetic theory; simulation rows: err is the error bar",
            fig.x_label, fig.y_label
        )?;
        writeln!(w, "# {}", granseg_core::UNITS)?;
        let mut csv = csv::Writer::from_writer(w);
        csv.write_record(["kind", "series", "case", "engine", "x", "y", "err", "theory"])?;
        for line in &fig.lines {
            let case = if line.dashed { "I" } else { "II" };
            for &(x, y) in &line.points {
                csv.write_record([
                    "theory",
                    &line.label,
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
                engine,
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

fn write_report(
    out: &Path,
    level: Level,
    rows: &[Row],
    stems: &[&str],
    failures: &[String],
    seconds: f64,
) -> Result<()> {
    let mut md = String::new();
    let _ = writeln!(md, "# granseg reproduction of VGK14 Figs. 1-4 ({level:?})\n");
    let _ = writeln!(md, "granseg {}; {:.0} s. T+/T- = 5, h = 15 mean free paths, d = 3. Error bars: statistical (blocking) combined with the paper's |Lambda_bulk - Lambda_whole| for Lambda. A value agrees when it lies within two error bars of the theory.\n", env!("CARGO_PKG_VERSION"), seconds);
    let agree = rows.iter().filter(|r| r.agrees()).count();
    let _ = writeln!(
        md,
        "{agree} of {} simulated values agree with the theory.\n",
        rows.len()
    );
    for f in failures {
        let _ = writeln!(md, "- failed: {f}");
    }
    let mut by_figure: BTreeMap<&str, Vec<&Row>> = BTreeMap::new();
    for r in rows {
        by_figure.entry(r.figure).or_default().push(r);
    }
    for (i, (fig, rs)) in by_figure.iter().enumerate() {
        let _ = writeln!(md, "## {fig}\n\n![{fig}]({}.png)\n", stems.get(i).unwrap_or(&""));
        let _ = writeln!(
            md,
            "| quantity | case | engine | simulation | error | theory | difference | agrees |"
        );
        let _ = writeln!(md, "|---|---|---|---|---|---|---|---|");
        for r in rs {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {:.4} | {:.4} | {:.4} | {:+.4} | {} |",
                r.what,
                r.case,
                r.engine,
                r.value,
                r.err,
                r.theory,
                r.value - r.theory,
                if r.agrees() { "yes" } else { "no" }
            );
        }
        let _ = writeln!(md);
    }
    crate::output::write_atomically(&out.join("REPORT.md"), |w| w.write_all(md.as_bytes()))?;
    let mut html =
        String::from("<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>granseg reproduction</title>");
    html.push_str("<style>body{font-family:sans-serif} td,th{padding:2px 8px;border-bottom:1px solid #ccc}</style></head><body>\n");
    let _ = writeln!(html, "<h1>granseg reproduction of VGK14 Figs. 1-4 ({level:?})</h1>");
    let _ = writeln!(html, "<p>granseg {}; {seconds:.0} s. {agree} of {} simulated values agree with the theory within two error bars.</p>", env!("CARGO_PKG_VERSION"), rows.len());
    for (i, (fig, rs)) in by_figure.iter().enumerate() {
        let bytes = std::fs::read(out.join(format!("{}.png", stems.get(i).unwrap_or(&"")))).unwrap_or_default();
        let _ = writeln!(
            html,
            "<h2>{fig}</h2><img alt=\"{fig}\" src=\"data:image/png;base64,{}\">",
            base64::engine::general_purpose::STANDARD.encode(bytes)
        );
        html.push_str("<table><tr><th>quantity</th><th>case</th><th>engine</th><th>simulation</th><th>error</th><th>theory</th><th>difference</th><th>agrees</th></tr>\n");
        for r in rs {
            let _ = writeln!(
                html,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{:.4}</td><td>{:.4}</td><td>{:.4}</td><td>{:+.4}</td><td>{}</td></tr>",
                r.what, r.case, r.engine, r.value, r.err, r.theory, r.value - r.theory, if r.agrees() { "yes" } else { "no" }
            );
        }
        html.push_str("</table>\n");
    }
    html.push_str("</body></html>\n");
    crate::output::write_atomically(&out.join("REPORT.html"), |w| w.write_all(html.as_bytes()))?;
    Ok(())
}
