//! The second and third velocity moments of the analysis: the impurity's stress and heat
//! flux taken about the gas's local flow (from the lab-frame sums of the sampler), and the
//! bulk's reduced pressure tensors and mean heat fluxes.

use crate::analysis::BinProfile;

/// The impurity's stress and heat flux per impurity about the gas's flow u = (u_x, u_y, 0):
/// m0⟨V_iV_j⟩ = m0(⟨v_iv_j⟩ − u_i⟨v_j⟩ − u_j⟨v_i⟩ + u_iu_j) and
/// (m0/2)⟨V²V_k⟩ = (m0/2)(⟨v²v_k⟩ − u_k⟨v²⟩ − 2Σ_i u_i⟨v_iv_k⟩ + 2u_k Σ_i u_i⟨v_i⟩ + u²⟨v_k⟩ − u²u_k),
/// from the lab-frame sums of `sampler::Block::add_impurity`.
pub(crate) struct TracerMoments {
    /// xx, yy, zz, xy.
    pub p: [f64; 4],
    /// x, y.
    pub q: [f64; 2],
}

impl TracerMoments {
    pub(crate) fn about(im: &[f64; crate::sampler::IMPURITY_MOMENTS], u: [f64; 2], m0: f64) -> Self {
        let c = im[0].max(f64::MIN_POSITIVE);
        let mean = |k: usize| im[k] / c;
        let v = [mean(1), mean(2), mean(3)];
        let (xx, yy, zz, xy, v2) = (mean(5), mean(6), mean(7), mean(8), mean(4));
        let central = |s: f64, i: usize, j: usize| {
            let (ui, uj) = (u.get(i).copied().unwrap_or(0.0), u.get(j).copied().unwrap_or(0.0));
            s - ui * v[j] - uj * v[i] + ui * uj
        };
        let u2 = u[0] * u[0] + u[1] * u[1];
        let u_dot_v = u[0] * v[0] + u[1] * v[1];
        let third = |v2vk: f64, k: usize, u_dot_vvk: f64| {
            v2vk - u[k] * v2 - 2.0 * u_dot_vvk + 2.0 * u[k] * u_dot_v + u2 * v[k] - u2 * u[k]
        };
        TracerMoments {
            p: [
                m0 * central(xx, 0, 0),
                m0 * central(yy, 1, 1),
                m0 * central(zz, 2, 2),
                m0 * central(xy, 0, 1),
            ],
            q: [
                0.5 * m0 * third(mean(9), 0, u[0] * xx + u[1] * xy),
                0.5 * m0 * third(mean(10), 1, u[0] * xy + u[1] * yy),
            ],
        }
    }
}

/// The bulk's reduced pressure tensors and mean heat fluxes, of the gas and of the impurity
/// (whose velocities are taken about the gas's flow). Components xx, yy, zz, xy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BulkMoments {
    /// P*_ij = Σ P_ij / Σ n T over the bulk bins.
    pub gas_pressure: [f64; 4],
    /// P0*_ij = Σ n0 (P0_ij/n0) / Σ n0 T over the bulk bins: the impurity's stress in units of
    /// the gas's temperature, as χ = Σ n0 T0 / Σ n0 T (its trace over d is χ about the gas's
    /// flow).
    pub impurity_pressure: [f64; 4],
    /// The bulk means of q_x, q0_x/n0 and q0_y/n0 (`BinProfile`'s units).
    pub q_x: f64,
    pub q0_x: f64,
    pub q0_y: f64,
}

impl BulkMoments {
    pub(crate) fn over(p: &[BinProfile]) -> Self {
        let sum = |f: &dyn Fn(&BinProfile) -> f64| p.iter().map(f).sum::<f64>();
        let (nt, n0t) = (sum(&|b| b.n * b.temperature), sum(&|b| b.n0 * b.temperature));
        let mean = |f: &dyn Fn(&BinProfile) -> f64| sum(f) / p.len() as f64;
        BulkMoments {
            gas_pressure: [
                sum(&|b| b.p_xx) / nt,
                sum(&|b| b.p_yy) / nt,
                sum(&|b| b.p_zz) / nt,
                sum(&|b| b.p_xy) / nt,
            ],
            impurity_pressure: [
                sum(&|b| b.n0 * b.p0_xx) / n0t,
                sum(&|b| b.n0 * b.p0_yy) / n0t,
                sum(&|b| b.n0 * b.p0_zz) / n0t,
                sum(&|b| b.n0 * b.p0_xy) / n0t,
            ],
            q_x: mean(&|b| b.q_x),
            q0_x: mean(&|b| b.q0_x),
            q0_y: mean(&|b| b.q0_y),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampler::{Block, Geometry};

    /// The impurity's stress and heat flux about the gas's flow, from the lab-frame sums of
    /// `Block::add_impurity`, are those computed directly from the peculiar velocities (to
    /// round-off), whatever the flow.
    #[test]
    fn tracer_moments_about_the_gas_flow_are_those_of_the_peculiar_velocities() {
        let geometry = Geometry { h: 1.0, bins: 1 };
        let mut block = Block::new(geometry);
        let velocities: Vec<[f64; 3]> = (0..50)
            .map(|k| {
                let k = k as f64;
                [(0.37 * k).sin() + 0.3, (1.3 * k).cos() - 0.1, (0.71 * k).sin() * 0.5]
            })
            .collect();
        for &v in &velocities {
            block.add_impurity(0.0, v);
        }
        let (m0, u) = (2.5, [0.8, -0.15]);
        let t = TracerMoments::about(&block.impurity[0], u, m0);
        let n = velocities.len() as f64;
        let peculiar: Vec<[f64; 3]> = velocities.iter().map(|v| [v[0] - u[0], v[1] - u[1], v[2]]).collect();
        let mean = |f: &dyn Fn(&[f64; 3]) -> f64| peculiar.iter().map(f).sum::<f64>() / n;
        let c2 = |c: &[f64; 3]| c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
        let expected_p = [
            m0 * mean(&|c| c[0] * c[0]),
            m0 * mean(&|c| c[1] * c[1]),
            m0 * mean(&|c| c[2] * c[2]),
            m0 * mean(&|c| c[0] * c[1]),
        ];
        let expected_q = [0.5 * m0 * mean(&|c| c2(c) * c[0]), 0.5 * m0 * mean(&|c| c2(c) * c[1])];
        for (a, b) in t.p.iter().zip(expected_p).chain(t.q.iter().zip(expected_q)) {
            assert!((a - b).abs() < 1e-13, "{a} against {b}");
        }
    }
}
