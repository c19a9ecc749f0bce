//! The temperature ratio χ = T0/T of the impurity (VGK14 sec. III.B).

use crate::cooling::{chi_of_zero_zeta0, zeta0_star, zeta_star};
use crate::root::{bracket_geometric, brent, RootFailure};
use crate::shear::{chi_ii_residual, GasShear};
use crate::{number_text, Case, Mechanics, TheoryError};

/// χ for the given case: [`chi_case_i`] or [`chi_case_ii`].
pub fn chi(m: &Mechanics, case: Case) -> Result<f64, TheoryError> {
    match case {
        Case::I => chi_case_i(m),
        Case::II => chi_case_ii(m),
    }
}

fn context(m: &Mechanics) -> String {
    let [alpha, alpha0, mu, omega] = [m.alpha, m.alpha0, m.mu, m.omega].map(number_text);
    format!(
        "alpha = {alpha}, alpha0 = {alpha0}, mu = {mu}, omega = {omega}, d = {}",
        m.dim
    )
}

fn failure(equation: &'static str, m: &Mechanics, low: f64, high: f64, e: RootFailure) -> TheoryError {
    match e {
        RootFailure::NoBracket => TheoryError::NoBracket {
            equation,
            low,
            high,
            context: context(m),
        },
        RootFailure::NoConvergence => TheoryError::NoConvergence {
            equation,
            context: context(m),
        },
    }
}

/// Case I (white noise with equal ξ² for both species): the root of χ ζ0*(χ) = μ ζ* (VGK14
/// eq. 3.3). The root is unique: it lies above χ_0 = μq/(1−q), where ζ0* ≥ 0, and χζ0*(χ)
/// increases there; the bracket starts at χ_0 and doubles until it holds the root (or the
/// balance is no longer a finite number).
pub fn chi_case_i(m: &Mechanics) -> Result<f64, TheoryError> {
    const EQ: &str = "chi zeta0*(chi) = mu zeta* (eq. 3.3)";
    let target = m.mu * zeta_star(m);
    let balance = |chi: f64| chi * zeta0_star(m, chi) - target;
    let low = chi_of_zero_zeta0(m);
    if balance(low) >= 0.0 {
        // Elastic gas (ζ* = 0): the root is χ_0 itself.
        return Ok(low);
    }
    let mut high = 2.0 * low;
    while balance(high) < 0.0 {
        high *= 2.0;
        if !balance(high).is_finite() {
            return Err(failure(EQ, m, low, high, RootFailure::NoBracket));
        }
    }
    brent(low, high, balance).map_err(|e| failure(EQ, m, low, high, e))
}

/// Case II (boundary shear, Grad's method for uniform shear flow): the root of the closed
/// equation ζ*F(χ) = 0 of FORMULAS.md sec. 2.3, which combines the trace, xy and yy moment
/// equations of the impurity; eq. (3.4) then holds at the root. The bracket is searched
/// geometrically outward from χ_I (up to a factor 10^12 either way: χ_II/χ_I grows like μ at
/// large μ).
pub fn chi_case_ii(m: &Mechanics) -> Result<f64, TheoryError> {
    const EQ: &str = "the Case II Grad moment equations (FORMULAS.md 2.3)";
    const SPAN: f64 = 1e12;
    let gas = GasShear::new(m);
    // The search starts at χ_I: without it (extreme μ or ω) there is no Case II root either.
    const START: &str = "chi zeta0*(chi) = mu zeta* (eq. 3.3), where the Case II search starts,";
    let start = chi_case_i(m).map_err(|e| match e {
        TheoryError::NoBracket { low, high, context, .. } => TheoryError::NoBracket {
            equation: START,
            low,
            high,
            context,
        },
        TheoryError::NoConvergence { context, .. } => TheoryError::NoConvergence {
            equation: START,
            context,
        },
        other => other,
    })?;
    let residual = |chi: f64| chi_ii_residual(m, &gas, chi);
    let (low, high) = bracket_geometric(start, 1.25, SPAN, residual)
        .ok_or_else(|| failure(EQ, m, start / SPAN, start * SPAN, RootFailure::NoBracket))?;
    if low == high {
        return Ok(low);
    }
    brent(low, high, residual).map_err(|e| failure(EQ, m, low, high, e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Dim;

    #[test]
    fn case_i_balance_holds_at_root() {
        let m = Mechanics::new(0.7, 0.8, 3.0, 1.5, Dim::Three).unwrap();
        let chi = chi_case_i(&m).unwrap();
        let lhs = chi * zeta0_star(&m, chi);
        let rhs = m.mu * zeta_star(&m);
        assert!((lhs - rhs).abs() < 1e-14 * rhs);
    }

    #[test]
    fn heavy_impurity_is_hotter() {
        // Heavier impurities keep more of their energy (VGK14 Fig. 1).
        let light = chi_case_i(&Mechanics::new(0.8, 0.8, 0.25, 1.0, Dim::Three).unwrap()).unwrap();
        let heavy = chi_case_i(&Mechanics::new(0.8, 0.8, 4.0, 1.0, Dim::Three).unwrap()).unwrap();
        assert!(light < 1.0 && heavy > 1.0, "{light} {heavy}");
    }
}
