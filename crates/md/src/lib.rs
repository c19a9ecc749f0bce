//! Event-driven molecular dynamics of smooth inelastic hard spheres (d = 3) and disks (d = 2):
//! the gas (σ = m = 1, α) and impurities (ω, μ, α0 with the gas), periodic along x (and z),
//! between thermal walls at y = ±h/2 moving along x (VGK14 sec. IV), or fully periodic (for
//! validation and benchmarks).
//!
//! - [`calendar`]: the event calendar, a calendar queue (bucket queue) of the particles' next
//!   events with lazy deletion by update stamps, O(1) per event.
//! - [`engine`]: the dynamics: free flight, pair collisions (VGK14 eqs. 2.3, 2.17), wall
//!   collisions, cell crossings (cell lists, dense gases) or cube entries (cube registration,
//!   below φ = 0.03), the TC model against inelastic collapse, Case I kicks, sampling into the
//!   same `Block`s as the DSMC engine.

pub mod calendar;
pub mod engine;

pub use engine::{Boundary, Md, MdError, MdSetup, Neighbourhood, Plate, CUBE_OCCUPANCY_FACTOR};
