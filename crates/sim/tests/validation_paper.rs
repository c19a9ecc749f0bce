//! Release validation (CI's --release step runs the ignored tests): DSMC at the paper's
//! point (α = α0 = 0.9, μ = 2, T+/T− = 5, h = 15) against the theory in Cases I and II.

mod common;
use common::{input, json, num, params, run, theory};

const VALIDATION_RUN: &str = "particles = 20000\nwarmup = 300\nsample = 800\nreplicas = 2";

// The model offsets allowed on top of 3 standard errors, measured with seeds 1-16 (the tests
// run seed 7): docs/VALIDATION.md, "The paper's point".

/// Case I: eq. 3.3's χ (its Maxwellian approximation) lies 0.32% above DSMC's.
const CASE_I_CHI_MODEL: f64 = 0.005;
/// Case I: the second-Sonine Λ within 0.0005 of DSMC's (seed spread 0.0064).
const CASE_I_LAMBDA_MODEL: f64 = 0.01;
/// Case I: the bulk spreads of q_y (mean 0.0031, largest 0.0051) and P_yy (mean 3.8e-4,
/// largest 7.0e-4) over the seeds.
const CASE_I_SPREADS: (f64, f64) = (0.008, 0.001);
/// Case II: linear Grad's χ lies 0.94% above DSMC's.
const CASE_II_CHI_MODEL: f64 = 0.02;
/// Case II: the shear-independent ansatz's Λ lies 0.048 below DSMC's in every seed.
const CASE_II_LAMBDA_MODEL: f64 = 0.05;
/// Case II: DSMC's a* lies 3.5% above linear Grad's.
const CASE_II_A_STAR_MODEL: f64 = 0.045;
/// Case II: the bulk energy balance is off by 0.010 (largest 0.030); a calibration that does
/// not work is 0.5 off.
const CASE_II_IMBALANCE: f64 = 0.05;
/// Case II: the bulk spread of P_xy (mean 7.3e-4, largest 1.4e-3).
const CASE_II_PXY_SPREAD: f64 = 0.002;

#[test]
#[ignore = "validation: ~20 s in release"]
fn paper_point_case_i() {
    let o = run(&params(&input("I", 0.9, 0.9, 2.0, 15.0, 5.0, VALIDATION_RUN, "")));
    let (chi, chi_err, chi_th) = (num(&o, "chi"), num(&o, "chi_err"), theory(&o, "chi"));
    let (lambda, lambda_err, lambda_th) = (num(&o, "lambda"), num(&o, "lambda_err"), theory(&o, "lambda"));
    assert!(
        (chi - chi_th).abs() < 3.0 * chi_err + CASE_I_CHI_MODEL * chi_th,
        "χ = {chi} ± {chi_err} vs {chi_th}"
    );
    assert!(
        (lambda - lambda_th).abs() < 3.0 * lambda_err + CASE_I_LAMBDA_MODEL,
        "Λ = {lambda} ± {lambda_err} vs {lambda_th}"
    );
    let (q, pyy) = (num(&o, "heat_flux_spread"), num(&o, "pyy_spread"));
    assert!(
        q < CASE_I_SPREADS.0 && pyy < CASE_I_SPREADS.1,
        "bulk spreads: q_y {q}, P_yy {pyy}"
    );
}

/// As Case I, the wall speed found by the energy balance, against linear Grad for uniform
/// shear flow (a*, χ) and the paper's ansatz Λ(Ξ, χ_II).
#[test]
#[ignore = "validation: ~30 s in release"]
fn paper_point_case_ii() {
    let o = run(&params(&input("II", 0.9, 0.9, 2.0, 15.0, 5.0, VALIDATION_RUN, "")));
    let (chi, chi_err, chi_th) = (num(&o, "chi"), num(&o, "chi_err"), theory(&o, "chi"));
    let (lambda, lambda_err, lambda_th) = (num(&o, "lambda"), num(&o, "lambda_err"), theory(&o, "lambda"));
    assert!(
        (chi - chi_th).abs() < 3.0 * chi_err + CASE_II_CHI_MODEL * chi_th,
        "χ = {chi} ± {chi_err} vs {chi_th}"
    );
    assert!(
        (lambda - lambda_th).abs() < 3.0 * lambda_err + CASE_II_LAMBDA_MODEL,
        "Λ = {lambda} ± {lambda_err} vs {lambda_th}"
    );
    let imbalance = json(&o)["energy_balance"]["relative_imbalance"].as_f64().unwrap();
    assert!(
        imbalance.abs() < CASE_II_IMBALANCE,
        "bulk energy balance off by {imbalance}"
    );
    let (a, a_th) = (num(&o, "a_star"), num(&o, "a_star_theory"));
    assert!((a / a_th - 1.0).abs() < CASE_II_A_STAR_MODEL, "a* = {a} vs Grad {a_th}");
    assert!(
        num(&o, "pxy_spread") < CASE_II_PXY_SPREAD,
        "P_xy spread {}",
        num(&o, "pxy_spread")
    );
}
