//! The thermal diffusion factor Λ (VGK14 eqs. Lambda and Lrel) and the marginal
//! segregation curve Λ = 0 (VGK14 Fig. 4).
//!
//! Sign convention (VGK14 sec. III.B): with T+ > T−, Λ < 0 sends the impurity to the hot
//! wall and Λ > 0 to the cold wall.

use crate::diffusion::CollisionFrequencies;
use crate::root::brent;
use crate::temperature_ratio::chi;
use crate::{Case, Mechanics, TheoryError};

/// Λ(Ξ, χ) at a given temperature ratio, second Sonine (closed form of FORMULAS.md sec. 4):
/// Λ = −χν3*/ν7* − (ν2*/ν4*)(1 − χν6*/ν7*).
pub fn lambda_at(m: &Mechanics, chi: f64) -> f64 {
    CollisionFrequencies::new(m, chi).lambda(chi)
}

/// Λ for a case: Λ_I = Λ(Ξ, χ_I), Λ_II = Λ(Ξ, χ_II) (the ansatz of VGK14 sec. III.B).
pub fn lambda(m: &Mechanics, case: Case) -> Result<f64, TheoryError> {
    Ok(lambda_at(m, chi(m, case)?))
}

/// Where to look for roots of Λ(μ): `points` log-spaced mass ratios in `[mu_min, mu_max]`;
/// every sign change between neighbours is refined by Brent's method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarginalScan {
    pub mu_min: f64,
    pub mu_max: f64,
    pub points: usize,
}

impl Default for MarginalScan {
    /// μ from 0.01 to 100 on 400 points (neighbours 2.3% apart).
    fn default() -> Self {
        MarginalScan {
            mu_min: 0.01,
            mu_max: 100.0,
            points: 400,
        }
    }
}

impl MarginalScan {
    /// A validated scan range.
    pub fn new(mu_min: f64, mu_max: f64, points: usize) -> Result<Self, TheoryError> {
        crate::mechanics::check_positive("mu_min", mu_min)?;
        crate::mechanics::check_positive("mu_max", mu_max)?;
        if mu_max <= mu_min {
            return Err(TheoryError::OutOfRange {
                name: "mu_max",
                value: mu_max,
                range: "(mu_min, inf)",
            });
        }
        // At most a million: ~0.5 s a curve, where more only takes longer.
        if !(2..=1_000_000).contains(&points) {
            return Err(TheoryError::OutOfRange {
                name: "points",
                value: points as f64,
                range: "[2, 1000000]",
            });
        }
        Ok(MarginalScan { mu_min, mu_max, points })
    }

    fn grid(&self) -> impl Iterator<Item = f64> + '_ {
        let ratio = (self.mu_max / self.mu_min).ln() / (self.points - 1) as f64;
        (0..self.points).map(move |i| self.mu_min * (ratio * i as f64).exp())
    }
}

/// Every mass ratio μ in the scan range where Λ = 0 for the given α, α0, ω, d (the μ of
/// `base` is ignored), in increasing order. The first is the primary root, the marginal
/// curve of VGK14 Fig. 4; Λ(μ) need not be monotonic (FORMULAS.md A3), so there can be more.
/// Points of the scan where χ has no root are skipped.
pub fn marginal_mu(base: &Mechanics, case: Case, scan: &MarginalScan) -> Result<Vec<f64>, TheoryError> {
    let lambda_of_mu = |mu: f64| -> f64 { base.with_mu(mu).and_then(|m| lambda(&m, case)).unwrap_or(f64::NAN) };
    let mut roots = Vec::new();
    let mut previous: Option<(f64, f64)> = None;
    for mu in scan.grid() {
        let value = lambda_of_mu(mu);
        if value == 0.0 {
            roots.push(mu);
        } else if let Some((mu_prev, value_prev)) = previous {
            if value.is_finite() && value_prev.is_finite() && value * value_prev < 0.0 {
                let root = brent(mu_prev, mu, lambda_of_mu).map_err(|_| TheoryError::NoConvergence {
                    equation: "Lambda(mu) = 0",
                    context: format!("between mu = {mu_prev} and {mu}"),
                })?;
                roots.push(root);
            }
        }
        previous = Some((mu, value));
    }
    Ok(roots)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Dim;

    #[test]
    fn marginal_curve_passes_through_mimicry_point() {
        // ω = 1: μ_c = (1 + 2α0 − α)/(1 + α) exactly (FORMULAS.md sec. 4).
        let base = Mechanics::new(0.9, 0.7, 1.0, 1.0, Dim::Three).unwrap();
        for case in Case::ALL {
            let roots = marginal_mu(&base, case, &MarginalScan::default()).unwrap();
            let expected = Mechanics::mimicry_mu(0.9, 0.7);
            assert!((roots[0] - expected).abs() < 1e-10, "{case}: {roots:?}");
        }
    }

    #[test]
    fn scan_validation() {
        assert!(MarginalScan::new(1.0, 0.5, 10).is_err());
        assert!(MarginalScan::new(0.1, 10.0, 1).is_err());
        assert!(MarginalScan::new(-1.0, 10.0, 10).is_err());
    }
}
