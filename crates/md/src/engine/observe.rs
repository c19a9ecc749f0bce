//! What is read off a system: samples of the moments for the sampler, snapshots, and the
//! counters and checks (energy, momentum, the smallest gap) of the tests.

use super::{dot, Boundary, Md, MdSetup, NONE};
use granseg_core::Block;

impl Md {
    pub(super) fn sample(&self, block: &mut Block) {
        let lam = self.setup.mean_free_path;
        for i in 0..self.p.len() {
            let y = self.position_at(i, self.now)[1] / lam;
            let v = self.velocity_at(i, self.now);
            if self.p[i].kind == 0 {
                block.add_gas(y, v);
            } else {
                block.add_impurity(y, v);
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

    /// Events processed (collisions, cell crossings, wall collisions, invalidated predictions).
    pub fn events(&self) -> u64 {
        self.events
    }

    /// Cells per axis.
    pub fn cells(&self) -> [usize; 3] {
        self.cells
    }

    /// The plates' work on the particles so far, Σ J·u over plate collisions (0 without
    /// plates): kinetic plus potential energy changes by this less what the plates' and the
    /// pairs' restitution dissipates.
    pub fn plate_work(&self) -> f64 {
        self.plate_work
    }

    /// Σ r_ij·Δp_i over all collisions so far.
    pub fn virial(&self) -> f64 {
        self.virial
    }

    /// Velocities of all particles at the current time (gas first, then impurities).
    pub fn velocities(&self) -> Vec<[f64; 3]> {
        (0..self.p.len()).map(|i| self.velocity_at(i, self.now)).collect()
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
            .zip(self.velocities())
            .zip(&self.p)
            .map(|((r, v), p)| granseg_core::SnapshotParticle {
                kind: p.kind,
                radius: self.kinds[p.kind as usize].radius,
                r,
                v,
            })
            .collect();
        granseg_core::Snapshot {
            time: self.now / tau,
            lengths: self.length,
            periodic: self.wrap,
            particles,
        }
    }

    /// Kinetic energy and momentum of all particles, now.
    pub fn energy_momentum(&self) -> (f64, [f64; 3]) {
        let mut e = 0.0;
        let mut momentum = [0.0; 3];
        for (particle, v) in self.p.iter().zip(self.velocities()) {
            let m = self.kinds[particle.kind as usize].mass;
            e += 0.5 * m * dot(v, v);
            for (pk, vk) in momentum.iter_mut().zip(v) {
                *pk += m * vk;
            }
        }
        (e, momentum)
    }

    /// Potential energy in the gravity field, Σ m g y now (0 without gravity).
    pub fn potential_energy(&self) -> f64 {
        let g = self.gravity();
        self.p
            .iter()
            .zip(self.positions())
            .map(|(particle, r)| self.kinds[particle.kind as usize].mass * g * r[1])
            .sum()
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

    pub(super) fn cell_of_position(&self, r: [f64; 3]) -> [usize; 3] {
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

    pub fn setup(&self) -> &MdSetup {
        &self.setup
    }
}
