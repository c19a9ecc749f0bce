//! Release validation (CI's --release step runs the ignored tests): MD against DSMC at the
//! paper's point and at strong inelasticity, in Cases I and II.

mod common;
use common::{input, json, num, params, run};
use granseg_sim::Outcome;

// Bounds measured with seeds 7, 1, 2, 3 (docs/VALIDATION.md, "MD against DSMC at the paper's
// point" and "at strong inelasticity"); χ and Λ are otherwise within 3 combined errors. The
// Case I differences quoted were measured before MD's thermostat of 0.5.0 (its noise now makes
// good the exchange with the impurities); at seed 7 the tests pass with it.

/// Case II at α = 0.9: MD's χ above DSMC's by up to 0.7 of a combined error, from the finite
/// density (g(σ) − 1 ≈ 0.018 at φ = 0.0071), relative to DSMC's χ.
const MD_CHI_DENSITY: f64 = 0.01;
/// Case II: MD's bulk energy balance is off by 0.015 on average (largest 0.039) after its
/// calibration's last round; a calibration that does not work is 0.5 off.
const MD_IMBALANCE: f64 = 0.06;
/// Case II: MD's a* at balance lies 1.0-1.8% above DSMC's (the finite density).
const MD_A_STAR_DENSITY: f64 = 0.03;

#[test]
#[ignore = "validation: ~2 min in release"]
fn md_agrees_with_dsmc_in_case_ii() {
    // The same point sheared by the walls (speeds calibrated by the bulk energy balance in
    // both engines). The impurities are 2% of the particles, close to the tracer limit that
    // DSMC (Boltzmann-Lorentz) simulates exactly: with 10% impurities of mass 2 the MD gas
    // itself changed (a* 4% and χ 1.8% above DSMC; the heavy impurities alter its viscosity
    // and cooling). The warmup is twice Case I's: the shear flow builds up from rest across
    // the slab (with 150 collisions per particle the MD bulk was still heating up when the
    // calibration ended). Bounds from this pair of runs with seeds 7, 1, 2, 3:
    // - The calibration stops when a round measures |H − C| below 0.5% of C and twice its
    //   error, but a round is short (its error 1-3% of C), so the sampled balance is off by
    //   what the last round could not see: 0.015 on average (spread 0.021, largest 0.039) in
    //   the MD runs. Bounded at 0.06, which a calibration that does not work (0.5 off,
    //   `unbalanced_case_ii_walls_are_a_warning`) does not meet.
    // - a* follows that imbalance δ (the viscous heating grows as a*², so a*/√(1 + δ) is the
    //   shear rate at balance). At balance MD's a* is 1.6% above DSMC's (1.8%, 1.7%, 1.0%,
    //   1.7%; MD is not at zero density, g(σ) − 1 ≈ 0.018 at φ = 0.0071): bounded at 3%.
    // - χ: MD − DSMC = +0.001, +0.003, +0.007, −0.009 (combined errors 0.006-0.008): 3
    //   combined errors and 1% for the finite density.
    // - Λ: within 3 combined errors (~0.1: 200 impurities), no allowance: both engines solve
    //   the same problem, so the ansatz's offset of paper_point_case_ii is not in it.
    let (md, dsmc) = md_and_dsmc(
        "II",
        0.9,
        "particles = 10000\nwarmup = 300\nsample = 400",
        "[md]\nimpurities = 200",
    );
    assert_shear_agrees(&md, &dsmc);
    assert_agree(&md, &dsmc, "chi", MD_CHI_DENSITY * num(&dsmc, "chi"));
    assert_agree(&md, &dsmc, "lambda", 0.0);
}

#[test]
#[ignore = "validation: ~2 min in release"]
fn md_agrees_with_dsmc_in_case_i() {
    // φ = 0.0071, α = α0 = 0.9, μ = 2: MD (no molecular chaos assumed) against DSMC of the
    // Boltzmann equations; χ and Λ within 3 combined standard errors. The impurities are 2%
    // (200), as in Case II: at 10% they take a fifth of the noise's energy and hand it to the
    // gas (q_y 8% lower), no longer tracers. With seeds 7, 1, 2, 3 MD − DSMC was −0.0033,
    // +0.0005, −0.0045, −0.0056 in χ (combined errors 0.005-0.009) and −0.003, +0.210,
    // +0.073, +0.045 in Λ (combined errors 0.05-0.11).
    let (md, dsmc) = md_and_dsmc(
        "I",
        0.9,
        "particles = 10000\nwarmup = 100\nsample = 400",
        "[md]\nimpurities = 200",
    );
    assert_agree(&md, &dsmc, "chi", 0.0);
    assert_agree(&md, &dsmc, "lambda", 0.0);
}

#[test]
#[ignore = "validation: ~1 min in release"]
fn md_agrees_with_dsmc_in_case_i_at_strong_inelasticity() {
    // α = α0 = 0.6, μ = 2, otherwise as at α = 0.9. With seeds 7, 1, 2, 3 MD − DSMC was
    // +0.0097, +0.0101, −0.0015, +0.0101 in χ (combined errors 0.008-0.014; +0.9, +1.2, −0.2,
    // +0.7 of them) and +0.030, +0.043, +0.061, −0.072 in Λ (combined errors 0.05-0.10):
    // within 3 combined errors, no allowance.
    let (md, dsmc) = md_and_dsmc(
        "I",
        0.6,
        "particles = 10000\nwarmup = 100\nsample = 400",
        "[md]\nimpurities = 200",
    );
    assert_agree(&md, &dsmc, "chi", 0.0);
    assert_agree(&md, &dsmc, "lambda", 0.0);
}

#[test]
#[ignore = "validation: ~1 min in release"]
fn md_agrees_with_dsmc_in_case_ii_at_strong_inelasticity() {
    // α = α0 = 0.75, μ = 2, otherwise as at α = 0.9. With seeds 7, 1, 2, 3: MD's bulk energy
    // balance +0.001, +0.010, +0.026, +0.019 (bounded at 0.06 as at 0.9); a* at balance
    // 0.9%, 1.1%, 1.5%, 0.8% above DSMC's (bounded at 3%); MD − DSMC −0.0016, −0.0030,
    // +0.0034, −0.0077 in χ (combined errors ~0.009) and +0.18, −0.087, +0.059, −0.155 in Λ
    // (combined errors 0.09-0.18): χ and Λ within 3 combined errors, no allowance (at 0.9 χ
    // needs 1% more for the finite density; here the differences stay within 0.8 errors).
    let (md, dsmc) = md_and_dsmc(
        "II",
        0.75,
        "particles = 10000\nwarmup = 300\nsample = 400",
        "[md]\nimpurities = 200",
    );
    assert_shear_agrees(&md, &dsmc);
    assert_agree(&md, &dsmc, "chi", 0.0);
    assert_agree(&md, &dsmc, "lambda", 0.0);
}

/// The paper's thermostat (VGK14 sec. IV): the Case I noise makes good the gas's whole energy
/// loss, to itself and to the impurities, so that 10% real impurities identical to the gas
/// (μ = ω = 1, α0 = α = 0.9, colliding with each other too) are the gas: q_y flat within 3
/// times its noise, χ = 1 and Λ = 0 within 3 errors, no allowance. (A noise that saw the gas–gas
/// losses alone left q_y 20% uneven, 48 times its noise: docs/VALIDATION.md.)
#[test]
#[ignore = "validation: ~40 s in release"]
fn md_identical_impurities_at_ten_percent_are_the_gas() {
    let md_table = "[md]\nimpurities = 1000\nimpurity_alpha = 0.9";
    let o = md_run("I", 0.9, 1.0, "particles = 10000\nwarmup = 400\nsample = 400", md_table);
    let (chi, chi_err) = (num(&o, "chi"), num(&o, "chi_err"));
    let (lambda, lambda_err) = (num(&o, "lambda"), num(&o, "lambda_err"));
    assert!((chi - 1.0).abs() < 3.0 * chi_err, "χ = {chi} ± {chi_err}");
    assert!(lambda.abs() < 3.0 * lambda_err, "Λ = {lambda} ± {lambda_err}");
    assert_q_y_flat(&o);
}

/// The run: 4% impurities of mass 0.5 (α = α0 = 0.9, 10000 particles, warmup 400,
/// sample 400, two replicas): q_y's bulk spread within 3 times its noise (it was 13.4%
/// against a noise of 0.8% when the exchange with the impurities went unaccounted).
#[test]
#[ignore = "validation: ~35 s in release"]
fn md_light_impurities_at_four_percent_keep_q_y_flat() {
    let run_text = "particles = 10000\nwarmup = 400\nsample = 400";
    assert_q_y_flat(&md_run("I", 0.9, 0.5, run_text, "[md]\nimpurities = 400"));
}

/// q_y's bulk spread within 3 times the spread its noise alone would give.
fn assert_q_y_flat(o: &Outcome) {
    let (spread, noise) = (num(o, "heat_flux_spread"), num(o, "heat_flux_spread_noise"));
    assert!(spread < 3.0 * noise, "q_y spread {spread} against its noise {noise}");
}

/// MD and DSMC runs at α = α0 = `alpha`, μ = 2, h = 15, T+/T− = 5 in `case` (the paper's
/// point at α = 0.9).
fn md_and_dsmc(case: &str, alpha: f64, run_text: &str, md_table: &str) -> (Outcome, Outcome) {
    let md = md_run(case, alpha, 2.0, run_text, md_table);
    let dsmc = run(&params(&input(case, alpha, alpha, 2.0, 15.0, 5.0, run_text, "")));
    (md, dsmc)
}

/// An MD run at α = α0 = `alpha`, mass ratio `mu`, h = 15, T+/T− = 5 in `case`.
fn md_run(case: &str, alpha: f64, mu: f64, run_text: &str, md_table: &str) -> Outcome {
    let mut p = params(&input(case, alpha, alpha, mu, 15.0, 5.0, run_text, md_table));
    p.engine = granseg_core::Engine::Md;
    run(&p)
}

/// Case II: MD's bulk energy balance within `MD_IMBALANCE`, and its a* at balance (a*/√(1 + δ)
/// for an imbalance δ: the viscous heating grows as a*²) within `MD_A_STAR_DENSITY` of DSMC's.
fn assert_shear_agrees(md: &Outcome, dsmc: &Outcome) {
    let imbalance = |o: &Outcome| json(o)["energy_balance"]["relative_imbalance"].as_f64().unwrap();
    assert!(
        imbalance(md).abs() < MD_IMBALANCE,
        "MD bulk energy balance off by {}",
        imbalance(md)
    );
    let balanced = |o: &Outcome| num(o, "a_star") / (1.0 + imbalance(o)).sqrt();
    let (a_md, a_dsmc) = (balanced(md), balanced(dsmc));
    assert!(
        (a_md / a_dsmc - 1.0).abs() < MD_A_STAR_DENSITY,
        "a* at balance: MD {a_md} vs DSMC {a_dsmc}"
    );
}

/// `key` of the MD and DSMC runs within 3 combined standard errors plus `allowance`.
fn assert_agree(md: &Outcome, dsmc: &Outcome, key: &str, allowance: f64) {
    let (a, b) = (num(md, key), num(dsmc, key));
    let err = (num(md, &format!("{key}_err")).powi(2) + num(dsmc, &format!("{key}_err")).powi(2)).sqrt();
    assert!(
        (a - b).abs() < 3.0 * err + allowance,
        "{key}: MD {a} vs DSMC {b} (combined error {err}, allowance {allowance})"
    );
}
