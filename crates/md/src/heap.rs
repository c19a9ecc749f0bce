//! An indexed binary min-heap: one entry per particle, keyed by the time of its next event,
//! updated in place (O(log N)) when the particle's prediction changes. Each entry holds its
//! key, so a sift compares neighbouring memory instead of chasing particle indices.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct EventHeap {
    /// (event time, particle) in heap order.
    heap: Vec<(f64, u32)>,
    /// Position of each particle in `heap`.
    pos: Vec<u32>,
}

impl EventHeap {
    /// All `n` particles with event time +∞.
    pub fn new(n: usize) -> Self {
        EventHeap {
            heap: (0..n as u32).map(|i| (f64::INFINITY, i)).collect(),
            pos: (0..n as u32).collect(),
        }
    }

    /// A heap of the given event times (particle i has time `keys[i]`).
    pub fn from_keys(keys: &[f64]) -> Self {
        let mut h = EventHeap::new(keys.len());
        for (i, &k) in keys.iter().enumerate() {
            h.heap[i].0 = k;
        }
        for p in (0..keys.len() / 2).rev() {
            h.sift_down(p);
        }
        h
    }

    /// The event time of particle i.
    #[inline]
    pub fn key(&self, i: usize) -> f64 {
        self.heap[self.pos[i] as usize].0
    }

    /// The particle with the earliest event, and its time.
    #[inline]
    pub fn min(&self) -> (usize, f64) {
        let (t, i) = self.heap[0];
        (i as usize, t)
    }

    /// Set the event time of particle i.
    #[inline]
    pub fn update(&mut self, i: usize, time: f64) {
        let p = self.pos[i] as usize;
        let old = self.heap[p].0;
        self.heap[p].0 = time;
        if time < old {
            self.sift_up(p);
        } else {
            self.sift_down(p);
        }
    }

    fn sift_up(&mut self, mut p: usize) {
        let entry = self.heap[p];
        while p > 0 {
            let parent = (p - 1) / 2;
            if entry.0 < self.heap[parent].0 {
                self.heap[p] = self.heap[parent];
                self.pos[self.heap[p].1 as usize] = p as u32;
                p = parent;
            } else {
                break;
            }
        }
        self.heap[p] = entry;
        self.pos[entry.1 as usize] = p as u32;
    }

    fn sift_down(&mut self, mut p: usize) {
        let n = self.heap.len();
        let entry = self.heap[p];
        loop {
            let l = 2 * p + 1;
            if l >= n {
                break;
            }
            let r = l + 1;
            let c = if r < n && self.heap[r].0 < self.heap[l].0 { r } else { l };
            if self.heap[c].0 < entry.0 {
                self.heap[p] = self.heap[c];
                self.pos[self.heap[p].1 as usize] = p as u32;
                p = c;
            } else {
                break;
            }
        }
        self.heap[p] = entry;
        self.pos[entry.1 as usize] = p as u32;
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
    fn heapify_from_keys() {
        let h = EventHeap::from_keys(&[4.0, 2.0, 7.0, 1.5, 9.0]);
        assert_eq!(h.min(), (3, 1.5));
        assert_eq!(h.key(2), 7.0);
    }
}
