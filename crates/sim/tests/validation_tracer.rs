//! Release validation (CI's --release step runs the ignored tests): an impurity identical to
//! the gas is the gas, in DSMC, in Cases I, II and walls only, at α = 0.9 and 0.6.

mod common;
use common::{input, num, params, run};

/// The run of the identical-tracer tests: 30000 gas particles and 60000 tracers per replica,
/// the default cells (150) and time step (0.05 mean free times).
const IDENTICAL_TRACER_RUN: &str = "particles = 30000\nwarmup = 300\nsample = 1000\nreplicas = 2";

/// An impurity identical to the gas (μ = ω = 1, α0 = α) is a gas particle with a label: χ = 1
/// and Λ = 0 exactly in the kinetic equations, so within 3 of the run's standard errors, with
/// no allowance (χ's are ~2e-4 here). A step that treats the two unlike (the impurities'
/// collisions all after the gas's) fails it (docs/VALIDATION.md).
fn identical_tracer(case: &str, alpha: f64, extra: &str) {
    let o = run(&params(&input(
        case,
        alpha,
        alpha,
        1.0,
        15.0,
        5.0,
        IDENTICAL_TRACER_RUN,
        &format!("[dsmc]\nimpurities = 60000\n{extra}"),
    )));
    let (chi, chi_err) = (num(&o, "chi"), num(&o, "chi_err"));
    let (lambda, lambda_err) = (num(&o, "lambda"), num(&o, "lambda_err"));
    assert!(
        (chi - 1.0).abs() < 3.0 * chi_err,
        "case {case}, α = {alpha}: χ = {chi} ± {chi_err}"
    );
    assert!(
        lambda.abs() < 3.0 * lambda_err,
        "case {case}, α = {alpha}: Λ = {lambda} ± {lambda_err}"
    );
}

#[test]
#[ignore = "validation: ~1 min in release"]
fn identical_tracer_case_i() {
    identical_tracer("I", 0.9, "");
}

#[test]
#[ignore = "validation: ~1 min in release"]
fn identical_tracer_case_i_strongly_inelastic() {
    identical_tracer("I", 0.6, "");
}

#[test]
#[ignore = "validation: ~1 min in release"]
fn identical_tracer_case_ii() {
    identical_tracer("II", 0.9, "");
}

#[test]
#[ignore = "validation: ~1 min in release"]
fn identical_tracer_case_ii_strongly_inelastic() {
    identical_tracer("II", 0.6, "");
}

#[test]
#[ignore = "validation: ~1 min in release"]
fn identical_tracer_walls_only() {
    identical_tracer("none", 0.9, "");
}

#[test]
#[ignore = "validation: ~1 min in release"]
fn identical_tracer_walls_only_strongly_inelastic() {
    // With walls only the gas cools far below both walls (T ≈ 0.05 T− in a dense layer near
    // the cold wall) and the wall bins are rarefied (n ≈ 0.15-0.5 n̄): two local mean free
    // paths there would leave no bulk, half of one leaves most of the slab.
    identical_tracer("none", 0.6, "[output]\nbulk_exclusion = 0.5");
}
