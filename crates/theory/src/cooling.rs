//! Cooling rates in the Maxwellian approximation (VGK14 eqs. 3.5 and 3.6), reduced by
//! ν = n σ^{d−1} √(2T/m).

use crate::Mechanics;

/// ζ* = √2 Γ_d (1 − α²)/d, the reduced cooling rate of the gas (VGK14 eq. 3.5).
pub fn zeta_star(m: &Mechanics) -> f64 {
    std::f64::consts::SQRT_2 * m.dim.gamma_d() * (1.0 - m.alpha * m.alpha) / m.dim.d()
}

/// ζ0*(χ), the reduced rate of change of the impurity temperature T0 by collisions with
/// the gas (VGK14 eq. 3.6):
///
/// ζ0* = (4Γ_d/d) ((1+ω)/2)^{d−1} (1/(1+μ)) √((μ+χ)/μ) (1+α0) [1 − (μ+χ)(1+α0)/(2χ(1+μ))].
pub fn zeta0_star(m: &Mechanics, chi: f64) -> f64 {
    let d = m.dim.d();
    let prefactor = 4.0 * m.dim.gamma_d() / d * m.cross_section_factor() / (1.0 + m.mu);
    let speed = ((m.mu + chi) / m.mu).sqrt();
    let bracket = 1.0 - (m.mu + chi) * (1.0 + m.alpha0) / (2.0 * chi * (1.0 + m.mu));
    prefactor * speed * (1.0 + m.alpha0) * bracket
}

/// The temperature ratio at which ζ0* vanishes, χ = μq/(1−q) with q = (1+α0)/(2(1+μ)): the
/// square bracket of eq. (3.6) is zero there and positive above it.
pub fn chi_of_zero_zeta0(m: &Mechanics) -> f64 {
    let q = (1.0 + m.alpha0) / (2.0 * (1.0 + m.mu));
    m.mu * q / (1.0 - q)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Dim;

    #[test]
    fn elastic_gas_does_not_cool() {
        let m = Mechanics::new(1.0, 1.0, 3.0, 1.0, Dim::Three).unwrap();
        assert_eq!(zeta_star(&m), 0.0);
        // An elastic impurity at the gas temperature exchanges no energy on average.
        assert!(zeta0_star(&m, 1.0).abs() < 1e-15);
        assert!((chi_of_zero_zeta0(&m) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn identical_tracer_cools_like_the_gas() {
        for dim in [Dim::Two, Dim::Three] {
            for alpha in [0.3, 0.7, 0.95] {
                let m = Mechanics::new(alpha, alpha, 1.0, 1.0, dim).unwrap();
                let (z, z0) = (zeta_star(&m), zeta0_star(&m, 1.0));
                assert!((z - z0).abs() < 1e-14 * z, "{z} vs {z0}");
            }
        }
    }
}
