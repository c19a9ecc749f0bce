//! The event-driven engine.
//!
//! Every particle carries one predicted event: a collision with a partner (valid while the
//! partner's velocity-change counter is unchanged: lazy invalidation), an event of its
//! neighbourhood (a crossing into the next cell, or its cube's entry into one), or (slab) a
//! wall collision. The earliest of all is taken from the event calendar (a calendar queue,
//! O(1) per event) and processed; the particles whose velocity changed are predicted again
//! against their neighbourhood. Particles are advanced lazily: each stores the time of its
//! position.
//!
//! The files, by job:
//! - `setup`: the box, its cells and the contact distances; the particles placed at random
//!   with the starting profiles.
//! - `lists` and `cubes`: the two neighbourhoods (`Neighbourhood`), chosen by the packing
//!   fraction: cell lists for dense gases, cube registration below φ = 0.03 (cells several
//!   diameters wide, about half the events per collision). The system holds one (`Hood`), and
//!   the event loop is compiled once for each (`events::Finder`).
//! - `events`: contact times, each particle's next event, the event loop.
//! - `dynamics`: flights, pair collisions with the TC model, thermal walls, Case I kicks.
//! - `fall`: flights under gravity (parabolas along y) and when they leave an interval.
//! - `plates`: vibrating plates, when a particle meets one and how it leaves.
//! - `observe`: samples of the moments, snapshots, counters and the tests' checks.
//! - `replica`: the engine as a replica of a run (`granseg_core::Replica`).
//!
//! Speed: the cost of an event is the scan of its candidates (two passes: a filter without
//! division or root, then a branch-free contact time for the few on a touching course), the
//! calendar update (a push into one bucket) and the particle's own data (its `Particle` and
//! `Plan`, one aligned line each; the velocity-change counters in a small array of their own).
//! When every velocity changes at once (a Case I kick), all particles are predicted together
//! and each pair of neighbours is evaluated once. docs/PERFORMANCE.md has the measurements.
//!
//! Units inside the engine: σ = m = 1, T− = 1; the sampler gets positions and times in mean
//! free paths λ̄ (as the DSMC engine gives them).

use crate::calendar::EventCalendar;
use granseg_core::forcing::WhiteNoise;
use granseg_core::random::Xoshiro;
use granseg_theory::Dim;
use serde::{Deserialize, Serialize};
use std::fmt;

#[cfg(any(test, feature = "test-support"))]
mod checks;
mod cubes;
mod dynamics;
mod events;
mod fall;
mod lists;
mod observe;
mod plates;
mod replica;
mod setup;
#[cfg(test)]
mod tests;

use cubes::Cubes;
pub use cubes::CUBE_OCCUPANCY_FACTOR;
use lists::{CellLists, Neighbours};
pub use plates::Plate;
pub use setup::MdError;

const NONE: u32 = u32::MAX;

/// A thermal wall: temperature (units of T−) and speed along x.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Wall {
    pub temperature: f64,
    pub speed: f64,
}

/// What bounds the box along y.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Boundary {
    /// Thermal walls at y = −h/2 (bottom) and +h/2 (top).
    Walls { bottom: Wall, top: Wall },
    /// Elastic specular walls at y = ±h/2 (v_y reversed, nothing else changed): a closed box
    /// that conserves energy.
    Specular,
    /// Vibrating plates at the bottom and the top (`Plate`), their strokes inside the box.
    Plates { bottom: Plate, top: Plate },
    /// Periodic along y as well.
    Periodic,
}

/// Case I kicks: every `interval` (σ/√(T−/m) units) each particle gets a Gaussian velocity
/// change of variance s² per component, s² = 2L̄/(d N̄) from running averages (memory
/// `memory` kicks) of the gas energy lost and of the gas count in its y slab.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Kicks {
    pub interval: f64,
    pub memory: f64,
}

/// How a particle's possible partners are found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Neighbourhood {
    /// Cell lists: each particle in the cell of its centre, cells a contact distance wide or
    /// more (`cell_occupancy` particles each); a crossing checks the 3^(d−1) cells of the new
    /// layer. Dense gases.
    Lists,
    /// Cube registration (`cubes`): each particle in every cell that the cube of half a
    /// contact distance around its centre overlaps, so that two particles in contact share a
    /// cell; cells of several diameters (`CUBE_OCCUPANCY_FACTOR` times `cell_occupancy`
    /// particles each). Dilute gases.
    Cubes,
}

impl Neighbourhood {
    /// Below this packing fraction the engine registers cubes: there they are the faster of
    /// the two, above it the cell lists (docs/PERFORMANCE.md).
    pub const CUBES_BELOW_PHI: f64 = 0.03;

    /// The faster neighbourhood at packing fraction φ.
    pub fn for_phi(phi: f64) -> Self {
        if phi < Self::CUBES_BELOW_PHI {
            Neighbourhood::Cubes
        } else {
            Neighbourhood::Lists
        }
    }
}

impl fmt::Display for Neighbourhood {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Neighbourhood::Lists => "cell lists",
            Neighbourhood::Cubes => "cubes",
        })
    }
}

/// Everything that defines a system.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MdSetup {
    pub dim: Dim,
    pub gas: usize,
    pub impurities: usize,
    /// Packing fraction of the gas.
    pub phi: f64,
    /// Box height along y in σ (for periodic boxes: None, a cube).
    pub height: Option<f64>,
    pub boundary: Boundary,
    pub alpha: f64,
    pub alpha0: f64,
    pub mu: f64,
    pub omega: f64,
    /// Restitution of impurity–impurity collisions; None: they pass through each other.
    pub impurity_alpha: Option<f64>,
    /// Acceleration along −y in σ units, T−/(m σ) (0: none); needs walls along y.
    pub gravity: f64,
    /// TC model: a collision within `tc` of either particle's previous one is elastic.
    pub tc: f64,
    /// Target mean number of particles per cell of the cell lists (cubes: times
    /// `CUBE_OCCUPANCY_FACTOR`).
    pub cell_occupancy: f64,
    pub neighbourhood: Neighbourhood,
    pub kicks: Option<Kicks>,
    /// Mean free path λ̄ in σ (lengths and times are given to the sampler in λ̄).
    pub mean_free_path: f64,
    /// Interval between samples of the moments, σ/√(T−/m) units.
    pub sample_interval: f64,
    pub seed: u64,
    pub stream: usize,
}

impl Default for MdSetup {
    /// An elastic periodic cube of 1000 spheres at the paper's φ = 0.0071, with nothing else
    /// on (no impurities, walls, gravity, noise or TC model): the base that tests and
    /// benchmarks change a few fields of (`MdSetup { gas: 20000, ..MdSetup::default() }`).
    fn default() -> Self {
        MdSetup {
            dim: Dim::Three,
            gas: 1000,
            impurities: 0,
            phi: 0.0071,
            height: None,
            boundary: Boundary::Periodic,
            alpha: 1.0,
            alpha0: 1.0,
            mu: 1.0,
            omega: 1.0,
            impurity_alpha: None,
            gravity: 0.0,
            tc: 0.0,
            cell_occupancy: granseg_core::params::DEFAULT_CELL_OCCUPANCY,
            neighbourhood: Neighbourhood::Lists,
            kicks: None,
            mean_free_path: 1.0,
            sample_interval: f64::INFINITY,
            seed: 1,
            stream: 0,
        }
    }
}

/// A particle of a scanned cell and the image code of its cell (see `Span`).
#[derive(Debug, Clone, Copy)]
struct Candidate {
    j: u32,
    image: u32,
}

/// What a particle's scheduled event is (a collision: the one in its `Plan`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
enum Event {
    None,
    Collision,
    /// Into the next cell along `axis` (cell lists: the particle's centre; cubes: the leading
    /// face of its cube, into the cell whose coordinate along `axis` its plan's `at` holds).
    Cross {
        axis: u8,
        up: bool,
    },
    Wall {
        top: bool,
    },
}

/// A particle's own bookkeeping, read once per event of it (half a cache line).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[repr(align(32))]
struct Plan {
    /// Best predicted collision: time, partner (NONE: none in reach) and the partner's
    /// velocity-change counter then (the prediction holds while the counter is unchanged).
    coll_time: f64,
    partner: u32,
    partner_count: u16,
    event: Event,
    /// Time of the particle's last collision (TC model).
    last: f64,
    /// The coordinates of the particle's cell (kept, not divided out of its index); with
    /// cubes, of the cells its cube enters next along each axis.
    at: [u16; 3],
}

const _: () = assert!(std::mem::size_of::<Plan>() == 32);

impl Plan {
    fn new(at: [usize; 3]) -> Self {
        Plan {
            coll_time: f64::INFINITY,
            partner: NONE,
            partner_count: 0,
            event: Event::None,
            last: f64::NEG_INFINITY,
            at: at.map(|x| x as u16),
        }
    }

    #[inline(always)]
    fn at(&self) -> [usize; 3] {
        let [x, y, z] = self.at;
        [usize::from(x), usize::from(y), usize::from(z)]
    }
}

/// Per-kind constants (0 = gas, 1 = impurity).
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct Kind {
    mass: f64,
    radius: f64,
}

/// One particle, in one cache line: position (at its own time `t`), velocity and kind
/// (0 = gas, 1 = impurity).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[repr(align(64))]
struct Particle {
    r: [f64; 3],
    t: f64,
    v: [f64; 3],
    kind: u8,
}

/// The neighbourhood a system holds: cell lists (also while the particles are placed) or
/// cube registration.
#[derive(Debug, Clone, Serialize, Deserialize)]
enum Hood {
    Lists(CellLists),
    Cubes(Cubes),
}

/// The state of one MD replica (serialisable, RNG included).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Md {
    setup: MdSetup,
    kinds: [Kind; 2],
    /// Box lengths; along y the box spans [−L_y/2, L_y/2], along x and z [0, L).
    length: [f64; 3],
    cells: [usize; 3],
    width: [f64; 3],
    neighbours: [Neighbours; 3],
    /// Shift of r_i − r_j by image code (see `Span`).
    images: [[f64; 3]; 27],
    p: Vec<Particle>,
    plan: Vec<Plan>,
    /// Velocity-change counter of each particle (wrapping: a stored prediction is checked long
    /// before 2^16 changes of its partner), apart from the particles so that checking a
    /// prediction reads a small array that stays in cache.
    count: Vec<u16>,
    /// The neighbourhood: its state, and so the choice (`setup.neighbourhood`).
    hood: Hood,
    calendar: EventCalendar,
    /// Whether the box is periodic along each axis.
    wrap: [bool; 3],
    /// The period along each axis (∞ along a bounded or unused one), and its half.
    image: [f64; 3],
    half_image: [f64; 3],
    /// The period along each axis (0 along a bounded or unused one), and its inverse (0 too).
    period: [f64; 3],
    inv_period: [f64; 3],
    /// Contact distances by kinds (see `contact_table`).
    contact: [[f64; 2]; 2],
    /// Candidates of the current scan (reused buffer).
    #[serde(skip)]
    scratch: Vec<Candidate>,
    now: f64,
    rng: Xoshiro,
    collisions: u64,
    impurity_collisions: u64,
    tc_collisions: u64,
    events: u64,
    /// Σ over collisions of r_ij·Δp_i (collision virial), for the pressure.
    virial: f64,
    /// The work of the plates on the particles, Σ J·u over plate collisions.
    plate_work: f64,
    next_sample: f64,
    next_kick: f64,
    /// Case I: the white noise's running averages, per layer of cells along y.
    noise: Option<WhiteNoise>,
    /// The gas energy lost in each layer of cells since the last kick.
    pending_loss: Vec<f64>,
}

/// Ask the CPU to bring `x` into the cache (a hint; no effect on the results).
#[inline(always)]
fn prefetch<T>(x: &T) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        // SAFETY: a prefetch never faults and reads nothing the program sees.
        unsafe { _mm_prefetch::<_MM_HINT_T0>((x as *const T).cast::<i8>()) }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = x;
}

#[inline]
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
