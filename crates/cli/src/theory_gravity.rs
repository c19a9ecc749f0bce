//! `granseg theory gravity` and `granseg theory gravity-profile`: segregation under gravity
//! (docs/theory/GRAVITY.md), ∂y ln(n0/n) = −Λ ∂y ln T − Λ_p ∂y ln p with the hydrostatic
//! ∂y ln p = −m g/T.

use crate::table::{Cell, Table, UNITS};
use crate::theory_cmd::{points, PointArgs};
use crate::UsageError;
use anyhow::Result;
use clap::Args;
use granseg_core::{Config, Parameters};
use granseg_theory::gravity::{barodiffusion_at, impurity_fraction};
use granseg_theory::temperature_ratio::chi;
use granseg_theory::{lambda_at, LtuProfile};
use std::path::{Path, PathBuf};

/// The units of the gravity tables.
pub const GRAVITY_UNITS: &str = "sigma = m = 1 (gas); temperatures in units of T- (the cold wall, at y = -h/2); \
lengths in mean free paths lambda of the mean density; g in units of T-/(m lambda) (m g lambda/T- = lambda over \
the barometric height at T-), along -y";

#[derive(Debug, Args)]
pub struct GravityArgs {
    #[command(flatten)]
    pub point: PointArgs,
    /// Gravity g along -y (towards the cold wall at y = -h/2; negative: towards the hot
    /// wall), in units of T-/(m lambda), in [-100, 100]; 0 gives VGK14's profile.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub gravity: f64,
    /// Wall temperature ratio T+/T-, in (0, inf) but 1, for the uniform-heat-flux T(y) at
    /// which the gravity term is compared with the thermal one.
    #[arg(long, default_value_t = 5.0, allow_hyphen_values = true)]
    pub t_ratio: f64,
    /// Wall separation h in mean free paths, in (0, inf).
    #[arg(long, default_value_t = 15.0, allow_hyphen_values = true)]
    pub h: f64,
}

#[derive(Debug, Args)]
pub struct GravityProfileArgs {
    /// A profiles.csv written by `granseg run` (its header's input gives the mechanics and
    /// the case); the theory's n0/n from its n(y) and T(y), p = nT, beside the simulation's.
    pub profiles: PathBuf,
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    pub format: crate::table::Format,
}

/// Λ_p = 1 − μ/χ beside χ and Λ, and the gravity term over the thermal one at the cold
/// wall, the middle and the hot wall of the uniform-heat-flux profile.
pub fn gravity_table(a: &GravityArgs) -> Result<Table> {
    if !(a.gravity.is_finite() && a.gravity.abs() <= 100.0) {
        return Err(UsageError(format!(
            "--gravity = {} is outside the allowed range [-100, 100]",
            a.gravity
        ))
        .into());
    }
    let geometry = LtuProfile::new(a.t_ratio, a.h)?;
    let mut t = Table::new(
        "segregation under gravity: d ln(n0/n)/dy = -Lambda d ln T/dy - Lambda_p d ln p/dy, Lambda_p = (D0* + D*)/D0* \
         = 1 - mu/chi, d ln p/dy = -m g/T (docs/theory/GRAVITY.md); gravity_over_thermal: the pressure term over \
         the temperature term at y = -h/2, 0, h/2 of the uniform-heat-flux profile",
        crate::theory_cmd::columns(&[
            "chi",
            "lambda",
            "lambda_p",
            "gravity_over_thermal_cold",
            "gravity_over_thermal_middle",
            "gravity_over_thermal_hot",
        ]),
    );
    for (m, case) in points(&a.point)? {
        let chi = chi(&m, case).unwrap_or(f64::NAN);
        let (lambda, lambda_p) = (lambda_at(&m, chi), barodiffusion_at(&m, chi));
        let mut row = crate::theory_cmd::key_cells(&m, case);
        row.extend([chi.into(), lambda.into(), lambda_p.into()]);
        for y in [-0.5 * a.h, 0.0, 0.5 * a.h] {
            row.push(ratio(&geometry, lambda, lambda_p, a.gravity, y).into());
        }
        t.push(row);
    }
    Ok(t)
}

/// The gravity term Λ_p g/T over the thermal term −Λ ∂y ln T at `y` of `geometry`
/// (GRAVITY.md sec. 7): −Λ_p g/(Λ ∂y T), ∂y T = (2/3) K T^{−1/2}.
fn ratio(geometry: &LtuProfile, lambda: f64, lambda_p: f64, g: f64, y: f64) -> f64 {
    let slope = (geometry.t_ratio.powf(1.5) - 1.0) / geometry.h;
    let dt_dy = 2.0 / 3.0 * slope / geometry.temperature(y).sqrt();
    -lambda_p * g / (lambda * dt_dy)
}

/// A profiles.csv written by `granseg run` (or a sweep's point): its validated input and
/// its columns.
pub struct ProfilesFile {
    path: PathBuf,
    pub params: Parameters,
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl ProfilesFile {
    /// Read and check a profiles.csv; every failure is a usage error naming the file.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| UsageError(format!("{}: {e}", path.display())))?;
        let params = profile_parameters(path, &text)?;
        let mut lines = text.lines().filter(|l| !l.starts_with('#'));
        let header: Vec<String> = lines.next().unwrap_or("").split(',').map(str::to_string).collect();
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|v| v.parse().unwrap_or(f64::NAN)).collect())
            .collect();
        let bad_row = rows.iter().position(|r| r.len() != header.len());
        if let Some(i) = bad_row.or(rows.is_empty().then_some(0)) {
            return Err(UsageError(format!("{}: row {} does not match the header", path.display(), i + 1)).into());
        }
        Ok(ProfilesFile {
            path: path.to_path_buf(),
            params,
            header,
            rows,
        })
    }

    /// One column, by its header name.
    pub fn column(&self, name: &str) -> Result<Vec<f64>> {
        let i = self
            .header
            .iter()
            .position(|c| c == name)
            .ok_or_else(|| UsageError(format!("{}: no column {name:?}", self.path.display())))?;
        Ok(self.rows.iter().map(|r| r[i]).collect())
    }
}

/// The header's input of a profiles.csv (`# input:` then `#   ` lines), validated.
fn profile_parameters(path: &Path, text: &str) -> Result<Parameters> {
    let name = path.display();
    let input: String = text
        .lines()
        .skip_while(|l| *l != "# input:")
        .skip(1)
        .map_while(|l| l.strip_prefix("#   ").or((l == "#   ").then_some("")))
        .map(|l| format!("{l}\n"))
        .collect();
    if input.is_empty() {
        return Err(UsageError(format!(
            "{name}: no \"# input:\" lines; give a profiles.csv of granseg run"
        ))
        .into());
    }
    let config = Config::from_toml(&input).map_err(|e| UsageError(format!("{name}: its input: {e}")))?;
    Parameters::new(&config).map_err(|e| UsageError(format!("{name}: its input: {e}")).into())
}

/// n0/n over the bulk bins of a profile: the simulation's and the theory's with and without
/// the pressure term (GRAVITY.md eq. 6), each divided by its mean (Σ n n0/n = Σ n0 over the
/// bulk).
pub struct BulkFractions {
    /// The bulk bins.
    pub bins: Vec<usize>,
    /// The pressure in each bulk bin (up to a constant factor).
    pub pressure: Vec<f64>,
    pub simulation: Vec<f64>,
    pub theory: Vec<f64>,
    pub theory_no_gravity: Vec<f64>,
}

impl BulkFractions {
    /// From the gas density `n`, temperature `t`, pressure `p` (up to a constant factor),
    /// impurity density `n0` and the bulk flags (`in_bulk` = 1) of a profile; `None` with
    /// fewer than two bulk bins.
    pub fn new(
        n: &[f64],
        t: &[f64],
        p: &[f64],
        n0: &[f64],
        in_bulk: &[f64],
        lambda: f64,
        lambda_p: f64,
    ) -> Option<Self> {
        let bins: Vec<usize> = (0..n.len()).filter(|&i| in_bulk[i] == 1.0).collect();
        if bins.len() < 2 {
            return None;
        }
        let pick = |v: &[f64]| bins.iter().map(|&i| v[i]).collect::<Vec<f64>>();
        let (nb, tb, pressure) = (pick(n), pick(t), pick(p));
        let fraction: Vec<f64> = bins.iter().map(|&i| n0[i] / n[i]).collect();
        let global = nb.iter().zip(&fraction).map(|(n, f)| n * f).sum::<f64>() / nb.iter().sum::<f64>();
        Some(BulkFractions {
            theory: impurity_fraction(&nb, &tb, &pressure, lambda, lambda_p),
            theory_no_gravity: impurity_fraction(&nb, &tb, &vec![1.0; nb.len()], lambda, lambda_p),
            simulation: fraction.iter().map(|f| f / global).collect(),
            pressure,
            bins,
        })
    }
}

/// The simulation's n0/n against the theory's with and without the pressure term, bin by
/// bin, each normalised to its mean over the bulk bins (Σ n n0/n = Σ n0 there).
pub fn gravity_profile_table(a: &GravityProfileArgs) -> Result<Table> {
    let path = &a.profiles;
    let file = ProfilesFile::read(path)?;
    let m = file.params.mechanics;
    let case = file.params.case.theory_case(m.alpha).ok_or_else(|| {
        UsageError(format!(
            "{}: case \"none\" with inelastic gas has no theory of chi (give a Case I or II run)",
            path.display()
        ))
    })?;
    let (y, n, t, n0, bulk) = (
        file.column("y")?,
        file.column("n")?,
        file.column("T")?,
        file.column("n0")?,
        file.column(granseg_core::output::IN_BULK)?,
    );
    let chi = chi(&m, case)?;
    let (lambda, lambda_p) = (lambda_at(&m, chi), barodiffusion_at(&m, chi));
    let p: Vec<f64> = n.iter().zip(&t).map(|(n, t)| n * t).collect();
    let f = BulkFractions::new(&n, &t, &p, &n0, &bulk, lambda, lambda_p)
        .ok_or_else(|| UsageError(format!("{}: fewer than two bulk bins (in_bulk = 1)", path.display())))?;
    let mut table = Table::new(
        format!(
            "n0/n over the bulk of {} (case {case}, alpha = {}, alpha0 = {}, mu = {}, omega = {}; chi = {chi:.6}, \
             Lambda = {lambda:.6}, Lambda_p = {lambda_p:.6}), each divided by its mean: the simulation's, the theory's \
             C T^-Lambda p^-Lambda_p with p = nT, and without the pressure term C T^-Lambda (VGK14)",
            path.display(),
            m.alpha,
            m.alpha0,
            m.mu,
            m.omega
        ),
        vec!["y", "n", "T", "p", "n0_over_n", "theory", "theory_no_gravity"],
    );
    for (k, &i) in f.bins.iter().enumerate() {
        table.push(vec![
            y[i].into(),
            n[i].into(),
            t[i].into(),
            f.pressure[k].into(),
            Cell::from(f.simulation[k]),
            f.theory[k].into(),
            f.theory_no_gravity[k].into(),
        ]);
    }
    Ok(table)
}

/// The units line of the profile table.
pub fn profile_units() -> String {
    format!("{UNITS}; lengths in mean free paths, densities in units of the mean density, as in profiles.csv")
}
