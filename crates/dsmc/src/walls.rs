//! Diffuse (thermal) walls: a particle that hits a wall leaves with the wall's flux-weighted
//! Maxwellian for its own mass, at the wall's temperature and moving with the wall along x.

use granseg_core::random::{normal, uniform_open0, Xoshiro};
use granseg_theory::Dim;

/// One wall: temperature (units of T−) and speed along x (units of √(T−/m)).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Wall {
    pub temperature: f64,
    pub speed: f64,
}

impl Wall {
    /// The velocity of a particle of mass `mass` leaving the wall; `up` is +1 for the bottom
    /// wall (the particle leaves upward) and −1 for the top wall. The normal component has
    /// density ∝ |v_y| exp(−m v_y²/2T); the tangential ones are Gaussian about the wall's
    /// velocity.
    #[inline]
    pub fn emit(&self, mass: f64, up: f64, dim: Dim, rng: &mut Xoshiro) -> [f64; 3] {
        let scale = (self.temperature / mass).sqrt();
        let normal_speed = scale * (-2.0 * uniform_open0(rng).ln()).sqrt();
        let vx = self.speed + scale * normal(rng);
        let vz = match dim {
            Dim::Three => scale * normal(rng),
            Dim::Two => 0.0,
        };
        [vx, up * normal_speed, vz]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use granseg_core::random::stream;

    #[test]
    fn emitted_flux_carries_the_wall_temperature() {
        // For a flux-weighted Maxwellian: ⟨v_y²⟩ = 2T/m and ⟨v_x⟩ = U, ⟨(v_x − U)²⟩ = T/m.
        // Tolerances: 4 standard errors of the means of the 4e5 draws. v_y² (Rayleigh: ⟨v_y⁴⟩ =
        // 8(T/m)²) and (v_x − U)² (Gaussian) have relative standard deviations 1 and √2; v_x
        // has √(T/m).
        let wall = Wall {
            temperature: 5.0,
            speed: 1.5,
        };
        let mut rng = stream(5, 0);
        let n = 400_000;
        let (mut vy2, mut vx, mut vx2) = (0.0, 0.0, 0.0);
        for _ in 0..n {
            let v = wall.emit(2.0, -1.0, Dim::Three, &mut rng);
            assert!(v[1] < 0.0);
            vy2 += v[1] * v[1];
            vx += v[0];
            vx2 += (v[0] - 1.5) * (v[0] - 1.5);
        }
        let n = n as f64;
        let error = |sd: f64| 4.0 * sd / n.sqrt();
        assert!((vy2 / n / (2.0 * 5.0 / 2.0) - 1.0).abs() < error(1.0));
        assert!((vx / n - 1.5).abs() < error((5.0f64 / 2.0).sqrt()));
        assert!((vx2 / n / (5.0 / 2.0) - 1.0).abs() < error(2f64.sqrt()));
    }
}
