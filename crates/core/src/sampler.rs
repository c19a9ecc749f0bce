//! Time-averaged profiles in bins along y, as sums an engine adds to. One [`Block`] holds a
//! stretch of the sampling phase; blocks of all replicas are kept apart for the statistical
//! errors and summed for the profiles.
//!
//! Densities are per sampling instant (`snapshots`), fluxes and rates per unit time. Flux
//! and rate sums are pre-multiplied by the weight h/N of a simulated particle (real particles
//! per unit area in units of n̄λ̄), so that blocks of replicas of any size add up.

use serde::{Deserialize, Serialize};

/// Gas moments per bin: count, vx, vy, vz, vx², vy², vz², vx vy, v² vy, v² vx.
pub const GAS_MOMENTS: usize = 10;
/// Impurity moments per bin: count, vx, vy, vz, v², vx², vy², vz², vx vy, v² vx, v² vy
/// (lab frame: the analysis takes them about the gas's local flow).
pub const IMPURITY_MOMENTS: usize = 11;
/// Exact kinetic fluxes through the bin boundaries (lab frame): mass, x-momentum,
/// y-momentum, energy m v²/2.
pub const PLANE_FLUXES: usize = 4;

/// The bins of a slab −h/2 < y < h/2.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Geometry {
    pub h: f64,
    pub bins: usize,
}

impl Geometry {
    /// Bin width.
    pub fn width(&self) -> f64 {
        self.h / self.bins as f64
    }

    /// The bin holding y (clamped to the slab).
    #[inline]
    pub fn bin(&self, y: f64) -> usize {
        let b = ((y / self.h + 0.5) * self.bins as f64) as isize;
        b.clamp(0, self.bins as isize - 1) as usize
    }

    /// Centre of bin b.
    pub fn centre(&self, b: usize) -> f64 {
        -0.5 * self.h + (b as f64 + 0.5) * self.width()
    }

    /// Position of plane k (k = 0 is the bottom wall, k = bins the top wall).
    pub fn plane(&self, k: usize) -> f64 {
        -0.5 * self.h + k as f64 * self.width()
    }
}

/// Sums over one stretch of sampling.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Block {
    pub geometry: Geometry,
    /// Σ over sampling instants of the number of simulated gas particles.
    pub gas_particle_snapshots: f64,
    /// The same for impurities.
    pub impurity_particle_snapshots: f64,
    /// Simulated time covered (summed over replicas).
    pub time: f64,
    /// Gas–gas collisions during the block.
    pub collisions: u64,
    pub gas: Vec<[f64; GAS_MOMENTS]>,
    pub impurity: Vec<[f64; IMPURITY_MOMENTS]>,
    /// Weighted fluxes through planes 0..=bins (signed: + for upward crossings).
    pub planes: Vec<[f64; PLANE_FLUXES]>,
    /// Weighted gas energy lost in collisions, per bin.
    pub cooling: Vec<f64>,
    /// Weighted energy injected into the gas by the forcing, per bin.
    pub forcing: Vec<f64>,
    /// Weighted energy the gas lost to the impurities in their collisions, per bin (MD; zero
    /// in DSMC, whose gas does not feel the impurities).
    pub exchange: Vec<f64>,
}

impl Block {
    pub fn new(geometry: Geometry) -> Self {
        let b = geometry.bins;
        Block {
            geometry,
            gas_particle_snapshots: 0.0,
            impurity_particle_snapshots: 0.0,
            time: 0.0,
            collisions: 0,
            gas: vec![[0.0; GAS_MOMENTS]; b],
            impurity: vec![[0.0; IMPURITY_MOMENTS]; b],
            planes: vec![[0.0; PLANE_FLUXES]; b + 1],
            cooling: vec![0.0; b],
            forcing: vec![0.0; b],
            exchange: vec![0.0; b],
        }
    }

    /// One gas particle at (mid-flight) position y with velocity v.
    #[inline]
    pub fn add_gas(&mut self, y: f64, v: [f64; 3]) {
        let b = self.geometry.bin(y);
        let v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        let m = &mut self.gas[b];
        m[0] += 1.0;
        m[1] += v[0];
        m[2] += v[1];
        m[3] += v[2];
        m[4] += v[0] * v[0];
        m[5] += v[1] * v[1];
        m[6] += v[2] * v[2];
        m[7] += v[0] * v[1];
        m[8] += v2 * v[1];
        m[9] += v2 * v[0];
    }

    /// One impurity at position y with velocity v.
    #[inline]
    pub fn add_impurity(&mut self, y: f64, v: [f64; 3]) {
        let b = self.geometry.bin(y);
        let m = &mut self.impurity[b];
        let v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        m[0] += 1.0;
        m[1] += v[0];
        m[2] += v[1];
        m[3] += v[2];
        m[4] += v2;
        m[5] += v[0] * v[0];
        m[6] += v[1] * v[1];
        m[7] += v[2] * v[2];
        m[8] += v[0] * v[1];
        m[9] += v2 * v[0];
        m[10] += v2 * v[1];
    }

    /// A gas particle of weight w crossing plane k upward (`sign` = 1) or downward (−1).
    #[inline]
    pub fn cross(&mut self, k: usize, sign: f64, v: [f64; 3], w: f64) {
        let s = sign * w;
        let p = &mut self.planes[k];
        p[0] += s;
        p[1] += s * v[0];
        p[2] += s * v[1];
        p[3] += s * 0.5 * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    }

    /// Every interior plane crossed by a straight flight from ya to yb (both inside the slab).
    #[inline]
    pub fn cross_between(&mut self, ya: f64, yb: f64, v: [f64; 3], w: f64) {
        let g = self.geometry;
        let (ka, kb) = (g.bin(ya), g.bin(yb));
        if ka < kb {
            for k in ka + 1..=kb {
                self.cross(k, 1.0, v, w);
            }
        } else {
            for k in kb + 1..=ka {
                self.cross(k, -1.0, v, w);
            }
        }
    }

    /// Every interior plane crossed by a flight under the acceleration g along −y, from ya
    /// at velocity v to yb after time t (both inside the slab; yb as the engine computed it,
    /// so that the next flight starts where this one ended), each plane counted with the
    /// velocity there: on each side of the turning point at t = v_y/g the path is monotonic,
    /// and v_y² = v_y(0)² − 2g(y_k − ya). A flight that turns crosses a plane twice.
    pub fn cross_parabola(&mut self, ya: f64, yb: f64, v: [f64; 3], g: f64, t: f64, w: f64) {
        let turn = v[1] / g;
        if turn > 0.0 && turn < t {
            let apex = ya + 0.5 * v[1] * turn;
            self.cross_monotonic(ya, ya, apex, v, g, w);
            self.cross_monotonic(ya, apex, yb, v, g, w);
        } else {
            self.cross_monotonic(ya, ya, yb, v, g, w);
        }
    }

    /// The planes between `from` and `to` on a monotonic stretch of the parabola that left
    /// `y0` (the start of `cross_parabola`'s flight) at velocity v.
    fn cross_monotonic(&mut self, y0: f64, from: f64, to: f64, v: [f64; 3], g: f64, w: f64) {
        let geometry = self.geometry;
        let (ka, kb) = (geometry.bin(from), geometry.bin(to));
        let at = |k: usize, up: bool| {
            let plane = -0.5 * geometry.h + k as f64 * geometry.width();
            let speed = (v[1] * v[1] - 2.0 * g * (plane - y0)).max(0.0).sqrt();
            [v[0], if up { speed } else { -speed }, v[2]]
        };
        if ka < kb {
            for k in ka + 1..=kb {
                self.cross(k, 1.0, at(k, true), w);
            }
        } else {
            for k in kb + 1..=ka {
                self.cross(k, -1.0, at(k, false), w);
            }
        }
    }

    /// A collision between gas particles at heights ya < yb (MD) carries momentum `dp_up` and
    /// energy `de_up` upward through every plane between them (the collisional transfer
    /// part of P_{iy} and q_y, weight w).
    #[inline]
    pub fn transfer_between(&mut self, ya: f64, yb: f64, dp_up: [f64; 3], de_up: f64, w: f64) {
        let g = self.geometry;
        for k in g.bin(ya) + 1..=g.bin(yb) {
            let p = &mut self.planes[k];
            p[1] += w * dp_up[0];
            p[2] += w * dp_up[1];
            p[3] += w * de_up;
        }
    }

    /// Add another block's sums (another replica or another stretch of time).
    pub fn merge(&mut self, other: &Block) {
        assert_eq!(self.geometry, other.geometry, "blocks of different geometry");
        self.gas_particle_snapshots += other.gas_particle_snapshots;
        self.impurity_particle_snapshots += other.impurity_particle_snapshots;
        self.time += other.time;
        self.collisions += other.collisions;
        add_rows(&mut self.gas, &other.gas);
        add_rows(&mut self.impurity, &other.impurity);
        add_rows(&mut self.planes, &other.planes);
        for (mine, theirs) in [
            (&mut self.cooling, &other.cooling),
            (&mut self.forcing, &other.forcing),
            (&mut self.exchange, &other.exchange),
        ] {
            for (a, b) in mine.iter_mut().zip(theirs) {
                *a += b;
            }
        }
    }
}

fn add_rows<const K: usize>(a: &mut [[f64; K]], b: &[[f64; K]]) {
    for (ra, rb) in a.iter_mut().zip(b) {
        for (x, y) in ra.iter_mut().zip(rb) {
            *x += y;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_parabola_crosses_a_plane_twice_with_the_speed_it_has_there() {
        // From y = 0.1 at v_y = 1 under g = 1 for t = 2: up to 0.6 and back to 0.1, through
        // the plane at 0.5 (bins of 0.5 between ±5) upward and downward at |v_y| = √0.2: no
        // net mass or energy, y-momentum 2√0.2 (the weight's doing), x-momentum none.
        let mut b = Block::new(Geometry { h: 10.0, bins: 20 });
        b.cross_parabola(0.1, 0.1, [0.3, 1.0, 0.0], 1.0, 2.0, 1.0);
        let plane = b.planes[11];
        assert!(plane[0].abs() < 1e-15 && plane[1].abs() < 1e-15 && plane[3].abs() < 1e-15);
        assert!((plane[2] - 2.0 * 0.2f64.sqrt()).abs() < 1e-14, "{plane:?}");
        assert!(b.planes.iter().enumerate().all(|(k, p)| k == 11 || p == &[0.0; 4]));
    }

    #[test]
    fn bins_and_planes() {
        let g = Geometry { h: 10.0, bins: 5 };
        assert_eq!(g.bin(-5.0), 0);
        assert_eq!(g.bin(4.999), 4);
        assert_eq!(g.bin(5.0), 4);
        assert_eq!(g.bin(-1.0), 2);
        assert_eq!(g.plane(0), -5.0);
        assert_eq!(g.centre(2), 0.0);
    }

    #[test]
    fn crossings_count_signed_planes() {
        let mut b = Block::new(Geometry { h: 10.0, bins: 5 });
        b.cross_between(-4.5, 0.5, [0.0, 1.0, 0.0], 1.0); // bins 0 -> 2: planes 1, 2
        b.cross_between(0.5, -0.5, [0.0, -1.0, 0.0], 1.0); // bin 2 -> 2: none
        b.cross_between(0.5, -2.5, [0.0, -1.0, 0.0], 1.0); // bin 2 -> 1: plane 2
        let mass: Vec<f64> = b.planes.iter().map(|p| p[0]).collect();
        assert_eq!(mass, vec![0.0, 1.0, 0.0, 0.0, 0.0, 0.0]);
    }
}
