//! Event-driven MD in a fully periodic box: conservation laws, no overlaps, the
//! Carnahan–Starling equation of state, Maxwellian equilibrium, and Haff's law.

use granseg_md::{Md, MdSetup, Neighbourhood};
use granseg_theory::cooling::zeta_star;
use granseg_theory::{Dim, Mechanics};

/// Both ways of finding partners: each test holds for either.
const NEIGHBOURHOODS: [Neighbourhood; 2] = [Neighbourhood::Lists, Neighbourhood::Cubes];

fn periodic(n: usize, phi: f64, alpha: f64, seed: u64, neighbourhood: Neighbourhood) -> Md {
    periodic_with(
        n,
        phi,
        alpha,
        seed,
        neighbourhood,
        granseg_core::params::DEFAULT_CELL_OCCUPANCY,
    )
}

fn periodic_with(n: usize, phi: f64, alpha: f64, seed: u64, neighbourhood: Neighbourhood, cell_occupancy: f64) -> Md {
    periodic_in(Dim::Three, n, phi, alpha, seed, neighbourhood, cell_occupancy)
}

fn periodic_in(
    dim: Dim,
    n: usize,
    phi: f64,
    alpha: f64,
    seed: u64,
    neighbourhood: Neighbourhood,
    cell_occupancy: f64,
) -> Md {
    Md::new(MdSetup {
        dim,
        gas: n,
        phi,
        alpha,
        cell_occupancy,
        neighbourhood,
        seed,
        ..MdSetup::default()
    })
    .expect("placement")
}

/// Run until `per_particle` more gas collisions per particle have happened.
fn run_collisions(md: &mut Md, n: usize, per_particle: f64) {
    let target = md.collisions() + (0.5 * per_particle * n as f64) as u64;
    while md.collisions() < target {
        let t = md.time() + 1.0;
        md.advance_to(t, None);
    }
}

/// Run `per_particle` elastic collisions per particle of `n` particles in a periodic box and
/// check energy and momentum to 1e-10 relative (round-off of ~1e6 collisions, each exact to
/// ~1e-16) and that no two overlap; the collisions run.
fn assert_conserves(dim: Dim, n: usize, phi: f64, neighbourhood: Neighbourhood, per_particle: f64) -> u64 {
    let d = granseg_core::params::DEFAULT_CELL_OCCUPANCY;
    let mut md = periodic_in(dim, n, phi, 1.0, 1, neighbourhood, d);
    let (e0, p0) = md.energy_momentum();
    run_collisions(&mut md, n, per_particle);
    let (e1, p1) = md.energy_momentum();
    let case = format!("d = {dim}, {neighbourhood}, φ = {phi}");
    assert!((e1 - e0).abs() < 1e-10 * e0, "{case}: energy {e0} -> {e1}");
    let scale = (2.0 * e0 * n as f64).sqrt();
    for k in 0..3 {
        assert!(
            (p1[k] - p0[k]).abs() < 1e-10 * scale,
            "{case}: momentum {p0:?} -> {p1:?}"
        );
    }
    let gap = md.smallest_gap();
    assert!(gap > -1e-9, "{case}: overlap {gap}");
    md.collisions()
}

#[test]
fn elastic_box_conserves_energy_and_momentum_without_overlaps() {
    // 10^6 collisions of 2000 spheres at φ = 0.3 and at 0.0071, each way of finding partners.
    for neighbourhood in NEIGHBOURHOODS {
        for phi in [0.3, 0.0071] {
            assert!(assert_conserves(Dim::Three, 2000, phi, neighbourhood, 1000.0) >= 1_000_000);
        }
    }
}

#[test]
fn elastic_disks_conserve_energy_and_momentum_without_overlaps() {
    // d = 2: 2000 disks, 500 collisions per particle at φ = 0.0071 (cubes' density) and 0.3,
    // each way of finding partners.
    for neighbourhood in NEIGHBOURHOODS {
        for phi in [0.0071, 0.3] {
            assert_conserves(Dim::Two, 2000, phi, neighbourhood, 500.0);
        }
    }
}

#[test]
fn narrow_box_gets_three_cells_each_a_contact_wide() {
    // 10 spheres at φ = 0.0071: a cube of 9.1σ, where cells for 0.6 particles (3.5σ) would
    // be only 2 a side; 3 cells of 3.02σ still hold every contact (≥ σ). The dynamics stays
    // exact: energy conserved to round-off and no overlap over 1000 collisions per particle.
    // Cubes get 3 cells too (cubes of one σ, cells of 3.02σ).
    let n = 10;
    for neighbourhood in NEIGHBOURHOODS {
        let mut md = periodic(n, 0.0071, 1.0, 3, neighbourhood);
        assert_eq!(md.cells(), [3, 3, 3]);
        let (e0, _) = md.energy_momentum();
        run_collisions(&mut md, n, 1000.0);
        let (e1, _) = md.energy_momentum();
        assert!((e1 - e0).abs() < 1e-12 * e0, "{neighbourhood}: energy {e0} -> {e1}");
        assert!(
            md.smallest_gap() > -1e-9,
            "{neighbourhood}: overlap {}",
            md.smallest_gap()
        );
    }
}

/// Z = P/(nT) from the collision virial and the kurtosis ⟨v⁴⟩/⟨v²⟩² of the velocities, each
/// as (mean, standard error) over 10 windows of 4 collisions per particle, after 30 that
/// forget the random placement (after 10 and one window of 40, two seeds of four came out
/// 0.65% above the accurate equation of state at φ = 0.3). The windows' error is realistic:
/// over 8 seeds at φ = 0.3 (30 + 10 × 8 and 10 + 10 × 4 collisions per particle) the means
/// spread by 0.13% and 0.19% about the accurate equation of state, the windows gave 0.12-0.22%.
fn equation_of_state(phi: f64, neighbourhood: Neighbourhood, cell_occupancy: f64) -> ((f64, f64), (f64, f64)) {
    let n = 4000;
    let mut md = periodic_with(n, phi, 1.0, 2, neighbourhood, cell_occupancy);
    run_collisions(&mut md, n, 30.0);
    let (energy, _) = md.energy_momentum();
    let t = 2.0 * energy / (3.0 * n as f64);
    let mut zs = Vec::new();
    let mut kurtosis = Vec::new();
    for _ in 0..10 {
        let (w, time) = (md.virial(), md.time());
        run_collisions(&mut md, n, 4.0);
        zs.push(1.0 + (md.virial() - w) / (3.0 * n as f64 * t * (md.time() - time)));
        let v = md.velocities();
        let (s2, s4) = v.iter().fold((0.0, 0.0), |(a, b), x| {
            let v2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
            (a + v2, b + v2 * v2)
        });
        kurtosis.push((s4 / n as f64) / (s2 / n as f64).powi(2));
    }
    let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
    let err = |x: &[f64]| {
        let m = mean(x);
        (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / ((x.len() - 1) * x.len()) as f64).sqrt()
    };
    ((mean(&zs), err(&zs)), (mean(&kurtosis), err(&kurtosis)))
}

#[test]
fn carnahan_starling_and_maxwellian_equilibrium() {
    // Each way of finding partners; and cubes in cells of 50 particles at φ = 0.1, whose
    // registrations (~90 a cell) overflow the blocks of 31 into the spill (a missed
    // collision there would lower Z).
    let d = granseg_core::params::DEFAULT_CELL_OCCUPANCY;
    let cases = [
        (0.1, Neighbourhood::Lists, d),
        (0.3, Neighbourhood::Lists, d),
        (0.1, Neighbourhood::Cubes, d),
        (0.3, Neighbourhood::Cubes, d),
        (0.1, Neighbourhood::Cubes, 5.0),
    ];
    for (phi, neighbourhood, occupancy) in cases {
        let ((z, z_err), (kurtosis, kurtosis_err)) = equation_of_state(phi, neighbourhood, occupancy);
        let phi_label = format!("{neighbourhood} ({occupancy} per list cell), φ = {phi}");
        let cs = (1.0 + phi + phi * phi - phi.powi(3)) / (1.0 - phi).powi(3);
        // Kolafa's correction of Carnahan–Starling, Z = (1 + φ + φ² − ⅔φ³(1 + φ))/(1 − φ)³
        // (in Boublík & Nezbeda, Collect. Czech. Chem. Commun. 51, 2301 (1986)): the exact
        // virial series to B10 gives the same at φ = 0.3 to 1e-4 relative. Carnahan–Starling is
        // below it by 0.02% at φ = 0.1 and 0.26% at φ = 0.3. Z must agree with it within 3
        // standard errors, and so (3σ ≈ 0.2% and 0.5%) with Carnahan–Starling within the 1%
        // the issue asks.
        let accurate = (1.0 + phi + phi * phi - 2.0 / 3.0 * (phi.powi(3) + phi.powi(4))) / (1.0 - phi).powi(3);
        assert!(
            (z - accurate).abs() < 3.0 * z_err,
            "{phi_label}: Z = {z} ± {z_err}, accurate equation of state {accurate}"
        );
        assert!(
            (z / cs - 1.0).abs() < 0.01,
            "{phi_label}: Z = {z}, Carnahan–Starling {cs}"
        );
        // ⟨v⁴⟩/⟨v²⟩² = 5/3 for a 3D Maxwellian; 3 standard errors (~0.015). At fixed energy the
        // N = 4000 particles expect 5/3·3N/(3N + 2), 3e-4 lower: negligible.
        assert!(
            (kurtosis - 5.0 / 3.0).abs() < 3.0 * kurtosis_err,
            "{phi_label}: kurtosis {kurtosis} ± {kurtosis_err}"
        );
    }
}

#[test]
fn haff_law() {
    // Homogeneous cooling, α = 0.9, φ = 0.01 (L ≈ 5 mean free paths: no clustering).
    // T^{−1/2} grows linearly: d(T^{−1/2})/dt = ζ_eff n σ² √2 / 2, with
    // ζ_eff = g(σ) ζ*(1 + 3a2/16), g(σ) = (1 − φ/2)/(1 − φ)³ (Enskog, Carnahan–Starling) and
    // a2 = −0.0146 (first Sonine, van Noije & Ernst 1998). Tolerance: 3 standard errors over 8 stretches,
    // plus 15% of the a2 correction (first-Sonine accuracy).
    let (n, phi, alpha) = (6000, 0.01, 0.9);
    for neighbourhood in NEIGHBOURHOODS {
        haff_law_with(n, phi, alpha, neighbourhood);
    }
}

fn haff_law_with(n: usize, phi: f64, alpha: f64, neighbourhood: Neighbourhood) {
    let mut md = periodic(n, phi, alpha, 3, neighbourhood);
    let density = phi / (std::f64::consts::PI / 6.0);
    let temperature = |md: &Md| 2.0 * md.energy_momentum().0 / (3.0 * n as f64);
    run_collisions(&mut md, n, 5.0);
    let mut rates = Vec::new();
    for _ in 0..8 {
        let (t0, time0) = (temperature(&md), md.time());
        run_collisions(&mut md, n, 3.0);
        let (t1, time1) = (temperature(&md), md.time());
        let slope = (t1.powf(-0.5) - t0.powf(-0.5)) / (time1 - time0);
        rates.push(2.0 * slope / (density * std::f64::consts::SQRT_2));
    }
    let mean = rates.iter().sum::<f64>() / rates.len() as f64;
    let err = (rates.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (rates.len() * (rates.len() - 1)) as f64).sqrt();
    let m = Mechanics::new(alpha, alpha, 1.0, 1.0, Dim::Three).unwrap();
    let a2 = 16.0 * (1.0 - alpha) * (1.0 - 2.0 * alpha * alpha)
        / (9.0 + 72.0 - alpha * 17.0 + 30.0 * alpha * alpha * (1.0 - alpha));
    let g = (1.0 - 0.5 * phi) / (1.0 - phi).powi(3);
    let expected = g * zeta_star(&m) * (1.0 + 3.0 * a2 / 16.0);
    let tolerance = 3.0 * err + 0.15 * (3.0 * a2 / 16.0).abs() * expected;
    assert!(
        (mean - expected).abs() < tolerance,
        "{neighbourhood}: ζ_eff = {mean} ± {err}, expected {expected}"
    );
}
