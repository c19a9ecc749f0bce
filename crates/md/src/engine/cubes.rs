//! Cube registration, the neighbourhood of dilute gases (`Neighbourhood::Cubes`).
//!
//! Each particle is registered in every cell that the cube of half-width `reach` (half the
//! largest contact distance, and a margin of 1e-9 σ against round-off) around its centre
//! overlaps. Two particles in contact have their midpoint within half a contact distance of
//! both centres along every axis, so both cubes hold it: they share the midpoint's cell. So a
//! particle's next partner is among the particles registered in its own cells, and cells can
//! be several diameters wide: at φ = 0.0071 they hold ~6 particles, against 0.6 for cell
//! lists, and a collision costs about half the events.
//!
//! A registration is added when the cube's leading face enters a cell (an event, which checks
//! the particles registered there); it is dropped lazily, by the next check of that cell that
//! finds the particle's cube gone from it. A stale registration costs a check, never a wrong
//! result: each check is the exact pair test.
//!
//! Why no collision is missed: let i and j touch at time t, in the cell C of their midpoint.
//! Of their cubes' last entries into C before t, take the later, say j's at t_j: then i's cube
//! has overlapped C since before t_j, so i was registered there, and j's entry checked it.
//! A velocity change makes the particle check every particle of its cells again; a partner
//! whose velocity changed invalidates the stored prediction (its counter), as with lists.

use super::events::{keep_earlier, Finder};
use super::{prefetch, Candidate, Event, Hood, Md, NONE};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::hint::select_unpredictable as select;

/// Cube cells are sized for this many times `md.cell_occupancy` particles (6 at the default
/// 0.6): 3 to 10 particles per cell are alike, fewer cost more events per collision
/// (docs/PERFORMANCE.md).
pub const CUBE_OCCUPANCY_FACTOR: f64 = 10.0;

/// Registrations a cell holds in place (two cache lines with its count); more go to
/// `Cubes::spill`.
const BLOCK: usize = 31;

/// One cell's registrations.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[repr(C, align(64))]
struct CellBlock {
    len: u16,
    /// Whether `Cubes::spill` holds more registrations of this cell.
    spilt: bool,
    entries: [u32; BLOCK],
}

impl CellBlock {
    const EMPTY: CellBlock = CellBlock {
        len: 0,
        spilt: false,
        entries: [NONE; BLOCK],
    };
}

const _: () = assert!(std::mem::size_of::<CellBlock>() == 128);

/// The cells and registrations of the cube neighbourhood.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(super) struct Cubes {
    cells: [usize; 3],
    width: [f64; 3],
    inv_width: [f64; 3],
    reach: f64,
    blocks: Vec<CellBlock>,
    /// Registrations beyond a full block, by cell (a block holds ~3x the mean: rare).
    spill: BTreeMap<u32, Vec<u32>>,
}

impl Cubes {
    /// Cells for the particles of `md` (placed), whose largest contact distance is `contact`.
    fn new(md: &Md, contact: f64) -> Cubes {
        let d = md.dims();
        let volume: f64 = md.length[..d].iter().product();
        let density = md.p.len() as f64 / volume;
        let reach = 0.5 * contact + 1e-9;
        let target = (md.setup.cell_occupancy * CUBE_OCCUPANCY_FACTOR / density)
            .powf(1.0 / d as f64)
            .max(2.0 * reach);
        let mut cells = [1usize; 3];
        let mut width = [1.0; 3];
        for k in 0..d {
            // At least 3 along a periodic axis, as the cell lists (the box allows it).
            let least = if md.wrap[k] { 3 } else { 1 };
            cells[k] = ((md.length[k] / target).floor() as usize).clamp(least, u16::MAX as usize);
            width[k] = md.length[k] / cells[k] as f64;
        }
        Cubes {
            cells,
            width,
            inv_width: width.map(|w| 1.0 / w),
            reach,
            blocks: vec![CellBlock::EMPTY; cells.iter().product()],
            spill: BTreeMap::new(),
        }
    }

    fn index(&self, at: [usize; 3]) -> usize {
        (at[2] * self.cells[1] + at[1]) * self.cells[0] + at[0]
    }
}

impl Finder for Cubes {
    const WRAPS: bool = true;

    #[inline(always)]
    fn scan(md: &mut Md, i: usize) -> (f64, u32, u16) {
        md.scan_cubes(i)
    }

    #[inline(always)]
    fn next_move(md: &mut Md, i: usize, just: Option<usize>, best: (f64, Event)) -> (f64, Event) {
        md.next_entry(i, just, best)
    }

    fn moved(md: &mut Md, i: usize, axis: usize, _up: bool) {
        md.enter(i, axis);
    }

    fn predict_all(md: &mut Md) {
        md.predict_all_cubes();
    }
}

/// x rounded to the nearest integer (|x| < 2^51), by two additions: no library call.
#[inline(always)]
pub(super) fn nearest(x: f64) -> f64 {
    const SHIFT: f64 = 6_755_399_441_055_744.0; // 1.5 · 2^52
    (x + SHIFT) - SHIFT
}

/// floor(x) for |x| < 2^51, without a library call.
#[inline(always)]
fn floor(x: f64) -> f64 {
    let r = nearest(x);
    r - f64::from(u8::from(r > x))
}

/// A cell's centre and reach (see `Md::frame`).
type Frame = ([f64; 3], [f64; 3]);

/// The cells of a cube: up to 3 coordinates along each axis, and how many.
type Span3 = ([[usize; 3]; 3], [usize; 3]);

/// A cell coordinate `c` within a period of the `n` cells of an axis, wrapped into them.
#[inline(always)]
fn wrap_cell(c: i64, n: i64) -> usize {
    (if c < 0 {
        c + n
    } else if c >= n {
        c - n
    } else {
        c
    }) as usize
}

impl Md {
    #[inline]
    fn cubes(&self) -> &Cubes {
        match &self.hood {
            Hood::Cubes(cubes) => cubes,
            Hood::Lists(_) => unreachable!("the cubes of a system with cell lists"),
        }
    }

    #[inline]
    fn cubes_mut(&mut self) -> &mut Cubes {
        match &mut self.hood {
            Hood::Cubes(cubes) => cubes,
            Hood::Lists(_) => unreachable!("the cubes of a system with cell lists"),
        }
    }

    /// Set up the cube neighbourhood for the placed particles (largest contact distance
    /// `contact`); the cell lists, needed only to place them, are dropped.
    pub(super) fn register_cubes(&mut self, contact: f64) {
        self.hood = Hood::Cubes(Cubes::new(self, contact));
        for i in 0..self.p.len() {
            let span = self.cube_span(i, None);
            self.for_cells(span, |md, c, _| md.register(c, i));
        }
    }

    /// Keep particle i in the box along the periodic axes (a period at most: it is brought
    /// back at each of its events).
    pub(super) fn wrap_into_box(&mut self, i: usize) {
        let origin = [0.0, -0.5 * self.length[1], 0.0];
        let d = self.dims();
        let r = &mut self.p[i].r;
        for (k, (x, low)) in r.iter_mut().zip(origin).enumerate().take(d) {
            if self.wrap[k] {
                let l = self.length[k];
                *x = if *x >= low + l {
                    *x - l
                } else if *x < low {
                    *x + l
                } else {
                    *x
                };
            }
        }
    }

    /// The cells that particle i's cube overlaps now, or (`entered`: axis and coordinate)
    /// those of them at that coordinate along the axis (the cells its entry there adds): the
    /// coordinates along each axis and how many.
    #[inline(always)]
    fn cube_span(&self, i: usize, entered: Option<(usize, usize)>) -> Span3 {
        let cubes = self.cubes();
        let origin = [0.0, -0.5 * self.length[1], 0.0];
        let mut along = [[0usize; 3]; 3];
        let mut counts = [1usize; 3];
        for k in 0..self.dims() {
            if let Some((axis, c)) = entered.filter(|&(axis, _)| axis == k) {
                along[axis][0] = c;
                continue;
            }
            let n = cubes.cells[k] as i64;
            let x = self.p[i].r[k] - origin[k];
            let mut lo = floor((x - cubes.reach) * cubes.inv_width[k]) as i64;
            let mut hi = floor((x + cubes.reach) * cubes.inv_width[k]) as i64;
            if !self.wrap[k] {
                (lo, hi) = (lo.max(0), hi.min(n - 1));
            }
            counts[k] = (hi - lo + 1).clamp(1, 3) as usize;
            for (a, c) in along[k][..counts[k]].iter_mut().enumerate() {
                *c = wrap_cell(lo + a as i64, n);
            }
        }
        (along, counts)
    }

    /// Call `f` with the index and coordinates of every cell of `span`.
    #[inline(always)]
    fn for_cells(&mut self, (along, counts): Span3, mut f: impl FnMut(&mut Md, usize, [u16; 3])) {
        for &z in &along[2][..counts[2]] {
            for &y in &along[1][..counts[1]] {
                for &x in &along[0][..counts[0]] {
                    let at = [x, y, z];
                    let cell = self.cubes().index(at);
                    f(self, cell, at.map(|c| c as u16));
                }
            }
        }
    }

    /// The centre of the cell at `at` and the largest distance from it, along each axis, of
    /// a centre whose cube overlaps the cell.
    #[inline(always)]
    fn frame(&self, at: [u16; 3]) -> Frame {
        let cubes = self.cubes();
        let origin = [0.0, -0.5 * self.length[1], 0.0];
        // All three axes, also in d = 2: there z = 0 and the one cell along z, 1 wide, spans
        // [−0.5, 0.5] about its centre.
        let centre = [0, 1, 2].map(|k| origin[k] + (f64::from(at[k]) + 0.5) * cubes.width[k]);
        let reach = [0, 1, 2].map(|k| 0.5 * cubes.width[k] + cubes.reach);
        (centre, reach)
    }

    /// Whether particle j's cube (at `now`) still overlaps the cell of `frame`.
    #[inline(always)]
    fn still_over(&self, j: usize, (centre, reach): Frame) -> bool {
        let pj = &self.p[j];
        let dt = self.now - pj.t;
        let mut over = true;
        for k in 0..3 {
            let mut x = pj.r[k] + pj.v[k] * dt;
            if k == 1 && self.gravity() != 0.0 {
                x -= self.fallen(dt);
            }
            let d = self.nearest_image(x - centre[k], k);
            over &= d.abs() < reach[k];
        }
        over
    }

    /// Register i in the cell `cell`: in its block, or (full even without its stale
    /// registrations) in the spill.
    fn register(&mut self, cell: usize, i: usize) {
        if usize::from(self.cubes().blocks[cell].len) == BLOCK {
            let frame = self.frame(self.cell_at(cell));
            let live: Vec<u32> = self.cubes().blocks[cell]
                .entries
                .iter()
                .copied()
                .filter(|&j| self.still_over(j as usize, frame))
                .collect();
            let block = &mut self.cubes_mut().blocks[cell];
            block.entries[..live.len()].copy_from_slice(&live);
            block.len = live.len() as u16;
        }
        let cubes = self.cubes_mut();
        let block = &mut cubes.blocks[cell];
        if usize::from(block.len) < BLOCK {
            block.entries[usize::from(block.len)] = i as u32;
            block.len += 1;
        } else {
            block.spilt = true;
            cubes.spill.entry(cell as u32).or_default().push(i as u32);
        }
    }

    /// The coordinates of a cell from its index.
    fn cell_at(&self, cell: usize) -> [u16; 3] {
        let n = self.cubes().cells;
        [cell % n[0], cell / n[0] % n[1], cell / (n[0] * n[1])].map(|c| c as u16)
    }

    /// Append the particles registered in `cell` (at `at`), but i, to `buf` from `len`,
    /// dropping the registrations whose cube has left the cell; whether i is registered
    /// there.
    #[inline(always)]
    fn check_cell(&mut self, cell: usize, at: [u16; 3], i: usize, buf: &mut Vec<Candidate>, len: &mut usize) -> bool {
        let cubes = self.cubes();
        let block = &cubes.blocks[cell];
        let n = usize::from(block.len);
        if buf.len() < *len + n + 1 {
            buf.resize(*len + n + 1, Candidate { j: NONE, image: 0 });
        }
        for &j in &block.entries[..n] {
            prefetch(&self.p[j as usize]);
        }
        let mut own = false;
        let spilt = block.spilt;
        let frame = self.frame(at);
        let mut k = 0;
        let mut n = n;
        while k < n {
            let j = self.cubes().blocks[cell].entries[k];
            if j == i as u32 {
                own = true;
                k += 1;
            } else if self.still_over(j as usize, frame) {
                buf[*len] = Candidate { j, image: 0 };
                *len += 1;
                k += 1;
            } else {
                // The block's last registration fills the gap.
                n -= 1;
                let block = &mut self.cubes_mut().blocks[cell];
                block.entries[k] = block.entries[n];
                block.len = n as u16;
            }
        }
        if spilt {
            own |= self.check_spill(cell, frame, i, buf, len);
        }
        own
    }

    /// `check_cell` for the registrations of `cell` in the spill.
    fn check_spill(&mut self, cell: usize, frame: Frame, i: usize, buf: &mut Vec<Candidate>, len: &mut usize) -> bool {
        let spilt = self.cubes_mut().spill.remove(&(cell as u32)).unwrap_or_default();
        let mut own = false;
        let mut kept = Vec::with_capacity(spilt.len());
        for j in spilt {
            if j == i as u32 {
                own = true;
                kept.push(j);
            } else if self.still_over(j as usize, frame) {
                if buf.len() <= *len {
                    buf.resize(*len + 1, Candidate { j: NONE, image: 0 });
                }
                buf[*len] = Candidate { j, image: 0 };
                *len += 1;
                kept.push(j);
            }
        }
        let cubes = self.cubes_mut();
        cubes.blocks[cell].spilt = !kept.is_empty();
        if !kept.is_empty() {
            cubes.spill.insert(cell as u32, kept);
        }
        own
    }

    /// The candidates of i's cells (each particle once per cell it shares with i), from the
    /// front of `buf`; how many.
    #[inline(always)]
    fn gather_cubes(&mut self, i: usize, buf: &mut Vec<Candidate>) -> usize {
        let span = self.cube_span(i, None);
        let mut len = 0;
        self.for_cells(span, |md, c, at| {
            md.check_cell(c, at, i, buf, &mut len);
        });
        len
    }

    /// The earliest collision of i with the particles registered in its cells.
    #[inline(always)]
    pub(super) fn scan_cubes(&mut self, i: usize) -> (f64, u32, u16) {
        let mut found = std::mem::take(&mut self.scratch);
        let len = self.gather_cubes(i, &mut found);
        let best = self.best_collision::<Cubes>(i, &mut found[..len]);
        self.scratch = found;
        best
    }

    /// i's cube enters the cells at the coordinate of its event along `axis` (stored in its
    /// plan by `next_entry`): register it there and check their particles.
    pub(super) fn enter(&mut self, i: usize, axis: usize) {
        let target = usize::from(self.plan[i].at[axis]);
        let span = self.cube_span(i, Some((axis, target)));
        let mut found = std::mem::take(&mut self.scratch);
        let mut len = 0;
        self.for_cells(span, |md, c, at| {
            if !md.check_cell(c, at, i, &mut found, &mut len) {
                md.register(c, i);
            }
        });
        if !self.collision_valid(i) {
            self.scratch = found;
            self.predict::<Cubes>(i);
            return;
        }
        let candidate = self.best_collision::<Cubes>(i, &mut found[..len]);
        self.scratch = found;
        if candidate.0 < self.plan[i].coll_time {
            self.set_collision(i, candidate);
        }
        self.schedule::<Cubes>(i, Some(axis));
    }

    /// Predict every particle again, all at `now`, cell by cell: each pair registered in a
    /// cell is evaluated once there (from its first particle in the cell's order) and counts
    /// for both (a pair registered together in two cells, twice).
    pub(super) fn predict_all_cubes(&mut self) {
        let n = self.p.len();
        let mut best = vec![(f64::INFINITY, NONE); n];
        let mut found = std::mem::take(&mut self.scratch);
        let mut rest = Vec::new();
        for cell in 0..self.cubes().blocks.len() {
            // No particle is "own" here: every live registration is returned.
            let mut len = 0;
            self.check_cell(cell, self.cell_at(cell), NONE as usize, &mut found, &mut len);
            for a in 0..len {
                let i = found[a].j as usize;
                debug_assert_eq!(self.p[i].t, self.now);
                rest.clear();
                rest.extend_from_slice(&found[a + 1..len]);
                self.for_each_contact::<Cubes>(i, &mut rest, |j, delay| keep_earlier(&mut best, i, j, delay));
            }
        }
        self.scratch = found;
        self.schedule_all::<Cubes>(best);
    }

    /// The earlier of `(best, event)` and the next entry of i's cube into a cell (none
    /// beyond a wall); the entered cell's coordinate along each axis goes to i's plan. After
    /// an entry along `just` at `now` its face lies on that cell's boundary, so the next
    /// boundary is counted from the nearest one, not from a floor that round-off could put
    /// on either side.
    #[inline(always)]
    pub(super) fn next_entry(
        &mut self,
        i: usize,
        just: Option<usize>,
        (mut best, mut event): (f64, Event),
    ) -> (f64, Event) {
        let cubes = self.cubes();
        let (r, v) = (self.p[i].r, self.p[i].v);
        let origin = [0.0, -0.5 * self.length[1], 0.0];
        let mut entered = self.plan[i].at;
        for k in 0..self.dims() {
            if k == 1 && self.gravity() != 0.0 {
                let (t, up, cell) = self.next_entry_falling(i, just);
                entered[1] = cell;
                let earlier = t < best;
                best = select(earlier, t, best);
                event = select(earlier, Event::Cross { axis: 1, up }, event);
                continue;
            }
            let up = v[k] > 0.0;
            let face = r[k] - origin[k] + select(up, cubes.reach, -cubes.reach);
            let u = face * cubes.inv_width[k];
            let boundary = if just == Some(k) {
                nearest(u) + select(up, 1.0, -1.0)
            } else {
                floor(u) + f64::from(u8::from(up))
            };
            let n = cubes.cells[k] as i64;
            let cell = boundary as i64 - i64::from(!up);
            let inside = self.wrap[k] || (0..n).contains(&cell);
            let t = self.now + ((boundary * cubes.width[k] - face) / v[k]).max(0.0);
            let t = select(v[k] != 0.0 && inside, t, f64::INFINITY);
            entered[k] = wrap_cell(cell, n) as u16;
            let earlier = t < best;
            best = select(earlier, t, best);
            event = select(earlier, Event::Cross { axis: k as u8, up }, event);
        }
        self.plan[i].at = entered;
        (best, event)
    }

    /// `next_entry` along y under gravity: the cube's top face rising into the cell above
    /// or its bottom face falling into the cell below, whichever the parabola reaches first
    /// (a flight that turns enters below after rising); its time, direction and the entered
    /// cell's coordinate. A side without a cell (a wall) is open. After an entry along y
    /// (`just`) the face that entered lies on a boundary: the next one is counted from it.
    #[inline(never)]
    fn next_entry_falling(&self, i: usize, just: Option<usize>) -> (f64, bool, u16) {
        let cubes = self.cubes();
        let (w, n) = (cubes.width[1], cubes.cells[1] as f64);
        let centre = self.p[i].r[1] + 0.5 * self.length[1];
        let top = (centre + cubes.reach) * cubes.inv_width[1];
        let bottom = (centre - cubes.reach) * cubes.inv_width[1];
        let entered_up = match (just, self.plan[i].event) {
            (Some(1), Event::Cross { up, .. }) => Some(up),
            _ => None,
        };
        let above = if entered_up == Some(true) {
            nearest(top) + 1.0
        } else {
            floor(top) + 1.0
        };
        let below = if entered_up == Some(false) {
            nearest(bottom) - 1.0
        } else {
            floor(bottom)
        };
        let hi = if above < n {
            above * w - cubes.reach
        } else {
            f64::INFINITY
        };
        let lo = if below >= 1.0 {
            below * w + cubes.reach
        } else {
            f64::NEG_INFINITY
        };
        let (t, up) = super::fall::exit_time(centre, self.p[i].v[1], self.gravity(), lo, hi);
        let cell = if up { above } else { below - 1.0 };
        (self.now + t, up, cell.clamp(0.0, n - 1.0) as u16)
    }
}
