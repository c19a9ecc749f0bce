//! The Case I white-noise forcing (VGK14 sec. III.A), the same in both engines.
//!
//! The noise is a Fokker–Planck term −½ξ²∂²/∂v² acting alike on gas and impurities, with an
//! intensity ξ²(y) that keeps the heat flux uniform (VGK14 eq. qbal, sec. IV's "energy inputs
//! in the simulations"): in each slab the energy injected equals, on time average, the energy
//! the gas loses in collisions there, with one another and (MD, whose gas feels its
//! impurities) to the impurities, so that the gas's whole energy balance is uniform. Each slab
//! (a DSMC collision cell, an MD layer of cells) keeps running averages, with a memory of
//! `memory` kicks, of the gas energy L̄ lost there between two kicks and of its gas count N̄;
//! at a kick every particle of the slab gets an independent Gaussian velocity change of
//! variance s² = 2L̄/(d N̄) per component, so that the gas gains d N̄ s²/2 = L̄ on average.
//!
//! Independent kicks are the Fokker–Planck operator's own discretisation: each particle's
//! velocity diffuses on its own, with the same ξ² for both species (VGK14 sec. III.A). The
//! momentum is conserved on average (eq. 2.14), not kick by kick: a variant that took each
//! slab's mean kick away would conserve it exactly but lower the gas's variance by a
//! fraction 1/N̄ (and the tracers', which are not part of the slab's momentum, would need
//! another variance). An impurity identical to the gas gets the gas's kicks either way.

use crate::random::{normal, Xoshiro};
use serde::{Deserialize, Serialize};

/// The running averages behind the noise, per slab.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WhiteNoise {
    /// Kicks in the running averages.
    memory: f64,
    /// L̄: gas energy lost in the slab between two kicks.
    loss: Vec<f64>,
    /// N̄: gas particles in the slab.
    count: Vec<f64>,
}

impl WhiteNoise {
    /// Averages started at `loss` and `count` per slab.
    pub fn new(memory: f64, loss: Vec<f64>, count: Vec<f64>) -> Self {
        WhiteNoise { memory, loss, count }
    }

    /// Take the energy `lost` in each slab since the last kick and its gas count now into the
    /// averages; the standard deviation s of this kick's velocity change in each slab
    /// (dimension `d`).
    pub fn update(&mut self, lost: &[f64], occupied: impl Iterator<Item = f64>, d: f64) -> Vec<f64> {
        let decay = 1.0 / self.memory;
        self.loss
            .iter_mut()
            .zip(self.count.iter_mut())
            .zip(lost.iter().zip(occupied))
            .map(|((loss, count), (&lost, occupied))| {
                *loss += decay * (lost - *loss);
                *count += decay * (occupied - *count);
                if *count > 0.0 {
                    (2.0 * *loss / (d * *count)).max(0.0).sqrt()
                } else {
                    0.0
                }
            })
            .collect()
    }
}

/// Kick the first `components` velocity components of `v` by independent Gaussian changes of
/// standard deviation `s`; the kinetic energy gained per unit mass, v·Δv + Δv²/2.
#[inline]
pub fn kick(v: &mut [f64; 3], s: f64, components: usize, rng: &mut Xoshiro) -> f64 {
    let mut gain = 0.0;
    for vk in v.iter_mut().take(components) {
        let dv = s * normal(rng);
        gain += *vk * dv + 0.5 * dv * dv;
        *vk += dv;
    }
    gain
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A steady loss L in a slab of N particles gives, once the averages have forgotten their
    /// start, s² = 2L/(dN): the d N s²/2 gained per kick equals the energy lost.
    #[test]
    fn the_noise_injects_what_the_gas_lost() {
        let mut noise = WhiteNoise::new(10.0, vec![0.0, 5.0], vec![100.0, 0.0]);
        let mut sd = Vec::new();
        for _ in 0..2000 {
            sd = noise.update(&[3.0, 0.0], [50.0, 0.0].into_iter(), 3.0);
        }
        let injected = 3.0 * 50.0 * sd[0] * sd[0] / 2.0;
        assert!((injected - 3.0).abs() < 1e-9, "{injected}");
        assert_eq!(sd[1], 0.0, "an empty slab gets no kick");
    }
}
