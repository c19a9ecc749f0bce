//! DSMC solver of the inelastic Boltzmann equation (gas) and the Boltzmann–Lorentz equation
//! (impurities as test particles) in a slab between two diffuse walls (VGK14 sec. IV).
//!
//! - [`collision`]: the collision rules (VGK14 eqs. 2.3 and 2.17) and the impact-direction
//!   sampling of hard spheres and disks.
//! - [`walls`]: diffuse (thermal) walls moving along x.
//! - [`engine`]: the slab solver: free flight, walls, cell sort, Bird's no-time-counter
//!   collisions, the Case I white-noise forcing, sampling.
//! - [`homogeneous`]: one periodic cell without walls (homogeneous cooling, homogeneous
//!   white-noise state), for validation against the theory.

pub mod collision;
pub mod engine;
pub mod homogeneous;
pub mod walls;

pub use engine::Dsmc;
pub use homogeneous::HomogeneousBox;
