//! One periodic cell without walls: the homogeneous states of the theory, solved with the
//! same collision rules and no-time-counter scheme as the slab. Density n̄ = 1 in units of
//! 1/(σ^{d−1}λ̄), so that the mean free path is λ̄ = 1.

use crate::collision::{gas_pair, impact, relative, tracer};
use granseg_core::random::{below, normal, stream, uniform, Xoshiro};
use granseg_theory::{Dim, Mechanics};

/// Gas and impurities in one homogeneous cell.
#[derive(Debug, Clone)]
pub struct HomogeneousBox {
    pub mechanics: Mechanics,
    pub gas: Vec<[f64; 3]>,
    pub impurities: Vec<[f64; 3]>,
    dt: f64,
    pair_rate: f64,
    g_max: f64,
    g_max0: f64,
    remainder: f64,
    remainder0: f64,
    rng: Xoshiro,
    /// Gas–gas collisions so far.
    pub collisions: u64,
}

impl HomogeneousBox {
    /// `particles` gas particles and `impurities` tracers, Maxwellian at T = 1 (T0 = 1), with
    /// time step `dt` in units of λ̄/√(T/m).
    pub fn new(mechanics: Mechanics, particles: usize, impurities: usize, dt: f64, seed: u64) -> Self {
        let mut rng = stream(seed, 0);
        let dim = mechanics.dim;
        let mut maxwellian = |mass: f64| {
            let s = (1.0 / mass).sqrt();
            let z = if dim == Dim::Three { s * normal(&mut rng) } else { 0.0 };
            [s * normal(&mut rng), s * normal(&mut rng), z]
        };
        let gas = (0..particles).map(|_| maxwellian(1.0)).collect();
        let impurities = (0..impurities).map(|_| maxwellian(mechanics.mu)).collect();
        HomogeneousBox {
            mechanics,
            gas,
            impurities,
            dt,
            pair_rate: 1.0 / (std::f64::consts::SQRT_2 * particles as f64),
            g_max: 6.0,
            g_max0: 6.0 * (1.0 + 1.0 / mechanics.mu).sqrt(),
            remainder: 0.0,
            remainder0: 0.0,
            rng,
            collisions: 0,
        }
    }

    /// Gas temperature T = ⟨v²⟩/d − u²/d (m = 1).
    pub fn temperature(&self) -> f64 {
        temperature(&self.gas, 1.0, self.mechanics.dim)
    }

    /// Impurity temperature T0.
    pub fn impurity_temperature(&self) -> f64 {
        temperature(&self.impurities, self.mechanics.mu, self.mechanics.dim)
    }

    /// Scale the peculiar velocities of both species about their mean velocities by `factor`
    /// (homogeneous cooling in scaled variables: the shape of the distribution, and so the
    /// largest relative speed the collision scheme expects, are unchanged).
    pub fn rescale(&mut self, factor: f64) {
        for species in [&mut self.gas, &mut self.impurities] {
            let u = mean(species);
            for v in species.iter_mut() {
                for k in 0..3 {
                    v[k] = u[k] + factor * (v[k] - u[k]);
                }
            }
        }
    }

    /// One collision step; returns the gas energy lost.
    pub fn collide(&mut self) -> f64 {
        let n = self.gas.len();
        let dim = self.mechanics.dim;
        let alpha = self.mechanics.alpha;
        let expected = 0.5 * (n * (n - 1)) as f64 * self.pair_rate * self.g_max * self.dt + self.remainder;
        let candidates = expected.floor();
        self.remainder = expected - candidates;
        let mut lost = 0.0;
        for _ in 0..candidates as u64 {
            let i = below(&mut self.rng, n);
            let mut j = below(&mut self.rng, n - 1);
            if j >= i {
                j += 1;
            }
            let (g, speed) = relative(&self.gas[i], &self.gas[j]);
            self.g_max = self.g_max.max(speed);
            if uniform(&mut self.rng) * self.g_max < speed {
                let s = impact(g, dim, &mut self.rng);
                let (vi, vj) = if i < j {
                    let (lo, hi) = self.gas.split_at_mut(j);
                    (&mut lo[i], &mut hi[0])
                } else {
                    let (lo, hi) = self.gas.split_at_mut(i);
                    (&mut hi[0], &mut lo[j])
                };
                lost += gas_pair(vi, vj, s, alpha);
                self.collisions += 1;
            }
        }
        self.collide_impurities();
        lost
    }

    fn collide_impurities(&mut self) {
        let (n, n0) = (self.gas.len(), self.impurities.len());
        if n0 == 0 {
            return;
        }
        let m = &self.mechanics;
        let kick = m.mass_fraction_gas() * (1.0 + m.alpha0);
        let expected =
            (n * n0) as f64 * self.pair_rate * m.cross_section_factor() * self.g_max0 * self.dt + self.remainder0;
        let candidates = expected.floor();
        self.remainder0 = expected - candidates;
        for _ in 0..candidates as u64 {
            let i = below(&mut self.rng, n0);
            let j = below(&mut self.rng, n);
            let (g, speed) = relative(&self.impurities[i], &self.gas[j]);
            self.g_max0 = self.g_max0.max(speed);
            if uniform(&mut self.rng) * self.g_max0 < speed {
                let s = impact(g, m.dim, &mut self.rng);
                tracer(&mut self.impurities[i], s, kick);
            }
        }
    }

    /// White-noise kicks of variance `variance` per velocity component, for both species
    /// (equal ξ²Δt); returns the gas energy injected.
    pub fn kick(&mut self, variance: f64) -> f64 {
        let s = variance.sqrt();
        let components = self.mechanics.dim.get() as usize;
        let mut gained = 0.0;
        let gas_count = self.gas.len();
        for (k, v) in self.gas.iter_mut().chain(self.impurities.iter_mut()).enumerate() {
            let mut gain = 0.0;
            for x in v.iter_mut().take(components) {
                let dv = s * normal(&mut self.rng);
                gain += *x * dv + 0.5 * dv * dv;
                *x += dv;
            }
            if k < gas_count {
                gained += gain;
            }
        }
        gained
    }

    /// Sonine coefficient a2 = (d/(d+2))⟨V⁴⟩/⟨V²⟩² − 1 of the gas.
    pub fn a2(&self) -> f64 {
        let d = self.mechanics.dim.d();
        let n = self.gas.len() as f64;
        let (mut s2, mut s4) = (0.0, 0.0);
        for v in &self.gas {
            let v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
            s2 += v2;
            s4 += v2 * v2;
        }
        d / (d + 2.0) * (s4 / n) / (s2 / n).powi(2) - 1.0
    }

    /// Time step.
    pub fn dt(&self) -> f64 {
        self.dt
    }
}

fn mean(v: &[[f64; 3]]) -> [f64; 3] {
    let n = v.len().max(1) as f64;
    let mut sum = [0.0; 3];
    for x in v {
        for k in 0..3 {
            sum[k] += x[k];
        }
    }
    sum.map(|s| s / n)
}

fn temperature(v: &[[f64; 3]], mass: f64, dim: Dim) -> f64 {
    let n = v.len() as f64;
    let mut sum = [0.0; 3];
    let mut sq = 0.0;
    for x in v {
        for k in 0..3 {
            sum[k] += x[k];
        }
        sq += x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
    }
    let u2 = (sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]) / (n * n);
    mass * (sq / n - u2) / dim.d()
}
