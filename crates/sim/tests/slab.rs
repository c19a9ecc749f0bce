//! Slab runs of the DSMC engine through the driver: elastic Fourier flow, reproducibility,
//! and (marked #[ignore], run by CI's --release validation step) the paper's states against
//! the theory.

mod common;
use common::{input, num, params, run, theory};
use granseg_sim::Outcome;

/// Chapman–Enskog thermal conductivity of hard spheres, κ = 1.025 (75/64) σ^{-2} √(T/(πm))
/// (the factor 1.025 is the higher Sonine correction), in units of n̄λ̄√(T−/m) with
/// σ² = 1/(√2 π n̄ λ̄): κ = 1.025 (75/64) √(2π) √T.
fn kappa_chapman_enskog() -> f64 {
    1.025 * 75.0 / 64.0 * (2.0 * std::f64::consts::PI).sqrt()
}

#[test]
fn elastic_fourier_flow() {
    // Near the Navier–Stokes regime (h = 30 mean free paths, T+/T− = 2: local Knudsen number
    // λ∂ln T/∂y ≈ 0.03), away from the Knudsen layers (5 local mean free paths). There
    // q_y = −κ0 √T ∂T/∂y = −(2/3) κ0 ∂(T^{3/2})/∂y with κ0 the Chapman–Enskog value. Seeds
    // 7-10 give κ0/κ_CE = 0.995, 0.992, 1.007, 0.989: a standard deviation of 0.8%, so 3σ is
    // 2.4%; the DSMC discretisation error (cells of 0.1 λ̄, Δt = τ/20) is below 1%: within
    // the 3%. It needs ~100 particles per cell: at ~30 per cell DSMC's correlations
    // lower κ0 by ~3.5% (0.963, 0.985, 0.947 for three seeds). The uniformity bounds are
    // 2.4-3x the largest of the same four seeds: T^{3/2} residual 0.0031-0.0037 (bound 0.01),
    // q_y spread 0.0060-0.0084 (0.02), P_yy spread 2.2e-4-3.3e-4 (0.001).
    let p = params(&input(
        "none",
        1.0,
        1.0,
        1.0,
        30.0,
        2.0,
        "particles = 30000\nwarmup = 400\nsample = 400",
        "[output]\nbulk_exclusion = 5.0",
    ));
    let o = run(&p);
    let kappa = -num(&o, "heat_flux") / (2.0 / 3.0 * num(&o, "t32_slope"));
    let expected = kappa_chapman_enskog();
    assert!(
        (kappa / expected - 1.0).abs() < 0.03,
        "κ0 = {kappa}, Chapman–Enskog {expected}"
    );
    assert!(
        num(&o, "t32_residual") < 0.01,
        "T^(3/2) not linear: {}",
        num(&o, "t32_residual")
    );
    assert!(
        num(&o, "heat_flux_spread") < 0.02,
        "q_y not uniform: {}",
        num(&o, "heat_flux_spread")
    );
    assert!(
        num(&o, "pyy_spread") < 0.001,
        "P_yy not uniform: {}",
        num(&o, "pyy_spread")
    );
}

#[test]
fn same_seed_same_numbers_whatever_the_thread_count() {
    let p = params(&input(
        "I",
        0.8,
        0.8,
        2.0,
        10.0,
        3.0,
        "particles = 2000\nwarmup = 10\nsample = 20\nreplicas = 3",
        "",
    ));
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| run(&p));
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap()
        .install(|| run(&p));
    for key in [
        "chi",
        "chi_err",
        "lambda",
        "lambda_err",
        "heat_flux",
        "pyy",
        "collisions",
        "impurity_collisions",
    ] {
        assert_eq!(one.summary[key], two.summary[key], "{key}");
    }
    let mut q = p.clone();
    q.seed += 1;
    assert_ne!(
        run(&q).summary["lambda"],
        one.summary["lambda"],
        "another seed, other numbers"
    );
}

/// With T+ = T− there is no gradient and so no Λ: the summary says so instead of reporting
/// the slope of noise; χ is that of the homogeneous white-noise state, the theory's within 4
/// of its standard errors plus the 1% of the Maxwellian approximation (eq. 3.3).
#[test]
fn equal_wall_temperatures_have_no_lambda() {
    let o = run(&params(&input(
        "I",
        0.9,
        0.9,
        2.0,
        10.0,
        1.0,
        "particles = 2000\nwarmup = 10\nsample = 40\nreplicas = 2",
        "",
    )));
    for key in ["lambda", "lambda_err", "lambda_whole"] {
        assert!(o.summary[key].is_null(), "{key}: {}", o.summary[key]);
    }
    assert!(o.summary["lambda_undefined"]
        .as_str()
        .unwrap()
        .contains("no temperature gradient"));
    let (chi, err, expected) = (num(&o, "chi"), num(&o, "chi_err"), theory(&o, "chi"));
    assert!(
        (chi - expected).abs() < 4.0 * err + 0.01 * expected,
        "chi {chi} +- {err}, theory {expected}"
    );
}

const VALIDATION_RUN: &str = "particles = 20000\nwarmup = 300\nsample = 800\nreplicas = 2";

/// χ = 1 and Λ = 0 for an impurity identical to the gas. Tolerances: 3 standard errors, and
/// for χ the bias of a finite number of particles per cell (DSMC correlations; measured
/// ≈ −3e-3 at ~130 particles per cell, FORMULAS.md sec. 8), allowed as 5e-3.
fn identical_tracer(case: &str) {
    let o = run(&params(&input(case, 0.9, 0.9, 1.0, 15.0, 5.0, VALIDATION_RUN, "")));
    let (chi, chi_err) = (num(&o, "chi"), num(&o, "chi_err"));
    let (lambda, lambda_err) = (num(&o, "lambda"), num(&o, "lambda_err"));
    assert!(
        (chi - 1.0).abs() < 3.0 * chi_err + 5e-3,
        "case {case}: χ = {chi} ± {chi_err}"
    );
    assert!(
        lambda.abs() < 3.0 * lambda_err,
        "case {case}: Λ = {lambda} ± {lambda_err}"
    );
}

#[test]
#[ignore = "validation: ~20 s in release"]
fn identical_tracer_case_i() {
    identical_tracer("I");
}

#[test]
#[ignore = "validation: ~20 s in release"]
fn identical_tracer_case_ii() {
    identical_tracer("II");
}

#[test]
#[ignore = "validation: ~20 s in release"]
fn paper_point_case_i() {
    // α = α0 = 0.9, μ = 2, ω = 1, T+/T− = 5, h = 15 (VGK14 Figs. 1-2). Model tolerances on top
    // of 3σ: χ 1% (the Maxwellian approximation of eq. 3.3), Λ 0.03 (second Sonine).
    let o = run(&params(&input("I", 0.9, 0.9, 2.0, 15.0, 5.0, VALIDATION_RUN, "")));
    let (chi, chi_err, chi_th) = (num(&o, "chi"), num(&o, "chi_err"), theory(&o, "chi"));
    let (lambda, lambda_err, lambda_th) = (num(&o, "lambda"), num(&o, "lambda_err"), theory(&o, "lambda"));
    assert!(
        (chi - chi_th).abs() < 3.0 * chi_err + 0.01 * chi_th,
        "χ = {chi} ± {chi_err} vs {chi_th}"
    );
    assert!(
        (lambda - lambda_th).abs() < 3.0 * lambda_err + 0.03,
        "Λ = {lambda} ± {lambda_err} vs {lambda_th}"
    );
    assert!(num(&o, "heat_flux_spread") < 0.02 && num(&o, "pyy_spread") < 0.005);
}

#[test]
#[ignore = "validation: ~30 s in release"]
fn paper_point_case_ii() {
    // As Case I, with the wall speed found by the energy balance. Model tolerances: χ 2%
    // (linear Grad solution of uniform shear flow), Λ 0.05: the ansatz Λ(Ξ, χ_II) ignores the
    // shear dependence of the diffusion coefficients; at this shear rate (a* ≈ 1.44) DSMC runs
    // give 0.22-0.26 against 0.215 depending on the seed, a spread larger than the blocking
    // error bars (the impurity profile relaxes slowly).
    let o = run(&params(&input("II", 0.9, 0.9, 2.0, 15.0, 5.0, VALIDATION_RUN, "")));
    let (chi, chi_err, chi_th) = (num(&o, "chi"), num(&o, "chi_err"), theory(&o, "chi"));
    let (lambda, lambda_err, lambda_th) = (num(&o, "lambda"), num(&o, "lambda_err"), theory(&o, "lambda"));
    assert!(
        (chi - chi_th).abs() < 3.0 * chi_err + 0.02 * chi_th,
        "χ = {chi} ± {chi_err} vs {chi_th}"
    );
    assert!(
        (lambda - lambda_th).abs() < 3.0 * lambda_err + 0.05,
        "Λ = {lambda} ± {lambda_err} vs {lambda_th}"
    );
    let imbalance = o.summary["energy_balance"]["relative_imbalance"].as_f64().unwrap();
    assert!(imbalance.abs() < 0.02, "bulk energy balance off by {imbalance}");
    let (a, a_th) = (num(&o, "a_star"), num(&o, "a_star_theory"));
    assert!((a / a_th - 1.0).abs() < 0.05, "a* = {a} vs Grad {a_th}");
    assert!(num(&o, "pxy_spread") < 0.01);
}

#[test]
fn md_elastic_fourier_flow() {
    // Event-driven MD between thermal walls at the paper's conditions (φ = 0.0071, h = 15,
    // T+/T− = 5): T^{3/2} linear in the bulk, and the total fluxes (free flights through the
    // planes plus the collisional transfer between centres on either side of a plane) uniform:
    // q_y and P_yy. 30 bins keep the statistical scatter of T per bin (~0.3%) well below the 1%
    // allowed for the rms deviation from a line; the bulk starts 3 local mean free paths from
    // the walls (at 2, the cold Knudsen layer bends the first bulk bin by ~4%). Without the
    // collisional transfer (~2% of the fluxes here, growing with the density n ∝ 1/T) the
    // spreads were 0.4-0.6% (q_y) and 0.6% (P_yy); with it, 0.34% and 0.05% here (0.15% and
    // below 0.1% with twice the samples), so 1% and 0.5% leave room for the scatter. Impurities
    // are 1%: their collisions with the gas exchange heat that the gas's fluxes do not count.
    let p = params(&input(
        "none",
        1.0,
        1.0,
        1.0,
        15.0,
        5.0,
        "particles = 4000\nwarmup = 60\nsample = 300",
        "[md]\nimpurities = 40\n[output]\nbins = 30\nbulk_exclusion = 3.0",
    ));
    let mut p = p;
    p.engine = granseg_core::Engine::Md;
    let o = run(&p);
    assert_eq!(o.summary["engine"], "md");
    assert!(
        num(&o, "t32_residual") < 0.01,
        "T^(3/2) not linear: {}",
        num(&o, "t32_residual")
    );
    assert!(
        num(&o, "heat_flux_spread") < 0.01,
        "q_y not uniform: {}",
        num(&o, "heat_flux_spread")
    );
    assert!(
        num(&o, "pyy_spread") < 0.005,
        "P_yy not constant: {}",
        num(&o, "pyy_spread")
    );
    assert!(num(&o, "heat_flux") < 0.0, "heat flows from the hot top wall down");
}

#[test]
#[ignore = "validation: ~2 min in release"]
fn md_agrees_with_dsmc_in_case_ii() {
    // The same point sheared by the walls (speeds calibrated by the bulk energy balance in
    // both engines). The impurities are 2% of the particles, close to the tracer limit that
    // DSMC (Boltzmann-Lorentz) simulates exactly: with 10% impurities of mass 2 the MD gas
    // itself changed (a* 4% and χ 1.8% above DSMC; the heavy impurities alter its viscosity
    // and cooling), with 2% a* agreed to 0.3% and χ within its error. Tolerances on top of 3
    // combined standard errors: a* 2% and χ 1% (MD is not at zero density: g(σ) − 1 ≈ 0.018 at
    // φ = 0.0071), Λ 0.05 (the seed-to-seed spread of Case II Λ, see paper_point_case_ii).
    // The warmup is twice Case I's: the shear flow builds up from rest across the slab (with
    // 150 collisions per particle the MD bulk was still heating up when the calibration ended).
    let (md, dsmc) = md_and_dsmc(
        "II",
        "particles = 10000\nwarmup = 300\nsample = 400",
        "[md]\nimpurities = 200",
    );
    let (a_md, a_dsmc) = (num(&md, "a_star"), num(&dsmc, "a_star"));
    assert!((a_md / a_dsmc - 1.0).abs() < 0.02, "a*: MD {a_md} vs DSMC {a_dsmc}");
    assert_agree(&md, &dsmc, "chi", 0.01 * num(&dsmc, "chi"));
    assert_agree(&md, &dsmc, "lambda", 0.05);
    let imbalance = md.summary["energy_balance"]["relative_imbalance"].as_f64().unwrap();
    assert!(imbalance.abs() < 0.02, "MD bulk energy balance off by {imbalance}");
}

#[test]
#[ignore = "validation: ~2 min in release"]
fn md_agrees_with_dsmc_in_case_i() {
    // φ = 0.0071, α = α0 = 0.9, μ = 2: MD (no molecular chaos assumed) against DSMC of the
    // Boltzmann equations; χ and Λ within 3 combined standard errors.
    let (md, dsmc) = md_and_dsmc(
        "I",
        "particles = 10000\nwarmup = 100\nsample = 400",
        "[md]\nimpurities = 1000",
    );
    assert_agree(&md, &dsmc, "chi", 0.0);
    assert_agree(&md, &dsmc, "lambda", 0.0);
}

/// MD and DSMC runs of the paper's point α = α0 = 0.9, μ = 2, h = 15, T+/T− = 5 in `case`.
fn md_and_dsmc(case: &str, run_text: &str, md_table: &str) -> (Outcome, Outcome) {
    let mut p = params(&input(case, 0.9, 0.9, 2.0, 15.0, 5.0, run_text, md_table));
    p.engine = granseg_core::Engine::Md;
    let md = run(&p);
    let dsmc = run(&params(&input(case, 0.9, 0.9, 2.0, 15.0, 5.0, run_text, "")));
    (md, dsmc)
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
