//! Flights under gravity: a uniform acceleration g along −y bends every flight into the
//! parabola y(t) = y + v_y t − g t²/2, v_y(t) = v_y − g t (x and z stay straight). Pair
//! contact times are those of straight flights (the acceleration is common to both particles
//! and cancels in their relative motion, once both are taken to the same time); walls, cell
//! boundaries and cube faces are reached on the parabola, found here.

use super::Md;

/// The time t ≥ 0 at which the parabola from y at velocity v_y (acceleration g ≠ 0 along −y)
/// leaves the interval [lo, hi], and whether through the top (`hi` = ∞ or `lo` = −∞: that side
/// is open; both open: t = ∞).
///
/// Directed, so that round-off at a boundary just crossed cannot bring the particle back: a
/// flight rising through `hi` or falling through `lo` leaves now (t = 0) if it is already
/// beyond it, and a boundary is only ever left in the direction of motion there. Every root is
/// taken in the form without cancellation.
pub(super) fn exit_time(y: f64, vy: f64, g: f64, lo: f64, hi: f64) -> (f64, bool) {
    if g < 0.0 {
        // The mirror image y → −y of an acceleration along +y.
        let (t, up) = exit_falling(-y, -vy, -g, -hi, -lo);
        (t, !up)
    } else {
        exit_falling(y, vy, g, lo, hi)
    }
}

/// `exit_time` for g > 0.
fn exit_falling(y: f64, vy: f64, g: f64, lo: f64, hi: f64) -> (f64, bool) {
    let mut fall_from = (y, vy, 0.0);
    if vy > 0.0 {
        let rise = (hi - y).max(0.0);
        let apex_gain = 0.5 * vy * vy / g;
        if rise <= apex_gain {
            // Through the top on the way up: the smaller root of g t²/2 − v_y t + rise = 0.
            let disc = (vy * vy - 2.0 * g * rise).max(0.0);
            return (2.0 * rise / (vy + disc.sqrt()), true);
        }
        // It turns below the top at t = v_y/g and falls from the apex.
        fall_from = (y + apex_gain, 0.0, vy / g);
    }
    let (from, v, start) = fall_from;
    if lo == f64::NEG_INFINITY {
        return (f64::INFINITY, false);
    }
    let drop = (from - lo).max(0.0);
    if drop == 0.0 {
        return (start, false);
    }
    // The positive root of g t²/2 − v t − drop = 0 (v ≤ 0), without cancellation.
    let speed = -v;
    (
        start + 2.0 * drop / (speed + (speed * speed + 2.0 * g * drop).sqrt()),
        false,
    )
}

impl Md {
    /// The acceleration along −y in σ units (0 without gravity).
    #[inline(always)]
    pub(super) fn gravity(&self) -> f64 {
        self.setup.gravity
    }

    /// How far a particle has fallen after dt, g dt²/2 (0 without gravity, exactly, so that
    /// `y + v dt − fallen` is `y + v dt` to the last bit).
    #[inline(always)]
    pub(super) fn fallen(&self, dt: f64) -> f64 {
        0.5 * self.gravity() * dt * dt
    }
}

#[cfg(test)]
mod tests {
    use super::exit_time;

    /// The first exit from [lo, hi] by stepping along the parabola (a check of `exit_time`).
    fn stepped(y: f64, vy: f64, g: f64, lo: f64, hi: f64) -> (f64, bool) {
        let dt = 1e-6;
        for k in 1..100_000_000u64 {
            let t = k as f64 * dt;
            let yt = y + vy * t - 0.5 * g * t * t;
            if yt > hi || yt < lo {
                return (t, yt > hi);
            }
        }
        (f64::INFINITY, false)
    }

    #[test]
    fn exits_agree_with_a_stepped_parabola() {
        // Up through the top, up and back down through the bottom, down at once, and the
        // mirror images under an upward acceleration: within a step of 1e-6.
        for (y, vy, g, lo, hi) in [
            (0.0, 2.0, 1.0, -1.0, 1.0),
            (0.0, 1.0, 1.0, -1.0, 1.0),
            (0.5, -0.3, 2.0, 0.0, 1.0),
            (0.0, -2.0, -1.0, -1.0, 1.0),
            (0.0, -1.0, -1.0, -1.0, 1.0),
            (0.2, 0.0, 0.5, 0.0, 1.0),
        ] {
            let (t, up) = exit_time(y, vy, g, lo, hi);
            let (ts, ups) = stepped(y, vy, g, lo, hi);
            assert_eq!(up, ups, "{y} {vy} {g}");
            assert!((t - ts).abs() < 2e-6, "{y} {vy} {g}: {t} against {ts}");
        }
        // Thrown up at 1 from 0 under g = 1 in [−5, 5]: it turns at t = 1 (apex 0.5) and
        // reaches −5 at t = 1 + √11.
        let (t, up) = exit_time(0.0, 1.0, 1.0, -5.0, 5.0);
        assert!(!up && (t - (1.0 + 11f64.sqrt())).abs() < 1e-14, "{t}");
    }

    #[test]
    fn a_boundary_just_crossed_is_not_crossed_back_by_round_off() {
        // Just past the bottom of a cell entered upwards (1e-15 below it): the exit is the
        // top or, after turning, the bottom on the way down, never now.
        let (t, up) = exit_time(-1e-15, 1.0, 1.0, 0.0, 2.0);
        assert!(!up && (t - 2.0).abs() < 1e-12, "{t}");
        let (t, up) = exit_time(-1e-15, 1.0, 1.0, 0.0, 0.3);
        assert!(up && t > 0.3, "{t}");
        // Past the top, rising: now; past the bottom, falling: now.
        assert_eq!(exit_time(1.0 + 1e-15, 0.5, 1.0, 0.0, 1.0), (0.0, true));
        assert_eq!(exit_time(-1e-15, -0.5, 1.0, 0.0, 1.0), (0.0, false));
    }

    #[test]
    fn an_open_side_is_never_left() {
        // Rising under g > 0 with no top: it turns and falls to the bottom.
        let (t, up) = exit_time(0.0, 1.0, 1.0, -1.0, f64::INFINITY);
        assert!(!up && (t - (1.0 + 3f64.sqrt())).abs() < 1e-14, "{t}");
        assert_eq!(
            exit_time(0.0, 1.0, 1.0, f64::NEG_INFINITY, f64::INFINITY).0,
            f64::INFINITY
        );
        // Under an upward acceleration with no bottom it reaches the top.
        let (t, up) = exit_time(0.0, -1.0, -1.0, f64::NEG_INFINITY, 1.0);
        assert!(up && (t - (1.0 + 3f64.sqrt())).abs() < 1e-14, "{t}");
    }
}
