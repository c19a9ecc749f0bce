//! Bracketed root finding: a thin layer over Brent's method of the `roots` crate.

use roots::{find_root_brent, Convergency};

/// Stop when the bracket is a few ulps wide or the function is exactly zero.
struct Relative {
    max_iter: usize,
}

impl Convergency<f64> for Relative {
    fn is_root_found(&mut self, y: f64) -> bool {
        y == 0.0
    }
    fn is_converged(&mut self, x1: f64, x2: f64) -> bool {
        (x1 - x2).abs() <= 4.0 * f64::EPSILON * x1.abs().max(x2.abs()) + f64::MIN_POSITIVE
    }
    fn is_iteration_limit_reached(&mut self, iter: usize) -> bool {
        iter >= self.max_iter
    }
}

/// Why a bracketed search failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum RootFailure {
    NoBracket,
    NoConvergence,
}

/// The root of `f` in `[a, b]` (f(a) and f(b) of opposite signs, or one of them zero).
pub(crate) fn brent(a: f64, b: f64, f: impl FnMut(f64) -> f64) -> Result<f64, RootFailure> {
    let mut conv = Relative { max_iter: 200 };
    find_root_brent(a, b, f, &mut conv).map_err(|e| match e {
        roots::SearchError::NoBracketing => RootFailure::NoBracket,
        _ => RootFailure::NoConvergence,
    })
}

/// Search outward from `x0` by factors of `growth` (geometrically, for a positive variable)
/// until `f` changes sign between two neighbours; return the bracket. Both directions are tried
/// alternately, up to `x0 * span` and `x0 / span`.
pub(crate) fn bracket_geometric(x0: f64, growth: f64, span: f64, mut f: impl FnMut(f64) -> f64) -> Option<(f64, f64)> {
    let f0 = f(x0);
    if f0 == 0.0 {
        return Some((x0, x0));
    }
    let (mut up, mut fup) = (x0, f0);
    let (mut down, mut fdown) = (x0, f0);
    while up < x0 * span || down > x0 / span {
        if up < x0 * span {
            let next = up * growth;
            let fnext = f(next);
            if fnext.is_finite() && fnext * fup <= 0.0 {
                return Some((up, next));
            }
            up = next;
            fup = fnext;
        }
        if down > x0 / span {
            let next = down / growth;
            let fnext = f(next);
            if fnext.is_finite() && fnext * fdown <= 0.0 {
                return Some((next, down));
            }
            down = next;
            fdown = fnext;
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brent_finds_sqrt2_to_the_last_ulps() {
        let r = brent(1.0, 2.0, |x| x * x - 2.0).unwrap();
        assert!((r - std::f64::consts::SQRT_2).abs() <= 4.0 * f64::EPSILON * 2.0);
    }

    #[test]
    fn brent_reports_missing_bracket() {
        assert_eq!(brent(1.0, 2.0, |x| x * x + 1.0), Err(RootFailure::NoBracket));
    }

    #[test]
    fn geometric_bracket_contains_root() {
        let (a, b) = bracket_geometric(1.0, 1.5, 1e6, |x| x - 1234.5).unwrap();
        assert!(a <= 1234.5 && 1234.5 <= b);
        let (a, b) = bracket_geometric(1.0, 1.5, 1e6, |x| x - 1e-3).unwrap();
        assert!(a <= 1e-3 && 1e-3 <= b);
        assert!(bracket_geometric(1.0, 1.5, 10.0, |x| x + 1.0).is_none());
    }
}
