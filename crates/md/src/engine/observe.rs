//! What is read off a system: samples of the moments for the sampler, snapshots and counters.

use super::{Md, MdSetup};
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

    pub fn setup(&self) -> &MdSetup {
        &self.setup
    }
}
