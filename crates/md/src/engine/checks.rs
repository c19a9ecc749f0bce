//! The checks of the tests, not of a run: kinetic energy and momentum, the potential energy
//! under gravity, and the smallest gap between two particles (compiled for this crate's
//! tests and, with the `test-support` feature, for its integration tests).

use super::{dot, Boundary, Md, NONE};

impl Md {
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
}
