//! Vibrating plates: walls that oscillate sinusoidally along y, as the plates of a vibrated
//! granular experiment do. A particle meets a plate when the gap between its surface and the
//! plate closes; it leaves with the normal velocity relative to the plate reversed and scaled
//! by the plate's restitution e: v_y′ − u = −e (v_y − u), u the plate's velocity then (x and z
//! unchanged: a smooth plate of infinite mass).
//!
//! The meeting is found by conservative advancement: the gap s(t) has |s″| ≤ K = |g| + Aω²,
//! so from (s, s′) it cannot close before the first root of s + s′τ − Kτ²/2, a step that
//! never passes a root and shrinks to none as the root is approached. Only the stretch of
//! the flight within reach of the plate's stroke is searched; the rest of the flight is a
//! parabola whose entry into that stretch is exact.

use super::fall::exit_time;
use super::Md;
use serde::{Deserialize, Serialize};

/// A plate oscillating along y. Its stroke, 2A, lies inside the box from the box's edge: the
/// bottom plate's surface is at −L/2 + A(1 + sin(ωt + φ)), the top plate's at
/// L/2 − A(1 + sin(ωt + φ)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Plate {
    /// Amplitude A in σ.
    pub amplitude: f64,
    /// Angular frequency ω in units of √(T−/m)/σ.
    pub angular_frequency: f64,
    /// Phase φ at t = 0 (radians).
    pub phase: f64,
    /// Restitution e against the plate, in (0, 1].
    pub restitution: f64,
}

impl Plate {
    /// How far the plate is from the box's edge, A(1 + sin(ωt + φ)), and its velocity into
    /// the box, at time t.
    pub fn lift(&self, t: f64) -> (f64, f64) {
        let (sin, cos) = (self.angular_frequency * t + self.phase).sin_cos();
        (
            self.amplitude * (1.0 + sin),
            self.amplitude * self.angular_frequency * cos,
        )
    }

    /// The stroke 2A: no particle's surface comes closer to the box's edge than the plate's
    /// farthest position from it.
    pub fn stroke(&self) -> f64 {
        2.0 * self.amplitude
    }
}

/// A gap below this (σ) is a contact: the advancement approaches the root from the open side,
/// so a contact is at most this early.
const CONTACT: f64 = 1e-11;

/// Steps of the advancement before it gives up and asks for a new prediction later (a
/// grazing flight: its gap stays a little open for long).
const MOST_STEPS: usize = 200;

/// The gap of a particle to a plate and its rate: the particle's side (`top`) and kinematics
/// at one time.
struct Gap {
    /// +1 for the bottom plate (the gap grows with y), −1 for the top one.
    side: f64,
    /// The box's edge on that side, ∓L/2, plus the particle's radius towards the inside.
    edge: f64,
    g: f64,
    plate: Plate,
    /// |s″| ≤ bound.
    bound: f64,
}

impl Gap {
    /// s and s′ at time t of a particle at (y, v_y) then.
    fn at(&self, t: f64, y: f64, vy: f64) -> (f64, f64) {
        let (lift, u) = self.plate.lift(t);
        (self.side * (y - self.edge) - lift, self.side * vy - u)
    }

    /// Whether a particle at y is within reach of the plate's stroke.
    fn in_reach(&self, y: f64) -> bool {
        self.side * (y - self.edge) <= self.plate.stroke()
    }

    /// The time until a particle at (y, v_y) comes within reach (0 if it is), or ∞.
    fn until_reach(&self, y: f64, vy: f64) -> f64 {
        if self.in_reach(y) {
            return 0.0;
        }
        let level = self.edge + self.side * self.plate.stroke();
        if self.g == 0.0 {
            let closing = -self.side * vy;
            return if closing > 0.0 {
                self.side * (y - level) / closing
            } else {
                f64::INFINITY
            };
        }
        let (lo, hi) = if self.side > 0.0 {
            (level, f64::INFINITY)
        } else {
            (f64::NEG_INFINITY, level)
        };
        exit_time(y, vy, self.g, lo, hi).0
    }
}

/// A predicted meeting with a plate, or a time to predict again.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Meeting {
    /// The particle meets the plate then.
    Hit(f64),
    /// No meeting was found up to then (a grazing flight, or the flight left the plate's
    /// reach and may come back): predict again at that time.
    Recheck(f64),
    /// Not before the horizon.
    None,
}

impl Md {
    /// The plates, if the box has them.
    pub(super) fn plates(&self) -> Option<(Plate, Plate)> {
        match self.setup.boundary {
            super::Boundary::Plates { bottom, top } => Some((bottom, top)),
            _ => None,
        }
    }

    fn gap(&self, i: usize, top: bool, plate: Plate) -> Gap {
        let radius = self.kinds[self.p[i].kind as usize].radius;
        let side = if top { -1.0 } else { 1.0 };
        Gap {
            side,
            edge: -side * (0.5 * self.length[1] - radius),
            g: self.gravity(),
            plate,
            bound: self.gravity().abs() + plate.amplitude * plate.angular_frequency.powi(2),
        }
    }

    /// When particle i (at `now`) next meets the plate on its `top` side, searched no further
    /// than `horizon` (an earlier event of i predicts it again anyway).
    pub(super) fn plate_meeting(&self, i: usize, top: bool, plate: Plate, horizon: f64) -> Meeting {
        let gap = self.gap(i, top, plate);
        let (y0, v0) = (self.p[i].r[1], self.p[i].v[1]);
        let state = |t: f64| {
            let dt = t - self.now;
            (y0 + v0 * dt - self.fallen(dt), v0 - gap.g * dt)
        };
        let mut t = self.now + gap.until_reach(y0, v0);
        if t >= horizon {
            return Meeting::None;
        }
        for _ in 0..MOST_STEPS {
            let (y, vy) = state(t);
            if !gap.in_reach(y) && gap.side * vy > 0.0 {
                // Left the plate's reach, moving away: it may come back.
                return Meeting::Recheck(t);
            }
            let (s, rate) = gap.at(t, y, vy);
            if s <= CONTACT && rate < 0.0 {
                return Meeting::Hit(t);
            }
            let s = s.max(0.0);
            let root = (rate * rate + 2.0 * gap.bound * s).sqrt();
            let step = if rate < 0.0 {
                // The first root of s + s′τ − Kτ²/2, in the form without cancellation.
                2.0 * s / (root - rate)
            } else if gap.bound > 0.0 {
                (rate + root) / gap.bound
            } else {
                f64::INFINITY
            };
            t += step.max(f64::EPSILON * t.abs());
            if t >= horizon {
                return Meeting::None;
            }
        }
        Meeting::Recheck(t)
    }

    /// Particle i (at `now`) meets the plate on its `top` side: the normal velocity relative
    /// to the plate reversed and scaled by e (by 1 within the TC time of i's last collision,
    /// as pair collisions), the plate's work Σ J·u kept. The gas's momentum and energy
    /// exchanged count as crossing the wall's plane.
    pub(super) fn bounce_off_plate(&mut self, i: usize, top: bool, block: &mut Option<&mut granseg_core::Block>) {
        let (bottom, upper) = self.plates().expect("a plate event in a box with plates");
        let plate = if top { upper } else { bottom };
        let e = if self.now - self.plan[i].last < self.setup.tc {
            1.0
        } else {
            plate.restitution
        };
        let side = if top { -1.0 } else { 1.0 };
        // The plate's velocity along y.
        let u = side * plate.lift(self.now).1;
        let old = self.p[i].v;
        let kind = self.p[i].kind as usize;
        let mass = self.kinds[kind].mass;
        self.p[i].v[1] = u - e * (old[1] - u);
        let impulse = mass * (self.p[i].v[1] - old[1]);
        self.plate_work += impulse * u;
        self.count[i] = self.count[i].wrapping_add(1);
        self.plan[i].last = self.now;
        self.count_at_wall(i, top, old, block);
    }
}
