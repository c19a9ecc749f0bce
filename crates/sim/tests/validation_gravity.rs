//! Release validation (CI's --release step runs the ignored tests): gravity in both engines
//! against the barometric profiles of an elastic gas, and MD's vibrating plates against
//! their similarity law.

mod common;
use common::{json, params, run};
use granseg_sim::Outcome;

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
