//! `granseg experiment`: the laboratory estimate of VGK14 sec. V, formula by formula, with
//! the paper's rounded estimates beside the exact values. SI units. With `--simulate`, the
//! set-up run by MD (`experiment_sim`).

use crate::table::{Cell, Format, Table};
use crate::UsageError;
use anyhow::Result;
use clap::Args;
use granseg_theory::mechanics_check::{check_positive, check_restitution};
use serde_json::json;
use std::f64::consts::PI;

#[derive(Debug, Args)]
pub struct ExperimentArgs {
    /// Built-in material: "steel" (sigma = 1 mm, m = 0.028304462 g, alpha = 0.95, VGK14 sec. V.A).
    #[arg(long, default_value = "steel")]
    pub material: String,
    /// Ball diameter sigma in metres, in (0, inf) (overrides the material's).
    #[arg(long, allow_hyphen_values = true)]
    pub sigma: Option<f64>,
    /// Ball mass in kilograms, in (0, inf) (overrides the material's).
    #[arg(long, allow_hyphen_values = true)]
    pub mass: Option<f64>,
    /// Coefficient of restitution, in (0, 1] (overrides the material's; the estimate reports
    /// it, --simulate gives it to the balls).
    #[arg(long, allow_hyphen_values = true)]
    pub alpha: Option<f64>,
    /// Packing fraction phi, in (0, 0.5) (sec. V asks for 1e-2 or less: a warning above).
    #[arg(long, default_value_t = 0.01, allow_hyphen_values = true)]
    pub phi: f64,
    /// B = lambda/h, the mean free path over the height, in (0, inf) (a warning above 0.1).
    #[arg(long, default_value_t = 0.1, allow_hyphen_values = true)]
    pub b: f64,
    /// Wall vibration amplitude A in metres, in (0, inf) (a warning above the ball size).
    #[arg(long, default_value_t = 1e-3, allow_hyphen_values = true)]
    pub amplitude: f64,
    /// Wall vibration frequency f in hertz, in (0, inf).
    #[arg(long, default_value_t = 80.0, allow_hyphen_values = true)]
    pub frequency: f64,
    /// Gravitational acceleration g in m/s^2, in (0, inf).
    #[arg(long, default_value_t = 9.81, allow_hyphen_values = true)]
    pub g: f64,
    /// Output format of the estimate (table, csv or json; --simulate writes its files in
    /// --out and prints a table).
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
    /// Simulate the set-up by event-driven MD (docs/EXPERIMENT.md): the balls under gravity
    /// between a hot plate vibrated from below and a cold lossy plate on top, a few
    /// impurities, at the paper's drive, at the other --gamma-over-g and without gravity,
    /// walls only and with the Case I white noise; profiles, Lambda and the theory with and
    /// without gravity into --out.
    #[arg(long)]
    pub simulate: bool,
    #[command(flatten)]
    pub sim: crate::experiment_sim::SimulateArgs,
}

/// A value checked by the theory's own check (the same range text everywhere), its error a
/// usage error naming the option.
fn checked(
    name: &'static str,
    v: f64,
    check: fn(&'static str, f64) -> Result<f64, granseg_theory::TheoryError>,
) -> Result<f64> {
    check(name, v).map_err(|e| UsageError(format!("--{e}")).into())
}

fn positive(name: &'static str, v: f64) -> Result<f64> {
    checked(name, v, check_positive)
}

/// Every number of the estimate.
pub struct Estimate {
    pub sigma: f64,
    pub mass: f64,
    pub alpha: f64,
    pub phi: f64,
    pub b: f64,
    lambda: f64,
    height: f64,
    volume: f64,
    particles: f64,
    pub lambda_exact: f64,
    pub height_exact: f64,
    pub particles_exact: f64,
    omega: f64,
    gamma: f64,
    speed: f64,
    steel_mass_from_density: f64,
}

pub fn estimate(a: &ExperimentArgs) -> Result<Estimate> {
    let (sigma0, mass0, alpha0) = match a.material.as_str() {
        "steel" => (1e-3, 2.8304462e-5, 0.95),
        other => {
            return Err(UsageError(format!(
                "--material = '{other}' is not a built-in material: steel (or give --sigma and --mass)"
            ))
            .into())
        }
    };
    let sigma = positive("sigma", a.sigma.unwrap_or(sigma0))?;
    let mass = positive("mass", a.mass.unwrap_or(mass0))?;
    let alpha = checked("alpha", a.alpha.unwrap_or(alpha0), check_restitution)?;
    let phi = positive("phi", a.phi)?;
    if phi >= 0.5 {
        return Err(UsageError(format!("--phi = {phi} is outside the allowed range (0, 0.5)")).into());
    }
    let b = positive("b", a.b)?;
    let amplitude = positive("amplitude", a.amplitude)?;
    let frequency = positive("frequency", a.frequency)?;
    let g = positive("g", a.g)?;
    // Paper: φ ≈ ½ n σ³ and λ ~ 1/(nσ²) give λ = σ/(2φ) (eqs. nulambda, lambdaAL).
    let lambda = sigma / (2.0 * phi);
    let height = lambda / b;
    let volume = height.powi(3) / 4.0;
    // φ = 2N(σ/h)³ (eq. Nlambda).
    let particles = phi * height.powi(3) / (2.0 * sigma.powi(3));
    // Exact: n = 6φ/(πσ³) and the mean free path of sec. IV, λ = 1/(√2 π n σ²).
    let n_exact = 6.0 * phi / (PI * sigma.powi(3));
    let lambda_exact = 1.0 / (std::f64::consts::SQRT_2 * PI * n_exact * sigma * sigma);
    let height_exact = lambda_exact / b;
    let particles_exact = n_exact * height_exact.powi(3) / 4.0;
    let omega = 2.0 * PI * frequency;
    let gamma = amplitude * omega * omega;
    Ok(Estimate {
        sigma,
        mass,
        alpha,
        phi,
        b,
        lambda,
        height,
        volume,
        particles,
        lambda_exact,
        height_exact,
        particles_exact,
        omega,
        gamma: gamma / g,
        speed: (gamma * height).sqrt(),
        steel_mass_from_density: 7850.0 * PI / 6.0 * sigma.powi(3),
    })
}

/// Where the set-up leaves the conditions of sec. V (the numbers are still computed): a dilute
/// gas (V.A: φ = 10⁻² or less), a bulk many mean free paths wide (V.A: B small, h ≫ λ; the paper
/// takes B = 0.1), an amplitude no larger than a ball (V.B) and a wall acceleration above
/// gravity (V.B: Γ = γg with γ > 1); and a box that holds a gas at all.
fn warnings(e: &Estimate, a: &ExperimentArgs) -> Vec<String> {
    let mut w = Vec::new();
    if e.phi > 0.01 {
        w.push(format!(
            "phi = {} is above the dilute gas of sec. V.A (phi = 1e-2 or less), which the Boltzmann theory describes",
            e.phi
        ));
    }
    if e.b > 0.1 {
        w.push(format!(
            "B = {} puts only {:.2} mean free paths between the walls: sec. V.A needs B small (h >> lambda, the paper takes B = 0.1) for a bulk beyond the boundary layers",
            e.b,
            1.0 / e.b
        ));
    }
    if e.height < e.sigma || e.particles < 1.0 {
        w.push(format!(
            "the box (h = {:.3e} m, {:.3e} balls of sigma = {} m) holds no gas",
            e.height, e.particles, e.sigma
        ));
    }
    if a.amplitude > e.sigma {
        w.push(format!(
            "the amplitude A = {} m is larger than a ball (sigma = {} m); sec. V.B suggests A no larger than the ball size",
            a.amplitude, e.sigma
        ));
    }
    if e.gamma <= 1.0 {
        w.push(format!(
            "Gamma/g = {:.4} is not above 1: sec. V.B needs the wall acceleration A omega^2 larger than gravity",
            e.gamma
        ));
    }
    w
}

/// The estimate as one CSV row, after `#` lines with the version, the command and the units.
fn write_csv(e: &Estimate) -> Result<()> {
    let mut t = Table::new(
        "laboratory estimate of VGK14 sec. V",
        vec![
            "sigma",
            "mass",
            "alpha",
            "phi",
            "b",
            "mean_free_path",
            "height",
            "volume",
            "particles",
            "exact_mean_free_path",
            "exact_height",
            "exact_particles",
            "angular_frequency",
            "gamma_over_g",
            "speed",
            "steel_mass_from_density",
        ],
    );
    t.push(
        [
            e.sigma,
            e.mass,
            e.alpha,
            e.phi,
            e.b,
            e.lambda,
            e.height,
            e.volume,
            e.particles,
            e.lambda_exact,
            e.height_exact,
            e.particles_exact,
            e.omega,
            e.gamma,
            e.speed,
            e.steel_mass_from_density,
        ]
        .into_iter()
        .map(Cell::from)
        .collect(),
    );
    t.write(
        &mut std::io::stdout().lock(),
        Format::Csv,
        &crate::command_line(),
        "SI units (m, kg, s; angular_frequency in rad/s, gamma_over_g and b dimensionless)",
    )?;
    Ok(())
}

pub fn run(a: &ExperimentArgs) -> Result<()> {
    let e = estimate(a)?;
    let warnings = warnings(&e, a);
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    if a.simulate {
        return crate::experiment_sim::run(&e, a.amplitude, a.frequency, a.g, &a.sim);
    }
    if a.format == Format::Json {
        let v = json!({
            "granseg_version": env!("CARGO_PKG_VERSION"),
            "command": crate::command_line(),
            "units": "SI (m, kg, s)",
            "sigma": e.sigma, "mass": e.mass, "alpha": e.alpha, "phi": e.phi, "b": e.b,
            "mean_free_path": e.lambda, "height": e.height,
            "box": [e.height / 2.0, e.height / 2.0, e.height], "volume": e.volume,
            "particles": e.particles,
            "exact_mean_free_path": e.lambda_exact, "exact_height": e.height_exact,
            "exact_particles": e.particles_exact,
            "angular_frequency": e.omega, "gamma_over_g": e.gamma, "speed": e.speed,
            "steel_mass_from_density": e.steel_mass_from_density,
            "warnings": warnings,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    if a.format == Format::Csv {
        return write_csv(&e);
    }
    println!("Laboratory estimate of VGK14 sec. V (SI units)");
    println!(
        "  material: sigma = {} m, m = {} kg, alpha = {}",
        e.sigma, e.mass, e.alpha
    );
    println!("  packing fraction phi = {}, B = lambda/h = {}", e.phi, e.b);
    println!();
    println!("Dimensions (paper's estimate: phi ~ n sigma^3 / 2, lambda ~ 1/(n sigma^2)):");
    println!(
        "  lambda = sigma/(2 phi)                    = {:.6} m   (eqs. nulambda, lambdaAL)",
        e.lambda
    );
    println!(
        "  h      = lambda/B                         = {:.6} m   (eq. Lbound: h >~ 5e-2/B m)",
        e.height
    );
    println!(
        "  box    = (h/2) x (h/2) x h, V = h^3/4     = {:.6} m^3 (the paper writes L^3/4)",
        e.volume
    );
    println!(
        "  N      = phi h^3/(2 sigma^3)              = {:.4e}   (eq. Nlambda: N >~ 6e2/B^3)",
        e.particles
    );
    println!();
    println!(
        "Dimensions with the exact definitions (n = 6 phi/(pi sigma^3), lambda = 1/(sqrt2 pi n sigma^2), sec. IV):"
    );
    println!("  lambda = sigma/(6 sqrt2 phi)              = {:.6} m", e.lambda_exact);
    println!("  h      = lambda/B                         = {:.6} m", e.height_exact);
    println!(
        "  N      = n h^3/4                          = {:.4e}",
        e.particles_exact
    );
    println!();
    println!(
        "Energy input (sec. V.B), wall amplitude A = {} m, frequency f = {} Hz:",
        a.amplitude, a.frequency
    );
    println!("  omega  = 2 pi f                           = {:.4} rad/s", e.omega);
    println!(
        "  Gamma/g = A omega^2 / g                   = {:.4}   (g = {} m/s^2; the paper states 23)",
        e.gamma, a.g
    );
    println!(
        "  v      ~ sqrt(A omega^2 h)                = {:.4} m/s (paper's h; the paper states ~10 m/s)",
        e.speed
    );
    println!();
    println!("Notes:");
    println!("  - the paper's lambda ~ 1/(n sigma^2) is an order-of-magnitude estimate; with the exact mean free");
    println!(
        "    path the same B needs a {:.1} times smaller h and {:.0} times fewer balls.",
        e.height / e.height_exact,
        e.particles / e.particles_exact
    );
    println!(
        "  - a steel ball (7850 kg/m^3) of this diameter weighs {:.3e} kg; m = {:.3e} kg would be a",
        e.steel_mass_from_density, e.mass
    );
    println!(
        "    {:.2} mm steel ball. The mass sets the time scale, not the dimensions.",
        1e3 * (6.0 * e.mass / (7850.0 * PI)).cbrt()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(clap::Parser)]
    struct Command {
        #[command(flatten)]
        args: ExperimentArgs,
    }

    fn paper() -> ExperimentArgs {
        <Command as clap::Parser>::parse_from(["experiment", "--format", "json"]).args
    }

    #[test]
    fn reproduces_the_papers_numbers() {
        let e = estimate(&paper()).unwrap();
        assert!((e.height - 0.5).abs() < 1e-12, "h = {}", e.height);
        assert!((e.particles - 6.25e5).abs() < 1.0, "N = {}", e.particles);
        assert!((e.speed - 11.24).abs() < 0.01, "v = {}", e.speed);
        // Γ/g = (2π·80)²·1e-3/9.81 = 25.76, not the paper's 23.
        assert!((e.gamma - 25.76).abs() < 0.01, "Γ/g = {}", e.gamma);
        assert!(warnings(&e, &paper()).is_empty(), "the paper's set-up meets sec. V");
    }

    #[test]
    fn warns_where_the_set_up_leaves_section_v() {
        let a = ExperimentArgs {
            phi: 0.4,
            b: 2.0,
            amplitude: 2e-3,
            frequency: 10.0,
            ..paper()
        };
        let w = warnings(&estimate(&a).unwrap(), &a);
        // Dense, no bulk, no gas (h = 0.625 mm < sigma, N = 0.049), A > sigma, Γ/g = 0.80.
        assert_eq!(w.len(), 5, "{w:#?}");
        for (warning, names) in w
            .iter()
            .zip(["phi = 0.4", "B = 2", "holds no gas", "A = 0.002", "Gamma/g = 0.8049"])
        {
            assert!(warning.contains(names), "{warning}");
        }
    }
}
