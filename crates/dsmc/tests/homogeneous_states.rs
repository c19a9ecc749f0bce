//! The homogeneous states of the kinetic theory, solved by the engine's collision scheme in
//! one periodic cell (no walls).
//!
//! References (first Sonine, van Noije & Ernst 1998):
//! homogeneous cooling a2 = 16(1−α)(1−2α²)/(9+24d−α(41−8d)+30α²(1−α)), ζ/ν = ζ*(1 + 3a2/16);
//! white-noise steady state a2 = 16(1−α)(1−2α²)/(73+56d−3α(35+8d)+30α²(1−α)).
//! The first-Sonine a2 is itself an approximation: for α ≥ 0.5 in d = 3 it is within ~15% of
//! the exact value (Brilliantov & Pöschel 2006; Santos & Montanero 2009). Every tolerance
//! below is three standard errors (from block averages) plus that model error.

use granseg_dsmc::HomogeneousBox;
use granseg_theory::cooling::zeta_star;
use granseg_theory::temperature_ratio::chi_case_i;
use granseg_theory::{Dim, Mechanics};

fn a2_cooling(alpha: f64, d: f64) -> f64 {
    16.0 * (1.0 - alpha) * (1.0 - 2.0 * alpha * alpha)
        / (9.0 + 24.0 * d - alpha * (41.0 - 8.0 * d) + 30.0 * alpha * alpha * (1.0 - alpha))
}

fn a2_white_noise(alpha: f64, d: f64) -> f64 {
    16.0 * (1.0 - alpha) * (1.0 - 2.0 * alpha * alpha)
        / (73.0 + 56.0 * d - 3.0 * alpha * (35.0 + 8.0 * d) + 30.0 * alpha * alpha * (1.0 - alpha))
}

/// Mean and standard error of `x` from `blocks` consecutive blocks.
fn blocked(x: &[f64], blocks: usize) -> (f64, f64) {
    let size = x.len() / blocks;
    let means: Vec<f64> = (0..blocks)
        .map(|b| x[b * size..(b + 1) * size].iter().sum::<f64>() / size as f64)
        .collect();
    let mean = means.iter().sum::<f64>() / blocks as f64;
    let var = means.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (blocks - 1) as f64;
    (mean, (var / blocks as f64).sqrt())
}

/// ν = n σ^{d−1} √(2T/m) with n σ^{d−1} λ̄ = [`Dim::mean_free_path_factor`] and λ̄ = 1.
fn nu(dim: Dim, t: f64) -> f64 {
    dim.mean_free_path_factor() * (2.0 * t).sqrt()
}

/// Homogeneous cooling in scaled variables: after every step the velocities are rescaled to
/// T = 1, which leaves the shape of the distribution (and so a2 and ζ*) unchanged.
fn cooling_state(alpha: f64, dim: Dim, seed: u64) -> ((f64, f64), (f64, f64)) {
    let m = Mechanics::new(alpha, alpha, 1.0, 1.0, dim).unwrap();
    let mut cell = HomogeneousBox::new(m, 20_000, 0, 0.02, seed);
    let d = dim.d();
    let (mut zetas, mut a2s) = (Vec::new(), Vec::new());
    for step in 0..14_000 {
        let before = cell.temperature();
        let lost = cell.collide();
        if step >= 4_000 {
            // T falls by ~ζΔt during the step: refer the loss to the step's mean temperature
            // (the energy-loss rate is ∝ T^{3/2}), which leaves an O(Δt²) error.
            let t = 0.5 * (before + cell.temperature());
            let n = cell.gas.len() as f64;
            zetas.push(lost / (cell.dt() * 0.5 * d * n * t) / nu(dim, t));
            if step % 10 == 0 {
                a2s.push(cell.a2());
            }
        }
        cell.rescale((1.0 / cell.temperature()).sqrt());
    }
    (blocked(&zetas, 10), blocked(&a2s, 10))
}

#[test]
fn homogeneous_cooling_rate_and_a2() {
    for (alpha, seed) in [(0.8, 1), (0.5, 2)] {
        let dim = Dim::Three;
        let ((zeta, zeta_err), (a2, a2_err)) = cooling_state(alpha, dim, seed);
        let a2_theory = a2_cooling(alpha, 3.0);
        let model = 0.15 * a2_theory.abs();
        assert!(
            (a2 - a2_theory).abs() < 3.0 * a2_err + model,
            "α = {alpha}: a2 = {a2} ± {a2_err}, first Sonine {a2_theory}"
        );
        let m = Mechanics::new(alpha, alpha, 1.0, 1.0, dim).unwrap();
        let zeta_theory = zeta_star(&m) * (1.0 + 3.0 * a2_theory / 16.0);
        let tolerance = 3.0 * zeta_err + zeta_star(&m) * 3.0 / 16.0 * model;
        assert!(
            (zeta - zeta_theory).abs() < tolerance,
            "α = {alpha}: ζ/ν = {zeta} ± {zeta_err}, theory {zeta_theory} (tolerance {tolerance})"
        );
    }
}

/// The first-Sonine a2 is above DSMC's in d = 2 at α = 0.5 too: seeds 1-5 of this state gave
/// a2 = 0.0731 (spread 0.0013) against 0.0829, 12% below, within the 15% allowed as in d = 3.
#[test]
fn homogeneous_cooling_in_two_dimensions() {
    let ((zeta, zeta_err), (a2, a2_err)) = cooling_state(0.5, Dim::Two, 3);
    let a2_theory = a2_cooling(0.5, 2.0);
    let model = 0.15 * a2_theory.abs();
    assert!(
        (a2 - a2_theory).abs() < 3.0 * a2_err + model,
        "a2 = {a2} ± {a2_err} vs {a2_theory}"
    );
    let m = Mechanics::new(0.5, 0.5, 1.0, 1.0, Dim::Two).unwrap();
    let zeta_theory = zeta_star(&m) * (1.0 + 3.0 * a2_theory / 16.0);
    assert!(
        (zeta - zeta_theory).abs() < 3.0 * zeta_err + zeta_star(&m) * 3.0 / 16.0 * model,
        "ζ/ν = {zeta} ± {zeta_err} vs {zeta_theory}"
    );
}

#[test]
fn white_noise_steady_state_temperature_ratio_and_a2() {
    // Equal noise variance for both species, the energy injected into the gas equal to what
    // it lost in that step. χ from eq. (3.3) is a Maxwellian approximation (the gas's a2 is
    // −0.012 in the first Sonine approximation here): this test with seeds 1-7 measured χ
    // 0.24-0.45% below it (mean 0.33%, spread 0.08%); the tolerance adds 0.6% to 3σ.
    let (alpha, mu) = (0.9, 2.0);
    let m = Mechanics::new(alpha, alpha, mu, 1.0, Dim::Three).unwrap();
    let mut cell = HomogeneousBox::new(m, 10_000, 10_000, 0.02, 4);
    let d = 3.0;
    let (mut chis, mut a2s) = (Vec::new(), Vec::new());
    for step in 0..24_000 {
        let lost = cell.collide();
        let variance = 2.0 * lost / (d * cell.gas.len() as f64);
        cell.kick(variance);
        if step >= 4_000 && step % 5 == 0 {
            chis.push(cell.impurity_temperature() / cell.temperature());
            a2s.push(cell.a2());
        }
    }
    let (chi, chi_err) = blocked(&chis, 10);
    let expected = chi_case_i(&m).unwrap();
    assert!(
        (chi - expected).abs() < 3.0 * chi_err + 0.006 * expected,
        "χ = {chi} ± {chi_err}, eq. 3.3 gives {expected}"
    );
    let (a2, a2_err) = blocked(&a2s, 10);
    let a2_theory = a2_white_noise(alpha, d);
    assert!(
        (a2 - a2_theory).abs() < 3.0 * a2_err + 0.15 * a2_theory.abs(),
        "a2 = {a2} ± {a2_err}, first Sonine {a2_theory}"
    );
}
