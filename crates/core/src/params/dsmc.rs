//! The DSMC engine's settings (`[dsmc]`): validated, with their defaults, and written back
//! as the resolved input.

use super::{count, mean_speed_cold, within, ParameterError};
use crate::config::DsmcConfig;

/// DSMC settings, all validated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DsmcSettings {
    pub impurities: usize,
    pub cells: usize,
    /// Time step in units of λ̄/√(T−/m).
    pub time_step: f64,
    /// The same in units of the mean free time at n̄ and T−.
    pub time_step_mft: f64,
    pub forcing_memory: usize,
}

impl DsmcSettings {
    /// `[dsmc]` of an input with wall separation `h` (mean free paths) and `particles` gas
    /// particles: impurities default to half the gas, cells to 10 per mean free path (at most
    /// one per two particles), the time step to 0.05 mean free times.
    pub fn new(d: &DsmcConfig, h: f64, particles: usize) -> Result<Self, ParameterError> {
        let impurities = count(
            "dsmc.impurities",
            d.impurities.unwrap_or((particles as u64 / 2).max(1)),
            1,
            100_000_000,
        )?;
        let default_cells = (10.0 * h).round() as u64;
        let max_cells = (particles / 2) as u64;
        let cells = count(
            "dsmc.cells",
            d.cells.map_or(default_cells.min(max_cells), u64::from),
            1,
            max_cells,
        )?;
        let time_step_mft = within("dsmc.time_step", d.time_step.unwrap_or(0.05), 1e-4, 1.0)?;
        let forcing_memory = count(
            "dsmc.forcing_memory",
            u64::from(d.forcing_memory.unwrap_or(100)),
            1,
            1_000_000,
        )?;
        Ok(DsmcSettings {
            impurities,
            cells,
            time_step: time_step_mft / mean_speed_cold(),
            time_step_mft,
            forcing_memory,
        })
    }

    /// `[dsmc]` with every key set.
    pub fn resolved(&self) -> DsmcConfig {
        let whole = |x: usize| u32::try_from(x).expect("validated counts fit in u32");
        DsmcConfig {
            impurities: Some(self.impurities as u64),
            cells: Some(whole(self.cells)),
            time_step: Some(self.time_step_mft),
            forcing_memory: Some(whole(self.forcing_memory)),
        }
    }

    /// The keys of `[dsmc]` given in `d` that only the Case I forcing uses.
    pub fn forcing_keys(d: &DsmcConfig) -> Vec<&'static str> {
        d.forcing_memory.map(|_| "dsmc.forcing_memory").into_iter().collect()
    }
}
