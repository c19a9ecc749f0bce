//! Uniform-heat-flux ("LTu") bulk profiles between walls at y = ±h/2 (FORMULAS.md sec. 5;
//! VGK14 eqs. qbal and profiles). Reduced units: σ = m = 1, temperatures in units of T−,
//! lengths in units of the mean free path λ̄ of the mean density n̄, densities in units of n̄,
//! velocities in units of √(T−/m). Wall temperature jumps and Knudsen layers are ignored.

use crate::mechanics::check_positive;
use crate::shear::GasShear;
use crate::{Mechanics, TheoryError};

/// The profile of one run geometry: T+/T− and h/λ̄, with Λ of the impurity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LtuProfile {
    /// T+/T− (> 1 for the paper's set-up; any positive value ≠ 1 is accepted).
    pub t_ratio: f64,
    /// Wall separation in mean free paths, h/λ̄.
    pub h: f64,
}

impl LtuProfile {
    /// Validated geometry: T+/T− positive, finite and ≠ 1; h/λ̄ positive and finite.
    pub fn new(t_ratio: f64, h: f64) -> Result<Self, TheoryError> {
        check_positive("t_ratio", t_ratio)?;
        if t_ratio == 1.0 {
            return Err(TheoryError::OutOfRange {
                name: "t_ratio",
                value: t_ratio,
                range: "(0, inf) except 1 (a temperature gradient is needed)",
            });
        }
        check_positive("h", h)?;
        Ok(LtuProfile { t_ratio, h })
    }

    /// K = (T+^{3/2} − T−^{3/2})/h: T^{3/2} is linear in y with this slope.
    fn slope(&self) -> f64 {
        (self.t_ratio.powf(1.5) - 1.0) / self.h
    }

    /// T(y)/T−: T^{3/2} = (T+^{3/2} + T−^{3/2})/2 + (T+^{3/2} − T−^{3/2}) y/h, −h/2 ≤ y ≤ h/2
    /// (the "T ∝ y^{2/3}" of VGK14 eq. profiles, origin at y0 outside the slab).
    pub fn temperature(&self, y: f64) -> f64 {
        (0.5 * (self.t_ratio.powf(1.5) + 1.0) + self.slope() * y).powf(2.0 / 3.0)
    }

    /// p/(n̄ T−) = (T+^{3/2} − T−^{3/2})/(3(T+^{1/2} − T−^{1/2})): the uniform pressure
    /// (P_yy = const) that makes the mean density n̄.
    pub fn pressure(&self) -> f64 {
        (self.t_ratio.powf(1.5) - 1.0) / (3.0 * (self.t_ratio.sqrt() - 1.0))
    }

    /// n(y)/n̄ = p/T(y).
    pub fn density(&self, y: f64) -> f64 {
        self.pressure() / self.temperature(y)
    }

    /// (n0/n)(y) divided by its global value N0/N: n0/n = C T^{−Λ} (VGK14 eq. Lambda with
    /// Λ uniform), with C fixed by ∫n0 dy / ∫n dy = N0/N.
    pub fn impurity_fraction(&self, lambda: f64, y: f64) -> f64 {
        let (tp, tm) = (self.t_ratio, 1.0);
        let k = 0.5 - lambda;
        // ∫ n T^{−Λ} dy ∝ ∫ T^{−1/2−Λ} dT and ∫ n dy ∝ ∫ T^{−1/2} dT = 2(√T+ − √T−).
        let weighted = if k.abs() < 1e-12 {
            (tp / tm).ln()
        } else {
            (tp.powf(k) - tm.powf(k)) / k
        };
        let c = 2.0 * (tp.sqrt() - tm.sqrt()) / weighted;
        c * self.temperature(y).powf(-lambda)
    }

    /// Case I noise intensity ξ²(y) in units of (T−/m)^{3/2}/λ̄, from m ξ² = ζ T locally:
    /// ξ² = ζ* p σ^{d−1} √(2/m) T^{1/2}/m (FORMULAS.md sec. 5).
    pub fn noise_intensity(&self, m: &Mechanics, y: f64) -> f64 {
        crate::cooling::zeta_star(m)
            * self.pressure()
            * (2.0 * self.temperature(y)).sqrt()
            * m.dim.mean_free_path_factor()
    }

    /// Case II wall-speed difference U+ − U− in units of √(T−/m), bulk estimate without
    /// velocity slip (FORMULAS.md sec. 5, derived there):
    /// U+ − U− = a*(α) n̄ σ^{d−1} h √(2/m) (√T+ + √T−)/2.
    pub fn wall_speed_difference(&self, m: &Mechanics) -> f64 {
        let a_star = GasShear::new(m).a_star;
        a_star * m.dim.mean_free_path_factor() * self.h * std::f64::consts::SQRT_2 * 0.5 * (self.t_ratio.sqrt() + 1.0)
    }

    /// Case II flow velocity u_x(y) for walls moving at ±(U+ − U−)/2: u_x is linear in T,
    /// u_x = U− + (U+ − U−)(T − T−)/(T+ − T−).
    pub fn flow_velocity(&self, m: &Mechanics, y: f64) -> f64 {
        let du = self.wall_speed_difference(m);
        -0.5 * du + du * (self.temperature(y) - 1.0) / (self.t_ratio - 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Dim;

    fn midpoint_integral(f: impl Fn(f64) -> f64, h: f64) -> f64 {
        let n = 20000;
        let dy = h / n as f64;
        (0..n).map(|i| f(-0.5 * h + (i as f64 + 0.5) * dy)).sum::<f64>() * dy
    }

    #[test]
    fn walls_and_mean_density() {
        let p = LtuProfile::new(5.0, 15.0).unwrap();
        assert!((p.temperature(-7.5) - 1.0).abs() < 1e-14);
        assert!((p.temperature(7.5) - 5.0).abs() < 1e-13);
        let mean_n = midpoint_integral(|y| p.density(y), 15.0) / 15.0;
        assert!((mean_n - 1.0).abs() < 1e-8, "{mean_n}");
    }

    #[test]
    fn impurity_fraction_is_normalised() {
        let p = LtuProfile::new(5.0, 15.0).unwrap();
        for lambda in [-0.3, 0.0, 0.2, 0.5] {
            let n0 = midpoint_integral(|y| p.density(y) * p.impurity_fraction(lambda, y), 15.0);
            let n = midpoint_integral(|y| p.density(y), 15.0);
            assert!((n0 / n - 1.0).abs() < 1e-8, "Λ = {lambda}: {}", n0 / n);
        }
    }

    #[test]
    fn wall_speed_estimates_of_formulas_md() {
        // FORMULAS.md sec. 5: U+ − U− ≈ 11.1, 19.6, 25.2 for α = 0.9, 0.7, 0.5 (T+/T− = 5, h = 15).
        let p = LtuProfile::new(5.0, 15.0).unwrap();
        for (alpha, expected) in [(0.9, 11.1), (0.7, 19.6), (0.5, 25.2)] {
            let m = Mechanics::new(alpha, alpha, 1.0, 1.0, Dim::Three).unwrap();
            let du = p.wall_speed_difference(&m);
            assert!((du - expected).abs() < 0.05, "α = {alpha}: {du}");
        }
    }

    #[test]
    fn bad_geometry_is_rejected() {
        assert!(LtuProfile::new(1.0, 15.0).is_err());
        assert!(LtuProfile::new(5.0, 0.0).is_err());
        assert!(LtuProfile::new(f64::NAN, 1.0).is_err());
    }
}
