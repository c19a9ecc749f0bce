//! What both granseg engines share, in the order a run uses it:
//!
//! config (TOML, [`config`]) -> validated parameters ([`params`]) -> engine (DSMC | MD, other
//! crates) -> sampler ([`sampler`]) -> analysis ([`analysis`]) -> output ([`output`]).
//!
//! Reduced units throughout: σ = m = 1 for the gas; temperatures in units of T− (the bottom
//! wall); lengths in units of the mean free path λ̄ of the mean density n̄ (d = 3:
//! λ̄ = 1/(√2 π n̄ σ²), d = 2: λ̄ = 1/(2√2 n̄ σ)); densities in units of n̄ (n0 in units of its
//! own mean N0/V); velocities in units of √(T−/m); times in units of λ̄/√(T−/m). With
//! vibrating plates no wall is held at T−: it is the unit in which the plates' frequencies
//! are given.

pub mod analysis;
pub mod config;
pub mod forcing;
pub mod grid;
pub mod memory;
pub mod moments;
pub mod output;
pub mod params;
pub mod random;
pub mod replica;
pub mod sampler;

pub use config::Config;
pub use params::{Engine, FlowCase, ParameterError, Parameters, WallSpeeds};
pub use replica::{Counter, Replica, Snapshot, SnapshotParticle};
pub use sampler::{Block, Geometry};

/// The units statement of an output, with what sets the temperature unit.
macro_rules! units_with {
    ($temperature:literal) => {
        concat!(
            "reduced units: sigma = m = 1 (gas); temperatures in units of ",
            $temperature,
            "; lengths in mean free paths lambda of the mean density n (d = 3: 1/(sqrt(2) pi n sigma^2), d = 2: 1/(2 sqrt(2) n sigma)); \
densities in units of n (impurity density in units of its mean); velocities in units of sqrt(T-/m); \
times in units of lambda/sqrt(T-/m); pressures in units of n T-; heat flux in units of n T- sqrt(T-/m)"
        )
    };
}

/// The units statement written into every output file of a run between thermal walls.
pub const UNITS: &str = units_with!("T- (bottom wall)");

/// The units statement of a run between vibrating plates (see [`Parameters::units`]).
pub const PLATE_UNITS: &str =
    units_with!("T-, the unit of the plates' frequencies (cycles per lambda/sqrt(8 T-/(pi m))): no wall is held at T-");
