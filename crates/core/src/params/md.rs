//! The MD engine's settings (`[md]`): validated, with their defaults, and written back as the
//! resolved input.

use super::{count, restitution, within, ParameterError};
use crate::config::MdConfig;
use granseg_theory::Dim;

/// Default mean number of particles per MD cell of the cell lists, measured fastest at
/// φ = 0.0071, 0.1 and 0.3 (docs/PERFORMANCE.md); cells are never narrower than a contact
/// distance. The cubes of dilute gases (φ below 0.03) are sized for
/// `granseg_md::CUBE_OCCUPANCY_FACTOR` times as many.
pub const DEFAULT_CELL_OCCUPANCY: f64 = 0.6;

/// MD settings, all validated; times in mean free times τ̄ = λ̄/√(8T−/(πm)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MdSettings {
    pub phi: f64,
    pub impurities: usize,
    pub impurity_alpha: Option<f64>,
    pub tc: f64,
    pub cell_occupancy: f64,
    pub kick_interval: f64,
    /// Kicks in the running average of the energy lost per slab behind the Case I noise.
    pub forcing_memory: f64,
    pub sample_interval: f64,
}

impl MdSettings {
    /// `[md]` of an input of dimension `dim` with `particles` gas particles: φ defaults to
    /// the paper's 0.0071 (VGK14 sec. IV), the impurities to 2% of the gas.
    pub fn new(m: &MdConfig, dim: Dim, particles: usize) -> Result<Self, ParameterError> {
        let max_phi = match dim {
            Dim::Three => 0.45,
            Dim::Two => 0.6,
        };
        let phi = within("md.phi", m.phi.unwrap_or(0.0071), 1e-6, max_phi)?;
        // Impurities are a minority: at most as many as gas particles.
        let impurities = count(
            "md.impurities",
            m.impurities.unwrap_or((particles as u64 / 50).max(1)),
            1,
            particles as u64,
        )?;
        let impurity_alpha = m
            .impurity_alpha
            .map(|a| restitution("md.impurity_alpha", a))
            .transpose()?;
        Ok(MdSettings {
            phi,
            impurities,
            impurity_alpha,
            tc: within("md.tc", m.tc.unwrap_or(1e-5), 0.0, 1.0)?,
            cell_occupancy: within(
                "md.cell_occupancy",
                m.cell_occupancy.unwrap_or(DEFAULT_CELL_OCCUPANCY),
                0.01,
                100.0,
            )?,
            kick_interval: within("md.kick_interval", m.kick_interval.unwrap_or(0.1), 1e-4, 10.0)?,
            forcing_memory: within("md.forcing_memory", m.forcing_memory.unwrap_or(10.0), 1.0, 1e6)?,
            sample_interval: within("md.sample_interval", m.sample_interval.unwrap_or(0.2), 1e-4, 100.0)?,
        })
    }

    /// `[md]` with every key set (but `impurity_alpha`, whose absence means "pass through").
    pub fn resolved(&self) -> MdConfig {
        MdConfig {
            phi: Some(self.phi),
            impurities: Some(self.impurities as u64),
            impurity_alpha: self.impurity_alpha,
            tc: Some(self.tc),
            cell_occupancy: Some(self.cell_occupancy),
            kick_interval: Some(self.kick_interval),
            forcing_memory: Some(self.forcing_memory),
            sample_interval: Some(self.sample_interval),
        }
    }

    /// The keys of `[md]` given in `m` that only the Case I forcing uses.
    pub fn forcing_keys(m: &MdConfig) -> Vec<&'static str> {
        [
            m.kick_interval.map(|_| "md.kick_interval"),
            m.forcing_memory.map(|_| "md.forcing_memory"),
        ]
        .into_iter()
        .flatten()
        .collect()
    }

    /// λ̄ in units of σ: 1/(√2 π n σ²) (d = 3) or 1/(2√2 n σ) (d = 2), n = φ/v_σ.
    pub fn mean_free_path(&self, dim: Dim) -> f64 {
        let n = self.phi / dim.unit_volume();
        let inverse_factor = match dim {
            Dim::Three => std::f64::consts::SQRT_2 * std::f64::consts::PI,
            Dim::Two => 2.0 * std::f64::consts::SQRT_2,
        };
        1.0 / (inverse_factor * n)
    }
}
