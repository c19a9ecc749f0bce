//! What the driver needs of an engine replica (DSMC or MD).

use crate::sampler::Block;
use std::sync::atomic::AtomicU64;

/// One independent replica of a simulation.
pub trait Replica: Send {
    /// Advance until `per_particle` more collisions per gas particle have happened (a pair
    /// collision counts for both), sampling into `block` if given; add the collisions to
    /// `counter` as they happen, if given.
    fn run_collisions(&mut self, per_particle: f64, block: Option<&mut Block>, counter: Option<&AtomicU64>);
    /// Move the walls along x.
    fn set_wall_speeds(&mut self, u_plus: f64, u_minus: f64);
    /// (U+, U−).
    fn wall_speeds(&self) -> (f64, f64);
    /// Gas–gas collisions so far.
    fn collisions(&self) -> u64;
    /// Collisions involving an impurity so far.
    fn impurity_collisions(&self) -> u64;
    /// Work done: particle steps (DSMC) or events (MD).
    fn work(&self) -> f64;
    /// Simulated time in units of λ̄/√(T−/m).
    fn time(&self) -> f64;
    /// Engine-specific counters for the summary.
    fn extra(&self) -> Vec<(&'static str, f64)>;
}
