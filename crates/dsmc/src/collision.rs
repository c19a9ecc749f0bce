//! Binary collisions of smooth inelastic hard spheres (d = 3) and disks (d = 2).
//!
//! With g = v1 − v2 and the unit vector σ̂ along the line of centres (σ̂·g > 0), the
//! post-collision velocities are (inverting VGK14 eqs. 2.3, 2.17, 2.18)
//!
//! gas–gas (2.3):       v1' = v1 − ½(1+α)(σ̂·g)σ̂,   v2' = v2 + ½(1+α)(σ̂·g)σ̂,
//! impurity–gas (2.17): v0' = v0 − M(1+α0)(σ̂·g)σ̂,  M = m/(m+m0) (gas unchanged: tracer limit).
//!
//! For hard particles the collision rate is ∝ σ̂·g, so σ̂ is drawn with density ∝ σ̂·ĝ on the
//! hemisphere σ̂·ĝ > 0. Only the vector s = (σ̂·g)σ̂ enters.

use granseg_core::random::{uniform, Xoshiro};
use granseg_theory::Dim;

/// s = (σ̂·g)σ̂ for σ̂ drawn with density ∝ σ̂·ĝ.
///
/// d = 3: hard spheres scatter isotropically, so s = (g − |g|n̂)/2 with n̂ uniform on the
/// sphere (Marsaglia's method). d = 2: sin θ = 2U − 1 gives density ∝ cos θ, and
/// s = cos θ (cos θ g + sin θ g⊥) with g⊥ = (−g_y, g_x).
#[inline]
pub fn impact(g: [f64; 3], dim: Dim, rng: &mut Xoshiro) -> [f64; 3] {
    match dim {
        Dim::Three => {
            let g_abs = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
            let (a, b, s) = loop {
                let a = 2.0 * uniform(rng) - 1.0;
                let b = 2.0 * uniform(rng) - 1.0;
                let s = a * a + b * b;
                if s < 1.0 {
                    break (a, b, s);
                }
            };
            let r = 2.0 * (1.0 - s).sqrt();
            let n = [a * r, b * r, 1.0 - 2.0 * s];
            [
                0.5 * (g[0] - g_abs * n[0]),
                0.5 * (g[1] - g_abs * n[1]),
                0.5 * (g[2] - g_abs * n[2]),
            ]
        }
        Dim::Two => {
            let sin = 2.0 * uniform(rng) - 1.0;
            let cos = (1.0 - sin * sin).sqrt();
            [cos * (cos * g[0] - sin * g[1]), cos * (cos * g[1] + sin * g[0]), 0.0]
        }
    }
}

/// Gas–gas collision with impact vector s = (σ̂·g)σ̂ (VGK14 eq. 2.3). Returns the kinetic
/// energy lost, (1 − α²)(σ̂·g)²/4 (m = 1, reduced mass ½).
#[inline]
pub fn gas_pair(v1: &mut [f64; 3], v2: &mut [f64; 3], s: [f64; 3], alpha: f64) -> f64 {
    let k = 0.5 * (1.0 + alpha);
    for i in 0..3 {
        v1[i] -= k * s[i];
        v2[i] += k * s[i];
    }
    0.25 * (1.0 - alpha * alpha) * (s[0] * s[0] + s[1] * s[1] + s[2] * s[2])
}

/// Impurity–gas collision (VGK14 eq. 2.17): only the impurity's velocity changes, by
/// −M(1+α0) s; `kick` = M(1+α0).
#[inline]
pub fn tracer(v0: &mut [f64; 3], s: [f64; 3], kick: f64) {
    for i in 0..3 {
        v0[i] -= kick * s[i];
    }
}

/// |v1 − v2| and v1 − v2.
#[inline]
pub fn relative(v1: &[f64; 3], v2: &[f64; 3]) -> ([f64; 3], f64) {
    let g = [v1[0] - v2[0], v1[1] - v2[1], v1[2] - v2[2]];
    (g, (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use granseg_core::random::stream;

    fn energy(v: &[f64; 3], m: f64) -> f64 {
        0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    }

    #[test]
    fn gas_collision_conserves_momentum_and_loses_the_predicted_energy() {
        let mut rng = stream(7, 0);
        for dim in [Dim::Two, Dim::Three] {
            for alpha in [1.0, 0.9, 0.5, 0.1] {
                for _ in 0..1000 {
                    let z = if dim == Dim::Three { 1.0 } else { 0.0 };
                    let mut v1 = [uniform(&mut rng) - 0.5, 2.0 * uniform(&mut rng), z * uniform(&mut rng)];
                    let mut v2 = [uniform(&mut rng), -uniform(&mut rng), -z * uniform(&mut rng)];
                    let (p0, e0) = (
                        [v1[0] + v2[0], v1[1] + v2[1], v1[2] + v2[2]],
                        energy(&v1, 1.0) + energy(&v2, 1.0),
                    );
                    let (g, _) = relative(&v1, &v2);
                    let s = impact(g, dim, &mut rng);
                    // σ̂·g > 0 and s ∥ σ̂: s·g = (σ̂·g)² ≥ 0.
                    assert!(s[0] * g[0] + s[1] * g[1] + s[2] * g[2] >= 0.0);
                    let sg2 = s[0] * s[0] + s[1] * s[1] + s[2] * s[2];
                    let lost = gas_pair(&mut v1, &mut v2, s, alpha);
                    let p1 = [v1[0] + v2[0], v1[1] + v2[1], v1[2] + v2[2]];
                    for i in 0..3 {
                        assert!((p1[i] - p0[i]).abs() < 1e-14);
                    }
                    let e1 = energy(&v1, 1.0) + energy(&v2, 1.0);
                    assert!((e0 - e1 - lost).abs() < 1e-13, "energy balance");
                    assert!((lost - 0.25 * (1.0 - alpha * alpha) * sg2).abs() < 1e-15);
                    if dim == Dim::Two {
                        assert_eq!(v1[2], z * v1[2]);
                    }
                }
            }
        }
    }

    #[test]
    fn tracer_collision_is_the_two_body_rule_with_the_gas_recoil_dropped() {
        // Against the full two-body collision: the tracer's new velocity is the same, and the
        // pair's momentum would be conserved if the gas particle recoiled by +M0(1+α0)s.
        let mut rng = stream(3, 0);
        let (mu, alpha0) = (3.0, 0.7);
        let (big_m, big_m0) = (1.0 / (1.0 + mu), mu / (1.0 + mu));
        for _ in 0..100 {
            let mut v0 = [uniform(&mut rng), uniform(&mut rng), uniform(&mut rng)];
            let v1 = [-uniform(&mut rng), uniform(&mut rng), -uniform(&mut rng)];
            let before = v0;
            let (g, _) = relative(&v0, &v1);
            let s = impact(g, Dim::Three, &mut rng);
            tracer(&mut v0, s, big_m * (1.0 + alpha0));
            let v1_new: Vec<f64> = (0..3).map(|i| v1[i] + big_m0 * (1.0 + alpha0) * s[i]).collect();
            for i in 0..3 {
                let p_before = mu * before[i] + v1[i];
                let p_after = mu * v0[i] + v1_new[i];
                assert!((p_before - p_after).abs() < 1e-14);
            }
            // Energy lost by the pair: (1 − α0²) m_r (σ̂·g)²/2 with m_r = μ/(1+μ).
            let sg2 = s[0] * s[0] + s[1] * s[1] + s[2] * s[2];
            let e_before = energy(&before, mu) + energy(&v1, 1.0);
            let v1n = [v1_new[0], v1_new[1], v1_new[2]];
            let e_after = energy(&v0, mu) + energy(&v1n, 1.0);
            let expected = 0.5 * (1.0 - alpha0 * alpha0) * mu / (1.0 + mu) * sg2;
            assert!((e_before - e_after - expected).abs() < 1e-13);
        }
    }

    #[test]
    fn impact_directions_have_density_proportional_to_cosine() {
        // ⟨(σ̂·ĝ)²⟩ over density ∝ cos θ on the hemisphere: d = 3: 1/2 (⟨cos⁴θ⟩ = 1/3, so a
        // variance of 1/12); d = 2: 2/3 (⟨cos⁴θ⟩ = 8/15, variance 4/45). Tolerance: 4 standard
        // errors of the mean of the 2e5 draws (~6.5e-4).
        let mut rng = stream(11, 0);
        for (dim, expected, variance) in [(Dim::Three, 0.5, 1.0 / 12.0), (Dim::Two, 2.0 / 3.0, 4.0 / 45.0)] {
            let g = [0.3, -1.2, if dim == Dim::Three { 0.4 } else { 0.0 }];
            let g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
            let n = 200_000;
            let mean: f64 = (0..n)
                .map(|_| {
                    let s = impact(g, dim, &mut rng);
                    (s[0] * g[0] + s[1] * g[1] + s[2] * g[2]) / g2
                })
                .sum::<f64>()
                / n as f64;
            let tolerance = 4.0 * (variance / n as f64).sqrt();
            assert!(
                (mean - expected).abs() < tolerance,
                "d = {dim}: {mean}, tolerance {tolerance}"
            );
        }
    }
}
