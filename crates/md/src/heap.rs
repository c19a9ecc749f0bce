//! The event calendar: an indexed 4-ary min-heap, one entry per particle, keyed by the time
//! of its next event and updated in place (O(log N)) when the particle's prediction changes.
//!
//! The four children of a node share one cache line (entries of 16 bytes, grouped and
//! aligned by fours), so a sift reads one line per level over half the levels of a binary
//! heap, and writes back half as many positions.

use serde::{Deserialize, Serialize};

/// One heap entry: event time and particle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct Slot {
    time: f64,
    particle: u32,
}

/// Four entries in one cache line: the children of one node.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[repr(align(64))]
struct Group([Slot; 4]);

const ARITY: usize = 4;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct EventHeap {
    /// Node k is lane (k + 3) % 4 of group (k + 3) / 4, so the children 4k+1..4k+4 of node k
    /// are exactly group k + 1.
    groups: Vec<Group>,
    /// Heap node of each particle.
    pos: Vec<u32>,
}

impl EventHeap {
    /// All `n` particles with event time +∞.
    pub fn new(n: usize) -> Self {
        let empty = Slot {
            time: f64::INFINITY,
            particle: u32::MAX,
        };
        let mut heap = EventHeap {
            groups: vec![Group([empty; 4]); (n + 3).div_ceil(ARITY)],
            pos: vec![0; n],
        };
        for i in 0..n {
            heap.put(
                i,
                Slot {
                    time: f64::INFINITY,
                    particle: i as u32,
                },
            );
        }
        heap
    }

    #[inline]
    fn get(&self, k: usize) -> Slot {
        self.groups[(k + 3) / ARITY].0[(k + 3) % ARITY]
    }

    /// Store `slot` at node k and record the particle's position.
    #[inline]
    fn put(&mut self, k: usize, slot: Slot) {
        self.groups[(k + 3) / ARITY].0[(k + 3) % ARITY] = slot;
        self.pos[slot.particle as usize] = k as u32;
    }

    /// The particle with the earliest event, and its time.
    #[inline]
    pub fn min(&self) -> (usize, f64) {
        let s = self.get(0);
        (s.particle as usize, s.time)
    }

    /// The particle with the earliest event after the first (the earliest child of the root):
    /// the next to come unless the first one's new event comes sooner.
    #[inline]
    pub fn runner_up(&self) -> Option<usize> {
        let best = self.groups.get(1)?.0.iter().min_by(|a, b| a.time.total_cmp(&b.time))?;
        (best.particle != u32::MAX).then_some(best.particle as usize)
    }

    /// Set the event time of particle i.
    #[inline]
    pub fn update(&mut self, i: usize, time: f64) {
        let k = self.pos[i] as usize;
        let old = self.get(k).time;
        let slot = Slot {
            time,
            particle: i as u32,
        };
        if time < old {
            self.sift_up(k, slot);
        } else {
            self.sift_down(k, slot);
        }
    }

    fn sift_up(&mut self, mut k: usize, slot: Slot) {
        while k > 0 {
            let parent = (k - 1) / ARITY;
            let above = self.get(parent);
            if slot.time < above.time {
                self.put(k, above);
                k = parent;
            } else {
                break;
            }
        }
        self.put(k, slot);
    }

    /// Move `slot` down from node k. Lanes past the last node hold +∞ and are never chosen.
    fn sift_down(&mut self, mut k: usize, slot: Slot) {
        while k + 1 < self.groups.len() {
            let c = &self.groups[k + 1].0;
            let low = if c[1].time < c[0].time { 1 } else { 0 };
            let high = if c[3].time < c[2].time { 3 } else { 2 };
            let lane = if c[high].time < c[low].time { high } else { low };
            let child = c[lane];
            if child.time < slot.time {
                self.put(k, child);
                k = ARITY * k + 1 + lane;
            } else {
                break;
            }
        }
        self.put(k, slot);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_the_minimum_through_updates() {
        let mut h = EventHeap::new(6);
        for (i, t) in [5.0, 3.0, 8.0, 1.0, 9.0, 4.0].into_iter().enumerate() {
            h.update(i, t);
        }
        assert_eq!(h.min(), (3, 1.0));
        h.update(3, 10.0);
        assert_eq!(h.min(), (1, 3.0));
        h.update(4, 0.5);
        assert_eq!(h.min(), (4, 0.5));
        let mut order = Vec::new();
        for _ in 0..6 {
            let (i, t) = h.min();
            order.push(t);
            h.update(i, f64::INFINITY);
        }
        assert_eq!(order, vec![0.5, 3.0, 4.0, 5.0, 8.0, 10.0]);
    }

    #[test]
    fn sorts_many_random_times() {
        // A linear congruential sequence of times through a heap of 1000 comes out sorted.
        let n = 1000;
        let mut h = EventHeap::new(n);
        let mut x: u64 = 12345;
        let mut times = Vec::new();
        for i in 0..n {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let t = (x >> 11) as f64 / (1u64 << 53) as f64;
            times.push(t);
            h.update(i, t);
        }
        times.sort_by(f64::total_cmp);
        let popped: Vec<f64> = (0..n)
            .map(|_| {
                let (i, t) = h.min();
                h.update(i, f64::INFINITY);
                t
            })
            .collect();
        assert_eq!(popped, times);
    }
}
