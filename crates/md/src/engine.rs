//! The event-driven engine.
//!
//! Every particle carries one predicted event: a collision with a partner (valid while the
//! partner's velocity-change counter is unchanged: lazy invalidation), a crossing of its cell's
//! boundary, or (slab) a wall collision. The earliest of all is taken from the event calendar
//! (a calendar queue, O(1) per event) and processed; the particles whose velocity changed are
//! predicted again against their neighbourhood. Particles are advanced lazily: each stores the
//! time of its position.
//!
//! Two neighbourhoods (`Neighbourhood`), chosen by the packing fraction: cell lists for dense
//! gases, and below φ = 0.03 cube registration (module `cubes`: a particle is registered in
//! every cell its cube of half a contact distance overlaps, so cells can be several
//! diameters wide: ~7.4 events per collision at φ = 0.0071 instead of ~15, 1.27x as fast at
//! N = 10^5). What follows describes the cell lists.
//!
//! Cells: the box is cut into cells at least as wide as the largest contact distance, and wide
//! enough to hold about `cell_occupancy` particles on average (default 0.6): in a dilute gas
//! (φ = 0.0071, λ̄ ≈ 17σ) cells of one diameter would make nearly every event a cell crossing;
//! cells of (0.6/n)^{1/3} ≈ 3.5σ make ~14 events per collision while a crossing looks at only
//! the ~5 particles of the new layer of cells. Larger cells mean fewer crossings but more
//! candidates per prediction; `granseg bench md --cell-occupancy` measured 0.3-0.8 equally
//! fast at φ = 0.0071 (and 0.5-0.7 fastest before the calendar queue).
//!
//! Speed: the cost of an event is the scan of its candidates (cell lists walked breadth-first
//! without branches on what is read, candidates prefetched as they are found, the minimum image
//! taken once per cell, then two passes: a filter without division or root, and a branch-free
//! contact time for the few on a touching course), the calendar update (a push into one
//! bucket) and the particle's own data (its `Particle` and `Plan`, one aligned line each; the
//! velocity-change counters in a small array of their own). When every velocity changes at
//! once (a Case I kick), all particles are predicted together and each pair of neighbours is
//! evaluated once (`predict_all`).
//!
//! Units inside the engine: σ = m = 1, T− = 1; the sampler gets positions and times in mean
//! free paths λ̄ (as the DSMC engine gives them).

use crate::calendar::EventCalendar;
use granseg_core::forcing::{self, WhiteNoise};
use granseg_core::Block;
use granseg_theory::Dim;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};
use std::fmt;

type Rng = Xoshiro256PlusPlus;

const NONE: u32 = u32::MAX;

mod cubes;
use cubes::Cubes;
pub use cubes::CUBE_OCCUPANCY_FACTOR;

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
    /// Below this packing fraction the engine registers cubes. `granseg bench md`, N = 10^5,
    /// cubes against lists: 1.27x at φ = 0.0071 (alone in turn, ABBA, pairs 1.05-1.40; 1.5x at
    /// N = 10^6), 1.07x at 0.015, equal at 0.03, 0.79x at 0.05 (one run each).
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

/// Why a system cannot be built.
#[derive(Debug, Clone, PartialEq)]
pub enum MdError {
    /// Random insertion found no room: φ too high.
    Placement { phi: f64, placed: usize, wanted: usize },
    /// The box is too small for three cells along a periodic axis.
    BoxTooSmall {
        axis: &'static str,
        length: f64,
        needed: f64,
        /// Whether the impurity's diameter (ω > 1) sets the cells' width, not the gas's.
        by_impurity: bool,
    },
}

impl fmt::Display for MdError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MdError::Placement { phi, placed, wanted } => write!(
                f,
                "md.phi = {phi} is outside the allowed range: could place only {placed} of {wanted} \
                 non-overlapping particles at random (lower md.phi)"
            ),
            MdError::BoxTooSmall {
                axis,
                length,
                needed,
                by_impurity,
            } => write!(
                f,
                "the box is {length:.3} sigma along {axis}, below the {needed:.3} sigma of three cells: \
                 raise run.particles or lower geometry.h{}",
                if *by_impurity {
                    " (the cells are as wide as the impurity-gas contact distance, set by impurity.omega)"
                } else {
                    ""
                }
            ),
        }
    }
}

impl std::error::Error for MdError {}

/// Up to three cells along one axis: their coordinates, and for each its periodic image
/// along the axis as a digit of an image code (`Md::images`): 0 for a plain neighbour, 1
/// (times the axis's stride 1, 3 or 9) for the image below the box edge, whose partners are
/// reached with r_i − r_j + L, 2 (times the stride) for the one above (− L). So the minimum
/// image is found once per cell, not once per candidate.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct Span {
    at: [u32; 3],
    image: [u8; 3],
    len: u8,
}

impl Span {
    const EMPTY: Span = Span {
        at: [0; 3],
        image: [0; 3],
        len: 0,
    };

    fn one(at: usize, image: u8) -> Span {
        Span {
            at: [at as u32; 3],
            image: [image; 3],
            len: 1,
        }
    }

    /// This span followed by the cells of `more`.
    fn then(mut self, more: &Span) -> Span {
        for (x, image) in more.cells() {
            self.at[usize::from(self.len)] = x as u32;
            self.image[usize::from(self.len)] = image;
            self.len += 1;
        }
        self
    }

    /// How many cells (at most 3, which lets the compiler drop the bounds checks of `cell`).
    #[inline(always)]
    fn len(&self) -> usize {
        usize::from(self.len).min(3)
    }

    /// The coordinate and image digit of the `a`-th cell.
    #[inline(always)]
    fn cell(&self, a: usize) -> (usize, u8) {
        (self.at[a] as usize, self.image[a])
    }

    /// The cells in order. The hot loop of `Md::gather` indexes with `len` and `cell`
    /// instead: this iterator is built on the stack and read back at once, a store-forwarding
    /// stall (`perf annotate`: 7% of the scan).
    fn cells(&self) -> impl Iterator<Item = (usize, u8)> + '_ {
        (0..self.len()).map(|a| self.cell(a))
    }
}

/// The image code of a cell beyond the edge of the box along `axis` (`up`: above it).
fn image_code(axis: usize, up: bool) -> u8 {
    (1 + u8::from(up)) * [1, 3, 9][axis]
}

/// The neighbour cells of every cell coordinate along one axis, computed once: the 3 cells
/// around it (offsets 0, −1, +1; wrapped around a periodic axis with the shift of the image,
/// cut at a wall, only the cell itself along an unused axis) and the single cell below and
/// above it (the layer a crossing adds; empty beyond a wall).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Neighbours {
    around: Vec<Span>,
    sides: Vec<[Span; 2]>,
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
    /// Cell lists: the first particle of each cell, and the next particle of each particle's
    /// cell (a small array, mostly in cache, unlike the particles). With cubes, only while
    /// the particles are placed (empty after).
    head: Vec<u32>,
    next: Vec<u32>,
    /// The cube registration (`Neighbourhood::Cubes`).
    cubes: Option<Cubes>,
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
    rng: Rng,
    collisions: u64,
    impurity_collisions: u64,
    tc_collisions: u64,
    events: u64,
    /// Σ over collisions of r_ij·Δp_i (collision virial), for the pressure.
    virial: f64,
    next_sample: f64,
    next_kick: f64,
    /// Case I: the white noise's running averages, per layer of cells along y.
    noise: Option<WhiteNoise>,
    /// The gas energy lost in each layer of cells since the last kick.
    pending_loss: Vec<f64>,
}

/// A collision of i and j after `delay`, found once for the pair: the best (delay, partner) of
/// each keeps it if it is earlier.
#[inline(always)]
fn keep_earlier(best: &mut [(f64, u32)], i: usize, j: u32, delay: f64) {
    if delay < best[i].0 {
        best[i] = (delay, j);
    }
    if delay < best[j as usize].0 {
        best[j as usize] = (delay, i as u32);
    }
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

/// Time until two spheres at separation `dr` with relative velocity `dv` touch at distance
/// `contact`: ∞ if they miss or move apart, 0 if they already overlap and approach.
///
/// Written without branches on the outcome (about half the candidates move apart, at random):
/// the root is computed always and discarded by a select.
#[inline]
fn contact_delay(dr: [f64; 3], dv: [f64; 3], contact: f64) -> f64 {
    let b = dot(dr, dv);
    let gap = dot(dr, dr) - contact * contact;
    let disc = b * b - dot(dv, dv) * gap;
    let t = gap / (disc.max(0.0).sqrt() - b);
    let hits = (b < 0.0) & (disc >= 0.0);
    std::hint::select_unpredictable(hits, t.max(0.0), f64::INFINITY)
}

#[inline]
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn normal(rng: &mut Rng) -> f64 {
    StandardNormal.sample(rng)
}

fn uniform(rng: &mut Rng) -> f64 {
    use rand::Rng as _;
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

impl Md {
    /// Place the particles at random without overlap, Maxwellian velocities at T = 1 (or the
    /// mean wall temperature for slabs), and predict every event.
    pub fn new(setup: MdSetup) -> Result<Self, MdError> {
        let d = setup.dim.get() as usize;
        let unit_volume = match setup.dim {
            Dim::Three => std::f64::consts::PI / 6.0,
            Dim::Two => std::f64::consts::PI / 4.0,
        };
        let volume = setup.gas as f64 * unit_volume / setup.phi;
        let length = match setup.height {
            Some(h) => {
                let side = if d == 3 { (volume / h).sqrt() } else { volume / h };
                [side, h, if d == 3 { side } else { 0.0 }]
            }
            None => {
                let side = volume.powf(1.0 / d as f64);
                [side, side, if d == 3 { side } else { 0.0 }]
            }
        };
        let kinds = [
            Kind { mass: 1.0, radius: 0.5 },
            Kind {
                mass: setup.mu,
                radius: 0.5 * setup.omega,
            },
        ];
        let contact = if setup.impurity_alpha.is_some() {
            1f64.max(setup.omega)
        } else {
            1f64.max(0.5 * (1.0 + setup.omega))
        };
        let density = (setup.gas + setup.impurities) as f64 / volume;
        let target = (setup.cell_occupancy / density).powf(1.0 / d as f64).max(contact);
        let mut cells = [1usize; 3];
        let mut width = [1.0; 3];
        let periodic_y = setup.boundary == Boundary::Periodic;
        for k in 0..d {
            // Cells of about `target`, but at least 3 along a periodic axis (a narrow box gets
            // cells narrower than the occupancy asks, down to a contact distance), and at most
            // 2^16 − 1 (cell coordinates are u16): wider cells beyond.
            let periodic = k != 1 || periodic_y;
            let preferred = (length[k] / target).floor() as usize;
            let narrowest = (length[k] / contact).floor() as usize;
            let least = if periodic { 3 } else { 1 };
            cells[k] = preferred.max(least.min(narrowest)).clamp(1, u16::MAX as usize);
            if periodic && cells[k] < 3 {
                return Err(MdError::BoxTooSmall {
                    axis: ["x", "y", "z"][k],
                    length: length[k],
                    needed: 3.0 * contact,
                    by_impurity: contact > 1.0,
                });
            }
            width[k] = length[k] / cells[k] as f64;
        }
        let n = setup.gas + setup.impurities;
        let total_cells = cells[0] * cells[1] * cells[2];
        let mut rng = Rng::seed_from_u64(setup.seed);
        for _ in 0..setup.stream {
            rng.long_jump();
        }
        let mut md = Md {
            kinds,
            length,
            cells,
            width,
            neighbours: std::array::from_fn(|_| Neighbours {
                around: Vec::new(),
                sides: Vec::new(),
            }),
            images: [[0.0; 3]; 27],
            p: Vec::with_capacity(n),
            plan: Vec::with_capacity(n),
            count: vec![0; n],
            head: vec![NONE; total_cells],
            next: vec![NONE; n],
            cubes: None,
            calendar: EventCalendar::new(n),
            wrap: [true, periodic_y, d == 3],
            image: [0.0; 3],
            half_image: [0.0; 3],
            period: [0.0; 3],
            inv_period: [0.0; 3],
            contact: [[0.0; 2]; 2],
            scratch: Vec::new(),
            now: 0.0,
            rng,
            collisions: 0,
            impurity_collisions: 0,
            tc_collisions: 0,
            events: 0,
            virial: 0.0,
            next_sample: f64::INFINITY,
            next_kick: setup.kicks.map_or(f64::INFINITY, |k| k.interval),
            noise: setup
                .kicks
                .map(|k| WhiteNoise::new(k.memory, vec![0.0; cells[1]], vec![0.0; cells[1]])),
            pending_loss: vec![0.0; cells[1]],
            setup,
        };
        md.contact = md.contact_table();
        md.neighbours = [0, 1, 2].map(|axis| md.neighbours_along(axis));
        md.images = md.images();
        md.image = [0, 1, 2].map(|k| if md.wrap[k] { md.length[k] } else { f64::INFINITY });
        md.half_image = md.image.map(|l| 0.5 * l);
        md.period = [0, 1, 2].map(|k| if md.wrap[k] { md.length[k] } else { 0.0 });
        md.inv_period = md.period.map(|l| if l > 0.0 { 1.0 / l } else { 0.0 });
        md.place()?;
        if md.setup.neighbourhood == Neighbourhood::Cubes {
            md.register_cubes(contact);
        }
        md.predict_all();
        md.calendar.settle();
        Ok(md)
    }

    fn dims(&self) -> usize {
        self.setup.dim.get() as usize
    }

    /// Contact distance σ_ab of each pair of kinds, negative for pairs that do not collide.
    fn contact_table(&self) -> [[f64; 2]; 2] {
        let s = |a, b| self.pair_contact(a, b).map_or(-1.0, |(s, _)| s);
        [[s(0, 0), s(0, 1)], [s(1, 0), s(1, 1)]]
    }

    fn pair_contact(&self, a: u8, b: u8) -> Option<(f64, f64)> {
        let s = self.kinds[a as usize].radius + self.kinds[b as usize].radius;
        match (a, b) {
            (0, 0) => Some((s, self.setup.alpha)),
            (1, 1) => self.setup.impurity_alpha.map(|al| (s, al)),
            _ => Some((s, self.setup.alpha0)),
        }
    }

    /// The starting flow u_x at height y: between moving walls (Case II) the steady state's
    /// profile, u_x linear in T (linear in y between walls at one temperature), as the DSMC
    /// engine starts; 0 between walls at rest and in a periodic box. Started at rest, the shear
    /// flow took longer to grow than a short warmup, whose calibration then saw little heating.
    fn start_flow(&self, y: f64) -> f64 {
        match self.setup.boundary {
            Boundary::Walls { bottom, top } => {
                let share = if bottom.temperature != top.temperature {
                    (self.start_temperature(y) - bottom.temperature) / (top.temperature - bottom.temperature)
                } else {
                    y / self.length[1] + 0.5
                };
                bottom.speed + (top.speed - bottom.speed) * share
            }
            Boundary::Periodic => 0.0,
        }
    }

    /// The starting temperature at height y: between walls, the uniform-heat-flux profile
    /// (T^{3/2} linear in y, FORMULAS.md sec. 5) that the steady state has; otherwise 1.
    fn start_temperature(&self, y: f64) -> f64 {
        match self.setup.boundary {
            Boundary::Walls { bottom, top } if bottom.temperature != top.temperature => {
                let (a, b) = (bottom.temperature.powf(1.5), top.temperature.powf(1.5));
                (0.5 * (a + b) + (b - a) * y / self.length[1]).powf(2.0 / 3.0)
            }
            Boundary::Walls { bottom, .. } => bottom.temperature,
            Boundary::Periodic => 1.0,
        }
    }

    /// A height with density ∝ 1/T(y) for the starting profile (√T uniform between the wall
    /// values), or uniform.
    fn start_height(&mut self) -> f64 {
        let u = uniform(&mut self.rng);
        match self.setup.boundary {
            Boundary::Walls { bottom, top } if bottom.temperature != top.temperature => {
                let root = bottom.temperature.sqrt() + u * (top.temperature.sqrt() - bottom.temperature.sqrt());
                let (a, b) = (bottom.temperature.powf(1.5), top.temperature.powf(1.5));
                (root.powi(3) - 0.5 * (a + b)) / (b - a) * self.length[1]
            }
            _ => (u - 0.5) * self.length[1],
        }
    }

    /// Random sequential insertion with a cell-list overlap check; between walls the heights
    /// follow the uniform-heat-flux density profile, and velocities are Maxwellian at the local
    /// temperature of that profile.
    fn place(&mut self) -> Result<(), MdError> {
        let d = self.dims();
        let wanted = self.setup.gas + self.setup.impurities;
        for i in 0..wanted {
            let kind = u8::from(i >= self.setup.gas);
            let radius = self.kinds[kind as usize].radius;
            let mut placed = false;
            for _ in 0..10_000 {
                let mut r = [0.0; 3];
                for (k, rk) in r.iter_mut().enumerate().take(d) {
                    *rk = uniform(&mut self.rng) * self.length[k];
                }
                r[1] = self.start_height();
                if let Boundary::Walls { .. } = self.setup.boundary {
                    let half = 0.5 * self.length[1] - radius;
                    if r[1].abs() >= half {
                        continue;
                    }
                }
                self.p.push(Particle {
                    r,
                    t: 0.0,
                    v: [0.0; 3],
                    kind,
                });
                let at = self.cell_coords(r);
                if self.overlaps(i, at) {
                    self.p.pop();
                    continue;
                }
                self.plan.push(Plan::new(at));
                self.insert(i);
                placed = true;
                break;
            }
            if !placed {
                return Err(MdError::Placement {
                    phi: self.setup.phi,
                    placed: i,
                    wanted,
                });
            }
            let y = self.p[i].r[1];
            let scale = (self.start_temperature(y) / self.kinds[kind as usize].mass).sqrt();
            for k in 0..d {
                self.p[i].v[k] = scale * normal(&mut self.rng);
            }
            self.p[i].v[0] += self.start_flow(y);
        }
        Ok(())
    }

    fn overlaps(&self, i: usize, at: [usize; 3]) -> bool {
        let mut hit = false;
        self.for_neighbours(at, |j| {
            if j != i {
                if let Some((s, _)) = self.pair_contact(self.p[i].kind, self.p[j].kind) {
                    let dr = self.separation(self.p[i].r, self.p[j].r);
                    if dot(dr, dr) < s * s {
                        hit = true;
                    }
                }
            }
        });
        hit
    }

    fn cell_coords(&self, r: [f64; 3]) -> [usize; 3] {
        let mut c = [0usize; 3];
        let origin = [0.0, -0.5 * self.length[1], 0.0];
        for k in 0..self.dims() {
            c[k] = (((r[k] - origin[k]) / self.width[k]).floor().max(0.0) as usize).min(self.cells[k] - 1);
        }
        c
    }

    fn cell_index(&self, c: [usize; 3]) -> usize {
        (c[2] * self.cells[1] + c[1]) * self.cells[0] + c[0]
    }

    /// Put i at the head of the list of its cell (`plan[i].at`).
    fn insert(&mut self, i: usize) {
        let c = self.cell_index(self.plan[i].at());
        self.next[i] = self.head[c];
        self.head[c] = i as u32;
    }

    /// Unlink i from its cell's list (a walk along a list of about `cell_occupancy` particles).
    fn remove(&mut self, i: usize) {
        let c = self.cell_index(self.plan[i].at());
        let after = self.next[i];
        if self.head[c] == i as u32 {
            self.head[c] = after;
            return;
        }
        let mut j = self.head[c] as usize;
        while self.next[j] != i as u32 {
            j = self.next[j] as usize;
        }
        self.next[j] = after;
    }

    /// The shift of r_i − r_j for each image code (digit per axis: 0 none, 1 +L, 2 −L).
    fn images(&self) -> [[f64; 3]; 27] {
        std::array::from_fn(|code| {
            let digits = [code % 3, code / 3 % 3, code / 9];
            [0, 1, 2].map(|k| [0.0, self.length[k], -self.length[k]][digits[k]])
        })
    }

    fn neighbours_along(&self, axis: usize) -> Neighbours {
        let n = self.cells[axis];
        let wrap = self.wrap[axis] && n > 1;
        let sides: Vec<[Span; 2]> = (0..n)
            .map(|c| {
                let below = if c > 0 {
                    Span::one(c - 1, 0)
                } else if wrap {
                    Span::one(n - 1, image_code(axis, false))
                } else {
                    Span::EMPTY
                };
                let above = if c + 1 < n {
                    Span::one(c + 1, 0)
                } else if wrap {
                    Span::one(0, image_code(axis, true))
                } else {
                    Span::EMPTY
                };
                [below, above]
            })
            .collect();
        // Offsets 0, −1, +1: the cell, then its sides.
        let around = sides
            .iter()
            .enumerate()
            .map(|(c, [below, above])| Span::one(c, 0).then(below).then(above))
            .collect();
        Neighbours { around, sides }
    }

    /// The 3^d block of cells around the cell at `at`.
    #[inline(always)]
    fn block(&self, at: [usize; 3]) -> [&Span; 3] {
        let [x, y, z] = &self.neighbours;
        [&x.around[at[0]], &y.around[at[1]], &z.around[at[2]]]
    }

    /// The layer of the block around the cell at `at` on the `up` side along `axis`: the
    /// cells that became neighbours by a crossing into it (none beyond a wall).
    #[inline]
    fn layer(&self, at: [usize; 3], axis: usize, up: bool) -> [&Span; 3] {
        let mut block = self.block(at);
        block[axis] = &self.neighbours[axis].sides[at[axis]][usize::from(up)];
        block
    }

    /// Write the particles of the cells in `block` to the front of `buf` and return how many
    /// there are, prefetching each as it is found so that their cache misses overlap.
    ///
    /// The lists are walked breadth-first and without branches on what is read: first the
    /// head of every cell, then the next particle of every particle found, round by round,
    /// each entry written always and kept only if it is a particle. So the loads of one round
    /// are independent of each other and overlap, instead of waiting each on a mispredicted
    /// "is this cell empty" branch. `buf` needs room for every particle plus one.
    #[inline(always)]
    fn gather(&self, block: [&Span; 3], buf: &mut [Candidate]) -> usize {
        let [xs, ys, zs] = block;
        let mut len = 0;
        for a in 0..zs.len() {
            let (z, sz) = zs.cell(a);
            for b in 0..ys.len() {
                let (y, sy) = ys.cell(b);
                let row = (z * self.cells[1] + y) * self.cells[0];
                for c in 0..xs.len() {
                    let (x, sx) = xs.cell(c);
                    // Written always, kept only if the cell is not empty: no branch.
                    let j = self.head[row + x];
                    buf[len] = Candidate {
                        j,
                        image: u32::from(sx + sy + sz),
                    };
                    len += usize::from(j != NONE);
                }
            }
        }
        // Round by round, the successors of the particles found in the last round.
        let mut round = 0;
        while round < len {
            let end = len;
            for k in round..end {
                let c = buf[k];
                prefetch(&self.p[c.j as usize]);
                let j = self.next[c.j as usize];
                buf[len] = Candidate { j, image: c.image };
                len += usize::from(j != NONE);
            }
            round = end;
        }
        len
    }

    /// The reused candidate buffer, with the room `gather` needs: every particle once, plus
    /// the one entry written past the last kept (give it back to `scratch` after use).
    fn take_scratch(&mut self) -> Vec<Candidate> {
        let mut buf = std::mem::take(&mut self.scratch);
        buf.resize(self.p.len() + 1, Candidate { j: NONE, image: 0 });
        buf
    }

    /// Call `f` for every particle in the 3^d cells around the cell at `at`.
    fn for_neighbours(&self, at: [usize; 3], mut f: impl FnMut(usize)) {
        let [xs, ys, zs] = self.block(at);
        for (z, _) in zs.cells() {
            for (y, _) in ys.cells() {
                for (x, _) in xs.cells() {
                    let mut j = self.head[self.cell_index([x, y, z])];
                    while j != NONE {
                        f(j as usize);
                        j = self.next[j as usize];
                    }
                }
            }
        }
    }

    /// `d` (a separation along axis `k`) moved to its minimum image, by arithmetic only
    /// (the sign of a separation is random): `period` is 0 along a bounded or unused axis.
    #[inline(always)]
    fn nearest_image(&self, d: f64, k: usize) -> f64 {
        d - self.period[k] * cubes::nearest(d * self.inv_period[k])
    }

    /// r_a − r_b with the minimum-image convention along the periodic axes.
    #[inline]
    fn separation(&self, a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        let mut dr = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
        for (x, (l, half)) in dr.iter_mut().zip(self.image.iter().zip(self.half_image)) {
            if *x > half {
                *x -= l;
            } else if *x < -half {
                *x += l;
            }
        }
        dr
    }

    fn position_at(&self, i: usize, time: f64) -> [f64; 3] {
        let dt = time - self.p[i].t;
        let (r, v) = (self.p[i].r, self.p[i].v);
        [r[0] + v[0] * dt, r[1] + v[1] * dt, r[2] + v[2] * dt]
    }

    /// The earliest collision of i (at `now`) with one of `candidates`: (time, partner,
    /// partner's velocity-change counter), or (∞, NONE, 0).
    #[inline(always)]
    fn best_collision<const CUBES: bool>(&self, i: usize, candidates: &mut [Candidate]) -> (f64, u32, u16) {
        let mut best = (f64::INFINITY, NONE);
        self.for_each_contact::<CUBES>(i, candidates, |j, delay| {
            if delay < best.0 {
                best = (delay, j);
            }
        });
        self.found(best)
    }

    /// Call `f(j, delay)` for every candidate j that i (at `now`) would touch after `delay`,
    /// in the order of `candidates` (which it reorders).
    ///
    /// Two passes: the first keeps (at the front of `candidates`) those that i approaches on
    /// a course that touches, without a division or a root; the second takes the contact time
    /// of those only, a small fraction in a dilute gas. The kept ones get the same arithmetic
    /// as in a single pass, so the result is the same to the last bit.
    ///
    /// With cubes (`CUBES`) the candidates carry no image code: the minimum image is taken
    /// per candidate (positions stay in the box, so one period at most).
    #[inline(always)]
    fn for_each_contact<const CUBES: bool>(&self, i: usize, candidates: &mut [Candidate], mut f: impl FnMut(u32, f64)) {
        let pi = self.p[i];
        let contact = self.contact[pi.kind as usize];
        let relative = |c: Candidate| self.relative::<CUBES>(&pi, contact, c);
        let mut kept = 0;
        for k in 0..candidates.len() {
            let c = candidates[k];
            let (dr, dv, s) = relative(c);
            // i itself is among the candidates of its block: dr = dv = 0, b = 0, never kept.
            let b = dot(dr, dv);
            let disc = b * b - dot(dv, dv) * (dot(dr, dr) - s * s);
            candidates[kept] = c;
            kept += usize::from((b < 0.0) & (disc >= 0.0) & (s >= 0.0));
        }
        for &c in &candidates[..kept] {
            let (dr, dv, s) = relative(c);
            f(c.j, contact_delay(dr, dv, s));
        }
    }

    /// Separation r_i − r_j at `now` (minimum image: by the candidate's image code, or with
    /// cubes per candidate), relative velocity and contact distance (negative for kinds that
    /// pass through each other) of i (`pi`, at `now`) and candidate `c`.
    #[inline(always)]
    fn relative<const CUBES: bool>(&self, pi: &Particle, contact: [f64; 2], c: Candidate) -> ([f64; 3], [f64; 3], f64) {
        // Cubes' candidates carry no image code.
        let shift = if CUBES { [0.0; 3] } else { self.images[c.image as usize] };
        let pj = &self.p[c.j as usize];
        let dt = self.now - pj.t;
        // Written out: `[0, 1, 2].map(..)` here compiled to a call (callgrind: `try_map`).
        let dr = |k: usize| {
            let d = pi.r[k] + shift[k] - (pj.r[k] + pj.v[k] * dt);
            if CUBES {
                self.nearest_image(d, k)
            } else {
                d
            }
        };
        let dr = [dr(0), dr(1), dr(2)];
        let dv = [pi.v[0] - pj.v[0], pi.v[1] - pj.v[1], pi.v[2] - pj.v[2]];
        (dr, dv, contact[pj.kind as usize])
    }

    /// A collision found `delay` after `now` with `partner`, as the plan stores it.
    fn found(&self, (delay, partner): (f64, u32)) -> (f64, u32, u16) {
        if partner == NONE {
            (f64::INFINITY, NONE, 0)
        } else {
            (self.now + delay, partner, self.count[partner as usize])
        }
    }

    /// The earliest collision of i with the particles of the 3^d block around its cell, or
    /// (`Some((axis, up))`) of the layer a crossing added.
    fn scan(&mut self, i: usize, layer: Option<(usize, bool)>) -> (f64, u32, u16) {
        let mut found = self.take_scratch();
        let at = self.plan[i].at();
        let cells = match layer {
            None => self.block(at),
            Some((axis, up)) => self.layer(at, axis, up),
        };
        let len = self.gather(cells, &mut found);
        let best = self.best_collision::<false>(i, &mut found[..len]);
        self.scratch = found;
        best
    }

    /// Whether i's stored collision is still valid: its partner has not changed velocity since
    /// (or there was no partner in reach, which stays true until i's own velocity changes).
    fn collision_valid(&self, i: usize) -> bool {
        let plan = &self.plan[i];
        plan.partner == NONE || self.count[plan.partner as usize] == plan.partner_count
    }

    fn set_collision(&mut self, i: usize, (time, partner, count): (f64, u32, u16)) {
        let plan = &mut self.plan[i];
        plan.coll_time = time;
        plan.partner = partner;
        plan.partner_count = count;
    }

    /// Predict the next event of particle i (which must be at `now`) against all 3^d cells
    /// (cubes: against the particles registered in its cells).
    #[inline(always)]
    fn predict<const CUBES: bool>(&mut self, i: usize) {
        debug_assert_eq!(self.p[i].t, self.now);
        let best = if CUBES { self.scan_cubes(i) } else { self.scan(i, None) };
        self.set_collision(i, best);
        self.schedule::<CUBES>(i, None);
    }

    /// Predict every particle again, all at `now` (at the start, and after a kick changed every
    /// velocity). Each pair of neighbours is evaluated once, from the particle whose cell the
    /// other's precedes in the forward half of its block (`forward`), and counts for both: half
    /// the work of predicting each particle on its own.
    fn predict_all(&mut self) {
        if self.cubes.is_some() {
            self.predict_all_cubes();
            return;
        }
        let n = self.p.len();
        let mut best = vec![(f64::INFINITY, NONE); n];
        let mut found = self.take_scratch();
        for i in 0..n {
            debug_assert_eq!(self.p[i].t, self.now);
            let len = self.forward(i, &mut found);
            self.for_each_contact::<false>(i, &mut found[..len], |j, delay| keep_earlier(&mut best, i, j, delay));
        }
        self.scratch = found;
        self.schedule_all::<false>(best);
    }

    /// Store each particle's best collision (delay, partner) and schedule its next event.
    fn schedule_all<const CUBES: bool>(&mut self, best: Vec<(f64, u32)>) {
        for (i, b) in best.into_iter().enumerate() {
            self.set_collision(i, self.found(b));
            self.schedule::<CUBES>(i, None);
        }
    }

    /// The particles of the forward half of i's block, written to the front of `buf`: those
    /// after i in its own cell's list, and those of the 13 (d = 3; 4 in d = 2) neighbour cells
    /// whose offset (dz, dy, dx) is positive in that order of precedence. Of two neighbours,
    /// exactly one is in the other's forward half (a periodic axis has at least 3 cells).
    fn forward(&self, i: usize, buf: &mut [Candidate]) -> usize {
        let mut len = 0;
        let mut j = self.next[i];
        while j != NONE {
            buf[len] = Candidate { j, image: 0 };
            len += 1;
            j = self.next[j as usize];
        }
        let at = self.plan[i].at();
        let own = at.map(|c| Span::one(c, 0));
        let around = self.block(at);
        let above = [0, 1, 2].map(|k| &self.neighbours[k].sides[at[k]][1]);
        for part in [
            [around[0], around[1], above[2]],
            [around[0], above[1], &own[2]],
            [above[0], &own[1], &own[2]],
        ] {
            len += self.gather(part, &mut buf[len..]);
        }
        len
    }

    /// After a crossing along `axis`: only the new layer of cells can hold new partners; the
    /// stored collision stays (if still valid, otherwise everything is predicted again).
    fn predict_after_crossing(&mut self, i: usize, axis: usize, up: bool) {
        if !self.collision_valid(i) {
            self.predict::<false>(i);
            return;
        }
        let candidate = self.scan(i, Some((axis, up)));
        if candidate.0 < self.plan[i].coll_time {
            self.set_collision(i, candidate);
        }
        self.schedule::<false>(i, None);
    }

    /// The earliest of i's stored collision, cell crossing (cubes: a cube's entry into a
    /// cell; `just`: the axis of the one at `now`) and wall collision.
    #[inline(always)]
    fn schedule<const CUBES: bool>(&mut self, i: usize, just: Option<usize>) {
        use std::hint::select_unpredictable as select;
        let valid = self.plan[i].partner != NONE && self.collision_valid(i);
        let mut best = select(valid, self.plan[i].coll_time, f64::INFINITY);
        let mut event = select(valid, Event::Collision, Event::None);
        if CUBES {
            (best, event) = self.next_entry(i, just, (best, event));
        } else {
            (best, event) = self.next_crossing(i, (best, event));
        }
        let (r, v) = (self.p[i].r, self.p[i].v);
        if let Boundary::Walls { .. } = self.setup.boundary {
            let half = 0.5 * self.length[1] - self.kinds[self.p[i].kind as usize].radius;
            let top = v[1] > 0.0;
            let edge = select(top, half, -half);
            let t = select(v[1] != 0.0, self.now + ((edge - r[1]) / v[1]).max(0.0), f64::INFINITY);
            let first = t <= best;
            best = select(first, t, best);
            event = select(first, Event::Wall { top }, event);
        }
        self.plan[i].event = event;
        self.calendar.update(i, best);
    }

    /// The earlier of `(best, event)` and i's next crossing into another cell.
    #[inline(always)]
    fn next_crossing(&self, i: usize, (mut best, mut event): (f64, Event)) -> (f64, Event) {
        use std::hint::select_unpredictable as select;
        let cc = self.plan[i].at();
        let (r, v) = (self.p[i].r, self.p[i].v);
        let origin = [0.0, -0.5 * self.length[1], 0.0];
        // The signs of the velocity components are random: selects, not branches.
        for k in 0..self.dims() {
            let up = v[k] > 0.0;
            let edge = origin[k] + (cc[k] + usize::from(up)) as f64 * self.width[k];
            let t = select(v[k] != 0.0, self.now + ((edge - r[k]) / v[k]).max(0.0), f64::INFINITY);
            let earlier = t < best;
            best = select(earlier, t, best);
            event = select(earlier, Event::Cross { axis: k as u8, up }, event);
        }
        (best, event)
    }

    /// Bring particle i to `now`, counting its plane crossings in the block (gas only).
    fn sync(&mut self, i: usize, block: &mut Option<&mut Block>) {
        let dt = self.now - self.p[i].t;
        if dt == 0.0 {
            return;
        }
        let old = self.p[i].r[1];
        for k in 0..3 {
            self.p[i].r[k] += self.p[i].v[k] * dt;
        }
        if self.cubes.is_some() {
            self.wrap_into_box(i);
        }
        self.p[i].t = self.now;
        if self.p[i].kind == 0 {
            if let Some(b) = block.as_deref_mut() {
                let lam = self.setup.mean_free_path;
                b.cross_between(old / lam, self.p[i].r[1] / lam, self.p[i].v, self.weight());
            }
        }
    }

    /// Weight of a gas particle in the sampler's fluxes: h/N in mean free paths.
    fn weight(&self) -> f64 {
        self.length[1] / self.setup.mean_free_path / self.setup.gas as f64
    }

    fn slab_of(&self, y: f64) -> usize {
        (((y + 0.5 * self.length[1]) / self.width[1]).floor().max(0.0) as usize).min(self.cells[1] - 1)
    }

    /// When sampling starts at `now`: at once, or in Case I midway between two kicks. Between
    /// kicks the moments fall by a fraction ζΔt and each kick restores them: a sawtooth whose
    /// value midway is its mean over the interval (to second order in ζΔt). Sampled at the
    /// kicks (where the driver cuts a run into stretches, and every `sample_interval` of two
    /// kicks after), T was biased by ±ζΔt/2 and χ by ±(μ/χ − 1)ζΔt/2, + just after a kick and
    /// − just before one (which of the two depended on the rounding of the sampling times):
    /// +0.15% in χ at α = α0 = 0.9, μ = 2, −0.7% at α = 0.7, μ = 4, and +1.0% there sampling
    /// every kick.
    fn first_sample(&self) -> f64 {
        match self.setup.kicks {
            Some(kicks) => {
                let midway = self.next_kick - 0.5 * kicks.interval;
                if midway >= self.now {
                    midway
                } else {
                    midway + kicks.interval
                }
            }
            None => self.now,
        }
    }

    /// Process events up to time `end` (σ/√(T−/m) units); sample into `block` if given.
    pub fn advance_to(&mut self, end: f64, block: Option<&mut Block>) {
        if self.cubes.is_some() {
            self.run_events::<true>(end, block);
        } else {
            self.run_events::<false>(end, block);
        }
    }

    /// `advance_to` for one neighbourhood (`CUBES`), its calls inlined (a function of its
    /// own for each).
    #[inline(never)]
    fn run_events<const CUBES: bool>(&mut self, end: f64, mut block: Option<&mut Block>) {
        let start = self.now;
        if block.is_none() {
            self.next_sample = f64::INFINITY;
        } else if self.next_sample == f64::INFINITY || self.next_sample < self.now {
            self.next_sample = self.first_sample();
        }
        loop {
            let (i, t) = self.calendar.min();
            let global = end.min(self.next_sample).min(self.next_kick);
            if t > global {
                self.now = global;
                if global == self.next_kick {
                    self.kick(&mut block);
                    continue;
                }
                if global == self.next_sample {
                    if let Some(b) = block.as_deref_mut() {
                        self.sample(b);
                    }
                    self.next_sample += self.setup.sample_interval;
                    continue;
                }
                break;
            }
            self.now = t;
            self.events += 1;
            // Bring the likely next particle into the cache while this event is processed.
            if let Some(next) = self.calendar.runner_up() {
                prefetch(&self.plan[next]);
                prefetch(&self.p[next]);
            }
            match self.plan[i].event {
                Event::Collision => {
                    let j = self.plan[i].partner as usize;
                    if !self.collision_valid(i) {
                        self.sync(i, &mut block);
                        self.predict::<CUBES>(i);
                    } else {
                        self.sync(i, &mut block);
                        self.sync(j, &mut block);
                        self.collide(i, j, &mut block);
                        self.predict::<CUBES>(i);
                        self.predict::<CUBES>(j);
                    }
                }
                Event::Cross { axis, up } => {
                    self.sync(i, &mut block);
                    if CUBES {
                        self.enter(i, axis as usize);
                    } else {
                        self.cross(i, axis as usize, up);
                        self.predict_after_crossing(i, axis as usize, up);
                    }
                }
                Event::Wall { top } => {
                    self.sync(i, &mut block);
                    self.wall(i, top, &mut block);
                    self.predict::<CUBES>(i);
                }
                Event::None => {
                    self.sync(i, &mut block);
                    self.predict::<CUBES>(i);
                }
            }
        }
        if let Some(b) = block {
            b.time += (self.now - start) / self.setup.mean_free_path;
        }
        // The replica may go on in another thread (as after `new`).
        self.calendar.settle();
    }

    fn collide(&mut self, i: usize, j: usize, block: &mut Option<&mut Block>) {
        let (ki, kj) = (self.p[i].kind, self.p[j].kind);
        let (s, mut alpha) = self.pair_contact(ki, kj).expect("colliding kinds");
        if self.now - self.plan[i].last < self.setup.tc || self.now - self.plan[j].last < self.setup.tc {
            alpha = 1.0;
            self.tc_collisions += 1;
        }
        let dr = self.separation(self.p[i].r, self.p[j].r);
        let dist = dot(dr, dr).sqrt();
        let n = [dr[0] / dist, dr[1] / dist, dr[2] / dist];
        let dv = [
            self.p[i].v[0] - self.p[j].v[0],
            self.p[i].v[1] - self.p[j].v[1],
            self.p[i].v[2] - self.p[j].v[2],
        ];
        let vn = dot(n, dv);
        let (mi, mj) = (self.kinds[ki as usize].mass, self.kinds[kj as usize].mass);
        let reduced = mi * mj / (mi + mj);
        let impulse = -(1.0 + alpha) * reduced * vn;
        let before = [dot(self.p[i].v, self.p[i].v), dot(self.p[j].v, self.p[j].v)];
        for (k, nk) in n.iter().enumerate() {
            self.p[i].v[k] += impulse / mi * nk;
            self.p[j].v[k] -= impulse / mj * nk;
        }
        let lost = 0.5 * (1.0 - alpha * alpha) * reduced * vn * vn;
        self.virial += s * impulse;
        self.count[i] = self.count[i].wrapping_add(1);
        self.count[j] = self.count[j].wrapping_add(1);
        self.plan[i].last = self.now;
        self.plan[j].last = self.now;
        if ki == 0 && kj == 0 {
            self.collisions += 1;
            // The energy lost is shared by the slabs (and bins) of the two particles.
            for k in [i, j] {
                let slab = self.slab_of(self.p[k].r[1]);
                self.pending_loss[slab] += 0.5 * lost;
            }
            if let Some(b) = block.as_deref_mut() {
                let lam = self.setup.mean_free_path;
                for k in [i, j] {
                    let bin = b.geometry.bin(self.p[k].r[1] / lam);
                    b.cooling[bin] += 0.5 * lost * self.weight();
                }
                b.collisions += 1;
                // Collisional transfer through the planes between the two centres: the
                // momentum the upper particle received and half the difference of the energy
                // changes (the energy lost is counted in the cooling above).
                let gain = [
                    0.5 * (dot(self.p[i].v, self.p[i].v) - before[0]),
                    0.5 * (dot(self.p[j].v, self.p[j].v) - before[1]),
                ];
                let (lower, upper, sign) = if self.p[i].r[1] < self.p[j].r[1] {
                    (i, j, -1.0)
                } else {
                    (j, i, 1.0)
                };
                let dp_up = n.map(|nk| sign * impulse * nk);
                let (lo, up) = if upper == i { (1, 0) } else { (0, 1) };
                b.transfer_between(
                    self.p[lower].r[1] / lam,
                    self.p[upper].r[1] / lam,
                    dp_up,
                    0.5 * (gain[up] - gain[lo]),
                    self.weight(),
                );
            }
        } else {
            self.impurity_collisions += 1;
        }
    }

    fn cross(&mut self, i: usize, axis: usize, up: bool) {
        self.remove(i);
        let mut cc = self.plan[i].at();
        let n = self.cells[axis];
        if up {
            cc[axis] += 1;
            if cc[axis] == n {
                cc[axis] = 0;
                self.p[i].r[axis] -= self.length[axis];
            }
        } else if cc[axis] == 0 {
            cc[axis] = n - 1;
            if axis != 1 || self.setup.boundary == Boundary::Periodic {
                self.p[i].r[axis] += self.length[axis];
            }
        } else {
            cc[axis] -= 1;
        }
        self.plan[i].at = cc.map(|x| x as u16);
        self.insert(i);
    }

    fn wall(&mut self, i: usize, top: bool, block: &mut Option<&mut Block>) {
        let Boundary::Walls { bottom, top: upper } = self.setup.boundary else {
            return;
        };
        let wall = if top { upper } else { bottom };
        let kind = self.p[i].kind as usize;
        let mass = self.kinds[kind].mass;
        let scale = (wall.temperature / mass).sqrt();
        let normal_speed = scale * (-2.0 * (1.0 - uniform(&mut self.rng)).ln()).sqrt();
        let old = self.p[i].v;
        let mut v = [
            wall.speed + scale * normal(&mut self.rng),
            if top { -normal_speed } else { normal_speed },
            0.0,
        ];
        if self.dims() == 3 {
            v[2] = scale * normal(&mut self.rng);
        }
        let half = 0.5 * self.length[1] - self.kinds[kind].radius;
        self.p[i].r[1] = if top { half } else { -half };
        self.p[i].v = v;
        self.count[i] = self.count[i].wrapping_add(1);
        if kind == 0 {
            if let Some(b) = block.as_deref_mut() {
                let w = self.weight();
                let plane = if top { b.geometry.bins } else { 0 };
                let sign = if top { 1.0 } else { -1.0 };
                b.cross(plane, sign, old, w);
                b.cross(plane, -sign, v, w);
            }
        }
    }

    /// Case I kicks to every particle, then every prediction again.
    fn kick(&mut self, block: &mut Option<&mut Block>) {
        let Some(kicks) = self.setup.kicks else { return };
        let n = self.p.len();
        for i in 0..n {
            self.sync(i, block);
        }
        let d = self.dims();
        let mut occupied = vec![0.0; self.cells[1]];
        for p in self.p.iter().filter(|p| p.kind == 0) {
            occupied[self.slab_of(p.r[1])] += 1.0;
        }
        let noise = self.noise.as_mut().expect("kicks have their noise");
        let sd = noise.update(&self.pending_loss, occupied.into_iter(), d as f64);
        self.pending_loss.fill(0.0);
        for i in 0..n {
            let s = sd[self.slab_of(self.p[i].r[1])];
            let gain = forcing::kick(&mut self.p[i].v, s, d, &mut self.rng);
            self.count[i] = self.count[i].wrapping_add(1);
            if self.p[i].kind == 0 {
                if let Some(b) = block.as_deref_mut() {
                    let bin = b.geometry.bin(self.p[i].r[1] / self.setup.mean_free_path);
                    b.forcing[bin] += gain * self.weight();
                }
            }
        }
        self.predict_all();
        self.next_kick += kicks.interval;
    }

    fn sample(&self, block: &mut Block) {
        let lam = self.setup.mean_free_path;
        for i in 0..self.p.len() {
            let y = self.position_at(i, self.now)[1] / lam;
            if self.p[i].kind == 0 {
                block.add_gas(y, self.p[i].v);
            } else {
                block.add_impurity(y, self.p[i].v);
            }
        }
        block.gas_particle_snapshots += self.setup.gas as f64;
        block.impurity_particle_snapshots += self.setup.impurities as f64;
    }

    /// Current time (σ/√(T−/m) units).
    pub fn time(&self) -> f64 {
        self.now
    }

    /// Gas–gas collisions.
    pub fn collisions(&self) -> u64 {
        self.collisions
    }

    /// Collisions involving an impurity.
    pub fn impurity_collisions(&self) -> u64 {
        self.impurity_collisions
    }

    /// Collisions made elastic by the TC model.
    pub fn tc_collisions(&self) -> u64 {
        self.tc_collisions
    }

    /// Events processed (collisions, cell crossings, wall collisions, invalidated predictions).
    pub fn events(&self) -> u64 {
        self.events
    }

    /// Box lengths.
    pub fn box_lengths(&self) -> [f64; 3] {
        self.length
    }

    /// Cells per axis.
    pub fn cells(&self) -> [usize; 3] {
        self.cells
    }

    /// Σ r_ij·Δp_i over all collisions so far.
    pub fn virial(&self) -> f64 {
        self.virial
    }

    /// Velocities of all particles (gas first, then impurities).
    pub fn velocities(&self) -> Vec<[f64; 3]> {
        self.p.iter().map(|p| p.v).collect()
    }

    /// Positions of all particles at the current time.
    pub fn positions(&self) -> Vec<[f64; 3]> {
        (0..self.p.len()).map(|i| self.position_at(i, self.now)).collect()
    }

    /// All particles now, for `snapshots.xyz`.
    pub fn snapshot(&self) -> granseg_core::Snapshot {
        let tau = self.setup.mean_free_path / granseg_core::params::mean_speed_cold();
        let particles = self
            .positions()
            .into_iter()
            .zip(&self.p)
            .map(|(r, p)| granseg_core::SnapshotParticle {
                kind: p.kind,
                radius: self.kinds[p.kind as usize].radius,
                r,
                v: p.v,
            })
            .collect();
        granseg_core::Snapshot {
            time: self.now / tau,
            lengths: self.length,
            periodic: self.wrap,
            particles,
        }
    }

    /// Kinetic energy and momentum of all particles.
    pub fn energy_momentum(&self) -> (f64, [f64; 3]) {
        let mut e = 0.0;
        let mut momentum = [0.0; 3];
        for particle in &self.p {
            let m = self.kinds[particle.kind as usize].mass;
            e += 0.5 * m * dot(particle.v, particle.v);
            for (pk, vk) in momentum.iter_mut().zip(particle.v) {
                *pk += m * vk;
            }
        }
        (e, momentum)
    }

    /// The smallest gap |r_ij| − σ_ij over all colliding pairs (negative: an overlap).
    pub fn smallest_gap(&self) -> f64 {
        // Cell lists of the positions now, built afresh: the check does not rely on the
        // neighbourhood the engine keeps.
        let pos = self.positions();
        let at: Vec<[usize; 3]> = pos.iter().map(|&r| self.cell_of_position(r)).collect();
        let mut head = vec![NONE; self.cells.iter().product()];
        let mut next = vec![NONE; pos.len()];
        for (i, &c) in at.iter().enumerate() {
            let c = self.cell_index(c);
            next[i] = head[c];
            head[c] = i as u32;
        }
        let mut gap = f64::INFINITY;
        for i in 0..pos.len() {
            let [xs, ys, zs] = self.block(at[i]);
            for (z, _) in zs.cells() {
                for (y, _) in ys.cells() {
                    for (x, _) in xs.cells() {
                        let mut j = head[self.cell_index([x, y, z])];
                        while j != NONE {
                            let jj = j as usize;
                            if jj > i {
                                if let Some((s, _)) = self.pair_contact(self.p[i].kind, self.p[jj].kind) {
                                    let dr = self.separation(pos[i], pos[jj]);
                                    gap = gap.min(dot(dr, dr).sqrt() - s);
                                }
                            }
                            j = next[jj];
                        }
                    }
                }
            }
        }
        gap
    }

    fn cell_of_position(&self, r: [f64; 3]) -> [usize; 3] {
        let mut r = r;
        for k in 0..self.dims() {
            if k != 1 || self.setup.boundary == Boundary::Periodic {
                r[k] = r[k].rem_euclid(self.length[k]);
                if k == 1 {
                    r[1] = (r[1] + 0.5 * self.length[1]).rem_euclid(self.length[1]) - 0.5 * self.length[1];
                }
            }
        }
        self.cell_coords(r)
    }

    /// Move the walls along x. Panics on a speed that is not finite: a particle leaving the
    /// wall would carry it and cross cells without end at one instant.
    pub fn set_wall_speeds(&mut self, u_plus: f64, u_minus: f64) {
        assert!(
            u_plus.is_finite() && u_minus.is_finite(),
            "wall speeds must be finite: U+ = {u_plus}, U- = {u_minus}"
        );
        if let Boundary::Walls { bottom, top } = &mut self.setup.boundary {
            top.speed = u_plus;
            bottom.speed = u_minus;
        }
    }

    /// (U+, U−).
    pub fn wall_speeds(&self) -> (f64, f64) {
        match self.setup.boundary {
            Boundary::Walls { bottom, top } => (top.speed, bottom.speed),
            Boundary::Periodic => (0.0, 0.0),
        }
    }

    pub fn setup(&self) -> &MdSetup {
        &self.setup
    }
}

impl Md {
    /// Replica `replica` of a slab run: φ, h in mean free paths, walls at T− = 1 and T+,
    /// kicks for Case I; times of the input (in mean free times τ̄) converted to σ units.
    pub fn from_params(params: &granseg_core::Parameters, replica: usize) -> Result<Self, MdError> {
        use granseg_core::FlowCase;
        let md = &params.md;
        let m = &params.mechanics;
        let lambda = md.mean_free_path(m.dim);
        let tau = lambda / granseg_core::params::mean_speed_cold();
        let (u_plus, u_minus) = params.walls.initial();
        Md::new(MdSetup {
            dim: m.dim,
            gas: params.particles,
            impurities: md.impurities,
            phi: md.phi,
            height: Some(params.h * lambda),
            boundary: Boundary::Walls {
                bottom: Wall {
                    temperature: 1.0,
                    speed: u_minus,
                },
                top: Wall {
                    temperature: params.t_ratio,
                    speed: u_plus,
                },
            },
            alpha: m.alpha,
            alpha0: m.alpha0,
            mu: m.mu,
            omega: m.omega,
            impurity_alpha: md.impurity_alpha,
            tc: md.tc * tau,
            cell_occupancy: md.cell_occupancy,
            neighbourhood: Neighbourhood::for_phi(md.phi),
            kicks: (params.case == FlowCase::I).then_some(Kicks {
                interval: md.kick_interval * tau,
                memory: md.forcing_memory,
            }),
            mean_free_path: lambda,
            sample_interval: md.sample_interval * tau,
            seed: params.seed,
            stream: replica,
        })
    }
}

impl granseg_core::Replica for Md {
    fn run_collisions(
        &mut self,
        per_particle: f64,
        mut block: Option<&mut Block>,
        counter: Option<&std::sync::atomic::AtomicU64>,
    ) {
        let target = self.collisions + (0.5 * per_particle * self.setup.gas as f64).round() as u64;
        let chunk = self.setup.mean_free_path / granseg_core::params::mean_speed_cold();
        while self.collisions < target {
            let before = self.collisions;
            // A tenth of a mean free time per chunk keeps the overshoot of the target small.
            let end = self.now + 0.1 * chunk;
            self.advance_to(end, block.as_deref_mut());
            if let Some(c) = counter {
                c.fetch_add(self.collisions - before, std::sync::atomic::Ordering::Relaxed);
            }
        }
    }
    fn set_wall_speeds(&mut self, u_plus: f64, u_minus: f64) {
        Md::set_wall_speeds(self, u_plus, u_minus);
    }
    fn wall_speeds(&self) -> (f64, f64) {
        Md::wall_speeds(self)
    }
    fn collisions(&self) -> u64 {
        self.collisions
    }
    fn impurity_collisions(&self) -> u64 {
        self.impurity_collisions
    }
    fn work(&self) -> f64 {
        self.events as f64
    }
    fn time(&self) -> f64 {
        self.now / self.setup.mean_free_path
    }
    fn counters(&self) -> Vec<granseg_core::Counter> {
        use granseg_core::Counter::{Count, Size};
        vec![
            Count("events", self.events as f64),
            Count("tc_collisions", self.tc_collisions as f64),
            // In σ, unlike the summary's lengths in mean free paths: the names say so.
            Size("box_x_sigma", self.length[0]),
            Size("box_y_sigma", self.length[1]),
            Size("box_z_sigma", self.length[2]),
            Size("cells_x", self.cells[0] as f64),
            Size("cells_y", self.cells[1] as f64),
            Size("cells_z", self.cells[2] as f64),
        ]
    }
    fn snapshot(&self) -> Option<granseg_core::Snapshot> {
        Some(Md::snapshot(self))
    }
    fn save(&self) -> Vec<u8> {
        postcard::to_stdvec(self).expect("an MD replica always serialises")
    }
}

impl Md {
    /// A replica from the bytes of [`granseg_core::Replica::save`]: positions, velocities,
    /// plans, cell lists, the event calendar and the RNG, so that it goes on exactly as the
    /// saved one would have.
    pub fn restore(bytes: &[u8]) -> Result<Self, postcard::Error> {
        postcard::from_bytes(bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A slab between thermal walls with impurities (which pass through each other) and
    /// white-noise kicks, d = 3 or 2, a few collisions per particle in.
    fn slab(dim: Dim, seed: u64, neighbourhood: Neighbourhood) -> Md {
        let wall = |temperature| Wall {
            temperature,
            speed: 0.0,
        };
        let mut md = Md::new(MdSetup {
            dim,
            gas: 3000,
            impurities: 300,
            phi: 0.05,
            height: Some(20.0),
            boundary: Boundary::Walls {
                bottom: wall(1.0),
                top: wall(3.0),
            },
            alpha: 0.9,
            alpha0: 0.8,
            mu: 2.0,
            omega: 1.5,
            impurity_alpha: None,
            tc: 1e-5,
            cell_occupancy: 0.6,
            neighbourhood,
            kicks: Some(Kicks {
                interval: 0.3,
                memory: 10.0,
            }),
            mean_free_path: 1.0,
            sample_interval: f64::INFINITY,
            seed,
            stream: 0,
        })
        .expect("placement");
        md.advance_to(5.0, None);
        md
    }

    /// Between walls moving at U− = −2 and U+ = +2 at one temperature, the gas starts with
    /// the Couette profile u_x = 4y/L_y: over the upper quarter of the box (~750 of 3000
    /// particles, thermal spread 1 per component) its mean is 1.5, to 4 standard errors ~0.15.
    #[test]
    fn moving_walls_start_the_flow_profile() {
        let wall = |speed| Wall {
            temperature: 1.0,
            speed,
        };
        let md = Md::new(MdSetup {
            dim: Dim::Three,
            gas: 3000,
            impurities: 1,
            phi: 0.05,
            height: Some(20.0),
            boundary: Boundary::Walls {
                bottom: wall(-2.0),
                top: wall(2.0),
            },
            alpha: 0.9,
            alpha0: 0.9,
            mu: 1.0,
            omega: 1.0,
            impurity_alpha: None,
            tc: 1e-5,
            cell_occupancy: 0.6,
            neighbourhood: Neighbourhood::Lists,
            kicks: None,
            mean_free_path: 1.0,
            sample_interval: f64::INFINITY,
            seed: 4,
            stream: 0,
        })
        .expect("placement");
        let quarter = 0.25 * md.length[1];
        let upper: Vec<f64> = md.p.iter().filter(|p| p.r[1] > quarter).map(|p| p.v[0]).collect();
        let mean = upper.iter().sum::<f64>() / upper.len() as f64;
        let tolerance = 4.0 / (upper.len() as f64).sqrt();
        assert!(
            (mean - 1.5).abs() < tolerance,
            "mean u_x {mean} over {} particles",
            upper.len()
        );
    }

    /// The same partners, counters and events; the contact times differ only by rounding
    /// (a pair's separation is r_i − r_j from one side and r_j − r_i from the other, and a
    /// grazing contact amplifies its last bits): at most 7.4e-14 of the delay here, bounded
    /// at 1e-12.
    /// The predictions made for all particles at once (each pair once, at the start and at
    /// every kick) are those of predicting each particle on its own against its whole block
    /// (cubes: against the particles registered in its cells): the same partner, and the
    /// same time but for the last bits (the pair's time is computed from the other side).
    #[test]
    fn predicting_all_at_once_equals_predicting_each() {
        let cases = [(Dim::Three, 1), (Dim::Two, 2)];
        for (neighbourhood, (dim, seed)) in [Neighbourhood::Lists, Neighbourhood::Cubes]
            .into_iter()
            .flat_map(|nb| cases.map(|c| (nb, c)))
        {
            let mut all = slab(dim, seed, neighbourhood);
            for i in 0..all.p.len() {
                all.sync(i, &mut None);
            }
            let mut each = all.clone();
            all.predict_all();
            for i in 0..each.p.len() {
                match neighbourhood {
                    Neighbourhood::Lists => each.predict::<false>(i),
                    Neighbourhood::Cubes => each.predict::<true>(i),
                }
            }
            let mut partners = 0;
            for (a, e) in all.plan.iter().zip(&each.plan) {
                assert_eq!(a.partner, e.partner);
                assert_eq!(a.partner_count, e.partner_count);
                if a.partner != NONE {
                    partners += 1;
                    let scale = (a.coll_time - all.now).abs().max(1e-12);
                    assert!((a.coll_time - e.coll_time).abs() <= 1e-12 * scale, "{a:?} {e:?}");
                }
                assert_eq!(a.event, e.event);
            }
            assert!(partners > all.p.len() / 10, "{partners} particles with a partner");
        }
    }
}
