//! The slab solver. One time step Δt (move–collide splitting):
//!
//! 1. free flight of gas and impurities, with diffuse reflection at y = ±h/2 (the exact
//!    kinetic fluxes through the sampling planes are counted here);
//! 2. a counting sort of each species into collision cells;
//! 3. gas–gas collisions, Bird's no-time-counter scheme: per cell ½N_c(N_c−1)·k·g_max·Δt
//!    candidate pairs, each accepted with probability g/g_max;
//! 4. impurity–gas collisions, the same scheme with N0_c·N_c pairs and the impurity's
//!    cross-section ((1+ω)/2)^{d−1}; the gas does not feel them (Boltzmann–Lorentz). Steps
//!    3 and 4 are one: in each cell the impurities' candidates are spread evenly among the
//!    gas's, so that an impurity meets the gas at every stage of the step's cooling, as the
//!    gas's own collisions do. Had they all come after the gas's, an impurity would see a gas
//!    a fraction ζΔt/2 colder than the gas sees itself, and an impurity identical to the gas
//!    would be colder than it by about as much (docs/VALIDATION.md);
//! 5. Case I: the white noise of `granseg_core::forcing`, a kick every step, each collision
//!    cell a slab: Gaussian kicks of variance s_c² = ξ_c²Δt per velocity component for every
//!    particle of cell c, both species alike, with s_c² = 2L̄_c/(d N̄_c) from running averages
//!    (memory `forcing_memory` steps) of the gas energy lost there per step and of its
//!    occupation;
//! 6. sampling at mid-flight positions y + v_yΔt/2 (the velocities of the coming flight);
//!    in Case I before the kick at every other sampling step and after it at the others:
//!    between kicks the moments of each species fall by its fraction of the step's loss and
//!    the kick restores them, and sampled after the kicks only, χ would be biased by
//!    (μ/χ − 1)ζΔt/2, as in the MD engine.
//!
//! Units: λ̄ = 1 (so n̄σ^{d−1} is [`Dim::mean_free_path_factor`]), T− = 1, m = 1; the
//! candidate rate per pair is k = σ_T n̄ h/(N Δy_c) = cells/(√2 N) for both d = 2 and 3.

use crate::collision::{gas_pair, impact, relative, tracer};
use crate::walls::Wall;
use granseg_core::forcing::{self, WhiteNoise};
use granseg_core::random::{below, normal, stream, uniform, Xoshiro};
use granseg_core::{Block, FlowCase, Parameters};
use granseg_theory::{Dim, LtuProfile};
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicU64, Ordering};

/// The particles of one species, with their cell sort.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Species {
    /// Mass in units of the gas mass.
    pub mass: f64,
    pub y: Vec<f64>,
    pub v: Vec<[f64; 3]>,
    #[serde(skip)]
    cell: Vec<u32>,
    #[serde(skip)]
    order: Vec<u32>,
    #[serde(skip)]
    start: Vec<u32>,
}

impl Species {
    fn new(mass: f64) -> Self {
        Species {
            mass,
            y: Vec::new(),
            v: Vec::new(),
            cell: Vec::new(),
            order: Vec::new(),
            start: Vec::new(),
        }
    }

    pub fn len(&self) -> usize {
        self.y.len()
    }

    pub fn is_empty(&self) -> bool {
        self.y.is_empty()
    }

    /// Particles of cell c, as a range of `order`.
    #[inline]
    fn range(&self, c: usize) -> (usize, usize) {
        (self.start[c] as usize, self.start[c + 1] as usize)
    }

    /// Counting sort of the particles by `cell` into `order` (the free flight has already
    /// counted each cell's occupation into `start[c + 1]`).
    fn sort(&mut self, cells: usize) {
        let n = self.len();
        self.order.resize(n, 0);
        for c in 0..cells {
            self.start[c + 1] += self.start[c];
        }
        let mut next: Vec<u32> = self.start[..cells].to_vec();
        for (i, &c) in self.cell.iter().enumerate() {
            let slot = &mut next[c as usize];
            self.order[*slot as usize] = i as u32;
            *slot += 1;
        }
    }
}

impl Species {
    /// Store the particles in cell order (after [`Species::sort`]), so that the random pair
    /// picks of the collision step stay within a small stretch of memory. Positions drift by
    /// less than a cell per step, so this pays even when done every few steps.
    fn reorder(&mut self) {
        let y: Vec<f64> = self.order.iter().map(|&i| self.y[i as usize]).collect();
        let v: Vec<[f64; 3]> = self.order.iter().map(|&i| self.v[i as usize]).collect();
        let cell: Vec<u32> = self.order.iter().map(|&i| self.cell[i as usize]).collect();
        self.y = y;
        self.v = v;
        self.cell = cell;
        for (k, o) in self.order.iter_mut().enumerate() {
            *o = k as u32;
        }
    }
}

/// Steps between two reorderings of the particle arrays by cell.
const REORDER_EVERY: u64 = 16;

/// The constants of the free flight.
#[derive(Debug, Clone, Copy)]
struct Flight {
    half: f64,
    dt: f64,
    /// The acceleration along −y (0: straight flights).
    gravity: f64,
    inv_width: f64,
    last_cell: usize,
    dim: Dim,
    bottom: Wall,
    top: Wall,
}

/// A DSMC replica: the whole state, serialisable for checkpoints (RNG state included).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Dsmc {
    dim: Dim,
    h: f64,
    cells: usize,
    dt: f64,
    /// The acceleration along −y, `geometry.gravity`.
    gravity: f64,
    /// Moments are sampled every this many steps.
    sample_every: u64,
    alpha: f64,
    /// M(1+α0): the impurity's velocity change per unit impact vector.
    tracer_kick: f64,
    /// ((1+ω)/2)^{d−1}: impurity–gas over gas–gas cross-section.
    cross_section: f64,
    /// k = cells/(√2 N): candidates per pair per unit relative speed and time.
    pair_rate: f64,
    pub gas: Species,
    pub impurities: Species,
    g_max: Vec<f64>,
    g_max0: Vec<f64>,
    remainder: Vec<f64>,
    remainder0: Vec<f64>,
    /// Case I: the white noise's running averages, per cell (a kick every step).
    forcing: Option<WhiteNoise>,
    bottom: Wall,
    top: Wall,
    /// The gas's random stream, and the impurities' own (2^128 draws ahead): the gas never
    /// draws a number that depends on the impurities, so it runs the same whatever their
    /// number or state (Boltzmann–Lorentz: the gas does not feel them).
    rng: Xoshiro,
    tracer_rng: Xoshiro,
    time: f64,
    steps: u64,
    collisions: u64,
    impurity_collisions: u64,
    #[serde(skip)]
    cell_loss: Vec<f64>,
}

impl Dsmc {
    /// Replica `replica` of the run: initial state drawn from the uniform-heat-flux profiles of
    /// the theory (T^{3/2} linear in y, n ∝ 1/T, Case II flow linear in T), Maxwellian
    /// velocities, with the random stream `replica` of the seed.
    pub fn new(params: &Parameters, replica: usize) -> Self {
        let rng = stream(params.seed, replica);
        let m = &params.mechanics;
        let (u_plus, u_minus) = params.walls.initial();
        let cells = params.dsmc.cells;
        let h = params.h;
        let mut engine = Dsmc {
            dim: m.dim,
            h,
            cells,
            dt: params.dsmc.time_step,
            gravity: params.gravity,
            sample_every: params.output.sample_every as u64,
            alpha: m.alpha,
            tracer_kick: m.mass_fraction_gas() * (1.0 + m.alpha0),
            cross_section: m.cross_section_factor(),
            pair_rate: cells as f64 / (std::f64::consts::SQRT_2 * params.particles as f64),
            gas: Species::new(1.0),
            impurities: Species::new(m.mu),
            g_max: Vec::new(),
            g_max0: Vec::new(),
            remainder: vec![0.0; cells],
            remainder0: vec![0.0; cells],
            forcing: None,
            bottom: Wall {
                temperature: 1.0,
                speed: u_minus,
            },
            top: Wall {
                temperature: params.t_ratio,
                speed: u_plus,
            },
            tracer_rng: {
                let mut r = rng.clone();
                r.jump();
                r
            },
            rng,
            time: 0.0,
            steps: 0,
            collisions: 0,
            impurity_collisions: 0,
            cell_loss: Vec::new(),
        };
        let start = InitialProfile::new(params.t_ratio, h, u_minus, u_plus);
        engine.gas = start.draw(1.0, params.particles, m.dim, &mut engine.rng);
        engine.impurities = start.draw(m.mu, params.dsmc.impurities, m.dim, &mut engine.tracer_rng);
        let centre = |c: usize| -0.5 * h + (c as f64 + 0.5) * h / cells as f64;
        engine.g_max = (0..cells).map(|c| 5.0 * start.temperature(centre(c)).sqrt()).collect();
        engine.g_max0 = (0..cells)
            .map(|c| 5.0 * (start.temperature(centre(c)) * (1.0 + 1.0 / m.mu)).sqrt())
            .collect();
        if params.case == FlowCase::I {
            engine.forcing = Some(engine.initial_forcing(params, &start));
        }
        engine
    }

    /// Running averages started at the theory's noise intensity ξ²(y) (FORMULAS.md sec. 5).
    fn initial_forcing(&self, params: &Parameters, start: &InitialProfile) -> WhiteNoise {
        let count = self.cells_occupation();
        let d = self.dim.d();
        let loss = (0..self.cells)
            .map(|c| {
                let y = -0.5 * self.h + (c as f64 + 0.5) * self.h / self.cells as f64;
                let xi2 = start.noise_intensity(&params.mechanics, y);
                0.5 * d * xi2 * self.dt * count[c]
            })
            .collect();
        WhiteNoise::new(params.dsmc.forcing_memory as f64, loss, count)
    }

    fn cells_occupation(&self) -> Vec<f64> {
        let mut count = vec![0.0; self.cells];
        let inv = self.cells as f64 / self.h;
        for &y in &self.gas.y {
            count[(((y + 0.5 * self.h) * inv) as usize).min(self.cells - 1)] += 1.0;
        }
        count
    }

    /// Simulated time.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Time steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Gas–gas collisions so far.
    pub fn collisions(&self) -> u64 {
        self.collisions
    }

    /// Impurity–gas collisions so far.
    pub fn impurity_collisions(&self) -> u64 {
        self.impurity_collisions
    }

    /// (U+, U−).
    pub fn wall_speeds(&self) -> (f64, f64) {
        (self.top.speed, self.bottom.speed)
    }

    /// Move the walls along x (panics on a speed that is not finite).
    pub fn set_wall_speeds(&mut self, u_plus: f64, u_minus: f64) {
        assert!(
            u_plus.is_finite() && u_minus.is_finite(),
            "wall speeds must be finite: U+ = {u_plus}, U- = {u_minus}"
        );
        self.top.speed = u_plus;
        self.bottom.speed = u_minus;
    }

    /// Steps until `per_particle` more collisions per gas particle have happened (a pair
    /// collision counts for both particles), sampling into `block` if given. `counter`, if
    /// given, is increased by the collisions of every step (for progress reports).
    pub fn run_collisions(&mut self, per_particle: f64, mut block: Option<&mut Block>, counter: Option<&AtomicU64>) {
        let target = self.collisions + (0.5 * per_particle * self.gas.len() as f64).round() as u64;
        while self.collisions < target {
            let before = self.collisions;
            self.step(block.as_deref_mut());
            if let Some(c) = counter {
                c.fetch_add(self.collisions - before, Ordering::Relaxed);
            }
        }
    }

    /// One time step; sample into `block` if given.
    pub fn step(&mut self, mut block: Option<&mut Block>) {
        let weight = self.h / self.gas.len() as f64;
        let flight = Flight {
            half: 0.5 * self.h,
            dt: self.dt,
            gravity: self.gravity,
            inv_width: self.cells as f64 / self.h,
            last_cell: self.cells - 1,
            dim: self.dim,
            bottom: self.bottom,
            top: self.top,
        };
        match block.as_deref_mut() {
            Some(b) => fly::<true>(&mut self.gas, &flight, &mut self.rng, Some(b), weight),
            None => fly::<false>(&mut self.gas, &flight, &mut self.rng, None, weight),
        }
        fly::<false>(&mut self.impurities, &flight, &mut self.tracer_rng, None, weight);
        self.gas.sort(self.cells);
        self.impurities.sort(self.cells);
        if self.steps.is_multiple_of(REORDER_EVERY) {
            self.gas.reorder();
            self.impurities.reorder();
        }
        self.collide(block.as_deref_mut(), weight);
        let sampled = self.steps.is_multiple_of(self.sample_every);
        // Case I: the moments fall by a fraction ζΔt in the collisions and the kick restores
        // them. Sampled before the kick at every other sampling step and after it at the
        // others, they are taken at the middle of that sawtooth on average, its mean over the
        // step (to second order in ζΔt), at the cost of one sample a sampling step.
        let before_kick = self.forcing.is_some() && (self.steps / self.sample_every).is_multiple_of(2);
        if let (true, true, Some(b)) = (sampled, before_kick, block.as_deref_mut()) {
            self.sample(b);
        }
        if self.forcing.is_some() {
            self.force(block.as_deref_mut(), weight);
        }
        if let Some(b) = block {
            b.time += self.dt;
            if sampled && !before_kick {
                self.sample(b);
            }
        }
        self.time += self.dt;
        self.steps += 1;
    }

    /// Steps 3 and 4, cell by cell: the cell's gas–gas and impurity–gas candidates (Bird's
    /// no-time-counter numbers), the impurities' spread evenly among the gas's (the k-th of
    /// each kind at (k + ½)/count of the step), so that an impurity meets the gas at every
    /// stage of its cooling within the step, as a gas particle does.
    fn collide(&mut self, mut block: Option<&mut Block>, weight: f64) {
        self.cell_loss.clear();
        self.cell_loss.resize(self.cells, 0.0);
        for c in 0..self.cells {
            let (gas, tracer) = (self.gas_candidates(c), self.tracer_candidates(c));
            let (mut k, mut k0) = (0u64, 0u64);
            while k < gas || k0 < tracer {
                let gas_next =
                    k < gas && (k0 == tracer || (k as f64 + 0.5) * tracer as f64 <= (k0 as f64 + 0.5) * gas as f64);
                if gas_next {
                    self.gas_candidate(c, block.as_deref_mut(), weight);
                    k += 1;
                } else {
                    self.tracer_candidate(c);
                    k0 += 1;
                }
            }
        }
    }

    /// The gas–gas candidate pairs of cell c this step: ½N(N−1)·k·g_max·Δt, the fraction
    /// carried to the next step.
    fn gas_candidates(&mut self, c: usize) -> u64 {
        let (a, b) = self.gas.range(c);
        let n = b - a;
        if n < 2 {
            return 0;
        }
        let expected = 0.5 * (n * (n - 1)) as f64 * self.pair_rate * self.g_max[c] * self.dt + self.remainder[c];
        let candidates = expected.floor();
        self.remainder[c] = expected - candidates;
        candidates as u64
    }

    /// The impurity–gas candidate pairs of cell c this step: N0·N·k·s_ω·g_max0·Δt.
    fn tracer_candidates(&mut self, c: usize) -> u64 {
        let (a, b) = self.gas.range(c);
        let (a0, b0) = self.impurities.range(c);
        let (n, n0) = (b - a, b0 - a0);
        if n == 0 || n0 == 0 {
            return 0;
        }
        let rate = self.pair_rate * self.cross_section * self.dt;
        let expected = (n * n0) as f64 * rate * self.g_max0[c] + self.remainder0[c];
        let candidates = expected.floor();
        self.remainder0[c] = expected - candidates;
        candidates as u64
    }

    /// One gas–gas candidate of cell c, accepted with probability g/g_max.
    #[inline]
    fn gas_candidate(&mut self, c: usize, block: Option<&mut Block>, weight: f64) {
        let Dsmc {
            gas,
            rng,
            g_max,
            cell_loss,
            ..
        } = self;
        let (a, b) = gas.range(c);
        let n = b - a;
        let k1 = below(rng, n);
        let mut k2 = below(rng, n - 1);
        if k2 >= k1 {
            k2 += 1;
        }
        let (i, j) = (gas.order[a + k1] as usize, gas.order[a + k2] as usize);
        let (g, speed) = relative(&gas.v[i], &gas.v[j]);
        if speed > g_max[c] {
            g_max[c] = speed;
        }
        if uniform(rng) * g_max[c] < speed {
            let s = impact(g, self.dim, rng);
            let (vi, vj) = pair_mut(&mut gas.v, i, j);
            let loss = gas_pair(vi, vj, s, self.alpha);
            self.collisions += 1;
            cell_loss[c] += loss;
            if let Some(blk) = block {
                let bin = blk.geometry.bin(gas.y[i]);
                blk.cooling[bin] += loss * weight;
                blk.collisions += 1;
            }
        }
    }

    /// One impurity–gas candidate of cell c, accepted with probability g/g_max0; the gas does
    /// not feel it (Boltzmann–Lorentz).
    #[inline]
    fn tracer_candidate(&mut self, c: usize) {
        let Dsmc {
            gas,
            impurities,
            tracer_rng: rng,
            g_max0,
            ..
        } = self;
        let (a, b) = gas.range(c);
        let (a0, b0) = impurities.range(c);
        let i = impurities.order[a0 + below(rng, b0 - a0)] as usize;
        let j = gas.order[a + below(rng, b - a)] as usize;
        let (g, speed) = relative(&impurities.v[i], &gas.v[j]);
        if speed > g_max0[c] {
            g_max0[c] = speed;
        }
        if uniform(rng) * g_max0[c] < speed {
            let s = impact(g, self.dim, rng);
            tracer(&mut impurities.v[i], s, self.tracer_kick);
            self.impurity_collisions += 1;
        }
    }

    /// Case I white-noise kicks (step 5 of the module doc).
    fn force(&mut self, block: Option<&mut Block>, weight: f64) {
        let Some(forcing) = self.forcing.as_mut() else { return };
        let occupation = self.gas.start.windows(2).map(|w| f64::from(w[1] - w[0]));
        let sd = forcing.update(&self.cell_loss, occupation, self.dim.d());
        let components = self.dim.get() as usize;
        kick(&mut self.gas, &sd, components, &mut self.rng, block, weight);
        kick(
            &mut self.impurities,
            &sd,
            components,
            &mut self.tracer_rng,
            None,
            weight,
        );
    }

    fn sample(&self, block: &mut Block) {
        let half = 0.5 * self.h;
        let mid = |y: f64, vy: f64| (y + 0.5 * vy * self.dt).clamp(-half, half);
        for (y, v) in self.gas.y.iter().zip(&self.gas.v) {
            block.add_gas(mid(*y, v[1]), *v);
        }
        for (y, v) in self.impurities.y.iter().zip(&self.impurities.v) {
            block.add_impurity(mid(*y, v[1]), *v);
        }
        block.gas_particle_snapshots += self.gas.len() as f64;
        block.impurity_particle_snapshots += self.impurities.len() as f64;
    }
}

/// Gaussian kicks of standard deviation `sd[cell]` per velocity component; with a block, the
/// energy gained is added to its forcing profile.
fn kick(sp: &mut Species, sd: &[f64], components: usize, rng: &mut Xoshiro, mut block: Option<&mut Block>, w: f64) {
    for i in 0..sp.len() {
        let gain = forcing::kick(&mut sp.v[i], sd[sp.cell[i] as usize], components, rng);
        if let Some(b) = block.as_deref_mut() {
            let bin = b.geometry.bin(sp.y[i]);
            b.forcing[bin] += sp.mass * gain * w;
        }
    }
}

/// Two distinct elements of a slice, mutably.
#[inline]
fn pair_mut(v: &mut [[f64; 3]], i: usize, j: usize) -> (&mut [f64; 3], &mut [f64; 3]) {
    debug_assert_ne!(i, j);
    if i < j {
        let (lo, hi) = v.split_at_mut(j);
        (&mut lo[i], &mut hi[0])
    } else {
        let (lo, hi) = v.split_at_mut(i);
        (&mut hi[0], &mut lo[j])
    }
}

/// Free flight of one species over Δt with diffuse walls, straight or (with gravity) on
/// parabolas; fills `cell` and counts each cell's occupation into `start[c + 1]`. With
/// `SAMPLE`, every crossing of a sampling plane (walls included) is counted in the block with
/// weight `w`.
fn fly<const SAMPLE: bool>(sp: &mut Species, f: &Flight, rng: &mut Xoshiro, mut block: Option<&mut Block>, w: f64) {
    let n = sp.len();
    sp.cell.resize(n, 0);
    sp.start.clear();
    sp.start.resize(f.last_cell + 2, 0);
    for i in 0..n {
        let y0 = sp.y[i];
        let vy = sp.v[i][1];
        let straight = y0 + vy * f.dt;
        let y = if f.gravity != 0.0 {
            let (y, v) = parabola::<SAMPLE>(y0, sp.v[i], sp.mass, f, rng, block.as_deref_mut(), w);
            sp.v[i] = v;
            y
        } else if straight.abs() <= f.half {
            if SAMPLE {
                if let Some(b) = block.as_deref_mut() {
                    b.cross_between(y0, straight, sp.v[i], w);
                }
            }
            straight
        } else {
            let (y, v) = bounce::<SAMPLE>(y0, sp.v[i], sp.mass, f, rng, block.as_deref_mut(), w);
            sp.v[i] = v;
            y
        };
        sp.y[i] = y;
        let c = (((y + f.half) * f.inv_width) as usize).min(f.last_cell);
        sp.cell[i] = c as u32;
        sp.start[c + 1] += 1;
    }
}

/// A flight that reaches a wall: diffuse reflection, then the rest of the step (again and
/// again if a wall is reached once more). Returns the final position and velocity.
#[cold]
fn bounce<const SAMPLE: bool>(
    mut y: f64,
    mut v: [f64; 3],
    mass: f64,
    f: &Flight,
    rng: &mut Xoshiro,
    mut block: Option<&mut Block>,
    w: f64,
) -> (f64, [f64; 3]) {
    let mut t = f.dt;
    loop {
        let next = y + v[1] * t;
        if next < -f.half {
            let out = f.bottom.emit(mass, 1.0, f.dim, rng);
            if let (true, Some(b)) = (SAMPLE, block.as_deref_mut()) {
                b.cross_between(y, -f.half, v, w);
                b.cross(0, -1.0, v, w);
                b.cross(0, 1.0, out, w);
            }
            t -= (-f.half - y) / v[1];
            y = -f.half;
            v = out;
        } else if next > f.half {
            let out = f.top.emit(mass, -1.0, f.dim, rng);
            if let (true, Some(b)) = (SAMPLE, block.as_deref_mut()) {
                let top = b.geometry.bins;
                b.cross_between(y, f.half, v, w);
                b.cross(top, 1.0, v, w);
                b.cross(top, -1.0, out, w);
            }
            t -= (f.half - y) / v[1];
            y = f.half;
            v = out;
        } else {
            if let (true, Some(b)) = (SAMPLE, block.as_deref_mut()) {
                b.cross_between(y, next, v, w);
            }
            return (next, v);
        }
    }
}

/// A flight under the acceleration g along −y for Δt: exact parabolas, each wall reached at
/// its exact time and left with a diffuse reflection (again if reached once more), every
/// plane crossed counted with the velocity at that plane. Returns the final position and
/// velocity.
fn parabola<const SAMPLE: bool>(
    mut y: f64,
    mut v: [f64; 3],
    mass: f64,
    f: &Flight,
    rng: &mut Xoshiro,
    mut block: Option<&mut Block>,
    w: f64,
) -> (f64, [f64; 3]) {
    let g = f.gravity;
    let mut t = f.dt;
    loop {
        let (hit, top) = wall_time(y, v[1], g, f.half);
        if hit >= t {
            let end = (y + v[1] * t - 0.5 * g * t * t).clamp(-f.half, f.half);
            if let (true, Some(b)) = (SAMPLE, block.as_deref_mut()) {
                b.cross_parabola(y, end, v, g, t, w);
            }
            v[1] -= g * t;
            return (end, v);
        }
        let mut arriving = v;
        arriving[1] -= g * hit;
        let (out, wall_y) = if top {
            (f.top.emit(mass, -1.0, f.dim, rng), f.half)
        } else {
            (f.bottom.emit(mass, 1.0, f.dim, rng), -f.half)
        };
        if let (true, Some(b)) = (SAMPLE, block.as_deref_mut()) {
            b.cross_parabola(y, wall_y, v, g, hit, w);
            let (plane, sign) = if top { (b.geometry.bins, 1.0) } else { (0, -1.0) };
            b.cross(plane, sign, arriving, w);
            b.cross(plane, -sign, out, w);
        }
        t -= hit;
        y = wall_y;
        v = out;
    }
}

/// The first time t > 0 at which y + v_y t − g t²/2 reaches a wall at ±half, and whether it is
/// the top one (t = ∞: neither). At a wall and moving out of the slab: t = 0.
fn wall_time(y: f64, vy: f64, g: f64, half: f64) -> (f64, bool) {
    let (to_top, to_bottom) = (half - y, y + half);
    let top = if to_top <= 0.0 && vy > 0.0 {
        0.0
    } else {
        first_root(-0.5 * g, vy, -to_top)
    };
    let bottom = if to_bottom <= 0.0 && vy < 0.0 {
        0.0
    } else {
        first_root(-0.5 * g, vy, to_bottom)
    };
    if top < bottom {
        (top, true)
    } else {
        (bottom, false)
    }
}

/// The smallest root t > 0 of a t² + b t + c = 0 (a ≠ 0), or ∞; the roots in the form that
/// keeps their precision when one of them is small.
fn first_root(a: f64, b: f64, c: f64) -> f64 {
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return f64::INFINITY;
    }
    let q = -0.5 * (b + if b < 0.0 { -disc.sqrt() } else { disc.sqrt() });
    [q / a, if q != 0.0 { c / q } else { f64::NAN }]
        .into_iter()
        .filter(|t| *t > 0.0)
        .fold(f64::INFINITY, f64::min)
}

/// The initial state: the theory's uniform-heat-flux profile (uniform T = 1 if T+ = T−).
struct InitialProfile {
    profile: Option<LtuProfile>,
    t_ratio: f64,
    h: f64,
    u_minus: f64,
    u_plus: f64,
}

impl InitialProfile {
    fn new(t_ratio: f64, h: f64, u_minus: f64, u_plus: f64) -> Self {
        InitialProfile {
            profile: LtuProfile::new(t_ratio, h).ok(),
            t_ratio,
            h,
            u_minus,
            u_plus,
        }
    }

    fn temperature(&self, y: f64) -> f64 {
        self.profile.map_or(1.0, |p| p.temperature(y))
    }

    fn noise_intensity(&self, m: &granseg_theory::Mechanics, y: f64) -> f64 {
        self.profile.map_or(0.0, |p| p.noise_intensity(m, y))
    }

    /// A position with density ∝ n(y) ∝ 1/T(y): √T is uniform between √T− and √T+.
    fn position(&self, rng: &mut Xoshiro) -> f64 {
        let u = uniform(rng);
        match self.profile {
            None => (u - 0.5) * self.h,
            Some(_) => {
                let root = 1.0 + u * (self.t_ratio.sqrt() - 1.0);
                let t32 = (root * root).powf(1.5);
                let slope = (self.t_ratio.powf(1.5) - 1.0) / self.h;
                ((t32 - 0.5 * (self.t_ratio.powf(1.5) + 1.0)) / slope).clamp(-0.5 * self.h, 0.5 * self.h)
            }
        }
    }

    fn draw(&self, mass: f64, count: usize, dim: Dim, rng: &mut Xoshiro) -> Species {
        let mut sp = Species::new(mass);
        for _ in 0..count {
            let y = self.position(rng);
            let t = self.temperature(y);
            let flow = if self.t_ratio != 1.0 {
                self.u_minus + (self.u_plus - self.u_minus) * (t - 1.0) / (self.t_ratio - 1.0)
            } else {
                self.u_minus + (self.u_plus - self.u_minus) * (y / self.h + 0.5)
            };
            let scale = (t / mass).sqrt();
            let vz = if dim == Dim::Three { scale * normal(rng) } else { 0.0 };
            sp.y.push(y);
            sp.v.push([flow + scale * normal(rng), scale * normal(rng), vz]);
        }
        sp
    }
}

impl granseg_core::Replica for Dsmc {
    fn run_collisions(&mut self, per_particle: f64, block: Option<&mut Block>, counter: Option<&AtomicU64>) {
        Dsmc::run_collisions(self, per_particle, block, counter);
    }
    fn set_wall_speeds(&mut self, u_plus: f64, u_minus: f64) {
        Dsmc::set_wall_speeds(self, u_plus, u_minus);
    }
    fn wall_speeds(&self) -> (f64, f64) {
        Dsmc::wall_speeds(self)
    }
    fn collisions(&self) -> u64 {
        self.collisions
    }
    fn impurity_collisions(&self) -> u64 {
        self.impurity_collisions
    }
    fn work(&self) -> f64 {
        self.steps as f64 * (self.gas.len() + self.impurities.len()) as f64
    }
    fn time(&self) -> f64 {
        self.time
    }
    fn counters(&self) -> Vec<granseg_core::Counter> {
        vec![granseg_core::Counter::Count("steps", self.steps as f64)]
    }
    fn save(&self) -> Vec<u8> {
        postcard::to_stdvec(self).expect("a DSMC replica always serialises")
    }
}

impl Dsmc {
    /// A replica from the bytes of [`granseg_core::Replica::save`]. The cell sort that is not
    /// saved is rebuilt by the next step from the positions, so the replica goes on exactly
    /// as the saved one would have.
    pub fn restore(bytes: &[u8]) -> Result<Self, postcard::Error> {
        postcard::from_bytes(bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roots_of_the_flight_equation() {
        // t² − 3t + 2 = 0: roots 1 and 2; −t² + t = 0 from a wall: 1 (0 is not after now).
        assert_eq!(first_root(1.0, -3.0, 2.0), 1.0);
        assert_eq!(first_root(-1.0, 1.0, 0.0), 1.0);
        assert_eq!(first_root(1.0, 0.0, 1.0), f64::INFINITY);
        // Thrown up from y = 0 at v = 1 under g = 1 between walls at ±5: it turns at 0.5 and
        // falls to −5 at t = 1 + √11; with the top at 0.3 it hits it first, at 1 − √0.4.
        let (t, top) = wall_time(0.0, 1.0, 1.0, 5.0);
        assert!(!top && (t - (1.0 + 11f64.sqrt())).abs() < 1e-14, "{t}");
        let (t, top) = wall_time(0.0, 1.0, 1.0, 0.3);
        assert!(top && (t - (1.0 - 0.4f64.sqrt())).abs() < 1e-14, "{t}");
        // At the top wall moving out: now.
        assert_eq!(wall_time(5.0, 0.1, 1.0, 5.0), (0.0, true));
    }
}
