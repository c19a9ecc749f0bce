//! The engines as the input knows them: their names, their tables of the input and what
//! depends on the engine before one is built. With `granseg_sim::engines` (which builds
//! and restores them) this is the only place that tells the engines apart.

use super::{bad, DsmcSettings, MdSettings, ParameterError, Parameters};
use crate::config::{Config, DsmcConfig, MdConfig};

/// Which engine solves the problem (written "dsmc" or "md").
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Engine {
    /// Direct simulation Monte Carlo of the Boltzmann + Boltzmann–Lorentz equations.
    Dsmc,
    /// Event-driven molecular dynamics of inelastic hard spheres or disks.
    Md,
}

impl Engine {
    /// "dsmc" or "md", as the input names it.
    pub fn name(self) -> &'static str {
        match self {
            Engine::Dsmc => "dsmc",
            Engine::Md => "md",
        }
    }

    /// "DSMC" or "MD", for text.
    pub fn label(self) -> &'static str {
        match self {
            Engine::Dsmc => "DSMC",
            Engine::Md => "MD",
        }
    }

    /// The engine of the input's `engine = "..."`.
    pub(super) fn parse(text: &str) -> Result<Engine, ParameterError> {
        match text {
            "dsmc" => Ok(Engine::Dsmc),
            "md" => Ok(Engine::Md),
            other => Err(bad("engine", format!("\"{other}\""), "\"dsmc\" or \"md\"")),
        }
    }

    /// Simulated impurities per replica.
    pub fn impurities(self, params: &Parameters) -> usize {
        match self {
            Engine::Dsmc => params.dsmc.impurities,
            Engine::Md => params.md.impurities,
        }
    }

    /// Peak memory per simulated particle (gas and impurities) and replica, in bytes, rounded
    /// up from the peak resident size of large one-replica runs (docs/PERFORMANCE.md).
    pub fn bytes_per_particle(self) -> u64 {
        match self {
            Engine::Dsmc => 125,
            Engine::Md => 600,
        }
    }

    /// Whether the engine has particles with positions to write to `snapshots.xyz`.
    pub fn has_snapshots(self) -> bool {
        self == Engine::Md
    }

    /// The `[dsmc]` and `[md]` tables of the resolved input: the engine's own with every key,
    /// the other unset.
    pub(super) fn resolved_tables(self, dsmc: &DsmcSettings, md: &MdSettings) -> (DsmcConfig, MdConfig) {
        match self {
            Engine::Dsmc => (dsmc.resolved(), MdConfig::default()),
            Engine::Md => (DsmcConfig::default(), md.resolved()),
        }
    }

    /// The table of `config` that this engine does not use, if any of its keys is set.
    pub(super) fn unused_table(self, config: &Config) -> Option<&'static str> {
        match self {
            Engine::Dsmc => (config.md != MdConfig::default()).then_some("md"),
            Engine::Md => (config.dsmc != DsmcConfig::default()).then_some("dsmc"),
        }
    }

    /// The keys of this engine's table set in `config` that only the Case I forcing uses.
    pub(super) fn forcing_keys(self, config: &Config) -> Vec<&'static str> {
        match self {
            Engine::Dsmc => DsmcSettings::forcing_keys(&config.dsmc),
            Engine::Md => MdSettings::forcing_keys(&config.md),
        }
    }
}
