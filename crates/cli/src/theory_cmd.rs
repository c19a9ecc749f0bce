//! `granseg theory ...`: the kinetic theory of VGK14 on products of parameter values.

use crate::figures;
use crate::output::write_atomically;
use crate::table::{write_json_document, Cell, Format, Table, UNITS};
use crate::values;
use crate::UsageError;
use anyhow::Result;
use clap::{Args, Subcommand, ValueEnum};
use granseg_theory::diffusion::{coefficient_row, Thermostat, COEFFICIENT_NAMES};
use granseg_theory::temperature_ratio::chi as chi_of;
use granseg_theory::{
    cooling, lambda_at, marginal_mu, Case, Dim, GasShear, MarginalScan, Mechanics, TheoryError, TracerShear,
};
use std::io::Write;
use std::path::PathBuf;

#[derive(Debug, Subcommand)]
pub enum TheoryCommand {
    /// Temperature ratio chi = T0/T: eq. (3.3) for Case I, Grad's uniform-shear-flow
    /// equations for Case II (with the shear rate a* and the pressure tensors P*, P0*).
    Chi(PointArgs),
    /// Thermal diffusion factor Lambda = (DT* - D0* - D*)/D0* (VGK14 sec. III) at chi of each case. Lambda < 0: the
    /// impurity goes to the hot wall; Lambda > 0: to the cold wall.
    Lambda(PointArgs),
    /// Collision frequencies nu1*..nu7* (A4-A10), A, B, C, D (A11-A14), and the diffusion
    /// coefficients D0*, DT*, D* in the first (3.2) and second (A1-A3) Sonine approximations.
    Coefficients(CoefficientArgs),
    /// Marginal segregation curve Lambda = 0: every mass ratio mu_c at which Lambda changes
    /// sign, for each omega (VGK14 Fig. 4). The lowest is the primary root `mu_c`.
    Marginal(MarginalArgs),
    /// Uniform-heat-flux bulk profiles between the walls: T(y), n(y), n0/n, the Case I noise
    /// intensity xi^2(y) and the Case II flow u_x(y) with the wall-speed estimate U+ - U-.
    Profile(crate::theory_profile::ProfileArgs),
    /// The theory tables behind VGK14 Figs. 1-4 (d = 3); `--out DIR` writes them as CSV.
    Figures(FiguresArgs),
    /// Segregation under gravity g along -y (docs/theory/GRAVITY.md): the barodiffusion
    /// factor Lambda_p = 1 - mu/chi of d ln(n0/n)/dy = -Lambda d ln T/dy - Lambda_p d ln p/dy,
    /// and how large the gravity term is against the thermal one across the slab.
    Gravity(crate::theory_gravity::GravityArgs),
    /// The theory's n0/n(y) for the n(y) and T(y) of a simulation's profiles.csv, with the
    /// pressure term (p = nT, hydrostatic under gravity) and without it (VGK14), beside the
    /// simulation's n0/n.
    GravityProfile(crate::theory_gravity::GravityProfileArgs),
}

/// Which of the two steady states.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CaseArg {
    /// Case I: white-noise forcing, no shear.
    #[value(name = "I")]
    I,
    /// Case II: boundary shear, no volume forcing.
    #[value(name = "II")]
    II,
    /// Both cases, one row each.
    #[value(name = "both")]
    Both,
}

impl CaseArg {
    fn cases(self) -> Vec<Case> {
        match self {
            CaseArg::I => vec![Case::I],
            CaseArg::II => vec![Case::II],
            CaseArg::Both => Case::ALL.to_vec(),
        }
    }
}

/// The thermostat term s in the second-Sonine determinant (FORMULAS.md T2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ThermostatArg {
    /// s = mu zeta*/chi, derived for equal noise variance (default).
    Derived,
    /// s = zeta*, as printed in the paper's appendix.
    Printed,
    /// s = 0.
    None,
}

impl From<ThermostatArg> for Thermostat {
    fn from(t: ThermostatArg) -> Self {
        match t {
            ThermostatArg::Derived => Thermostat::Derived,
            ThermostatArg::Printed => Thermostat::Printed,
            ThermostatArg::None => Thermostat::None,
        }
    }
}

/// Options every theory table shares.
#[derive(Debug, Args)]
pub struct Common {
    /// Case I (white noise), II (shear) or both.
    #[arg(long, value_enum, default_value = "both", ignore_case = true)]
    pub case: CaseArg,
    /// Spatial dimension: 2 (disks) or 3 (spheres).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(2..=3))]
    pub dim: u32,
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
}

impl Common {
    fn dim(&self) -> Dim {
        Dim::new(self.dim).expect("clap checked the range")
    }
}

/// The mechanical parameters; each takes a value `0.9`, a list `0.5,1,2` or a range
/// `start:end:count`, and the table is their product.
#[derive(Debug, Args)]
pub struct PointArgs {
    /// Gas-gas coefficient of restitution alpha, in (0, 1]. Every parameter takes one value
    /// `0.9`, a list `0.5,1,2` or a range `start:end:count` (count equally spaced values,
    /// ends included; count = 1 gives start alone); the table holds every combination, at most
    /// 1,000,000 rows.
    #[arg(long, default_value = "0.9", value_parser = values::alpha, allow_hyphen_values = true)]
    pub alpha: values::Values,
    /// Impurity-gas coefficient of restitution alpha0, in (0, 1].
    #[arg(long, default_value = "0.9", value_parser = values::alpha0, allow_hyphen_values = true)]
    pub alpha0: values::Values,
    /// Mass ratio mu = m0/m, in (0, inf): the theory holds for any positive value (a
    /// simulation takes [1e-3, 1e3], what its particles and time step can resolve).
    #[arg(long, default_value = "2", value_parser = values::mu, allow_hyphen_values = true)]
    pub mu: values::Values,
    /// Diameter ratio omega = sigma0/sigma, in (0, inf) (a simulation takes [1e-2, 1e2]).
    #[arg(long, default_value = "1", value_parser = values::omega, allow_hyphen_values = true)]
    pub omega: values::Values,
    #[command(flatten)]
    pub common: Common,
}

#[derive(Debug, Args)]
pub struct CoefficientArgs {
    #[command(flatten)]
    pub point: PointArgs,
    /// Thermostat term s in the determinant of (A1)-(A3). Lambda does not depend on it.
    #[arg(long, value_enum, default_value = "derived")]
    pub thermostat: ThermostatArg,
}

#[derive(Debug, Args)]
pub struct MarginalArgs {
    /// Gas-gas coefficient of restitution alpha, in (0, 1]. Like alpha0 and omega it takes one
    /// value `0.9`, a list `0.5,1,2` or a range `start:end:count` (ends included); the curve
    /// is scanned for every combination.
    #[arg(long, default_value = "0.9", value_parser = values::alpha, allow_hyphen_values = true)]
    pub alpha: values::Values,
    /// Impurity-gas coefficient of restitution alpha0, in (0, 1].
    #[arg(long, default_value = "0.7", value_parser = values::alpha0, allow_hyphen_values = true)]
    pub alpha0: values::Values,
    /// Diameter ratio omega = sigma0/sigma, in (0, inf).
    #[arg(long, default_value = "0.5:2:7", value_parser = values::omega, allow_hyphen_values = true)]
    pub omega: values::Values,
    /// Lower end of the mass ratios scanned for sign changes of Lambda, in (0, inf).
    #[arg(long, default_value_t = 0.01, allow_hyphen_values = true)]
    pub mu_min: f64,
    /// Upper end of the scan, in (mu_min, inf).
    #[arg(long, default_value_t = 100.0, allow_hyphen_values = true)]
    pub mu_max: f64,
    /// Log-spaced scan points, in [2, 1000000] (neighbours are refined by Brent's method).
    #[arg(long, default_value_t = 400, allow_hyphen_values = true)]
    pub points: usize,
    #[command(flatten)]
    pub common: Common,
}

#[derive(Debug, Args)]
pub struct FiguresArgs {
    /// Write every table as a CSV file into this folder (created if missing).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Output format of what is printed.
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
}

/// Run one theory subcommand; `command` is the command line, echoed in CSV headers.
pub fn run(cmd: &TheoryCommand, command: &str) -> Result<()> {
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    match cmd {
        TheoryCommand::Chi(p) => write_one(&mut out, &chi_table(p)?, p.common.format, command),
        TheoryCommand::Lambda(p) => write_one(&mut out, &lambda_table(p)?, p.common.format, command),
        TheoryCommand::Coefficients(c) => {
            let table = coefficient_table(&c.point, c.thermostat.into())?;
            table.write(&mut out, c.point.common.format, command, &coefficient_units())?;
            Ok(())
        }
        TheoryCommand::Marginal(m) => write_one(&mut out, &marginal_table(m)?, m.common.format, command),
        TheoryCommand::Profile(p) => crate::theory_profile::profile(&mut out, p, command),
        TheoryCommand::Figures(f) => run_figures(&mut out, f, command),
        TheoryCommand::Gravity(g) => {
            let table = crate::theory_gravity::gravity_table(g)?;
            table.write(
                &mut out,
                g.point.common.format,
                command,
                crate::theory_gravity::GRAVITY_UNITS,
            )?;
            Ok(())
        }
        TheoryCommand::GravityProfile(g) => {
            let table = crate::theory_gravity::gravity_profile_table(g)?;
            table.write(&mut out, g.format, command, &crate::theory_gravity::profile_units())?;
            Ok(())
        }
    }
}

/// The units of the coefficient table: those of every table, and how the diffusion
/// coefficients are reduced.
fn coefficient_units() -> String {
    format!(
        "{UNITS}; D0* = m0^2 nu D0/(rho T), DT* = rho nu D^T/(n0 T), D* = m0 nu D/(n0 T), rho = m n \
         (VGK14 below eq. Lrel); A, B, C, D: the dimensionless functions of A7-A14"
    )
}

fn write_one(out: &mut dyn Write, table: &Table, format: Format, command: &str) -> Result<()> {
    table.write(out, format, command, UNITS)?;
    Ok(())
}

/// A table of one row per combination of these factors (an option and how many values it
/// gives) must fit `values::MOST_VALUES` rows; the error names the factors that multiply.
pub(crate) fn check_rows(factors: &[(&str, usize)]) -> Result<()> {
    let rows = factors
        .iter()
        .try_fold(1usize, |n, &(_, k)| n.checked_mul(k))
        .unwrap_or(usize::MAX);
    if rows > values::MOST_VALUES {
        let product: Vec<String> = factors
            .iter()
            .filter(|(_, k)| *k > 1)
            .map(|(name, k)| format!("{k} {name}"))
            .collect();
        return Err(UsageError(format!(
            "the table would hold {rows} rows ({}), above the {} a table may hold: lower one of them",
            product.join(" x "),
            values::MOST_VALUES
        ))
        .into());
    }
    Ok(())
}

/// The factors of a table of `p`'s points: one per option's values, and the cases.
pub(crate) fn point_factors(p: &PointArgs) -> [(&'static str, usize); 5] {
    [
        ("--alpha", p.alpha.len()),
        ("--alpha0", p.alpha0.len()),
        ("--mu", p.mu.len()),
        ("--omega", p.omega.len()),
        ("cases (--case)", p.common.case.cases().len()),
    ]
}

/// Every (mechanics, case) of the product of the parameter lists.
pub fn points(p: &PointArgs) -> Result<Vec<(Mechanics, Case)>> {
    let dim = p.common.dim();
    check_rows(&point_factors(p))?;
    let mut out = Vec::new();
    for &alpha in p.alpha.iter() {
        for &alpha0 in p.alpha0.iter() {
            for &mu in p.mu.iter() {
                for &omega in p.omega.iter() {
                    let m = Mechanics::new(alpha, alpha0, mu, omega, dim)?;
                    out.extend(p.common.case.cases().into_iter().map(|c| (m, c)));
                }
            }
        }
    }
    Ok(out)
}

/// The leading columns of every per-point row.
pub(crate) fn key_cells(m: &Mechanics, case: Case) -> Vec<Cell> {
    vec![
        m.alpha.into(),
        m.alpha0.into(),
        m.mu.into(),
        m.omega.into(),
        m.dim.get().into(),
        case.name().into(),
    ]
}

const KEY_COLUMNS: [&str; 6] = ["alpha", "alpha0", "mu", "omega", "dim", "case"];

pub(crate) fn columns(extra: &[&'static str]) -> Vec<&'static str> {
    KEY_COLUMNS.iter().chain(extra).copied().collect()
}

/// χ for one point, or NaN with a warning on stderr when no root exists.
pub(crate) fn chi_or_warn(m: &Mechanics, case: Case) -> f64 {
    chi_of(m, case).unwrap_or_else(|e: TheoryError| {
        eprintln!("warning: case {case}: {e}");
        f64::NAN
    })
}

pub fn lambda_table(p: &PointArgs) -> Result<Table> {
    Ok(lambda_rows(
        "thermal diffusion factor Lambda = (DT* - D0* - D*)/D0* (VGK14 sec. III, second Sonine)",
        points(p)?,
    ))
}

/// χ and Λ at each point: the rows of `theory lambda` and of Figs. 1-3.
pub fn lambda_rows(title: &str, points: Vec<(Mechanics, Case)>) -> Table {
    let mut t = Table::new(title, columns(&["chi", "lambda"]));
    for (m, case) in points {
        let chi = chi_or_warn(&m, case);
        let mut row = key_cells(&m, case);
        row.extend([chi.into(), lambda_at(&m, chi).into()]);
        t.push(row);
    }
    t
}

pub fn chi_table(p: &PointArgs) -> Result<Table> {
    let mut t = Table::new(
        "temperature ratio chi = T0/T (eq. 3.3 Case I; Grad USF Case II) and USF tensors (Case II)",
        columns(&[
            "chi", "zeta", "zeta0", "lambda", "a_star", "p_xx", "p_yy", "p_xy", "p0_xx", "p0_yy", "p0_xy",
        ]),
    );
    for (m, case) in points(p)? {
        let chi = chi_or_warn(&m, case);
        let mut row = key_cells(&m, case);
        row.extend([
            chi.into(),
            cooling::zeta_star(&m).into(),
            cooling::zeta0_star(&m, chi).into(),
            lambda_at(&m, chi).into(),
        ]);
        if case == Case::II && chi.is_finite() {
            let gas = GasShear::new(&m);
            let tracer = TracerShear::new(&m, &gas, chi);
            row.extend(
                [
                    gas.a_star,
                    gas.p_xx,
                    gas.p_yy,
                    gas.p_xy,
                    tracer.p0_xx,
                    tracer.p0_yy,
                    tracer.p0_xy,
                ]
                .map(Cell::from),
            );
        } else {
            row.extend(std::iter::repeat_n(Cell::Null, 7));
        }
        t.push(row);
    }
    Ok(t)
}

pub fn coefficient_table(p: &PointArgs, thermostat: Thermostat) -> Result<Table> {
    let mut t = Table::new(
        format!("collision frequencies (A4-A14) and diffusion coefficients (3.2, A1-A3), thermostat term {thermostat}"),
        columns(&[&["thermostat"][..], &COEFFICIENT_NAMES[..]].concat()),
    );
    for (m, case) in points(p)? {
        let chi = chi_or_warn(&m, case);
        let mut row = key_cells(&m, case);
        row.push(thermostat.name().into());
        row.extend(coefficient_row(&m, chi, thermostat).map(Cell::from));
        t.push(row);
    }
    Ok(t)
}

pub fn marginal_table(a: &MarginalArgs) -> Result<Table> {
    check_rows(&[
        ("--alpha", a.alpha.len()),
        ("--alpha0", a.alpha0.len()),
        ("--omega", a.omega.len()),
        ("cases (--case)", a.common.case.cases().len()),
    ])?;
    let scan = MarginalScan::new(a.mu_min, a.mu_max, a.points)?;
    let title = format!(
        "marginal curve Lambda = 0: mass ratios mu_c in [{}, {}] (mu_c = lowest root)",
        a.mu_min, a.mu_max
    );
    marginal_rows(
        &title,
        &a.alpha,
        &a.alpha0,
        &a.omega,
        &a.common.case.cases(),
        a.common.dim(),
        &scan,
    )
}

/// The roots of Λ(μ) = 0 for every (α, α0, ω, case): the rows of `theory marginal` and Fig. 4.
pub fn marginal_rows(
    title: &str,
    alphas: &[f64],
    alpha0s: &[f64],
    omegas: &[f64],
    cases: &[Case],
    dim: Dim,
    scan: &MarginalScan,
) -> Result<Table> {
    let mut t = Table::new(title, vec!["alpha", "alpha0", "omega", "dim", "case", "mu_c", "roots"]);
    let total = alphas.len() * alpha0s.len() * omegas.len() * cases.len();
    let mut progress = Progress::new(total, "curves");
    for &alpha in alphas {
        for &alpha0 in alpha0s {
            for &omega in omegas {
                let base = Mechanics::new(alpha, alpha0, 1.0, omega, dim)?;
                for &case in cases {
                    let roots = marginal_mu(&base, case, scan)?;
                    progress.one_more();
                    t.push(vec![
                        alpha.into(),
                        alpha0.into(),
                        omega.into(),
                        dim.get().into(),
                        case.name().into(),
                        roots.first().copied().into(),
                        Cell::List(roots),
                    ]);
                }
            }
        }
    }
    Ok(t)
}

/// Log lines on stderr for a long table: one every 5 seconds, none for a table done sooner.
struct Progress {
    done: usize,
    total: usize,
    what: &'static str,
    start: std::time::Instant,
    last: std::time::Instant,
}

impl Progress {
    fn new(total: usize, what: &'static str) -> Self {
        let now = std::time::Instant::now();
        Progress {
            done: 0,
            total,
            what,
            start: now,
            last: now,
        }
    }

    fn one_more(&mut self) {
        self.done += 1;
        if self.last.elapsed().as_secs_f64() >= 5.0 {
            self.last = std::time::Instant::now();
            let seconds = self.start.elapsed().as_secs_f64();
            let left = seconds / self.done as f64 * (self.total - self.done) as f64;
            eprintln!(
                "[granseg] {} of {} {}, {seconds:.0} s, about {left:.0} s to go",
                self.done, self.total, self.what
            );
        }
    }
}

fn run_figures(out: &mut dyn Write, f: &FiguresArgs, command: &str) -> Result<()> {
    let tables = figures::tables()?;
    if let Some(dir) = &f.out {
        crate::output::create_out(dir)?;
        for (stem, table) in &tables {
            let path = dir.join(format!("{stem}.csv"));
            write_atomically(&path, |w| table.write(w, Format::Csv, command, UNITS))?;
            eprintln!("wrote {} ({} rows)", path.display(), table.rows.len());
        }
    }
    match f.format {
        Format::Json => {
            let object: serde_json::Map<String, serde_json::Value> = tables
                .iter()
                .map(|(stem, t)| (stem.to_string(), serde_json::Value::from(t.json_rows())))
                .collect();
            let title = "the theory lines of Figs. 1-4: one array of rows per table (the CSV files of --out)";
            write_json_document(out, title, command, UNITS, "tables", &object)?;
        }
        format => {
            for (i, (_, table)) in tables.iter().enumerate() {
                if i > 0 {
                    writeln!(out)?;
                }
                table.write(out, format, command, UNITS)?;
            }
        }
    }
    Ok(())
}
