//! Property tests over the allowed parameter box: χ positive and finite, Λ finite, and the
//! roots returned really are roots.

use granseg_theory::cooling::{zeta0_star, zeta_star};
use granseg_theory::shear::{chi_ii_residual, GasShear};
use granseg_theory::{chi, lambda, marginal_mu, Case, Dim, MarginalScan, Mechanics};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

/// A fixed seed (the same cases on every run and machine) and no regression files.
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: RngSeed::Fixed(2014),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// Eq. 3.3 as a residual in χ, F(χ) = χ ζ0*(χ) − μ ζ*, at χ_I(1 − 1e-9) and χ_I(1 + 1e-9).
fn case_i_neighbours(m: &Mechanics, chi_i: f64) -> (f64, f64) {
    let balance = |x: f64| x * zeta0_star(m, x) - m.mu * zeta_star(m);
    (balance(chi_i * (1.0 - 1e-9)), balance(chi_i * (1.0 + 1e-9)))
}

/// A root to ~ulp precision leaves |F| ~ |dF/dχ| χ ε, too small for an absolute bound (one of
/// 1e-12 μζ* failed at μ = 0.079, where F = 1.6e-14); but F changes sign within a relative
/// 1e-9 of a simple root: its neighbours there differ by ~|dF/dχ| χ 2e-9, far above the
/// rounding of F.
fn brackets_a_root((lo, hi): (f64, f64)) -> bool {
    lo * hi <= 0.0
}

/// The case on which the absolute bound once failed, kept as a fixed test.
#[test]
fn case_i_root_where_an_absolute_bound_failed() {
    let m = Mechanics::new(
        0.9462591241335275,
        0.9280909326694263,
        0.07883047673215594,
        4.431387150818749,
        Dim::Three,
    )
    .unwrap();
    let around = case_i_neighbours(&m, chi(&m, Case::I).unwrap());
    assert!(
        brackets_a_root(around),
        "Case I residual does not change sign: {around:?}"
    );
}

fn dim() -> impl Strategy<Value = Dim> {
    prop_oneof![Just(Dim::Two), Just(Dim::Three)]
}

/// The box: α, α0 ∈ [0.05, 1], μ ∈ [0.05, 20] (log-uniform), ω ∈ [0.2, 5] (log-uniform).
fn mechanics() -> impl Strategy<Value = Mechanics> {
    (
        0.05f64..=1.0,
        0.05f64..=1.0,
        (0.05f64).ln()..(20.0f64).ln(),
        (0.2f64).ln()..(5.0f64).ln(),
        dim(),
    )
        .prop_map(|(a, a0, lmu, lom, d)| Mechanics::new(a, a0, lmu.exp(), lom.exp(), d).unwrap())
}

proptest! {
    #![proptest_config(config(300))]

    #[test]
    fn chi_is_positive_and_finite_and_a_root(m in mechanics()) {
        let chi_i = chi(&m, Case::I).unwrap();
        prop_assert!(chi_i > 0.0 && chi_i.is_finite());
        let around = case_i_neighbours(&m, chi_i);
        prop_assert!(brackets_a_root(around), "Case I residual does not change sign: {:?}", around);

        let chi_ii = chi(&m, Case::II).unwrap();
        prop_assert!(chi_ii > 0.0 && chi_ii.is_finite());
        let gas = GasShear::new(&m);
        let around = (
            chi_ii_residual(&m, &gas, chi_ii * (1.0 - 1e-9)),
            chi_ii_residual(&m, &gas, chi_ii * (1.0 + 1e-9)),
        );
        prop_assert!(brackets_a_root(around), "Case II residual does not change sign: {:?}", around);
    }

    #[test]
    fn lambda_is_finite(m in mechanics()) {
        for case in Case::ALL {
            let l = lambda(&m, case).unwrap();
            prop_assert!(l.is_finite(), "{:?} case {}: {}", m, case, l);
        }
    }
}

proptest! {
    #![proptest_config(config(24))]

    #[test]
    fn marginal_roots_are_roots(alpha in 0.5f64..=1.0, alpha0 in 0.5f64..=1.0, omega in 0.5f64..2.0, d in dim()) {
        let base = Mechanics::new(alpha, alpha0, 1.0, omega, d).unwrap();
        let scan = MarginalScan::new(0.05, 20.0, 120).unwrap();
        for case in Case::ALL {
            for mu in marginal_mu(&base, case, &scan).unwrap() {
                // Λ at a root must be below the Λ a relative step of 1e-8 away (it changes sign there).
                let at = |x: f64| lambda(&base.with_mu(x).unwrap(), case).unwrap();
                let (l, lo, hi) = (at(mu).abs(), at(mu * (1.0 - 1e-8)), at(mu * (1.0 + 1e-8)));
                prop_assert!(l <= lo.abs().max(hi.abs()), "Λ({}) = {} vs {} {}", mu, l, lo, hi);
                prop_assert!(lo * hi <= 0.0 || l < 1e-13, "no sign change around {}", mu);
            }
        }
    }
}
