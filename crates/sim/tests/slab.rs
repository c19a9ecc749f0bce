//! Slab runs through the driver (DSMC, and MD where said): elastic Fourier flow,
//! reproducibility, the summary read back, the gas that does not feel the impurities, the end
//! of a run without a bulk. The release validation is in the validation_*.rs files.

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

/// An impurity identical to the gas, sheared (Case II): its stress and heat flux per impurity
/// about the gas's flow are the gas's per particle, bin by bin. The test: the mean over the
/// bulk bins of the difference, within 4 standard errors from the scatter of the bins'
/// differences (bins two mean free paths wide are close to independent); and the shear
/// stress itself, resolved (above 5 of those errors), so that a sign or frame error shows.
#[test]
fn an_identical_tracer_has_the_gas_stress_and_heat_flux() {
    let lengths = "particles = 4000\nwarmup = 100\nsample = 300\nreplicas = 2";
    let p = params(&input(
        "II",
        0.9,
        0.9,
        1.0,
        15.0,
        5.0,
        lengths,
        "[dsmc]\nimpurities = 8000",
    ));
    let o = run(&p);
    let bulk: Vec<&granseg_core::analysis::BinProfile> = {
        let b = &o.analysis.bulk;
        o.analysis.profiles[b.first..=b.last].iter().collect()
    };
    let differences = |name: &str,
                       tracer: &dyn Fn(&granseg_core::analysis::BinProfile) -> f64,
                       gas: &dyn Fn(&granseg_core::analysis::BinProfile) -> f64| {
        let d: Vec<f64> = bulk.iter().map(|b| tracer(b) - gas(b) / b.n).collect();
        let k = d.len() as f64;
        let mean = d.iter().sum::<f64>() / k;
        let error = (d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (k - 1.0) / k).sqrt();
        assert!(mean.abs() < 4.0 * error, "{name}: tracer − gas = {mean} ± {error}");
        error
    };
    differences("P_xx", &|b| b.p0_xx, &|b| b.p_xx);
    differences("P_yy", &|b| b.p0_yy, &|b| b.p_yy);
    differences("P_zz", &|b| b.p0_zz, &|b| b.p_zz);
    let xy_error = differences("P_xy", &|b| b.p0_xy, &|b| b.p_xy);
    differences("q_x", &|b| b.q0_x, &|b| b.q_x);
    differences("q_y", &|b| b.q0_y, &|b| b.q_y_sampled);
    let shear = bulk.iter().map(|b| b.p0_xy).sum::<f64>() / bulk.len() as f64;
    assert!(shear.abs() > 5.0 * xy_error, "P0_xy = {shear} ± {xy_error}");
    // The summary's reduced tensors: the tracer's P0*_ij is the gas's P*_ij (within the same
    // errors, relative to T ~ 2), and its trace over d is χ about the gas's flow, ~1.
    let m = &o.summary.moments;
    let (gas, tracer) = (&m.gas_pressure, &m.impurity_pressure);
    for (g, t) in [(gas.xx, tracer.xx), (gas.yy, tracer.yy), (gas.xy, tracer.xy)] {
        let (g, t) = (g.unwrap(), t.unwrap());
        assert!((g - t).abs() < 0.02, "P*: gas {g}, tracer {t}");
    }
}
