//! Rheology of Case II: steady uniform shear flow (USF, u_x = a y) in Grad's approximation,
//! linear in the anisotropies (FORMULAS.md sec. 2.3). In the uniform-heat-flux class the
//! reduced shear rate is enslaved to α and the rheology is that of USF (VGK14 sec. III.A),
//! so these are the Case II pressure tensors behind eq. (3.4).
//!
//! Gas tensors are reduced by nT (P*_ij = P_ij/(nT)); impurity tensors by n0 T, the *gas*
//! temperature (P0*_ij = P0_ij/(n0 T), so that tr P0* = dχ).

use crate::cooling::{zeta0_star, zeta_star};
use crate::Mechanics;

/// The gas in steady USF (Grad): ∫ m V_iV_j J[f,f] = −ζ p δ_ij − ν_η (P_ij − p δ_ij).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GasShear {
    /// ν_η* = √2 Γ_d (1+α)(2d+3−3α)/(d(d+2)), the Grad collision frequency of the
    /// traceless pressure tensor.
    pub nu_eta: f64,
    /// ζ* of eq. (3.5).
    pub zeta: f64,
    /// Reduced shear rate a* = (∂u_x/∂y)/ν = ν_η* √(dζ*/(2(ν_η* − ζ*))).
    pub a_star: f64,
    /// P*_xx = 1 + (d−1) ζ*/ν_η*.
    pub p_xx: f64,
    /// P*_yy = 1 − ζ*/ν_η* (= P*_zz for d = 3).
    pub p_yy: f64,
    /// P*_xy = −a* P*_yy/ν_η* = −√(dζ* P*_yy/(2ν_η*)). (FORMULAS.md sec. 2.3 prints
    /// −√(dζ* P*_yy/2), which drops the 1/ν_η* and violates the trace equation.)
    pub p_xy: f64,
    /// Reduced shear viscosity η* = −P*_xy/a* = (ν_η* − ζ*)/ν_η*².
    pub eta: f64,
}

impl GasShear {
    /// Solve the gas moment equations: yy: 0 = −ζ* − ν_η*(P*_yy − 1);
    /// xy: a* P*_yy = −ν_η* P*_xy; trace: 2a* P*_xy = −dζ*.
    pub fn new(m: &Mechanics) -> Self {
        let d = m.dim.d();
        let alpha = m.alpha;
        let nu_eta = std::f64::consts::SQRT_2 * m.dim.gamma_d() * (1.0 + alpha) * (2.0 * d + 3.0 - 3.0 * alpha)
            / (d * (d + 2.0));
        let zeta = zeta_star(m);
        let p_yy = 1.0 - zeta / nu_eta;
        let a_star = nu_eta * (d * zeta / (2.0 * (nu_eta - zeta))).sqrt();
        GasShear {
            nu_eta,
            zeta,
            a_star,
            p_xx: 1.0 + (d - 1.0) * zeta / nu_eta,
            p_yy,
            p_xy: -a_star * p_yy / nu_eta,
            eta: (nu_eta - zeta) / (nu_eta * nu_eta),
        }
    }
}

/// Grad coefficients of the impurity–gas collision moment (FORMULAS.md sec. 2.3):
/// ∫ m0 V_iV_j J0[f0,f] /(n0 T ν) = −χζ0* δ_ij + K* [c1 Π0_ij + c2 Π_ij],
/// with Π0 = P0*/χ − I and Π = P* − I.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GradCoefficients {
    pub k_star: f64,
    pub c1: f64,
    pub c2: f64,
}

impl GradCoefficients {
    /// K* = (2Γ_d/d) s_ω M0 (1+α0) ((1+θ)/θ)^{3/2};
    /// c1 = {3M(1+α0)(1+θ) − 2[(d+3) + (d+2)θ]}/((d+2)(1+θ)²);
    /// c2 = θ{3M(1+α0)(1+θ) − 2}/((d+2)(1+θ)²); θ = μ/χ.
    pub fn new(m: &Mechanics, chi: f64) -> Self {
        let d = m.dim.d();
        let theta = m.mu / chi;
        let big_m = m.mass_fraction_gas();
        let one_alpha0 = 1.0 + m.alpha0;
        let k_star = 2.0 * m.dim.gamma_d() / d
            * m.cross_section_factor()
            * m.mass_fraction_impurity()
            * one_alpha0
            * ((1.0 + theta) / theta).powf(1.5);
        let denom = (d + 2.0) * (1.0 + theta) * (1.0 + theta);
        let common = 3.0 * big_m * one_alpha0 * (1.0 + theta);
        GradCoefficients {
            k_star,
            c1: (common - 2.0 * ((d + 3.0) + (d + 2.0) * theta)) / denom,
            c2: theta * (common - 2.0) / denom,
        }
    }
}

/// ζ* F(χ): the closed equation for χ_II obtained by eliminating P0*_xy and P0*_yy from the
/// impurity's steady USF moment equations (FORMULAS.md sec. 2.3). Multiplied by ζ* so that
/// it stays regular as α → 1, where it reduces to a multiple of ζ0*(χ).
pub fn chi_ii_residual(m: &Mechanics, gas: &GasShear, chi: f64) -> f64 {
    let g = GradCoefficients::new(m, chi);
    let zeta0 = zeta0_star(m, chi);
    let (nu, zeta) = (gas.nu_eta, gas.zeta);
    // ζ* P0*_yy = −K*(ν_η* − ζ*)(c1ζ0* + c2ζ*)/ν_η*²  (trace and xy equations)
    let zeta_p0_yy = -g.k_star * (nu - zeta) * (g.c1 * zeta0 + g.c2 * zeta) / (nu * nu);
    -chi * zeta0 * zeta + g.k_star * (g.c1 * (zeta_p0_yy / chi - zeta) - g.c2 * zeta * zeta / nu)
}

/// The impurity's reduced pressure tensor in USF at a given χ (normally χ_II).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TracerShear {
    /// The temperature ratio at which the tensor was evaluated.
    pub chi: f64,
    /// ζ0*(χ) of eq. (3.6).
    pub zeta0: f64,
    /// P0*_xx = dχ − (d−1) P0*_yy.
    pub p0_xx: f64,
    /// P0*_yy (= P0*_zz for d = 3), from the yy equation.
    pub p0_yy: f64,
    /// P0*_xy, from the xy equation.
    pub p0_xy: f64,
}

impl TracerShear {
    /// The impurity tensor from the yy and xy moment equations (both regular at α = 1):
    /// yy: 0 = −χζ0* + K*[c1(P0*_yy/χ − 1) + c2(P*_yy − 1)];
    /// xy: a* P0*_yy = K*[c1 P0*_xy/χ + c2 P*_xy].
    /// At χ = χ_II the trace equation 2a* P0*_xy = −dχζ0* holds as well, and with it (3.4).
    pub fn new(m: &Mechanics, gas: &GasShear, chi: f64) -> Self {
        let d = m.dim.d();
        let g = GradCoefficients::new(m, chi);
        let zeta0 = zeta0_star(m, chi);
        let p0_yy = chi * (1.0 + (chi * zeta0 / g.k_star - g.c2 * (gas.p_yy - 1.0)) / g.c1);
        let p0_xy = chi * (gas.a_star * p0_yy / g.k_star - g.c2 * gas.p_xy) / g.c1;
        TracerShear {
            chi,
            zeta0,
            p0_xx: d * chi - (d - 1.0) * p0_yy,
            p0_yy,
            p0_xy,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Dim;

    #[test]
    fn standard_grad_values_in_nu0_units() {
        // d = 3, α = 0.5: η* = 32/45 and a* = 0.8119 in units of ν0 = ν · ν0/ν.
        let m = Mechanics::new(0.5, 0.5, 1.0, 1.0, Dim::Three).unwrap();
        let g = GasShear::new(&m);
        let nu0_over_nu =
            8.0 * std::f64::consts::PI / (5.0 * std::f64::consts::SQRT_2 * (std::f64::consts::PI.sqrt() / 2.0));
        let eta_nu0 = g.eta * nu0_over_nu;
        assert!((eta_nu0 - 32.0 / 45.0).abs() < 1e-12, "{eta_nu0}");
        let a_nu0 = g.a_star / nu0_over_nu;
        assert!((a_nu0 - 0.8119).abs() < 1e-4, "{a_nu0}");
    }

    #[test]
    fn viscous_heating_balances_cooling() {
        for dim in [Dim::Two, Dim::Three] {
            let m = Mechanics::new(0.7, 0.7, 1.0, 1.0, dim).unwrap();
            let g = GasShear::new(&m);
            let balance = 2.0 * g.a_star * g.p_xy + dim.d() * g.zeta;
            assert!(balance.abs() < 1e-14, "{balance}");
            assert!((g.p_xx + (dim.d() - 1.0) * g.p_yy - dim.d()).abs() < 1e-14);
        }
    }

    #[test]
    fn identical_tracer_reduces_to_gas() {
        // θ = 1, M = 1/2, α0 = α: K*(c1 + c2) = −ν_η*.
        for dim in [Dim::Two, Dim::Three] {
            for alpha in [0.4, 0.8, 1.0] {
                let m = Mechanics::new(alpha, alpha, 1.0, 1.0, dim).unwrap();
                let gas = GasShear::new(&m);
                let c = GradCoefficients::new(&m, 1.0);
                assert!((c.k_star * (c.c1 + c.c2) + gas.nu_eta).abs() < 1e-13);
            }
        }
    }
}
