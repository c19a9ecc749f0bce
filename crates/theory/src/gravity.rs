//! Segregation with gravity (docs/theory/GRAVITY.md). A uniform acceleration g along −y
//! acts on gas and impurity alike, so it drops out of the mass flux (VGK14 eq. massflux),
//! whose zero reads D0* ∂y ln n0 + D* ∂y ln n + DT* ∂y ln T = 0; but it makes the pressure
//! p = nT hydrostatic, ∂y p = −ρg, instead of uniform. The zero of the flux becomes
//!
//!   ∂y ln(n0/n) = −Λ ∂y ln T − Λ_p ∂y ln p,    Λ_p = (D0* + D*)/D0* = 1 − μ/χ,
//!
//! with Λ of VGK14 eq. (Lrel) unchanged and Λ_p the barodiffusion factor. With ∂y ln p =
//! −mg/T the pressure term is (m/T − m0/T0) g: each species' own barometric height.
//!
//! Reduced units: m = 1 for the gas; g in units of T_u/(m L_u) for whatever temperature unit
//! T_u and length unit L_u the profiles use (T− and the mean free path in `granseg theory`).

use crate::diffusion::{CollisionFrequencies, DiffusionCoefficients, Thermostat};
use crate::temperature_ratio::chi;
use crate::{Case, Mechanics, TheoryError};

/// The barodiffusion factor Λ_p = (D0* + D*)/D0* at temperature ratio χ (second Sonine,
/// VGK14 A1 and A3: D*/D0* = −μ/χ, so Λ_p = 1 − μ/χ, as in the first Sonine approximation).
/// It does not depend on the thermostat term, which enters D0* and D* through their common
/// determinant only.
pub fn barodiffusion_at(m: &Mechanics, chi: f64) -> f64 {
    let f = CollisionFrequencies::new(m, chi);
    let c = DiffusionCoefficients::second_sonine(m, chi, &f, Thermostat::Derived);
    (c.d0 + c.d) / c.d0
}

/// Λ_p for a case, at χ of that case (the ansatz of VGK14 sec. III.B, as for Λ).
pub fn barodiffusion(m: &Mechanics, case: Case) -> Result<f64, TheoryError> {
    Ok(barodiffusion_at(m, chi(m, case)?))
}

/// p(y)/p(y_0) of a gas at temperatures `t` at the increasing positions `y` under gravity
/// `g` along −y: ln p = −g ∫ dy/T, by the trapezoidal rule (exact for uniform T).
pub fn hydrostatic_pressure(y: &[f64], t: &[f64], g: f64) -> Vec<f64> {
    assert_eq!(y.len(), t.len(), "one temperature per position");
    let mut ln_p = 0.0;
    let mut p = Vec::with_capacity(y.len());
    for i in 0..y.len() {
        if i > 0 {
            ln_p -= g * 0.5 * (1.0 / t[i] + 1.0 / t[i - 1]) * (y[i] - y[i - 1]);
        }
        p.push(ln_p.exp());
    }
    p
}

/// (n0/n)(y) divided by its global value N0/N along a profile of equal-width bins with gas
/// densities `n`, temperatures `t` and pressures `p`: n0/n = C T^{−Λ} p^{−Λ_p}, the
/// integral of the segregation gradient with uniform Λ and Λ_p, with C fixed by
/// Σ n0 / Σ n = N0/N. With p uniform (no gravity) it is VGK14's n0/n = C T^{−Λ}.
pub fn impurity_fraction(n: &[f64], t: &[f64], p: &[f64], lambda: f64, lambda_p: f64) -> Vec<f64> {
    assert!(n.len() == t.len() && t.len() == p.len(), "one n, T and p per bin");
    let shape: Vec<f64> = t
        .iter()
        .zip(p)
        .map(|(&t, &p)| t.powf(-lambda) * p.powf(-lambda_p))
        .collect();
    let weighted: f64 = n.iter().zip(&shape).map(|(n, s)| n * s).sum();
    let total: f64 = n.iter().sum();
    shape.iter().map(|s| s * total / weighted).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The segregation gradient ∂y ln(n0/n) = −Λ ∂y ln T − Λ_p ∂y ln p, for the local
    /// logarithmic gradients of the temperature and the pressure.
    fn segregation_gradient(lambda: f64, lambda_p: f64, dln_t: f64, dln_p: f64) -> f64 {
        -lambda * dln_t - lambda_p * dln_p
    }

    /// The hydrostatic ∂y ln p = −m g/T of a gas of mass m = 1 at temperature `t` under the
    /// acceleration g along −y (the tracer limit: the gas alone carries the weight).
    fn hydrostatic_log_gradient(g: f64, t: f64) -> f64 {
        -g / t
    }
    use crate::{lambda_at, Dim};

    #[test]
    fn barodiffusion_is_one_minus_theta() {
        for (a, a0, mu, om, chi) in [
            (0.9, 0.9, 2.0, 1.0, 1.17),
            (0.6, 0.8, 0.3, 1.4, 0.7),
            (1.0, 1.0, 4.0, 1.0, 1.0),
        ] {
            for dim in [Dim::Two, Dim::Three] {
                let m = Mechanics::new(a, a0, mu, om, dim).unwrap();
                let lp = barodiffusion_at(&m, chi);
                assert!((lp - (1.0 - mu / chi)).abs() < 1e-13, "{lp}");
            }
        }
    }

    #[test]
    fn an_identical_tracer_does_not_segregate_with_or_without_gravity() {
        // α0 = α, μ = ω = 1: χ = 1 in both cases, Λ = Λ_p = 0 to rounding, whatever T(y), p(y).
        for alpha in [0.5, 0.9, 1.0] {
            let m = Mechanics::new(alpha, alpha, 1.0, 1.0, Dim::Three).unwrap();
            for case in Case::ALL {
                let c = chi(&m, case).unwrap();
                let (l, lp) = (lambda_at(&m, c), barodiffusion(&m, case).unwrap());
                assert!(
                    l.abs() < 1e-12 && lp.abs() < 1e-12,
                    "α = {alpha}, {case}: Λ = {l}, Λ_p = {lp}"
                );
                for g in [0.0, 0.3] {
                    assert!(segregation_gradient(l, lp, 0.2, hydrostatic_log_gradient(g, 1.7)).abs() < 1e-12);
                }
            }
        }
    }

    #[test]
    fn an_elastic_isothermal_gas_gives_the_barometric_ratio() {
        // T uniform: n0/n ∝ exp(−(m0 − m) g y/T) exactly, from p = exp(−g y/T) and Λ_p = 1 − μ.
        let (g, t) = (0.04, 1.3);
        let y: Vec<f64> = (0..31).map(|i| -7.5 + 0.5 * i as f64).collect();
        let temps = vec![t; y.len()];
        let p = hydrostatic_pressure(&y, &temps, g);
        for mu in [0.5, 2.0, 4.0] {
            let m = Mechanics::new(1.0, 1.0, mu, 1.0, Dim::Three).unwrap();
            let c = chi(&m, Case::I).unwrap();
            assert!((c - 1.0).abs() < 1e-12);
            let n: Vec<f64> = p.iter().map(|p| p / t).collect();
            let f = impurity_fraction(&n, &temps, &p, lambda_at(&m, c), barodiffusion_at(&m, c));
            for i in 1..y.len() {
                let expected = -(mu - 1.0) * g * (y[i] - y[0]) / t;
                assert!(((f[i] / f[0]).ln() - expected).abs() < 1e-12, "μ = {mu}, y = {}", y[i]);
            }
        }
    }

    #[test]
    fn without_gravity_the_profile_is_vgk14s() {
        // g = 0: p uniform, n0/n = C T^{−Λ} with today's Λ, to the last digit.
        let m = Mechanics::new(0.9, 0.9, 2.0, 1.0, Dim::Three).unwrap();
        let c = chi(&m, Case::I).unwrap();
        let lambda = lambda_at(&m, c);
        let lp = barodiffusion_at(&m, c);
        assert_eq!(
            segregation_gradient(lambda, lp, 0.37, hydrostatic_log_gradient(0.0, 2.0)),
            -lambda * 0.37
        );
        let y: Vec<f64> = (0..20).map(|i| i as f64).collect();
        let t: Vec<f64> = y.iter().map(|y| 1.0 + 0.2 * y).collect();
        let p = hydrostatic_pressure(&y, &t, 0.0);
        assert!(p.iter().all(|&p| p == 1.0));
        let n: Vec<f64> = t.iter().map(|t| 1.0 / t).collect();
        let with = impurity_fraction(&n, &t, &p, lambda, lp);
        let without = impurity_fraction(&n, &t, &vec![1.0; t.len()], lambda, 0.0);
        assert_eq!(with, without);
    }

    #[test]
    fn hydrostatic_pressure_follows_the_temperature() {
        // T = 1 + y: ln p = −g ln(1 + y), which the trapezoidal rule gives to O(Δy²).
        let g = 0.5;
        for (points, tolerance) in [(101, 2e-5), (1001, 2e-7)] {
            let y: Vec<f64> = (0..points).map(|i| 2.0 * i as f64 / (points - 1) as f64).collect();
            let t: Vec<f64> = y.iter().map(|y| 1.0 + y).collect();
            let p = hydrostatic_pressure(&y, &t, g);
            let exact = -g * 3.0f64.ln();
            assert!((p.last().unwrap().ln() - exact).abs() < tolerance, "{points}");
        }
    }
}
