//! `granseg theory profile`: the uniform-heat-flux profiles of VGK14 sec. III (T, n, n0/n,
//! the Case I noise or the Case II flow along y), written row by row whatever `--points`.

use crate::table::{write_json_document, Cell, Format};
use crate::theory_cmd::{check_rows, chi_or_warn, columns, key_cells, point_factors, points, PointArgs};
use anyhow::Result;
use clap::Args;
use granseg_theory::{lambda_at, Case, LtuProfile, Mechanics};
use std::io::Write;

#[derive(Debug, Args)]
pub struct ProfileArgs {
    #[command(flatten)]
    pub point: PointArgs,
    /// Wall temperature ratio T+/T-, in (0, inf) but 1 (the profiles need a gradient).
    #[arg(long, default_value_t = 5.0, allow_hyphen_values = true)]
    pub t_ratio: f64,
    /// Wall separation h in mean free paths of the mean density, in (0, inf).
    #[arg(long, default_value_t = 15.0, allow_hyphen_values = true)]
    pub h: f64,
    /// Number of equally spaced positions from y = -h/2 to h/2, in [2, 1000000]; the table
    /// holds one row per position and combination of the parameters, at most 1,000,000.
    #[arg(long, default_value_t = 31, value_parser = clap::value_parser!(u32).range(2..=1_000_000))]
    pub points: u32,
}

const PROFILE_UNITS: &str =
    "sigma = m = 1 (gas); y in mean free paths lambda of the mean density (d = 3: 1/(sqrt(2) pi n sigma^2), d = 2: \
1/(2 sqrt(2) n sigma)); T in units of T-; n in units of the mean density; n0/n in units of N0/N; xi^2 in units of \
(T-/m)^(3/2)/lambda; u_x in units of sqrt(T-/m) with the walls at -/+ (U+ - U-)/2; pressure p in units of \
n T-; wall_speed_difference U+ - U- in units of sqrt(T-/m)";

/// One profile: the positions and every field along them.
struct ProfileData {
    m: Mechanics,
    case: Case,
    chi: f64,
    lambda: f64,
    pressure: f64,
    wall_speed_difference: Option<f64>,
    y: Vec<f64>,
    temperature: Vec<f64>,
    density: Vec<f64>,
    impurity_fraction: Vec<f64>,
    forcing: Vec<f64>,
}

fn profile_data(p: &ProfileArgs) -> Result<Vec<ProfileData>> {
    let geometry = LtuProfile::new(p.t_ratio, p.h)?;
    // One row per position and point: bounded as every table, before anything is computed.
    let q = &p.point;
    let mut factors = vec![("positions (--points)", p.points as usize)];
    factors.extend(point_factors(q));
    check_rows(&factors)?;
    let y = granseg_core::grid::linspace(-0.5 * p.h, 0.5 * p.h, p.points as usize);
    let mut out = Vec::new();
    for (m, case) in points(&p.point)? {
        let chi = chi_or_warn(&m, case);
        let lambda = lambda_at(&m, chi);
        let forcing = match case {
            Case::I => y.iter().map(|&y| geometry.noise_intensity(&m, y)).collect(),
            Case::II => y.iter().map(|&y| geometry.flow_velocity(&m, y)).collect(),
        };
        out.push(ProfileData {
            m,
            case,
            chi,
            lambda,
            pressure: geometry.pressure(),
            wall_speed_difference: (case == Case::II).then(|| geometry.wall_speed_difference(&m)),
            temperature: y.iter().map(|&y| geometry.temperature(y)).collect(),
            density: y.iter().map(|&y| geometry.density(y)).collect(),
            impurity_fraction: y.iter().map(|&y| geometry.impurity_fraction(lambda, y)).collect(),
            forcing,
            y: y.clone(),
        });
    }
    Ok(out)
}

/// The profile table, written row by row from the profiles (whatever `--points`, no table of
/// cells is held: a row costs the six numbers of `ProfileData`).
pub fn profile(out: &mut dyn Write, p: &ProfileArgs, command: &str) -> Result<()> {
    let data = profile_data(p)?;
    let title = format!(
        "uniform-heat-flux profiles, T+/T- = {}, h = {} mean free paths (noise_or_flow: xi^2 for Case I, u_x for Case II)",
        p.t_ratio, p.h
    );
    if p.point.common.format == Format::Json {
        let objects: Vec<ProfileJson> = data.iter().map(ProfileJson::of).collect();
        let title = title.replace(
            "(noise_or_flow: xi^2 for Case I, u_x for Case II)",
            "(noise_intensity: xi^2 for Case I, flow_velocity: u_x for Case II)",
        );
        write_json_document(out, &title, command, PROFILE_UNITS, "rows", &objects)?;
        return Ok(());
    }
    let columns = columns(&[
        "chi",
        "lambda",
        "y",
        "temperature",
        "density",
        "impurity_fraction",
        "noise_or_flow",
        "pressure",
        "wall_speed_difference",
    ]);
    let rows = || {
        data.iter().flat_map(|d| {
            (0..d.y.len()).map(move |i| {
                let mut row = key_cells(&d.m, d.case);
                row.extend(
                    [
                        d.chi,
                        d.lambda,
                        d.y[i],
                        d.temperature[i],
                        d.density[i],
                        d.impurity_fraction[i],
                        d.forcing[i],
                        d.pressure,
                    ]
                    .map(Cell::from),
                );
                // Case II only (the walls of Case I are at rest): empty in CSV, "-" in the table.
                row.push(Cell::from(d.wall_speed_difference));
                row
            })
        })
    };
    let format = p.point.common.format;
    crate::table::write_rows(out, format, &title, &columns, rows, command, PROFILE_UNITS)?;
    Ok(())
}

/// One profile in the JSON output: the point, its numbers, and every field along y (the
/// Case I noise intensity, or the Case II flow velocity).
#[derive(serde::Serialize)]
struct ProfileJson<'a> {
    alpha: f64,
    alpha0: f64,
    mu: f64,
    omega: f64,
    dim: u32,
    case: &'static str,
    chi: Option<f64>,
    lambda: Option<f64>,
    pressure: f64,
    wall_speed_difference: Option<f64>,
    y: &'a [f64],
    temperature: &'a [f64],
    density: &'a [f64],
    impurity_fraction: &'a [f64],
    #[serde(skip_serializing_if = "Option::is_none")]
    noise_intensity: Option<&'a [f64]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    flow_velocity: Option<&'a [f64]>,
}

impl<'a> ProfileJson<'a> {
    fn of(d: &'a ProfileData) -> Self {
        let finite = |x: f64| x.is_finite().then_some(x);
        ProfileJson {
            alpha: d.m.alpha,
            alpha0: d.m.alpha0,
            mu: d.m.mu,
            omega: d.m.omega,
            dim: d.m.dim.get(),
            case: d.case.name(),
            chi: finite(d.chi),
            lambda: finite(d.lambda),
            pressure: d.pressure,
            wall_speed_difference: d.wall_speed_difference,
            y: &d.y,
            temperature: &d.temperature,
            density: &d.density,
            impurity_fraction: &d.impurity_fraction,
            noise_intensity: (d.case == Case::I).then_some(&d.forcing[..]),
            flow_velocity: (d.case == Case::II).then_some(&d.forcing[..]),
        }
    }
}
