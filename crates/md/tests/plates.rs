//! Event-driven MD between vibrating plates: the energy's bookkeeping of the plates' work and
//! no particle ever through a plate (a missed meeting leaves it beyond, a doubled one sends it
//! on into the plate).

use granseg_md::{Boundary, Md, MdSetup, Neighbourhood, Plate};
use granseg_theory::Dim;

const NEIGHBOURHOODS: [Neighbourhood; 2] = [Neighbourhood::Lists, Neighbourhood::Cubes];

/// `gas` elastic spheres and 10% impurities (μ = 2, ω = 1.5) under g = 0.05 between elastic
/// plates, the bottom one driven hard (A = 1, ω = 1.5: a peak speed of 1.5 and Γ = Aω²/g = 45),
/// the top one at a peak speed of 1 (A = 0.3, ω = 3.3), in a box 40σ high.
fn plates_box(dim: Dim, gas: usize, phi: f64, neighbourhood: Neighbourhood) -> Md {
    let plate = |amplitude, angular_frequency, phase| Plate {
        amplitude,
        angular_frequency,
        phase,
        restitution: 1.0,
    };
    Md::new(MdSetup {
        dim,
        gas,
        impurities: gas / 10,
        phi,
        height: Some(40.0),
        boundary: Boundary::Plates {
            bottom: plate(1.0, 1.5, 0.0),
            top: plate(0.3, 3.3, 2.0),
        },
        mu: 2.0,
        omega: 1.5,
        impurity_alpha: Some(1.0),
        gravity: 0.05,
        neighbourhood,
        seed: 3,
        ..MdSetup::default()
    })
    .expect("placement")
}

/// The smallest gap between a particle's surface and either plate, now.
fn smallest_plate_gap(md: &Md) -> f64 {
    let Boundary::Plates { bottom, top } = md.setup().boundary else {
        unreachable!("a box with plates")
    };
    let half = 0.5 * md.setup().height.expect("a slab");
    let gas = md.setup().gas;
    let t = md.time();
    md.positions()
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let radius = if i < gas { 0.5 } else { 0.5 * md.setup().omega };
            let below = r[1] - radius - (-half + bottom.lift(t).0);
            let above = half - top.lift(t).0 - radius - r[1];
            below.min(above)
        })
        .fold(f64::INFINITY, f64::min)
}

/// Run `collisions` gas collisions, checking every tenth of the way that no particle is
/// through a plate, then that kinetic + potential energy changed by the plates' work Σ J·u to
/// 1e-10 of the kinetic energy (round-off of ~1e6 collisions), that the plates did work, and
/// that no two particles overlap.
fn assert_books_balance(dim: Dim, gas: usize, phi: f64, neighbourhood: Neighbourhood, collisions: u64) {
    let mut md = plates_box(dim, gas, phi, neighbourhood);
    let case = format!("d = {dim}, {neighbourhood}, φ = {phi}");
    let energy = |md: &Md| md.energy_momentum().0 + md.potential_energy();
    let (kinetic, _) = md.energy_momentum();
    let e0 = energy(&md);
    for tenth in 1..=10 {
        while md.collisions() < collisions * tenth / 10 {
            let t = md.time() + 10.0;
            md.advance_to(t, None);
        }
        let gap = smallest_plate_gap(&md);
        assert!(gap > -1e-9, "{case}: a particle {gap} through a plate");
    }
    let (e1, work) = (energy(&md), md.plate_work());
    assert!(
        (e1 - e0 - work).abs() < 1e-10 * kinetic,
        "{case}: energy {e0} -> {e1}, the plates' work {work}"
    );
    assert!(work.abs() > 1e-3 * kinetic, "{case}: the plates did no work ({work})");
    let gap = md.smallest_gap();
    assert!(gap > -1e-9, "{case}: overlap {gap}");
}

#[test]
fn the_energy_changes_by_the_plates_work_and_no_particle_passes_a_plate() {
    for neighbourhood in NEIGHBOURHOODS {
        for phi in [0.0071, 0.1] {
            assert_books_balance(Dim::Three, 2000, phi, neighbourhood, 500_000);
        }
        for phi in [0.0071, 0.2] {
            assert_books_balance(Dim::Two, 2000, phi, neighbourhood, 200_000);
        }
    }
}
