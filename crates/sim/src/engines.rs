//! The engines' code, built in one place: a replica of the input's engine, one restored
//! from a checkpoint, and the engine's own part of the summary. With
//! `granseg_core::params::Engine` (what the input says of each engine) this is the only place
//! that tells the engines apart; the rest of a run sees a `Box<dyn Replica>`.

use crate::summary::Work;
use granseg_core::{Engine, Parameters, Replica};
use granseg_dsmc::Dsmc;
use granseg_md::{Md, MdError};

/// Replica `replica` of the run (random stream `replica` of the seed). An MD system that
/// cannot be placed or is too small for its cells is an error (a bad input).
pub(crate) fn build(params: &Parameters, replica: usize) -> Result<Box<dyn Replica>, MdError> {
    Ok(match params.engine {
        Engine::Dsmc => Box::new(Dsmc::new(params, replica)),
        Engine::Md => Box::new(Md::from_params(params, replica)?),
    })
}

/// A replica of `engine` from the bytes of its [`Replica::save`].
pub(crate) fn restore(engine: Engine, bytes: &[u8]) -> Result<Box<dyn Replica>, postcard::Error> {
    Ok(match engine {
        Engine::Dsmc => Box::new(Dsmc::restore(bytes)?),
        Engine::Md => Box::new(Md::restore(bytes)?),
    })
}

/// The summary's account of the work done: `work` (all replicas' [`Replica::work`]) in
/// `seconds`, with the engine's resolution settings.
pub(crate) fn work(params: &Parameters, work: f64, seconds: f64) -> Work {
    let rate = crate::summary::finite(work / seconds);
    match params.engine {
        Engine::Dsmc => Work::Dsmc {
            particle_steps: work,
            particle_steps_per_second: rate,
            cells: params.dsmc.cells,
            time_step: params.dsmc.time_step,
            time_step_mean_free_times: params.dsmc.time_step_mft,
        },
        Engine::Md => Work::Md {
            events: work,
            events_per_second: rate,
            packing_fraction: params.md.phi,
            particle_steps_per_second: None,
        },
    }
}
