//! Cell lists, the neighbourhood of dense gases (`Neighbourhood::Lists`).
//!
//! Each particle is listed in the cell of its centre; cells are at least as wide as the
//! largest contact distance and wide enough to hold about `cell_occupancy` particles on
//! average (default 0.6, measured fastest: docs/PERFORMANCE.md). A crossing into the next cell
//! is an event, which checks only the new layer of 3^(d−1) cells. A scan walks the lists
//! breadth-first without branches on what is read, prefetching the candidates as they are
//! found, with the minimum image taken once per cell (`Span`).

use super::events::{keep_earlier, Finder};
use super::{prefetch, Boundary, Candidate, Event, Md, NONE};
use serde::{Deserialize, Serialize};

/// The lists: the first particle of each cell, and the next particle of each particle's cell
/// (small arrays, mostly in cache, unlike the particles).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(super) struct CellLists {
    pub(super) head: Vec<u32>,
    pub(super) next: Vec<u32>,
}

/// Up to three cells along one axis: their coordinates, and for each its periodic image
/// along the axis as a digit of an image code (`Md::images`): 0 for a plain neighbour, 1
/// (times the axis's stride 1, 3 or 9) for the image below the box edge, whose partners are
/// reached with r_i − r_j + L, 2 (times the stride) for the one above (− L). So the minimum
/// image is found once per cell, not once per candidate.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub(super) struct Span {
    at: [u32; 3],
    image: [u8; 3],
    len: u8,
}

impl Span {
    pub(super) const EMPTY: Span = Span {
        at: [0; 3],
        image: [0; 3],
        len: 0,
    };

    pub(super) fn one(at: usize, image: u8) -> Span {
        Span {
            at: [at as u32; 3],
            image: [image; 3],
            len: 1,
        }
    }

    /// This span followed by the cells of `more`.
    pub(super) fn then(mut self, more: &Span) -> Span {
        for (x, image) in more.cells() {
            self.at[usize::from(self.len)] = x as u32;
            self.image[usize::from(self.len)] = image;
            self.len += 1;
        }
        self
    }

    /// How many cells (at most 3, which lets the compiler drop the bounds checks of `cell`).
    #[inline(always)]
    pub(super) fn len(&self) -> usize {
        usize::from(self.len).min(3)
    }

    /// The coordinate and image digit of the `a`-th cell.
    #[inline(always)]
    pub(super) fn cell(&self, a: usize) -> (usize, u8) {
        (self.at[a] as usize, self.image[a])
    }

    /// The cells in order. The hot loop of `Md::gather` indexes with `len` and `cell`
    /// instead: this iterator is built on the stack and read back at once, a store-forwarding
    /// stall (`perf annotate`: 7% of the scan).
    pub(super) fn cells(&self) -> impl Iterator<Item = (usize, u8)> + '_ {
        (0..self.len()).map(|a| self.cell(a))
    }
}

/// The image code of a cell beyond the edge of the box along `axis` (`up`: above it).
pub(super) fn image_code(axis: usize, up: bool) -> u8 {
    (1 + u8::from(up)) * [1, 3, 9][axis]
}

/// The neighbour cells of every cell coordinate along one axis, computed once: the 3 cells
/// around it (offsets 0, −1, +1; wrapped around a periodic axis with the shift of the image,
/// cut at a wall, only the cell itself along an unused axis) and the single cell below and
/// above it (the layer a crossing adds; empty beyond a wall).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(super) struct Neighbours {
    pub(super) around: Vec<Span>,
    pub(super) sides: Vec<[Span; 2]>,
}

impl Finder for CellLists {
    const WRAPS: bool = false;

    #[inline(always)]
    fn scan(md: &mut Md, i: usize) -> (f64, u32, u16) {
        md.scan(i, None)
    }

    #[inline(always)]
    fn next_move(md: &mut Md, i: usize, _just: Option<usize>, best: (f64, Event)) -> (f64, Event) {
        md.next_crossing(i, best)
    }

    fn moved(md: &mut Md, i: usize, axis: usize, up: bool) {
        md.cross(i, axis, up);
        md.predict_after_crossing(i, axis, up);
    }

    fn predict_all(md: &mut Md) {
        md.predict_all_lists();
    }
}

impl Md {
    #[inline]
    fn lists(&self) -> &CellLists {
        match &self.hood {
            super::Hood::Lists(lists) => lists,
            super::Hood::Cubes(_) => unreachable!("the cell lists of a system with cubes"),
        }
    }

    #[inline]
    fn lists_mut(&mut self) -> &mut CellLists {
        match &mut self.hood {
            super::Hood::Lists(lists) => lists,
            super::Hood::Cubes(_) => unreachable!("the cell lists of a system with cubes"),
        }
    }

    /// Put i at the head of the list of its cell (`plan[i].at`).
    #[inline]
    pub(super) fn insert(&mut self, i: usize) {
        let c = self.cell_index(self.plan[i].at());
        let lists = self.lists_mut();
        lists.next[i] = lists.head[c];
        lists.head[c] = i as u32;
    }

    /// Unlink i from its cell's list (a walk along a list of about `cell_occupancy` particles).
    #[inline]
    pub(super) fn remove(&mut self, i: usize) {
        let c = self.cell_index(self.plan[i].at());
        let lists = self.lists_mut();
        let after = lists.next[i];
        if lists.head[c] == i as u32 {
            lists.head[c] = after;
            return;
        }
        let mut j = lists.head[c] as usize;
        while lists.next[j] != i as u32 {
            j = lists.next[j] as usize;
        }
        lists.next[j] = after;
    }

    pub(super) fn neighbours_along(&self, axis: usize) -> Neighbours {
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
    pub(super) fn block(&self, at: [usize; 3]) -> [&Span; 3] {
        let [x, y, z] = &self.neighbours;
        [&x.around[at[0]], &y.around[at[1]], &z.around[at[2]]]
    }

    /// The layer of the block around the cell at `at` on the `up` side along `axis`: the
    /// cells that became neighbours by a crossing into it (none beyond a wall).
    #[inline]
    pub(super) fn layer(&self, at: [usize; 3], axis: usize, up: bool) -> [&Span; 3] {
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
    pub(super) fn gather(&self, block: [&Span; 3], buf: &mut [Candidate]) -> usize {
        let [xs, ys, zs] = block;
        let lists = self.lists();
        let mut len = 0;
        for a in 0..zs.len() {
            let (z, sz) = zs.cell(a);
            for b in 0..ys.len() {
                let (y, sy) = ys.cell(b);
                let row = (z * self.cells[1] + y) * self.cells[0];
                for c in 0..xs.len() {
                    let (x, sx) = xs.cell(c);
                    // Written always, kept only if the cell is not empty: no branch.
                    let j = lists.head[row + x];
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
                let j = lists.next[c.j as usize];
                buf[len] = Candidate { j, image: c.image };
                len += usize::from(j != NONE);
            }
            round = end;
        }
        len
    }

    /// The reused candidate buffer, with the room `gather` needs: every particle once, plus
    /// the one entry written past the last kept (give it back to `scratch` after use).
    pub(super) fn take_scratch(&mut self) -> Vec<Candidate> {
        let mut buf = std::mem::take(&mut self.scratch);
        buf.resize(self.p.len() + 1, Candidate { j: NONE, image: 0 });
        buf
    }

    /// Call `f` for every particle in the 3^d cells around the cell at `at`.
    pub(super) fn for_neighbours(&self, at: [usize; 3], mut f: impl FnMut(usize)) {
        let [xs, ys, zs] = self.block(at);
        let lists = self.lists();
        for (z, _) in zs.cells() {
            for (y, _) in ys.cells() {
                for (x, _) in xs.cells() {
                    let mut j = lists.head[self.cell_index([x, y, z])];
                    while j != NONE {
                        f(j as usize);
                        j = lists.next[j as usize];
                    }
                }
            }
        }
    }

    /// The earliest collision of i with the particles of the 3^d block around its cell, or
    /// (`Some((axis, up))`) of the layer a crossing added.
    pub(super) fn scan(&mut self, i: usize, layer: Option<(usize, bool)>) -> (f64, u32, u16) {
        let mut found = self.take_scratch();
        let at = self.plan[i].at();
        let cells = match layer {
            None => self.block(at),
            Some((axis, up)) => self.layer(at, axis, up),
        };
        let len = self.gather(cells, &mut found);
        let best = self.best_collision::<CellLists>(i, &mut found[..len]);
        self.scratch = found;
        best
    }

    /// Predict every particle again, all at `now` (at the start, and after a kick changed every
    /// velocity). Each pair of neighbours is evaluated once, from the particle whose cell the
    /// other's precedes in the forward half of its block (`forward`), and counts for both: half
    /// the work of predicting each particle on its own.
    pub(super) fn predict_all_lists(&mut self) {
        let n = self.p.len();
        let mut best = vec![(f64::INFINITY, NONE); n];
        let mut found = self.take_scratch();
        for i in 0..n {
            debug_assert_eq!(self.p[i].t, self.now);
            let len = self.forward(i, &mut found);
            self.for_each_contact::<CellLists>(i, &mut found[..len], |j, delay| keep_earlier(&mut best, i, j, delay));
        }
        self.scratch = found;
        self.schedule_all::<CellLists>(best);
    }

    /// The particles of the forward half of i's block, written to the front of `buf`: those
    /// after i in its own cell's list, and those of the 13 (d = 3; 4 in d = 2) neighbour cells
    /// whose offset (dz, dy, dx) is positive in that order of precedence. Of two neighbours,
    /// exactly one is in the other's forward half (a periodic axis has at least 3 cells).
    pub(super) fn forward(&self, i: usize, buf: &mut [Candidate]) -> usize {
        let mut len = 0;
        let lists = self.lists();
        let mut j = lists.next[i];
        while j != NONE {
            buf[len] = Candidate { j, image: 0 };
            len += 1;
            j = lists.next[j as usize];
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
    pub(super) fn predict_after_crossing(&mut self, i: usize, axis: usize, up: bool) {
        if !self.collision_valid(i) {
            self.predict::<CellLists>(i);
            return;
        }
        let candidate = self.scan(i, Some((axis, up)));
        if candidate.0 < self.plan[i].coll_time {
            self.set_collision(i, candidate);
        }
        self.schedule::<CellLists>(i, None);
    }

    /// The earlier of `(best, event)` and i's next crossing into another cell.
    #[inline(always)]
    pub(super) fn next_crossing(&self, i: usize, (mut best, mut event): (f64, Event)) -> (f64, Event) {
        use std::hint::select_unpredictable as select;
        let cc = self.plan[i].at();
        let (r, v) = (self.p[i].r, self.p[i].v);
        let origin = [0.0, -0.5 * self.length[1], 0.0];
        // The signs of the velocity components are random: selects, not branches.
        for k in 0..self.dims() {
            let (t, up) = if k == 1 && self.gravity() != 0.0 {
                // On the parabola: out through the top, or (turning) through the bottom.
                let lo = origin[1] + cc[1] as f64 * self.width[1];
                let hi = origin[1] + (cc[1] + 1) as f64 * self.width[1];
                let (t, up) = super::fall::exit_time(r[1], v[1], self.gravity(), lo, hi);
                (self.now + t, up)
            } else {
                let up = v[k] > 0.0;
                let edge = origin[k] + (cc[k] + usize::from(up)) as f64 * self.width[k];
                (
                    select(v[k] != 0.0, self.now + ((edge - r[k]) / v[k]).max(0.0), f64::INFINITY),
                    up,
                )
            };
            let earlier = t < best;
            best = select(earlier, t, best);
            event = select(earlier, Event::Cross { axis: k as u8, up }, event);
        }
        (best, event)
    }

    pub(super) fn cross(&mut self, i: usize, axis: usize, up: bool) {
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
}
