//! What changes velocities: flights, pair collisions (VGK14 eqs. 2.3, 2.17) with the TC
//! model, thermal walls, and the Case I kicks (`granseg_core::forcing`).

use super::events::Finder;
use super::{dot, Boundary, Md};
use granseg_core::forcing;
use granseg_core::random::{normal, uniform};
use granseg_core::Block;

impl Md {
    /// Bring particle i to `now` (on its parabola under gravity), counting its plane
    /// crossings in the block (gas only).
    pub(super) fn sync<F: Finder>(&mut self, i: usize, block: &mut Option<&mut Block>) {
        let dt = self.now - self.p[i].t;
        if dt == 0.0 {
            return;
        }
        let (old, v) = (self.p[i].r[1], self.p[i].v);
        for (r, vk) in self.p[i].r.iter_mut().zip(v) {
            *r += vk * dt;
        }
        let g = self.gravity();
        if g != 0.0 {
            self.p[i].r[1] -= self.fallen(dt);
            self.p[i].v[1] -= g * dt;
        }
        if F::WRAPS {
            self.wrap_into_box(i);
        }
        self.p[i].t = self.now;
        if self.p[i].kind == 0 {
            if let Some(b) = block.as_deref_mut() {
                let lam = self.setup.mean_free_path;
                let (ya, yb, w) = (old / lam, self.p[i].r[1] / lam, self.weight());
                if g == 0.0 {
                    b.cross_between(ya, yb, v, w);
                } else {
                    // In the sampler's units: lengths and times in λ̄, g in T−/(m λ̄).
                    b.cross_parabola(ya, yb, v, g * lam, dt / lam, w);
                }
            }
        }
    }

    /// Weight of a gas particle in the sampler's fluxes: h/N in mean free paths.
    #[inline]
    pub(super) fn weight(&self) -> f64 {
        self.length[1] / self.setup.mean_free_path / self.setup.gas as f64
    }

    #[inline]
    pub(super) fn slab_of(&self, y: f64) -> usize {
        (((y + 0.5 * self.length[1]) / self.width[1]).floor().max(0.0) as usize).min(self.cells[1] - 1)
    }

    pub(super) fn collide(&mut self, i: usize, j: usize, block: &mut Option<&mut Block>) {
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
            self.count_exchange([i, j], before, block);
        }
    }

    /// A gas–impurity collision's exchange: the energy the gas particle lost to the impurity
    /// (negative if it gained) joins its slab's loss, which the Case I noise makes good (the
    /// paper's thermostat keeps the gas's whole energy balance uniform), and its bin's
    /// `exchange` sum. `before` holds the pair's v² before the collision; nothing for two
    /// impurities.
    fn count_exchange(&mut self, pair: [usize; 2], before: [f64; 2], block: &mut Option<&mut Block>) {
        let Some(k) = (0..2).find(|&k| self.p[pair[k]].kind == 0) else {
            return;
        };
        let gas = pair[k];
        let lost = 0.5 * self.kinds[0].mass * (before[k] - dot(self.p[gas].v, self.p[gas].v));
        let slab = self.slab_of(self.p[gas].r[1]);
        self.pending_loss[slab] += lost;
        if let Some(b) = block.as_deref_mut() {
            let bin = b.geometry.bin(self.p[gas].r[1] / self.setup.mean_free_path);
            b.exchange[bin] += lost * self.weight();
        }
    }

    pub(super) fn wall(&mut self, i: usize, top: bool, block: &mut Option<&mut Block>) {
        let (bottom, upper) = match self.setup.boundary {
            Boundary::Walls { bottom, top } => (bottom, top),
            Boundary::Specular => return self.reflect(i, top, block),
            Boundary::Plates { .. } => return self.bounce_off_plate(i, top, block),
            Boundary::Periodic => return,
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
        self.count_at_wall(i, top, old, block);
    }

    /// A wall's exchange with gas particle i, which arrived at velocity `old` and left at
    /// its velocity now: a crossing of the wall's plane outward and one back (nothing for an
    /// impurity).
    pub(super) fn count_at_wall(&self, i: usize, top: bool, old: [f64; 3], block: &mut Option<&mut Block>) {
        if self.p[i].kind == 0 {
            if let Some(b) = block.as_deref_mut() {
                let w = self.weight();
                let plane = if top { b.geometry.bins } else { 0 };
                let sign = if top { 1.0 } else { -1.0 };
                b.cross(plane, sign, old, w);
                b.cross(plane, -sign, self.p[i].v, w);
            }
        }
    }

    /// A specular wall: v_y reversed, the particle put on the wall (its flight ended there up
    /// to round-off); the gas's crossings of the wall plane counted as at a thermal wall.
    fn reflect(&mut self, i: usize, top: bool, block: &mut Option<&mut Block>) {
        let kind = self.p[i].kind as usize;
        let old = self.p[i].v;
        let half = 0.5 * self.length[1] - self.kinds[kind].radius;
        self.p[i].r[1] = if top { half } else { -half };
        self.p[i].v[1] = -old[1];
        self.count[i] = self.count[i].wrapping_add(1);
        self.count_at_wall(i, top, old, block);
    }

    /// Case I kicks to every particle, then every prediction again.
    pub(super) fn kick<F: Finder>(&mut self, block: &mut Option<&mut Block>) {
        let Some(kicks) = self.setup.kicks else { return };
        let n = self.p.len();
        for i in 0..n {
            self.sync::<F>(i, block);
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
        F::predict_all(self);
        self.next_kick += kicks.interval;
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
            Boundary::Specular | Boundary::Plates { .. } | Boundary::Periodic => (0.0, 0.0),
        }
    }
}
