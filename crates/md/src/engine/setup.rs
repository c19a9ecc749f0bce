//! Building a system: the box and its cells, the contact distances, and the particles placed
//! at random without overlap with the starting profiles of the uniform-heat-flux state.

use super::lists::CellLists;
use super::{dot, Boundary, Hood, Kind, Md, MdSetup, Neighbourhood, Neighbours, Particle, Plan, NONE};
use crate::calendar::EventCalendar;
use granseg_core::forcing::WhiteNoise;
use granseg_core::random::{normal, stream, uniform};
use std::fmt;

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
    /// Gravity in a box periodic along y (it would accelerate the gas without end).
    GravityWithoutWalls { gravity: f64 },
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
            MdError::GravityWithoutWalls { gravity } => write!(
                f,
                "gravity = {gravity} needs walls along y: a box periodic along y has none to hold the gas"
            ),
        }
    }
}

impl std::error::Error for MdError {}

impl Md {
    /// Place the particles at random without overlap, Maxwellian velocities at T = 1 (or the
    /// mean wall temperature for slabs), and predict every event.
    pub fn new(setup: MdSetup) -> Result<Self, MdError> {
        if setup.gravity != 0.0 && setup.boundary == Boundary::Periodic {
            return Err(MdError::GravityWithoutWalls { gravity: setup.gravity });
        }
        let d = setup.dim.get() as usize;
        let volume = setup.gas as f64 * setup.dim.unit_volume() / setup.phi;
        let length = box_lengths(&setup, volume);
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
        let periodic_y = setup.boundary == Boundary::Periodic;
        let (cells, width) = cell_grid(&setup, length, volume, contact)?;
        let n = setup.gas + setup.impurities;
        let total_cells = cells[0] * cells[1] * cells[2];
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
            // The particles are placed with cell lists, whatever the neighbourhood after.
            hood: Hood::Lists(CellLists {
                head: vec![NONE; total_cells],
                next: vec![NONE; n],
            }),
            calendar: EventCalendar::new(n),
            wrap: [true, periodic_y, d == 3],
            image: [0.0; 3],
            half_image: [0.0; 3],
            period: [0.0; 3],
            inv_period: [0.0; 3],
            contact: [[0.0; 2]; 2],
            scratch: Vec::new(),
            now: 0.0,
            rng: stream(setup.seed, setup.stream),
            collisions: 0,
            impurity_collisions: 0,
            tc_collisions: 0,
            events: 0,
            virial: 0.0,
            plate_work: 0.0,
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

    /// The larger of the plates' strokes (0 without plates): where no particle starts.
    fn plates_stroke(&self) -> f64 {
        self.plates()
            .map_or(0.0, |(bottom, top)| bottom.stroke().max(top.stroke()))
    }

    /// Whether walls bound the box along y.
    #[inline]
    pub(super) fn walled(&self) -> bool {
        self.setup.boundary != Boundary::Periodic
    }

    #[inline]
    pub(super) fn dims(&self) -> usize {
        self.setup.dim.get() as usize
    }

    /// Contact distance σ_ab of each pair of kinds, negative for pairs that do not collide.
    pub(super) fn contact_table(&self) -> [[f64; 2]; 2] {
        let s = |a, b| self.pair_contact(a, b).map_or(-1.0, |(s, _)| s);
        [[s(0, 0), s(0, 1)], [s(1, 0), s(1, 1)]]
    }

    pub(super) fn pair_contact(&self, a: u8, b: u8) -> Option<(f64, f64)> {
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
    pub(super) fn start_flow(&self, y: f64) -> f64 {
        match self.setup.boundary {
            Boundary::Walls { bottom, top } => {
                let share = if bottom.temperature != top.temperature {
                    (self.start_temperature(y) - bottom.temperature) / (top.temperature - bottom.temperature)
                } else {
                    y / self.length[1] + 0.5
                };
                bottom.speed + (top.speed - bottom.speed) * share
            }
            Boundary::Specular | Boundary::Plates { .. } | Boundary::Periodic => 0.0,
        }
    }

    /// The starting temperature at height y: between walls, the uniform-heat-flux profile
    /// (T^{3/2} linear in y, FORMULAS.md sec. 5) that the steady state has; between plates,
    /// the mean of their mean square speeds, ((A_b ω_b)² + (A_t ω_t)²)/4 (so that the start
    /// scales with the drive, as the steady state does); otherwise 1.
    pub(super) fn start_temperature(&self, y: f64) -> f64 {
        match self.setup.boundary {
            Boundary::Walls { bottom, top } if bottom.temperature != top.temperature => {
                let (a, b) = (bottom.temperature.powf(1.5), top.temperature.powf(1.5));
                (0.5 * (a + b) + (b - a) * y / self.length[1]).powf(2.0 / 3.0)
            }
            Boundary::Walls { bottom, .. } => bottom.temperature,
            Boundary::Plates { bottom, top } => {
                let square = |p: super::Plate| (p.amplitude * p.angular_frequency).powi(2);
                0.25 * (square(bottom) + square(top))
            }
            Boundary::Specular | Boundary::Periodic => 1.0,
        }
    }

    /// A height for a particle of mass `mass` in the starting profile: density ∝ 1/T(y) (√T
    /// uniform between the wall values) or uniform, and under gravity times the hydrostatic
    /// factor exp(−m g ∫dy/T) of the starting T(y), by rejection (taking ~m g h/T− draws).
    pub(super) fn start_height(&mut self, mass: f64) -> f64 {
        let g = self.gravity();
        let lowest = if g > 0.0 { -0.5 } else { 0.5 } * self.length[1];
        loop {
            let y = self.height_without_gravity();
            if g == 0.0 {
                return y;
            }
            let exponent = -mass * g * (self.start_integral(y) - self.start_integral(lowest));
            if uniform(&mut self.rng) < exponent.exp() {
                return y;
            }
        }
    }

    /// ∫dy/T(y) of the starting temperature (up to a constant): with T^{3/2} = s(y) linear,
    /// 3 s^{1/3} / s′.
    fn start_integral(&self, y: f64) -> f64 {
        match self.setup.boundary {
            Boundary::Walls { bottom, top } if bottom.temperature != top.temperature => {
                let (a, b) = (bottom.temperature.powf(1.5), top.temperature.powf(1.5));
                let s = 0.5 * (a + b) + (b - a) * y / self.length[1];
                3.0 * s.cbrt() * self.length[1] / (b - a)
            }
            _ => y / self.start_temperature(y),
        }
    }

    /// A height with density ∝ 1/T(y) for the starting profile (√T uniform between the wall
    /// values), or uniform.
    fn height_without_gravity(&mut self) -> f64 {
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
    pub(super) fn place(&mut self) -> Result<(), MdError> {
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
                r[1] = self.start_height(self.kinds[kind as usize].mass);
                if self.walled() {
                    let half = 0.5 * self.length[1] - radius - self.plates_stroke();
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

    pub(super) fn overlaps(&self, i: usize, at: [usize; 3]) -> bool {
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

    pub(super) fn cell_coords(&self, r: [f64; 3]) -> [usize; 3] {
        let mut c = [0usize; 3];
        let origin = [0.0, -0.5 * self.length[1], 0.0];
        for k in 0..self.dims() {
            c[k] = (((r[k] - origin[k]) / self.width[k]).floor().max(0.0) as usize).min(self.cells[k] - 1);
        }
        c
    }

    #[inline]
    pub(super) fn cell_index(&self, c: [usize; 3]) -> usize {
        (c[2] * self.cells[1] + c[1]) * self.cells[0] + c[0]
    }

    /// The shift of r_i − r_j for each image code (digit per axis: 0 none, 1 +L, 2 −L).
    pub(super) fn images(&self) -> [[f64; 3]; 27] {
        std::array::from_fn(|code| {
            let digits = [code % 3, code / 3 % 3, code / 9];
            [0, 1, 2].map(|k| [0.0, self.length[k], -self.length[k]][digits[k]])
        })
    }
}

/// The box of volume `volume`: `setup.height` along y (a square or a side across it), or a
/// cube (a square in d = 2); the unused length of d = 2 is 0.
fn box_lengths(setup: &MdSetup, volume: f64) -> [f64; 3] {
    let d = setup.dim.get() as usize;
    match setup.height {
        Some(h) => {
            let side = if d == 3 { (volume / h).sqrt() } else { volume / h };
            [side, h, if d == 3 { side } else { 0.0 }]
        }
        None => {
            let side = volume.powf(1.0 / d as f64);
            [side, side, if d == 3 { side } else { 0.0 }]
        }
    }
}

/// The cells of the box (of `length` and `volume`): about `cell_occupancy` particles each,
/// never narrower than the largest contact distance `contact`; their count and width along
/// each axis.
fn cell_grid(setup: &MdSetup, length: [f64; 3], volume: f64, contact: f64) -> Result<([usize; 3], [f64; 3]), MdError> {
    let d = setup.dim.get() as usize;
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
    Ok((cells, width))
}
