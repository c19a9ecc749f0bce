//! Slab runs of the DSMC engine through the driver: elastic Fourier flow, reproducibility,
//! and (marked #[ignore], run by CI's --release validation step) the paper's states against
//! the theory.

mod common;
use common::{input, json, num, params, run, theory};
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
    // q_y = −κ0 √T ∂T/∂y = −(2/3) κ0 ∂(T^{3/2})/∂y with κ0 the Chapman–Enskog value. Sampled
    // for 400 collisions per particle, seeds 7-18 gave κ0/κ_CE with a standard deviation of
    // 2.2% (0.963 to 1.042, mean 1.005); the noise falls as the sampling grows (seeds 7 and 8:
    // 0.963 and 1.042 at 400, 0.983 and 1.004 at 1600), so the test samples 1600, where 3% is
    // about 2.7 standard deviations. The DSMC discretisation error (cells of 0.1 λ̄,
    // Δt = τ/20) is below 1%. It needs ~100 particles per cell: at ~30 per cell DSMC's
    // correlations lower κ0 by ~3.5%. The uniformity bounds are 2.4-3x the largest of four
    // seeds sampled for 400 (T^{3/2} residual 0.0031-0.0037, bound 0.01; q_y spread
    // 0.0060-0.0084, bound 0.02; P_yy spread 2.2e-4-3.3e-4, bound 0.001); at 1600 seed 7
    // gives 0.0015, 0.0022 and 1.4e-4.
    let p = params(&input(
        "none",
        1.0,
        1.0,
        1.0,
        30.0,
        2.0,
        "particles = 30000\nwarmup = 400\nsample = 1600",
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
        assert_eq!(json(&one)[key], json(&two)[key], "{key}");
    }
    let mut q = p.clone();
    q.seed += 1;
    assert_ne!(
        json(&run(&q))["lambda"],
        json(&one)["lambda"],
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
        assert!(json(&o)[key].is_null(), "{key}: {}", json(&o)[key]);
    }
    assert!(json(&o)["lambda_undefined"]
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

#[test]
#[ignore = "validation: ~20 s in release"]
fn paper_point_case_i() {
    // α = α0 = 0.9, μ = 2, ω = 1, T+/T− = 5, h = 15 (VGK14 Figs. 1-2). The model allowances on
    // top of 3σ come from this run with seeds 1-16 (the test uses seed 7; spreads are the
    // standard deviation over the seeds):
    // - χ = 1.1695 (spread 0.0005) against 1.1733 of eq. 3.3 (its Maxwellian approximation):
    //   0.32% below, allowed as 0.5%.
    // - Λ = 0.1975 (spread 0.0064) against 0.197 (second Sonine): allowed 0.01.
    // - The bulk spread of q_y is 0.0031 (spread 0.0011, largest 0.0051), bounded at 0.008;
    //   that of P_yy 3.8e-4 (spread 1.5e-4, largest 7.0e-4), bounded at 0.001.
    let o = run(&params(&input("I", 0.9, 0.9, 2.0, 15.0, 5.0, VALIDATION_RUN, "")));
    let (chi, chi_err, chi_th) = (num(&o, "chi"), num(&o, "chi_err"), theory(&o, "chi"));
    let (lambda, lambda_err, lambda_th) = (num(&o, "lambda"), num(&o, "lambda_err"), theory(&o, "lambda"));
    assert!(
        (chi - chi_th).abs() < 3.0 * chi_err + 0.005 * chi_th,
        "χ = {chi} ± {chi_err} vs {chi_th}"
    );
    assert!(
        (lambda - lambda_th).abs() < 3.0 * lambda_err + 0.01,
        "Λ = {lambda} ± {lambda_err} vs {lambda_th}"
    );
    let (q, pyy) = (num(&o, "heat_flux_spread"), num(&o, "pyy_spread"));
    assert!(q < 0.008 && pyy < 0.001, "bulk spreads: q_y {q}, P_yy {pyy}");
}

#[test]
#[ignore = "validation: ~30 s in release"]
fn paper_point_case_ii() {
    // As Case I, with the wall speed found by the energy balance. Measured as in Case I over
    // seeds 1-16, against linear Grad for uniform shear flow (a*, χ) and the ansatz Λ(Ξ, χ_II),
    // which ignores the shear dependence of the diffusion coefficients:
    // - χ = 1.1053 (spread 0.0013) against 1.1158: 0.94% below, allowed as 2%.
    // - Λ = 0.263 (spread 0.0077) against 0.215: 0.048 above, allowed as 0.05. The error bars
    //   of the runs (~0.010) cover the spread over seeds; the offset is the ansatz's.
    // - a* = 1.489 (spread 0.012) against 1.4386: 3.5% above, allowed as 4.5%.
    // - The bulk energy balance is off by 0.010 (spread 0.012, largest 0.030): bounded at
    //   0.05, which a calibration that does not work (0.5 off) does not meet.
    // - The bulk spread of P_xy is 7.3e-4 (spread 3.3e-4, largest 1.4e-3): bounded at 0.002.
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
    let imbalance = json(&o)["energy_balance"]["relative_imbalance"].as_f64().unwrap();
    assert!(imbalance.abs() < 0.05, "bulk energy balance off by {imbalance}");
    let (a, a_th) = (num(&o, "a_star"), num(&o, "a_star_theory"));
    assert!((a / a_th - 1.0).abs() < 0.045, "a* = {a} vs Grad {a_th}");
    assert!(num(&o, "pxy_spread") < 0.002, "P_xy spread {}", num(&o, "pxy_spread"));
}

#[test]
fn md_elastic_fourier_flow() {
    // Event-driven MD between thermal walls at the paper's conditions (φ = 0.0071, h = 15,
    // T+/T− = 5): T^{3/2} linear in the bulk, and the total fluxes (free flights through the
    // planes plus the collisional transfer between centres on either side of a plane) uniform:
    // q_y and P_yy. 30 bins; the bulk starts 3 local mean free paths from the walls (at 2, the
    // cold Knudsen layer bends the first bulk bin by ~4%). Impurities are 1%: their collisions
    // with the gas exchange heat that the gas's fluxes do not count. This run with seeds 1-8
    // gave (mean, spread over the seeds, largest):
    // - T^{3/2} residual: 0.0058, 0.0017, 0.0095: bounded at the mean plus 3 spreads, 0.011.
    // - q_y spread: 0.0037, 0.0017, 0.0071: bounded at 0.01. Without the collisional transfer
    //   (~2% of the fluxes here, growing with the density n ∝ 1/T) it was 0.004-0.006, so this
    //   bound does not see that transfer at this length; the P_yy bound does:
    // - P_yy spread: 5.5e-4, 2.2e-4, 9.6e-4, against 0.006 without the transfer: bounded at
    //   0.002.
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
    assert_eq!(json(&o)["engine"], "md");
    assert!(
        num(&o, "t32_residual") < 0.011,
        "T^(3/2) not linear: {}",
        num(&o, "t32_residual")
    );
    assert!(
        num(&o, "heat_flux_spread") < 0.01,
        "q_y not uniform: {}",
        num(&o, "heat_flux_spread")
    );
    assert!(
        num(&o, "pyy_spread") < 0.002,
        "P_yy not constant: {}",
        num(&o, "pyy_spread")
    );
    assert!(num(&o, "heat_flux") < 0.0, "heat flows from the hot top wall down");
}

/// Case I MD samples midway between kicks, where the sawtooth of the moments (they fall by
/// ζΔt between kicks) takes its mean: sampling every kick gives the same χ as sampling at
/// times unrelated to the kicks (the trajectory is the same; only when it is sampled
/// differs), also without a warmup, where sampling starts with the run. When samples fell on
/// the kicks, this run gave χ = 2.5871 against 2.5622 (+1.0%; +0.75% without a warmup);
/// midway, 2.5626 against 2.5622 (+0.02%). Sampling schedules of one trajectory differ by up
/// to ~0.2% in runs of this length (which moments of the noise they see): bounded at 0.3%.
#[test]
fn md_case_i_samples_are_not_locked_to_the_kicks() {
    let chi = |warmup: f64, interval: f64| {
        let mut p = params(&input(
            "I",
            0.7,
            0.7,
            4.0,
            15.0,
            5.0,
            &format!("particles = 2000\nwarmup = {warmup}\nsample = 60"),
            &format!("[md]\nimpurities = 200\nsample_interval = {interval}"),
        ));
        p.engine = granseg_core::Engine::Md;
        num(&run(&p), "chi")
    };
    for warmup in [30.0, 0.0] {
        let (every_kick, unrelated) = (chi(warmup, 0.1), chi(warmup, 0.0173));
        assert!(
            (every_kick / unrelated - 1.0).abs() < 0.003,
            "warmup {warmup}: χ sampled every kick {every_kick}, at unrelated times {unrelated}"
        );
    }
}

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
    assert_agree(&md, &dsmc, "chi", 0.01 * num(&dsmc, "chi"));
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

/// MD and DSMC runs at α = α0 = `alpha`, μ = 2, h = 15, T+/T− = 5 in `case` (the paper's
/// point at α = 0.9).
fn md_and_dsmc(case: &str, alpha: f64, run_text: &str, md_table: &str) -> (Outcome, Outcome) {
    let mut p = params(&input(case, alpha, alpha, 2.0, 15.0, 5.0, run_text, md_table));
    p.engine = granseg_core::Engine::Md;
    let md = run(&p);
    let dsmc = run(&params(&input(case, alpha, alpha, 2.0, 15.0, 5.0, run_text, "")));
    (md, dsmc)
}

/// Case II: MD's bulk energy balance within 0.06, and its a* at balance (a*/√(1 + δ) for an
/// imbalance δ) within 3% of DSMC's (the bounds of `md_agrees_with_dsmc_in_case_ii`).
fn assert_shear_agrees(md: &Outcome, dsmc: &Outcome) {
    let imbalance = |o: &Outcome| json(o)["energy_balance"]["relative_imbalance"].as_f64().unwrap();
    assert!(
        imbalance(md).abs() < 0.06,
        "MD bulk energy balance off by {}",
        imbalance(md)
    );
    let balanced = |o: &Outcome| num(o, "a_star") / (1.0 + imbalance(o)).sqrt();
    let (a_md, a_dsmc) = (balanced(md), balanced(dsmc));
    assert!(
        (a_md / a_dsmc - 1.0).abs() < 0.03,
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

/// summary.json reads back as the summary that was written, for each engine and case (the
/// consumers of a sweep's points read it so).
#[test]
fn a_summary_reads_back_as_written() {
    for (case, engine) in [("I", "dsmc"), ("II", "dsmc"), ("none", "md")] {
        let text = input(
            case,
            0.9,
            0.9,
            2.0,
            10.0,
            3.0,
            "particles = 1000\nwarmup = 2\nsample = 4\nreplicas = 1",
            "",
        )
        .replace("engine = \"dsmc\"", &format!("engine = \"{engine}\""));
        let o = run(&params(&text));
        let again = granseg_sim::Summary::from_json(&o.summary.to_json()).expect("readable");
        assert_eq!(again, o.summary, "{case} {engine}");
    }
}

/// The gas does not feel the impurities (Boltzmann–Lorentz), and DSMC draws the impurities'
/// random numbers from a stream of their own: runs that differ only in the impurities (their
/// number, mass and restitution) have the same gas, to the last digit, in Cases I and II
/// (whose wall-speed calibration watches the gas alone).
#[test]
fn the_gas_does_not_feel_the_impurities() {
    let run_text = "particles = 1000\nwarmup = 4\nsample = 4\nreplicas = 1";
    for case in ["I", "II"] {
        let a = run(&params(&input(
            case,
            0.9,
            0.9,
            2.0,
            10.0,
            3.0,
            run_text,
            "[dsmc]\nimpurities = 100",
        )));
        let b = run(&params(&input(
            case,
            0.9,
            0.6,
            0.5,
            10.0,
            3.0,
            run_text,
            "[dsmc]\nimpurities = 900",
        )));
        let gas = |o: &Outcome| -> Vec<[f64; 9]> {
            o.analysis
                .profiles
                .iter()
                .map(|p| {
                    [
                        p.n,
                        p.u_x,
                        p.temperature,
                        p.p_yy,
                        p.p_xy,
                        p.q_y,
                        p.p_yy_flux,
                        p.cooling_rate,
                        p.forcing_rate,
                    ]
                })
                .collect()
        };
        assert_eq!(gas(&a), gas(&b), "case {case}");
        assert_eq!(a.summary.collisions, b.summary.collisions, "case {case}");
        assert_ne!(a.summary.chi, b.summary.chi, "case {case}: the impurities differ");
    }
}

/// The slope of ln(v) against y by least squares over the bins, and its standard error from
/// the scatter of the residuals (bins taken as independent).
fn log_slope(y: &[f64], v: &[f64]) -> (f64, f64) {
    let n = y.len() as f64;
    let ln: Vec<f64> = v.iter().map(|v| v.ln()).collect();
    let (my, ml) = (y.iter().sum::<f64>() / n, ln.iter().sum::<f64>() / n);
    let syy: f64 = y.iter().map(|y| (y - my).powi(2)).sum();
    let slope = y.iter().zip(&ln).map(|(y, l)| (y - my) * (l - ml)).sum::<f64>() / syy;
    let residual: f64 = y
        .iter()
        .zip(&ln)
        .map(|(y, l)| (l - ml - slope * (y - my)).powi(2))
        .sum::<f64>()
        / (n - 2.0);
    (slope, (residual / syy).sqrt())
}

#[test]
#[ignore = "validation: ~30 s in release"]
fn gravity_gives_the_barometric_profiles_of_an_elastic_isothermal_gas() {
    // Elastic gas and impurity (μ = 2) between walls at T− under g = 0.1 along −y: the exact
    // steady state is Maxwell–Boltzmann, n ∝ exp(−g y/T), n0 ∝ exp(−μ g y/T), T = 1, and
    // P_yy + g ∫ρ dy uniform. The slopes of ln n and ln n0 within 5 of their least-squares
    // errors (~2e-4 and ~5e-4 here; by hand, seed 3 and 200 sampled gave −0.09999 for −0.1
    // and −0.1991 for −0.2, and after a warmup of 50 instead of 600 −0.191: the impurities
    // take that long to settle); T within 1% of 1 in every bin (it scatters by ~0.3%); P_yy
    // flat by the summary's test with the weight of the gas below added (it varies by 0.07%,
    // P_yy itself by a factor 3.5).
    let g = 0.1;
    let p = params(&format!(
        "engine = \"dsmc\"\ncase = \"none\"\nseed = 7\n[gas]\nalpha = 1.0\n[impurity]\nalpha0 = 1.0\nmu = 2.0\n\
         omega = 1.0\n[geometry]\nh = 15.0\nt_ratio = 1.0\ngravity = {g}\n[run]\nparticles = 20000\nwarmup = 600\n\
         sample = 400\nreplicas = 1\n[output]\nbins = 30\nbulk_exclusion = 0.0\n"
    ));
    let o = run(&p);
    let bins = &o.analysis.profiles;
    let y: Vec<f64> = bins.iter().map(|b| b.y).collect();
    let n: Vec<f64> = bins.iter().map(|b| b.n).collect();
    let n0: Vec<f64> = bins.iter().map(|b| b.n0).collect();
    for (what, values, expected) in [("ln n", &n, -g), ("ln n0", &n0, -2.0 * g)] {
        let (slope, err) = log_slope(&y, values);
        assert!(
            (slope - expected).abs() < 5.0 * err,
            "{what}: slope {slope} ± {err}, expected {expected}"
        );
    }
    for b in bins {
        assert!(
            (b.temperature - 1.0).abs() < 0.01,
            "T = {} at y = {}",
            b.temperature,
            b.y
        );
    }
    assert_eq!(json(&o)["pyy_flat"], serde_json::Value::Bool(true), "{}", json(&o));
}

#[test]
#[ignore = "validation: ~30 s in release"]
fn md_gravity_gives_the_barometric_profiles_of_a_dense_elastic_gas() {
    // The DSMC test's state by MD (φ = 0.0071, 10% impurities of the gas's size, μ = 2; the
    // impurities pass through each other), where the finite density bends the barometric
    // law: in equilibrium ln n_a + βμ_a^ex + m_a g y/T is uniform for each kind, and at
    // second-virial order βμ^ex = 2 B₂ (n + n0) for the gas, 2 B₂ n for an impurity (σ_ab = σ),
    // with 2 B₂ n = 8φ in d = 3. So d ln n/dy = −g − 8φ̄ dν/dy with ν = n + x n0 (x = N0/N,
    // densities over their means), and d ln n0/dy = −μ g − 8φ̄ dn/dy, the slopes of ν and n
    // measured; the third virial term is ~3% of the correction.
    //
    // Errors from four seeds: the impurities' slope is their slowest mode (diffusion across
    // the slab, ~h² collisions per particle), so within one run the bins' scatter understates
    // it ~6 times (least-squares errors ~0.0013, seeds 1-4 spread by 0.008); the gas's
    // follows the pressure and the seeds agree with its least-squares errors (~0.0008). Each
    // mean within 5 standard errors of the mean (t with 3 degrees of freedom: 1.5% two-sided)
    // of its expected slope; the gas's finite-density correction (~6% of its slope, ~12 of
    // those errors) seen: the ideal law is more than 5 errors off. T within 1% of 1 in every
    // bin of the seeds' mean, and P_yy flat with the gas's weight below in every seed.
    let (g, phi, x) = (0.1, 0.0071, 0.1);
    let input = |seed: u64| {
        let mut p = params(&format!(
            "engine = \"md\"\ncase = \"none\"\nseed = {seed}\n[gas]\nalpha = 1.0\n[impurity]\nalpha0 = 1.0\n\
             mu = 2.0\nomega = 1.0\n[geometry]\nh = 15.0\nt_ratio = 1.0\ngravity = {g}\n[run]\nparticles = 4000\n\
             warmup = 300\nsample = 900\nreplicas = 1\n[md]\nphi = {phi}\nimpurities = 400\n[output]\nbins = 30\n\
             bulk_exclusion = 0.0\n"
        ));
        p.engine = granseg_core::Engine::Md;
        p
    };
    let outcomes: Vec<Outcome> = std::thread::scope(|scope| {
        let halves: Vec<_> = [[1, 3], [2, 4]]
            .map(|seeds| scope.spawn(move || seeds.map(|s| run(&input(s)))))
            .into_iter()
            .collect();
        halves.into_iter().flat_map(|h| h.join().expect("runs")).collect()
    });
    // (slope, expected) of ln n and ln n0 in each run.
    let slopes: Vec<[(f64, f64); 2]> = outcomes
        .iter()
        .map(|o| {
            let bins = &o.analysis.profiles;
            let y: Vec<f64> = bins.iter().map(|b| b.y).collect();
            let n: Vec<f64> = bins.iter().map(|b| b.n).collect();
            let n0: Vec<f64> = bins.iter().map(|b| b.n0).collect();
            let all: Vec<f64> = bins.iter().map(|b| b.n + x * b.n0).collect();
            let density_slope = |v: &[f64]| granseg_core::analysis::fit_line(&y, v).0;
            [
                (log_slope(&y, &n).0, -g - 8.0 * phi * density_slope(&all)),
                (log_slope(&y, &n0).0, -2.0 * g - 8.0 * phi * density_slope(&n)),
            ]
        })
        .collect();
    let mean_and_error = |v: Vec<f64>| {
        let k = v.len() as f64;
        let mean = v.iter().sum::<f64>() / k;
        let var = v.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / (k - 1.0);
        (mean, (var / k).sqrt())
    };
    for (kind, what, ideal) in [(0, "ln n", -g), (1, "ln n0", -2.0 * g)] {
        let (slope, err) = mean_and_error(slopes.iter().map(|s| s[kind].0).collect());
        let (expected, _) = mean_and_error(slopes.iter().map(|s| s[kind].1).collect());
        assert!(
            (slope - expected).abs() < 5.0 * err,
            "{what}: slope {slope} ± {err} over the seeds, expected {expected} (ideal {ideal})"
        );
        if kind == 0 {
            assert!(
                (slope - ideal).abs() > 5.0 * err,
                "{what}: slope {slope} ± {err}: the finite density's correction is not seen"
            );
        }
    }
    let bins = outcomes[0].analysis.profiles.len();
    for b in 0..bins {
        let t = outcomes.iter().map(|o| o.analysis.profiles[b].temperature).sum::<f64>() / outcomes.len() as f64;
        assert!((t - 1.0).abs() < 0.01, "T = {t} in bin {b}");
    }
    for o in &outcomes {
        assert_eq!(json(o)["pyy_flat"], serde_json::Value::Bool(true), "{}", json(o));
    }
}

#[test]
#[ignore = "validation: ~30 s in release"]
fn md_plates_follow_the_similarity_law() {
    // Hard spheres have no energy scale of their own: without gravity, plates driven at twice
    // the frequency make every speed twice as large and every time half as long, so T(y) and
    // T0(y) grow by 4 and n(y), n0(y) stay. A bottom plate at f = 1, e = 0.8 and a top one at
    // f = 2.5, e = 0.95 (A = 0.06 λ̄ each), then both at twice f, seeds 1-4, α = α0 = 0.9: the
    // density-weighted mean T's and T0's ratios within 4 standard errors (from the seeds'
    // scatter) of 4: 4.003 ± 0.020 and 3.987 ± 0.078 (docs/VALIDATION.md). The start scales with
    // the drive; started at T = 1 whatever the drive, a warmup of 100 left the ratio 0.5% low.
    // The plates make a gradient, which the summary measures: the top bins hotter than the
    // bottom ones.
    let input = |seed: u64, k: f64| {
        let mut p = params(&format!(
            "engine = \"md\"\ncase = \"none\"\nseed = {seed}\n[gas]\nalpha = 0.9\n[impurity]\nalpha0 = 0.9\n\
             mu = 2.0\nomega = 1.0\n[geometry]\nh = 15.0\n[run]\nparticles = 4000\nwarmup = 100\nsample = 200\n\
             replicas = 1\n[md]\nimpurities = 200\n[plates.bottom]\namplitude = 0.06\nfrequency = {}\n\
             restitution = 0.8\n[plates.top]\namplitude = 0.06\nfrequency = {}\nrestitution = 0.95\n",
            k,
            2.5 * k
        ));
        p.engine = granseg_core::Engine::Md;
        p
    };
    let mean_t = |o: &Outcome, impurity: bool| {
        let bins = &o.analysis.profiles;
        let (weight, t): (Vec<f64>, Vec<f64>) = if impurity {
            bins.iter().map(|b| (b.n0, b.t0)).unzip()
        } else {
            bins.iter().map(|b| (b.n, b.temperature)).unzip()
        };
        weight.iter().zip(&t).map(|(w, t)| w * t).sum::<f64>() / weight.iter().sum::<f64>()
    };
    let ratios: Vec<[f64; 2]> = std::thread::scope(|scope| {
        let halves: Vec<_> = [[1, 3], [2, 4]]
            .map(|seeds| {
                scope.spawn(move || {
                    seeds.map(|s| {
                        let (slow, fast) = (run(&input(s, 1.0)), run(&input(s, 2.0)));
                        let plates = json(&slow)["plates"].clone();
                        assert!(
                            plates["top"].as_f64().unwrap() > plates["bottom"].as_f64().unwrap(),
                            "{plates}"
                        );
                        [false, true].map(|imp| mean_t(&fast, imp) / mean_t(&slow, imp))
                    })
                })
            })
            .into_iter()
            .collect();
        halves.into_iter().flat_map(|h| h.join().expect("runs")).collect()
    });
    for (kind, what) in [(0, "T"), (1, "T0")] {
        let r: Vec<f64> = ratios.iter().map(|r| r[kind]).collect();
        let k = r.len() as f64;
        let mean = r.iter().sum::<f64>() / k;
        let err = (r.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (k - 1.0) / k).sqrt();
        assert!(
            (mean - 4.0).abs() < 4.0 * err,
            "{what}: ratio {mean} ± {err} over the seeds ({r:?}), expected 4"
        );
    }
}

/// Counts the run's checks for a stop: one before each stretch (a tenth of the warmup, the
/// turn to sampling, a sampling block).
struct CountingChecks(std::sync::atomic::AtomicUsize);

impl granseg_sim::Observer for CountingChecks {
    fn progress(&self, _: u64, _: u64, _: &str) {}
    fn message(&self, _: &str) {}
    fn cancelled(&self) -> bool {
        self.0.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        false
    }
}

/// A state whose walls' exclusion leaves no bin of bulk ends after the fewest blocks (10),
/// not at the cap of 1000, with the thin bulk as its result; in both engines. Walls only at
/// α = 0.6: the gas cools into a dense layer and thins by the walls (n ≈ 0.1 n̄ by the hot
/// one), so two local mean free paths at each wall span the slab.
#[test]
fn a_state_without_a_bulk_ends_after_the_fewest_blocks() {
    for engine in ["dsmc", "md"] {
        let run = "particles = 2000\nwarmup = 30\nsample = 1000\nblock = 1\ntarget_lambda_err = 1e-6\nreplicas = 1";
        let text = input("none", 0.6, 0.6, 2.0, 15.0, 5.0, run, "")
            .replace("engine = \"dsmc\"", &format!("engine = \"{engine}\""));
        let checks = CountingChecks(std::sync::atomic::AtomicUsize::new(0));
        let result = granseg_sim::run(&params(&text), &checks);
        match result {
            Err(granseg_sim::RunError::Analysis { error, .. }) => {
                assert!(error.to_string().contains("holds 0 bins"), "{engine}: {error}")
            }
            other => panic!("{engine}: {:?}", other.map(|o| o.summary.sampled)),
        }
        // 10 tenths of the warmup, the turn to sampling, 10 blocks.
        let n = checks.0.load(std::sync::atomic::Ordering::Relaxed);
        assert_eq!(n, 10 + 1 + 10, "{engine}: {n} checks");
    }
}
