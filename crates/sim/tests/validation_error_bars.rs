//! The error bars are honest: over many seeds of a small DSMC run, a long run's χ and Λ lie
//! within one error bar of a run's in ~68% of the runs and within two in ~95%, whether the
//! run samples a fixed length or until a target error (marked #[ignore]: CI's release
//! validation step; the offline study behind it, DSMC and MD, is in docs/VALIDATION.md).

mod common;
use common::{input, params};
use granseg_sim::Outcome;
use rayon::prelude::*;

/// Seeds of each way of sampling.
const SEEDS: u64 = 60;

/// The small system of the study: Case I, α = α0 = 0.9, μ = 2, h = 10, T+/T− = 3, 2000 gas
/// particles and 1000 impurities per replica, 2 replicas, warmup 100.
fn small(seed: u64, run: &str, extra: &str) -> Outcome {
    let run = format!("particles = 2000\nwarmup = 100\nreplicas = 2\n{run}");
    let text = input("I", 0.9, 0.9, 2.0, 10.0, 3.0, &run, extra).replace("seed = 7", &format!("seed = {seed}"));
    common::run(&params(&text))
}

/// The fractions of `runs` whose `key` lies within one and within two of its own error bars
/// of `truth`.
fn coverage(runs: &[Outcome], key: &str, truth: f64) -> (f64, f64) {
    let z: Vec<f64> = runs
        .iter()
        .map(|o| {
            let s = common::json(o);
            let (value, err) = (s[key].as_f64().unwrap(), s[format!("{key}_err")].as_f64().unwrap());
            (value - truth).abs() / err
        })
        .collect();
    let within = |k: f64| z.iter().filter(|&&x| x <= k).count() as f64 / z.len() as f64;
    (within(1.0), within(2.0))
}

#[test]
#[ignore = "validation: ~2 min in release"]
fn error_bars_cover_a_long_runs_value_with_and_without_a_target() {
    // The truth: 40 times the fixed runs' sampling, its error a sixth of theirs (which widens
    // the spread of run − truth by under 3%).
    let truth = small(1000, "sample = 8000", "[output]\nblocks = 40");
    let fixed: Vec<Outcome> = (1..=SEEDS)
        .into_par_iter()
        .map(|seed| small(seed, "sample = 200", ""))
        .collect();
    // Stopped at Λ's error 0.04 (the fixed runs': ~0.066), within a cap of 2000.
    let target: Vec<Outcome> = (1..=SEEDS)
        .into_par_iter()
        .map(|seed| small(seed, "sample = 2000\nblock = 20\ntarget_lambda_err = 0.04", ""))
        .collect();
    let reached = target
        .iter()
        .filter(|o| o.summary.target.is_some_and(|t| t.reached))
        .count();
    assert!(
        reached as u64 >= SEEDS * 9 / 10,
        "{reached} of {SEEDS} reached the target"
    );
    let runs: Vec<Outcome> = fixed.into_iter().chain(target).collect();
    for key in ["chi", "lambda"] {
        let value = common::num(&truth, key);
        let (one, two) = coverage(&runs, key, value);
        // 120 runs: the binomial standard deviations of the two fractions are 0.042 and
        // 0.019 about 0.683 and 0.954, so three of them allow [0.56, 0.81] and 0.90 at
        // least. Above, 0.85: χ's bars are conservative, measured within one bar in 76% and
        // 78% of 200 runs each (the blocking error takes the largest over its levels).
        assert!(
            (0.56..=0.85).contains(&one),
            "{key}: within one error bar in {one} of the runs"
        );
        assert!(two >= 0.90, "{key}: within two error bars in {two} of the runs");
    }
}
