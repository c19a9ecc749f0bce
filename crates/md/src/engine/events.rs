//! Predicting and processing events: contact times, each particle's next event, and the
//! event loop, compiled once for each neighbourhood (`Finder`).

use super::cubes::Cubes;
use super::lists::CellLists;
use super::{dot, prefetch, Candidate, Event, Hood, Md, Particle, NONE};
use granseg_core::Block;

/// What the event loop needs of a neighbourhood; implemented by its state's type, so that the
/// loop is compiled once for each (`Md::run_events::<F>`) from the one `Hood` the system holds.
pub(super) trait Finder {
    /// Whether positions are kept in the box along the periodic axes, the minimum image taken
    /// per candidate (cubes); otherwise it comes with the candidate's cell (`Span`).
    const WRAPS: bool;
    /// The earliest collision of i (at `now`) with every particle it could meet next.
    fn scan(md: &mut Md, i: usize) -> (f64, u32, u16);
    /// The earlier of `(best, event)` and i's next event of the neighbourhood (a crossing or a
    /// cube's entry; `just`: the axis of the one at `now`).
    fn next_move(md: &mut Md, i: usize, just: Option<usize>, best: (f64, Event)) -> (f64, Event);
    /// Process i's event of the neighbourhood along `axis`, and predict i again.
    fn moved(md: &mut Md, i: usize, axis: usize, up: bool);
    /// Predict every particle (all at `now`) again.
    fn predict_all(md: &mut Md);
}

/// A collision of i and j after `delay`, found once for the pair: the best (delay, partner) of
/// each keeps it if it is earlier.
#[inline(always)]
pub(super) fn keep_earlier(best: &mut [(f64, u32)], i: usize, j: u32, delay: f64) {
    if delay < best[i].0 {
        best[i] = (delay, j);
    }
    if delay < best[j as usize].0 {
        best[j as usize] = (delay, i as u32);
    }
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

impl Md {
    /// `d` (a separation along axis `k`) moved to its minimum image, by arithmetic only
    /// (the sign of a separation is random): `period` is 0 along a bounded or unused axis.
    #[inline(always)]
    pub(super) fn nearest_image(&self, d: f64, k: usize) -> f64 {
        d - self.period[k] * super::cubes::nearest(d * self.inv_period[k])
    }

    /// r_a − r_b with the minimum-image convention along the periodic axes.
    #[inline]
    pub(super) fn separation(&self, a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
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

    #[inline]
    pub(super) fn position_at(&self, i: usize, time: f64) -> [f64; 3] {
        let dt = time - self.p[i].t;
        let (r, v) = (self.p[i].r, self.p[i].v);
        [r[0] + v[0] * dt, r[1] + v[1] * dt - self.fallen(dt), r[2] + v[2] * dt]
    }

    #[inline]
    pub(super) fn velocity_at(&self, i: usize, time: f64) -> [f64; 3] {
        let v = self.p[i].v;
        [v[0], v[1] - self.gravity() * (time - self.p[i].t), v[2]]
    }

    /// The earliest collision of i (at `now`) with one of `candidates`: (time, partner,
    /// partner's velocity-change counter), or (∞, NONE, 0).
    #[inline(always)]
    pub(super) fn best_collision<F: Finder>(&self, i: usize, candidates: &mut [Candidate]) -> (f64, u32, u16) {
        let mut best = (f64::INFINITY, NONE);
        self.for_each_contact::<F>(i, candidates, |j, delay| {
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
    /// With cubes (`F::WRAPS`) the candidates carry no image code: the minimum image is taken
    /// per candidate (positions stay in the box, so one period at most).
    ///
    /// Compiled twice, with and without gravity (`FALL`), so that straight flights pay
    /// nothing for the parabolas.
    #[inline(always)]
    pub(super) fn for_each_contact<F: Finder>(&self, i: usize, candidates: &mut [Candidate], f: impl FnMut(u32, f64)) {
        if self.gravity() == 0.0 {
            self.contacts::<F, false>(i, candidates, f);
        } else {
            self.contacts::<F, true>(i, candidates, f);
        }
    }

    /// `for_each_contact` with (`FALL`) or without gravity.
    #[inline(always)]
    fn contacts<F: Finder, const FALL: bool>(
        &self,
        i: usize,
        candidates: &mut [Candidate],
        mut f: impl FnMut(u32, f64),
    ) {
        let pi = self.p[i];
        let contact = self.contact[pi.kind as usize];
        let relative = |c: Candidate| self.relative::<F, FALL>(&pi, contact, c);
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
    /// pass through each other) of i (`pi`, at `now`) and candidate `c`; `FALL`: j's flight
    /// is a parabola.
    #[inline(always)]
    pub(super) fn relative<F: Finder, const FALL: bool>(
        &self,
        pi: &Particle,
        contact: [f64; 2],
        c: Candidate,
    ) -> ([f64; 3], [f64; 3], f64) {
        // Cubes' candidates carry no image code.
        let shift = if F::WRAPS {
            [0.0; 3]
        } else {
            self.images[c.image as usize]
        };
        let pj = &self.p[c.j as usize];
        let dt = self.now - pj.t;
        // j at `now`, on its parabola along y under gravity.
        let (fallen, vj) = if FALL {
            (
                [0.0, self.fallen(dt), 0.0],
                [pj.v[0], pj.v[1] - self.gravity() * dt, pj.v[2]],
            )
        } else {
            ([0.0; 3], pj.v)
        };
        // Written out: `[0, 1, 2].map(..)` here compiled to a call (callgrind: `try_map`).
        let dr = |k: usize| {
            let straight = pj.r[k] + pj.v[k] * dt;
            let d = pi.r[k] + shift[k] - if FALL { straight - fallen[k] } else { straight };
            if F::WRAPS {
                self.nearest_image(d, k)
            } else {
                d
            }
        };
        let dr = [dr(0), dr(1), dr(2)];
        let dv = [pi.v[0] - vj[0], pi.v[1] - vj[1], pi.v[2] - vj[2]];
        (dr, dv, contact[pj.kind as usize])
    }

    /// A collision found `delay` after `now` with `partner`, as the plan stores it.
    #[inline]
    pub(super) fn found(&self, (delay, partner): (f64, u32)) -> (f64, u32, u16) {
        if partner == NONE {
            (f64::INFINITY, NONE, 0)
        } else {
            (self.now + delay, partner, self.count[partner as usize])
        }
    }

    /// Whether i's stored collision is still valid: its partner has not changed velocity since
    /// (or there was no partner in reach, which stays true until i's own velocity changes).
    #[inline]
    pub(super) fn collision_valid(&self, i: usize) -> bool {
        let plan = &self.plan[i];
        plan.partner == NONE || self.count[plan.partner as usize] == plan.partner_count
    }

    #[inline]
    pub(super) fn set_collision(&mut self, i: usize, (time, partner, count): (f64, u32, u16)) {
        let plan = &mut self.plan[i];
        plan.coll_time = time;
        plan.partner = partner;
        plan.partner_count = count;
    }

    /// Predict the next event of particle i (which must be at `now`) against all 3^d cells
    /// (cubes: against the particles registered in its cells).
    #[inline(always)]
    pub(super) fn predict<F: Finder>(&mut self, i: usize) {
        debug_assert_eq!(self.p[i].t, self.now);
        let best = F::scan(self, i);
        self.set_collision(i, best);
        self.schedule::<F>(i, None);
    }

    /// Store each particle's best collision (delay, partner) and schedule its next event.
    pub(super) fn schedule_all<F: Finder>(&mut self, best: Vec<(f64, u32)>) {
        for (i, b) in best.into_iter().enumerate() {
            self.set_collision(i, self.found(b));
            self.schedule::<F>(i, None);
        }
    }

    /// The earliest of i's stored collision, cell crossing (cubes: a cube's entry into a
    /// cell; `just`: the axis of the one at `now`) and wall collision.
    #[inline(always)]
    pub(super) fn schedule<F: Finder>(&mut self, i: usize, just: Option<usize>) {
        use std::hint::select_unpredictable as select;
        let valid = self.plan[i].partner != NONE && self.collision_valid(i);
        let mut best = select(valid, self.plan[i].coll_time, f64::INFINITY);
        let mut event = select(valid, Event::Collision, Event::None);
        (best, event) = F::next_move(self, i, just, (best, event));
        let (r, v) = (self.p[i].r, self.p[i].v);
        if let Some((bottom, top)) = self.plates() {
            (best, event) = self.plate_events(i, [bottom, top], (best, event));
        } else if self.walled() {
            let half = 0.5 * self.length[1] - self.kinds[self.p[i].kind as usize].radius;
            let (t, top) = if self.gravity() == 0.0 {
                let top = v[1] > 0.0;
                let edge = select(top, half, -half);
                (
                    select(v[1] != 0.0, self.now + ((edge - r[1]) / v[1]).max(0.0), f64::INFINITY),
                    top,
                )
            } else {
                let (t, top) = super::fall::exit_time(r[1], v[1], self.gravity(), -half, half);
                (self.now + t, top)
            };
            let first = t <= best;
            best = select(first, t, best);
            event = select(first, Event::Wall { top }, event);
        }
        self.plan[i].event = event;
        self.calendar.update(i, best);
    }

    /// The earlier of `(best, event)` and i's next meeting with either plate (or the time to
    /// look for one again).
    #[cold]
    fn plate_events(&self, i: usize, plates: [super::Plate; 2], (mut best, mut event): (f64, Event)) -> (f64, Event) {
        use super::plates::Meeting;
        for (top, plate) in [false, true].into_iter().zip(plates) {
            match self.plate_meeting(i, top, plate, best) {
                Meeting::Hit(t) if t <= best => (best, event) = (t, Event::Wall { top }),
                Meeting::Recheck(t) if t < best => (best, event) = (t, Event::None),
                _ => {}
            }
        }
        (best, event)
    }

    /// When sampling starts at `now`: at once, or in Case I midway between two kicks. Between
    /// kicks the moments fall by a fraction ζΔt and each kick restores them: a sawtooth whose
    /// value midway is its mean over the interval (to second order in ζΔt). Sampled at the
    /// kicks (where the driver cuts a run into stretches, and every `sample_interval` of two
    /// kicks after), T was biased by ±ζΔt/2 and χ by ±(μ/χ − 1)ζΔt/2, + just after a kick and
    /// − just before one (which of the two depended on the rounding of the sampling times):
    /// +0.15% in χ at α = α0 = 0.9, μ = 2, −0.7% at α = 0.7, μ = 4, and +1.0% there sampling
    /// every kick.
    pub(super) fn first_sample(&self) -> f64 {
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
        match self.hood {
            Hood::Lists(_) => self.run_events::<CellLists>(end, block),
            Hood::Cubes(_) => self.run_events::<Cubes>(end, block),
        }
    }

    /// Predict every particle again, all at `now` (at the start; the event loop's kicks do
    /// it through its `Finder`).
    pub(super) fn predict_all(&mut self) {
        match self.hood {
            Hood::Lists(_) => CellLists::predict_all(self),
            Hood::Cubes(_) => Cubes::predict_all(self),
        }
    }

    /// `advance_to` for one neighbourhood (`F`), its calls inlined (a function of its own for
    /// each).
    #[inline(never)]
    pub(super) fn run_events<F: Finder>(&mut self, end: f64, mut block: Option<&mut Block>) {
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
                    self.kick::<F>(&mut block);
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
                        self.sync::<F>(i, &mut block);
                        self.predict::<F>(i);
                    } else {
                        self.sync::<F>(i, &mut block);
                        self.sync::<F>(j, &mut block);
                        self.collide(i, j, &mut block);
                        self.predict::<F>(i);
                        self.predict::<F>(j);
                    }
                }
                Event::Cross { axis, up } => {
                    self.sync::<F>(i, &mut block);
                    F::moved(self, i, axis as usize, up);
                }
                Event::Wall { top } => {
                    self.sync::<F>(i, &mut block);
                    self.wall(i, top, &mut block);
                    self.predict::<F>(i);
                }
                Event::None => {
                    self.sync::<F>(i, &mut block);
                    self.predict::<F>(i);
                }
            }
        }
        if let Some(b) = block {
            b.time += (self.now - start) / self.setup.mean_free_path;
        }
        // The replica may go on in another thread (as after `new`).
        self.calendar.settle();
    }
}
