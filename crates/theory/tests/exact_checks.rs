//! The exact checks of FORMULAS.md sec. 4: limits in which χ and Λ are known exactly.

use granseg_theory::cooling::{zeta0_star, zeta_star};
use granseg_theory::temperature_ratio::{chi_case_i, chi_case_ii};
use granseg_theory::{
    chi, lambda, lambda_at, Case, CollisionFrequencies, DiffusionCoefficients, Dim, GasShear, Mechanics, Thermostat,
    TracerShear,
};

const DIMS: [Dim; 2] = [Dim::Two, Dim::Three];

fn alphas() -> impl Iterator<Item = f64> {
    (1..=20).map(|k| k as f64 / 20.0)
}

#[test]
fn identical_tracer_has_chi_one_and_no_segregation() {
    for dim in DIMS {
        for alpha in alphas() {
            let m = Mechanics::new(alpha, alpha, 1.0, 1.0, dim).unwrap();
            for case in Case::ALL {
                let c = chi(&m, case).unwrap();
                let l = lambda(&m, case).unwrap();
                assert!((c - 1.0).abs() < 1e-12, "d = {dim}, α = {alpha}, case {case}: χ = {c}");
                assert!(l.abs() < 1e-12, "d = {dim}, α = {alpha}, case {case}: Λ = {l}");
            }
        }
    }
}

#[test]
fn elastic_limit_has_chi_one() {
    for dim in DIMS {
        for &(mu, omega) in &[(0.1, 1.0), (0.5, 2.0), (3.0, 0.5), (20.0, 1.5)] {
            let m = Mechanics::new(1.0, 1.0, mu, omega, dim).unwrap();
            for case in Case::ALL {
                let c = chi(&m, case).unwrap();
                assert!(
                    (c - 1.0).abs() < 1e-12,
                    "d = {dim}, μ = {mu}, ω = {omega}, case {case}: χ = {c}"
                );
            }
        }
    }
}

#[test]
fn mimicry_point_has_chi_mu_star_and_no_segregation() {
    // ω = 1, M(1+α0) = (1+α)/2: the impurity with T0/m0 = T/m moves like a gas particle.
    for dim in DIMS {
        for alpha in [0.3, 0.5, 0.7, 0.9, 1.0] {
            for alpha0 in [0.2, 0.6, 0.7, 0.95, 1.0] {
                let mu_star = Mechanics::mimicry_mu(alpha, alpha0);
                let m = Mechanics::new(alpha, alpha0, mu_star, 1.0, dim).unwrap();
                for case in Case::ALL {
                    let c = chi(&m, case).unwrap();
                    let l = lambda(&m, case).unwrap();
                    assert!(
                        (c / mu_star - 1.0).abs() < 1e-12,
                        "d = {dim}, α = {alpha}, α0 = {alpha0}: χ = {c}, μ* = {mu_star}"
                    );
                    assert!(
                        l.abs() < 1e-12,
                        "d = {dim}, α = {alpha}, α0 = {alpha0}, case {case}: Λ = {l}"
                    );
                }
            }
        }
    }
}

#[test]
fn first_sonine_predicts_no_segregation() {
    for dim in DIMS {
        for &(alpha, alpha0, mu, omega) in &[(0.9, 0.9, 2.0, 1.0), (0.5, 0.7, 0.25, 2.0), (0.7, 0.3, 8.0, 0.5)] {
            let m = Mechanics::new(alpha, alpha0, mu, omega, dim).unwrap();
            for case in Case::ALL {
                let c = chi(&m, case).unwrap();
                let f = CollisionFrequencies::new(&m, c);
                let l = DiffusionCoefficients::first_sonine(&m, c, &f).lambda();
                assert!(l.abs() < 1e-14, "{l}");
            }
        }
    }
}

#[test]
fn isotopic_elastic_slope_is_chapman_cowling() {
    // dΛ/dμ at μ = 1, α = α0 = 1, ω = 1, d = 3 equals 105/236 (CC's rigid-sphere k_T).
    // Central difference with step 1e-4: truncation error ~ Λ''' h²/6 ~ 1e-9, round-off
    // ~ 1e-16/1e-4 = 1e-12, both well inside the 1e-6 tolerance.
    let step = 1e-4;
    let at = |mu: f64| lambda(&Mechanics::new(1.0, 1.0, mu, 1.0, Dim::Three).unwrap(), Case::I).unwrap();
    let slope = (at(1.0 + step) - at(1.0 - step)) / (2.0 * step);
    assert!((slope - 105.0 / 236.0).abs() < 1e-6, "{slope} vs {}", 105.0 / 236.0);
    let at_ii = |mu: f64| lambda(&Mechanics::new(1.0, 1.0, mu, 1.0, Dim::Three).unwrap(), Case::II).unwrap();
    let slope_ii = (at_ii(1.0 + step) - at_ii(1.0 - step)) / (2.0 * step);
    assert!((slope_ii - 105.0 / 236.0).abs() < 1e-6, "{slope_ii}");
}

#[test]
fn elastic_lorentz_limit() {
    // μ → 0, ω = 1, α = α0 = 1: Λ[2] → −5/13 (d = 3) and −4/11 (d = 2); the correction is O(μ).
    for (dim, expected) in [(Dim::Three, -5.0 / 13.0), (Dim::Two, -4.0 / 11.0)] {
        let m = Mechanics::new(1.0, 1.0, 1e-9, 1.0, dim).unwrap();
        let l = lambda(&m, Case::I).unwrap();
        assert!((l - expected).abs() < 1e-6, "d = {dim}: {l} vs {expected}");
    }
}

#[test]
fn case_ii_solution_satisfies_eq_3_4() {
    // χ_II = ζ* P0*_xy / (ζ0* P*_xy) at the Case II root (VGK14 eq. 3.4), and the trace
    // equation 2a* P0*_xy = −dχζ0* that it follows from.
    for dim in DIMS {
        for &(alpha, alpha0, mu, omega) in &[
            (0.9, 0.9, 2.0, 1.0),
            (0.5, 0.5, 4.0, 1.0),
            (0.7, 0.9, 0.25, 1.5),
            (0.9, 0.7, 3.0, 0.5),
        ] {
            let m = Mechanics::new(alpha, alpha0, mu, omega, dim).unwrap();
            let c = chi_case_ii(&m).unwrap();
            let gas = GasShear::new(&m);
            let tracer = TracerShear::new(&m, &gas, c);
            let ratio = zeta_star(&m) * tracer.p0_xy / (zeta0_star(&m, c) * gas.p_xy);
            assert!(
                (ratio / c - 1.0).abs() < 1e-10,
                "d = {dim}: χ_II = {c}, eq. 3.4 gives {ratio}"
            );
            let trace = 2.0 * gas.a_star * tracer.p0_xy + dim.d() * c * tracer.zeta0;
            assert!(trace.abs() < 1e-10 * c, "trace residual {trace}");
        }
    }
}

#[test]
fn lambda_does_not_depend_on_thermostat_term() {
    for dim in DIMS {
        for &(alpha, alpha0, mu, omega) in &[(0.5, 0.5, 8.0, 1.0), (0.9, 0.7, 0.3, 2.0), (0.7, 0.9, 16.0, 0.5)] {
            let m = Mechanics::new(alpha, alpha0, mu, omega, dim).unwrap();
            let c = chi_case_i(&m).unwrap();
            let f = CollisionFrequencies::new(&m, c);
            let reference = lambda_at(&m, c);
            let mut d0 = Vec::new();
            for t in Thermostat::ALL {
                let coeffs = DiffusionCoefficients::second_sonine(&m, c, &f, t);
                assert!(
                    (coeffs.lambda() - reference).abs() < 1e-12 * reference.abs().max(1.0),
                    "{t}: {} vs {reference}",
                    coeffs.lambda()
                );
                d0.push(coeffs.d0);
            }
            // ... while the coefficients themselves do depend on it whenever θ ≠ 1 and α < 1.
            assert!((d0[0] - d0[1]).abs() > 1e-6 * d0[0].abs(), "{d0:?}");
        }
    }
}

#[test]
fn second_sonine_d_star_is_minus_mu_over_chi_d0() {
    // B0 = −(μ/χ) C0 ⇒ D* = −(μ/χ) D0* (FORMULAS.md sec. 3.1).
    let m = Mechanics::new(0.8, 0.6, 2.5, 1.2, Dim::Three).unwrap();
    let c = chi_case_i(&m).unwrap();
    let f = CollisionFrequencies::new(&m, c);
    let coeffs = DiffusionCoefficients::second_sonine(&m, c, &f, Thermostat::Derived);
    assert!((coeffs.d + m.mu / c * coeffs.d0).abs() < 1e-14 * coeffs.d0.abs());
}
