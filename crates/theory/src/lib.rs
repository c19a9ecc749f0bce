//! Kinetic theory of impurity segregation in a driven dilute granular gas with uniform heat flux.
//!
//! Implements the theory of F. Vega Reyes, V. Garzó and N. Khalil, *Hydrodynamic granular
//! segregation induced by boundary heating and shear*, Phys. Rev. E **89**, 052206 (2014)
//! ("VGK14"), for hard disks (d = 2) and spheres (d = 3). Equation numbers in the doc comments
//! are those of VGK14; `FORMULAS.md` of the project notes records every derivation and the
//! typos of the paper's appendix that are corrected here.
//!
//! Reduced units throughout: σ = m = 1 for the gas, temperatures in units of the gas
//! temperature T, rates in units of ν = n σ^{d−1} √(2T/m) (VGK14, below eq. Lrel).
//!
//! The pieces, in the order the theory uses them:
//! - [`Mechanics`]: the mechanical parameters Ξ = {α, α0, μ, ω} and d, validated.
//! - [`cooling`]: ζ* (3.5) and ζ0*(χ) (3.6).
//! - [`shear`]: the uniform-shear-flow rheology of Case II in Grad's approximation.
//! - [`temperature_ratio`]: χ for Case I (3.3) and Case II (Grad; consistent with (3.4)).
//! - [`diffusion`]: ν1*…ν7* (A4–A10), A, B, C, D (A11–A14) and D0*, DT*, D* (A1–A3, 3.2).
//! - [`segregation`]: Λ (Lambda, Lrel) and the marginal curve Λ = 0.
//! - [`gravity`]: the barodiffusion factor Λ_p and n0/n under a hydrostatic pressure.
//! - [`profiles`]: the uniform-heat-flux (LTu) profiles T(y), n(y), n0/n, ξ²(y), U+ − U−.

pub mod cooling;
pub mod diffusion;
mod error;
pub mod gravity;
mod mechanics;
pub mod profiles;
mod root;
pub mod segregation;
pub mod shear;
pub mod temperature_ratio;

pub use diffusion::{CollisionFrequencies, DiffusionCoefficients, Thermostat};
pub use error::{number_text, TheoryError};
pub use mechanics::{Case, Dim, Mechanics};

/// Range checks shared with front ends (CLI, Python), so that every layer reports a bad
/// value with the same message.
pub mod mechanics_check {
    pub use crate::mechanics::{check_positive, check_restitution};
}
pub use profiles::LtuProfile;
pub use segregation::{lambda, lambda_at, marginal_mu, MarginalScan};
pub use shear::{GasShear, TracerShear};
pub use temperature_ratio::chi;
