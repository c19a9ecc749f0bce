//! What the driver needs of an engine replica (DSMC or MD).

use crate::sampler::Block;
use serde::{Deserialize, Serialize};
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
    /// The engine's own counters, for the summary's `engine_counters`.
    fn counters(&self) -> Vec<Counter>;
    /// The particles now, for `snapshots.xyz` (engines of real particles only).
    fn snapshot(&self) -> Option<Snapshot> {
        None
    }
    /// The whole state (RNG included) as bytes, for a checkpoint: the engine's own `restore`
    /// of them goes on exactly as this replica would have.
    fn save(&self) -> Vec<u8>;
}

/// One of an engine's counters: a count (summed over the replicas) or a size (the same in
/// every replica), by name.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Counter {
    Count(&'static str, f64),
    Size(&'static str, f64),
}

impl Counter {
    /// The name, the value, and whether the replicas' values add up.
    pub fn parts(self) -> (&'static str, f64, bool) {
        match self {
            Counter::Count(name, value) => (name, value, true),
            Counter::Size(name, value) => (name, value, false),
        }
    }
}

/// One particle of a snapshot: kind (0 = gas, 1 = impurity), radius, position and velocity
/// (σ and √(T−/m) units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SnapshotParticle {
    pub kind: u8,
    pub radius: f64,
    pub r: [f64; 3],
    pub v: [f64; 3],
}

/// The particles of one replica at one time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Snapshot {
    /// Time in mean free times τ̄ since the start.
    pub time: f64,
    /// Box lengths (σ); the box spans [0, L_x) × [−L_y/2, L_y/2] × [0, L_z), L_z = 0 in d = 2.
    pub lengths: [f64; 3],
    /// Periodic along x, y, z.
    pub periodic: [bool; 3],
    pub particles: Vec<SnapshotParticle>,
}
