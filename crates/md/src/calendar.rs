//! The event calendar: a bucket queue (calendar queue) of the particles' next events, O(1)
//! per event on average, with lazy deletion.
//!
//! Time is cut into buckets of width w. Events of the current bucket (and any earlier, which
//! can follow a global event such as a kick) sit in `soon`, sorted when the bucket becomes
//! current (latest first, so the earliest is popped from the end without a branch on the
//! times; a binary heap there cost about a mispredicted branch per level and pop); the events of
//! the next `fill.len()` buckets sit unsorted in their bucket, and later ones in `later`,
//! which is sorted into the buckets once per turn of the calendar (a "year"). When `soon` runs
//! empty, the next bucket becomes `soon`. A particle's new event does not remove its old one:
//! every entry carries the particle's update stamp, and entries whose stamp is no longer the
//! particle's are dropped when they are reached.
//!
//! The width is set so that a bucket holds about `PER_BUCKET` entries: first from the mean
//! delay of the events present, then again at the start of each year from the entries the
//! buckets held during the last one (the event rate changes as a gas heats or cools). With
//! one event per particle, a heap costs a sift of log N levels per event, each a cache miss at
//! large N; here an event costs a push into one bucket and its share of sorting ~`PER_BUCKET`.
//! Beyond a few MiB of buckets (N above ~3·10^4) the pushes are non-temporal stores, so that
//! they do not push the cell lists out of the core's cache.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Target number of entries per bucket (measured: docs/PERFORMANCE.md).
const PER_BUCKET: f64 = 32.0;

/// Room of a bucket in `slots`.
const CAP: usize = 3 * PER_BUCKET as usize;

/// Buckets per particle: the calendar spans about twice the mean time between two events of
/// one particle.
const BUCKETS_PER_PARTICLE: f64 = 2.0 / PER_BUCKET;

/// One scheduled event: time, particle and the particle's update stamp when it was scheduled.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[repr(C)]
struct Entry {
    time: f64,
    particle: u32,
    stamp: u32,
}

impl Entry {
    /// A free slot (never read: a bucket's entries are the first `fill` of its slots).
    const NONE: Entry = Entry {
        time: f64::INFINITY,
        particle: 0,
        stamp: 0,
    };

    /// The order of events: by time, and at equal times (a pair predicted together) the lower
    /// particle first, whatever the order the entries came in.
    fn order(&self, other: &Entry) -> std::cmp::Ordering {
        self.time
            .total_cmp(&other.time)
            .then(self.particle.cmp(&other.particle))
    }
}

/// Buckets of more bytes than this are written past the caches (`store_streaming`): beyond
/// a core's second-level cache (1-2 MiB), where writing them through it only pushes out the
/// cell lists and particles the next events read; below it streaming is slower
/// (docs/PERFORMANCE.md).
const STREAM_ABOVE: usize = 4 << 20;

/// `*slot = e`, with a non-temporal store (a bucket's slot is read again only a turn of the
/// calendar later). The core's own later loads see it like any store; other cores only after
/// `EventCalendar::settle`.
#[inline(always)]
fn store_streaming(slot: &mut Entry, e: Entry) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::_mm_stream_si64;
        let ptr = (slot as *mut Entry).cast::<i64>();
        let high = (u64::from(e.stamp) << 32 | u64::from(e.particle)) as i64;
        // SAFETY: `slot` is a valid, aligned Entry of 16 bytes (an f64, then two u32).
        unsafe {
            _mm_stream_si64(ptr, e.time.to_bits() as i64);
            _mm_stream_si64(ptr.add(1), high);
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        *slot = e;
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct EventCalendar {
    /// Bucket width; 0 until the first layout.
    width: f64,
    /// Absolute number of the current bucket, [current·w, (current+1)·w).
    current: u64,
    /// Entries of the current bucket and earlier, in `Entry::order` from the latest to the
    /// earliest (the next event is the last).
    soon: Vec<Entry>,
    /// Bucket b, for current < b < current + count (count = `fill.len()`, a power of two),
    /// holds `fill[b mod count]` entries from `slots[(b mod count) · CAP]` on. One flat
    /// array: placing an entry reads only its bucket's fill (a small array that stays in
    /// cache) and writes the entry, where a vector per bucket would first read the vector's
    /// header, a cache miss at large N.
    slots: Vec<Entry>,
    fill: Vec<u32>,
    /// Whether `slots` is written past the caches (`STREAM_ABOVE`).
    streaming: bool,
    /// The entries of full buckets beyond `CAP` (3× the mean: rare), by bucket number; so a
    /// width far too large (all events in a few buckets) costs time, not memory: `slots` stays
    /// at `count · CAP` entries (6 per particle, 96 bytes).
    spill: BTreeMap<u64, Vec<Entry>>,
    /// Entries beyond the last bucket (and all of them before the first layout).
    later: Vec<Entry>,
    /// Update stamp of each particle: an entry is valid while its stamp is the particle's.
    stamp: Vec<u32>,
    /// Entries held (valid or not).
    len: usize,
    /// Entries the buckets held when they became current, and buckets passed, this year.
    drained: u64,
    passed: u64,
}

impl EventCalendar {
    /// A calendar for `n` particles, none with an event.
    pub fn new(n: usize) -> Self {
        let count = ((n as f64 * BUCKETS_PER_PARTICLE) as usize).max(16).next_power_of_two();
        EventCalendar {
            width: 0.0,
            current: 0,
            soon: Vec::new(),
            slots: vec![Entry::NONE; count * CAP],
            fill: vec![0; count],
            streaming: count * CAP * std::mem::size_of::<Entry>() > STREAM_ABOVE,
            spill: BTreeMap::new(),
            later: Vec::new(),
            stamp: vec![0; n],
            len: 0,
            drained: 0,
            passed: 0,
        }
    }

    /// Make the streamed stores (`store_streaming`) visible to every core: call before the
    /// calendar may move to another thread (the engine does at the end of each public method
    /// that schedules events).
    pub fn settle(&self) {
        #[cfg(target_arch = "x86_64")]
        if self.streaming {
            // SAFETY: SFENCE only orders this core's stores.
            unsafe { std::arch::x86_64::_mm_sfence() }
        }
    }

    /// Set the event time of particle i (+∞: no event), replacing its previous one.
    #[inline]
    pub fn update(&mut self, i: usize, time: f64) {
        let stamp = self.stamp[i].wrapping_add(1);
        self.stamp[i] = stamp;
        if time.is_finite() {
            self.insert(Entry {
                time,
                particle: i as u32,
                stamp,
            });
        }
    }

    /// The particle with the earliest event, and its time ((0, +∞) if there is none).
    #[inline]
    pub fn min(&mut self) -> (usize, f64) {
        loop {
            if let Some(top) = self.soon.last() {
                if self.valid(top) {
                    return (top.particle as usize, top.time);
                }
                self.soon.pop();
                self.len -= 1;
            } else if self.len == 0 {
                return (0, f64::INFINITY);
            } else if self.width == 0.0 {
                self.lay_out(1.0);
            } else {
                self.advance();
            }
        }
    }

    /// The particle of the second entry of the current bucket: the event after the next one,
    /// unless that entry is stale (a hint for prefetching).
    #[inline]
    pub fn runner_up(&self) -> Option<usize> {
        let n = self.soon.len();
        (n >= 2).then(|| self.soon[n - 2].particle as usize)
    }

    #[inline]
    fn valid(&self, e: &Entry) -> bool {
        self.stamp[e.particle as usize] == e.stamp
    }

    #[inline]
    fn bucket_of(&self, time: f64) -> u64 {
        (time / self.width) as u64
    }

    #[inline]
    fn insert(&mut self, e: Entry) {
        self.len += 1;
        if self.width == 0.0 {
            self.later.push(e);
            return;
        }
        let b = self.bucket_of(e.time);
        if b <= self.current {
            self.push_soon(e);
        } else if b - self.current < self.fill.len() as u64 {
            let k = (b & (self.fill.len() as u64 - 1)) as usize;
            if self.fill[k] as usize == CAP {
                self.spill.entry(b).or_default().push(e);
            } else {
                let slot = &mut self.slots[k * CAP + self.fill[k] as usize];
                if self.streaming {
                    store_streaming(slot, e);
                } else {
                    *slot = e;
                }
                self.fill[k] += 1;
            }
        } else {
            self.later.push(e);
        }
    }

    /// Make the next bucket current; at the start of a year, sort `later` into the buckets
    /// and adjust the width to the entries per bucket of the year that ended.
    fn advance(&mut self) {
        self.current += 1;
        let len = self.fill.len() as u64;
        let k = (self.current & (len - 1)) as usize;
        let held = std::mem::take(&mut self.fill[k]) as usize;
        let spilt = self.spill.remove(&self.current).unwrap_or_default();
        self.len -= held + spilt.len();
        self.drained += (held + spilt.len()) as u64;
        self.passed += 1;
        // `soon` is empty: `min` advances only then.
        let stamp = &self.stamp;
        let entries = self.slots[k * CAP..][..held].iter().chain(&spilt);
        self.soon
            .extend(entries.filter(|e| stamp[e.particle as usize] == e.stamp));
        self.len += self.soon.len();
        self.soon.sort_unstable_by(|a, b| b.order(a));
        if self.current.is_multiple_of(len) {
            let per_bucket = self.drained as f64 / self.passed as f64;
            if !(0.5 * PER_BUCKET..=2.0 * PER_BUCKET).contains(&per_bucket) {
                self.lay_out((per_bucket / PER_BUCKET).clamp(1.0 / 64.0, 64.0).recip());
                return;
            }
            self.drained = 0;
            self.passed = 0;
            let later = std::mem::take(&mut self.later);
            self.len -= later.len();
            for e in later {
                if self.valid(&e) {
                    self.insert(e);
                }
            }
        }
    }

    /// Put every valid entry in place again with the width scaled by `factor` (the first
    /// time: from the mean delay of the entries after the earliest).
    fn lay_out(&mut self, factor: f64) {
        let mut all = std::mem::take(&mut self.later);
        all.append(&mut self.soon);
        self.drain_buckets(&mut all);
        let stamp = &self.stamp;
        all.retain(|e| stamp[e.particle as usize] == e.stamp);
        let first = all.iter().map(|e| e.time).fold(f64::INFINITY, f64::min);
        self.width = if self.width == 0.0 {
            let mean_delay = all.iter().map(|e| e.time - first).sum::<f64>() / all.len() as f64;
            PER_BUCKET * mean_delay / all.len() as f64
        } else {
            self.width * factor
        };
        if !(self.width > 0.0 && self.width.is_finite()) {
            self.width = 1.0;
        }
        self.current = if first.is_finite() { self.bucket_of(first) } else { 0 };
        self.drained = 0;
        self.passed = 0;
        self.len = 0;
        for e in all {
            self.insert(e);
        }
    }

    /// Move every bucket's entries (and the spilt ones) to `out`.
    fn drain_buckets(&mut self, out: &mut Vec<Entry>) {
        for (k, fill) in self.fill.iter_mut().enumerate() {
            out.extend_from_slice(&self.slots[k * CAP..][..*fill as usize]);
            *fill = 0;
        }
        for (_, mut spilt) in std::mem::take(&mut self.spill) {
            out.append(&mut spilt);
        }
    }

    /// Put `e` into its place in `soon`.
    fn push_soon(&mut self, e: Entry) {
        let k = self.soon.partition_point(|x| x.order(&e).is_gt());
        self.soon.insert(k, e);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A linear congruential generator of uniform numbers in [0, 1).
    struct Lcg(u64);

    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// A calendar of n particles with uniform random event times in [0, 1), the generator
    /// and the times.
    fn filled(n: usize, seed: u64) -> (EventCalendar, Lcg, Vec<f64>) {
        let mut c = EventCalendar::new(n);
        let mut rng = Lcg(seed);
        let times: Vec<f64> = (0..n).map(|_| rng.next()).collect();
        for (i, &t) in times.iter().enumerate() {
            c.update(i, t);
        }
        (c, rng, times)
    }

    /// The earliest event by a linear search (the reference).
    fn earliest(times: &[f64]) -> (usize, f64) {
        let mut best = (0, f64::INFINITY);
        for (i, &t) in times.iter().enumerate() {
            if t < best.1 {
                best = (i, t);
            }
        }
        best
    }

    #[test]
    fn keeps_the_minimum_through_updates() {
        let mut c = EventCalendar::new(6);
        for (i, t) in [5.0, 3.0, 8.0, 1.0, 9.0, 4.0].into_iter().enumerate() {
            c.update(i, t);
        }
        assert_eq!(c.min(), (3, 1.0));
        c.update(3, 10.0);
        assert_eq!(c.min(), (1, 3.0));
        c.update(4, 0.5);
        assert_eq!(c.min(), (4, 0.5));
        let mut order = Vec::new();
        for _ in 0..6 {
            let (i, t) = c.min();
            order.push(t);
            c.update(i, f64::INFINITY);
        }
        assert_eq!(order, vec![0.5, 3.0, 4.0, 5.0, 8.0, 10.0]);
        assert_eq!(c.min().1, f64::INFINITY);
    }

    /// Equal times (the two particles of a pair predicted together) come out lower particle
    /// first, whichever was scheduled first, both from a bucket and when added to the
    /// current one.
    #[test]
    fn breaks_ties_by_particle() {
        let mut c = EventCalendar::new(8);
        for (i, t) in [(5, 2.0), (1, 2.0), (7, 1.0), (3, 2.0), (0, 9.0)] {
            c.update(i, t);
        }
        assert_eq!(c.min(), (7, 1.0));
        c.update(6, 1.0);
        c.update(2, 1.0);
        let order: Vec<usize> = (0..7)
            .map(|_| {
                let (i, _) = c.min();
                c.update(i, f64::INFINITY);
                i
            })
            .collect();
        assert_eq!(order, vec![2, 6, 7, 1, 3, 5, 0]);
    }

    #[test]
    fn sorts_many_random_times() {
        let n = 1000;
        let (mut c, _, mut times) = filled(n, 12345);
        times.sort_by(f64::total_cmp);
        let popped: Vec<f64> = (0..n)
            .map(|_| {
                let (i, t) = c.min();
                c.update(i, f64::INFINITY);
                t
            })
            .collect();
        assert_eq!(popped, times);
    }

    /// An event loop as the engine runs it, against a linear search: the earliest particle is
    /// rescheduled after a random delay and a random other one is changed (a collision's
    /// partner), for many years of the calendar, with the event rate falling a hundredfold
    /// after a third and rising back after two thirds (the width must follow, and the buckets
    /// overflow until it does) and, at times, every particle rescheduled from a time before
    /// the current bucket (as a kick does). With the buckets written through the caches and
    /// past them (`streaming`, as for large N).
    #[test]
    fn follows_an_event_loop_through_rate_changes() {
        for streaming in [false, true] {
            follow_an_event_loop(streaming);
        }
    }

    fn follow_an_event_loop(streaming: bool) {
        let n = 500;
        let (mut c, mut rng, mut times) = filled(n, 7);
        c.streaming = streaming;
        let mut now = 0.0;
        let mut spilt = 0;
        for step in 0..200_000 {
            let scale = if (70_000..140_000).contains(&step) { 100.0 } else { 1.0 };
            let (i, t) = c.min();
            assert_eq!((i, t), earliest(&times), "step {step}");
            assert!(t >= now);
            now = t;
            times[i] = now + scale * rng.next();
            c.update(i, times[i]);
            let j = (rng.next() * n as f64) as usize;
            times[j] = if rng.next() < 0.01 {
                f64::INFINITY
            } else {
                now + scale * rng.next()
            };
            c.update(j, times[j]);
            spilt = spilt.max(c.spill.len());
            if step % 50_000 == 49_999 {
                now -= 0.5 * scale;
                for (k, time) in times.iter_mut().enumerate() {
                    *time = now + scale * rng.next();
                    c.update(k, *time);
                }
            }
        }
        assert!(spilt > 0, "the rise of the rate overflows the buckets");
    }
}
