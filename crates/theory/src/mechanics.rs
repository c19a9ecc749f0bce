//! The mechanical parameters Ξ = {α, α0, μ, ω} of VGK14 and the dimension d.

use crate::TheoryError;
use std::fmt;
use std::str::FromStr;

/// Spatial dimension: hard disks (2) or hard spheres (3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Dim {
    Two,
    Three,
}

impl Dim {
    /// d as a number.
    pub fn d(self) -> f64 {
        match self {
            Dim::Two => 2.0,
            Dim::Three => 3.0,
        }
    }

    /// d as an integer.
    pub fn get(self) -> u32 {
        match self {
            Dim::Two => 2,
            Dim::Three => 3,
        }
    }

    /// From an integer, with an error naming the allowed values.
    pub fn new(d: u32) -> Result<Self, TheoryError> {
        match d {
            2 => Ok(Dim::Two),
            3 => Ok(Dim::Three),
            _ => Err(TheoryError::OutOfRange {
                name: "dim",
                value: f64::from(d),
                range: "{2, 3}",
            }),
        }
    }

    /// Γ_d = π^{(d−1)/2} / Γ(d/2), the factor common to every collision frequency:
    /// √π for d = 2 and 2√π for d = 3.
    pub fn gamma_d(self) -> f64 {
        let sqrt_pi = std::f64::consts::PI.sqrt();
        match self {
            Dim::Two => sqrt_pi,
            Dim::Three => 2.0 * sqrt_pi,
        }
    }

    /// The volume (area) of a particle of unit diameter: π/6 (sphere) or π/4 (disk), so that
    /// the packing fraction is φ = n σ^d times it.
    pub fn unit_volume(self) -> f64 {
        match self {
            Dim::Two => std::f64::consts::PI / 4.0,
            Dim::Three => std::f64::consts::PI / 6.0,
        }
    }

    /// n̄ σ^{d−1} λ̄: the mean free path λ̄ of a dilute gas of density n̄ in units of
    /// 1/(n̄ σ^{d−1}). d = 3: λ̄ = 1/(√2 π n̄ σ²) (VGK14 sec. IV); d = 2: λ̄ = 1/(2√2 n̄ σ),
    /// the same construction with the cross-section 2σ of a disk.
    pub fn mean_free_path_factor(self) -> f64 {
        match self {
            Dim::Two => 1.0 / (2.0 * std::f64::consts::SQRT_2),
            Dim::Three => 1.0 / (std::f64::consts::SQRT_2 * std::f64::consts::PI),
        }
    }
}

impl fmt::Display for Dim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.get())
    }
}

/// The steady uniform-heat-flux state of VGK14 sec. III.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Case {
    /// Case I: no shear, white-noise forcing with the same acceleration variance ξ² for both
    /// species; χ from eq. (3.3).
    I,
    /// Case II: no volume forcing, boundary shear; χ from the uniform-shear-flow moment
    /// equations in Grad's approximation (consistent with eq. (3.4)).
    II,
}

impl Case {
    /// Both cases, in order.
    pub const ALL: [Case; 2] = [Case::I, Case::II];

    /// "I" or "II".
    pub fn name(self) -> &'static str {
        match self {
            Case::I => "I",
            Case::II => "II",
        }
    }
}

impl fmt::Display for Case {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Case {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "I" | "i" | "1" => Ok(Case::I),
            "II" | "ii" | "2" => Ok(Case::II),
            _ => Err(format!("case = '{s}' is not one of I, II")),
        }
    }
}

/// Ξ = {α, α0, μ, ω} and d (VGK14 sec. III.B). Construct with [`Mechanics::new`], which
/// checks every range, so that the theory functions never see an unphysical value.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Mechanics {
    /// Coefficient of normal restitution of gas–gas collisions, 0 < α ≤ 1.
    pub alpha: f64,
    /// Coefficient of normal restitution of impurity–gas collisions, 0 < α0 ≤ 1.
    pub alpha0: f64,
    /// Mass ratio μ = m0/m > 0.
    pub mu: f64,
    /// Diameter ratio ω = σ0/σ > 0.
    pub omega: f64,
    /// Spatial dimension.
    pub dim: Dim,
}

/// Check 0 < x ≤ 1 for a coefficient of restitution.
pub fn check_restitution(name: &'static str, value: f64) -> Result<f64, TheoryError> {
    if value > 0.0 && value <= 1.0 {
        Ok(value)
    } else {
        Err(TheoryError::OutOfRange {
            name,
            value,
            range: "(0, 1]",
        })
    }
}

/// Check that x is a positive finite number.
pub fn check_positive(name: &'static str, value: f64) -> Result<f64, TheoryError> {
    if value > 0.0 && value.is_finite() {
        Ok(value)
    } else {
        Err(TheoryError::OutOfRange {
            name,
            value,
            range: "(0, inf) (a positive finite number)",
        })
    }
}

impl Mechanics {
    /// Validated parameters: α, α0 ∈ (0, 1]; μ, ω positive and finite.
    pub fn new(alpha: f64, alpha0: f64, mu: f64, omega: f64, dim: Dim) -> Result<Self, TheoryError> {
        Ok(Mechanics {
            alpha: check_restitution("alpha", alpha)?,
            alpha0: check_restitution("alpha0", alpha0)?,
            mu: check_positive("mu", mu)?,
            omega: check_positive("omega", omega)?,
            dim,
        })
    }

    /// The same parameters with another mass ratio (validated).
    pub fn with_mu(self, mu: f64) -> Result<Self, TheoryError> {
        Mechanics::new(self.alpha, self.alpha0, mu, self.omega, self.dim)
    }

    /// s_ω = (σ̄/σ)^{d−1} = ((1+ω)/2)^{d−1}, the cross-section factor of impurity–gas
    /// collisions (VGK14 (2.16), σ̄ = (σ + σ0)/2).
    pub fn cross_section_factor(&self) -> f64 {
        let r = 0.5 * (1.0 + self.omega);
        match self.dim {
            Dim::Two => r,
            Dim::Three => r * r,
        }
    }

    /// M = m/(m + m0) = 1/(1+μ).
    pub fn mass_fraction_gas(&self) -> f64 {
        1.0 / (1.0 + self.mu)
    }

    /// M0 = m0/(m + m0) = μ/(1+μ).
    pub fn mass_fraction_impurity(&self) -> f64 {
        self.mu / (1.0 + self.mu)
    }

    /// The "mimicry" mass ratio μ* = (1 + 2α0 − α)/(1 + α): for ω = 1 the impurity with
    /// this mass and χ = μ* moves exactly like a gas particle (FORMULAS.md sec. 4), so
    /// χ_I = χ_II = μ* and Λ = 0 there.
    pub fn mimicry_mu(alpha: f64, alpha0: f64) -> f64 {
        (1.0 + 2.0 * alpha0 - alpha) / (1.0 + alpha)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_enforced() {
        assert!(Mechanics::new(0.9, 0.9, 2.0, 1.0, Dim::Three).is_ok());
        assert!(Mechanics::new(1.0, 1.0, 2.0, 1.0, Dim::Two).is_ok());
        let e = Mechanics::new(1.5, 0.9, 2.0, 1.0, Dim::Three).unwrap_err();
        assert_eq!(e.to_string(), "alpha = 1.5 is outside the allowed range (0, 1]");
        assert!(Mechanics::new(0.9, 0.0, 2.0, 1.0, Dim::Three).is_err());
        assert!(Mechanics::new(0.9, 0.9, f64::NAN, 1.0, Dim::Three).is_err());
        assert!(Mechanics::new(0.9, 0.9, 1.0, f64::INFINITY, Dim::Three).is_err());
        assert!(Dim::new(4).is_err());
    }

    #[test]
    fn gamma_d_matches_definition() {
        // Γ_d = π^{(d−1)/2}/Γ(d/2): Γ(1) = 1, Γ(3/2) = √π/2.
        let pi = std::f64::consts::PI;
        assert!((Dim::Two.gamma_d() - pi.sqrt()).abs() < 1e-15);
        assert!((Dim::Three.gamma_d() - pi / (pi.sqrt() / 2.0)).abs() < 1e-15);
    }
}
