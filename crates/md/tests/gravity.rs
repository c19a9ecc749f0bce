//! Event-driven MD under gravity between elastic specular walls: a closed, conservative box,
//! so kinetic plus potential energy is conserved to round-off and no two particles overlap
//! (a collision missed on a parabolic flight would leave an overlap, and a wall or cell
//! boundary crossed late would break the energy).

use granseg_md::{Boundary, Md, MdSetup, Neighbourhood};
use granseg_theory::Dim;

/// Both ways of finding partners: their crossings along y are quadratic in time.
const NEIGHBOURHOODS: [Neighbourhood; 2] = [Neighbourhood::Lists, Neighbourhood::Cubes];

/// `gas` spheres and 10% impurities (μ = 2, ω = 1.5, colliding elastically with each other
/// too) at packing fraction φ in a box 40σ high between specular walls, under g = 0.05 along
/// −y (m g h = 2 T at the starting T = 1: the gas thins by e^−2 from bottom to top).
fn closed_box(dim: Dim, gas: usize, phi: f64, neighbourhood: Neighbourhood) -> Md {
    Md::new(MdSetup {
        dim,
        gas,
        impurities: gas / 10,
        phi,
        height: Some(40.0),
        boundary: Boundary::Specular,
        mu: 2.0,
        omega: 1.5,
        impurity_alpha: Some(1.0),
        gravity: 0.05,
        neighbourhood,
        seed: 5,
        ..MdSetup::default()
    })
    .expect("placement")
}

/// Run `collisions` gas collisions and check kinetic + potential energy to 1e-10 of the
/// kinetic energy (round-off of ~1e6 collisions and parabolic flights, each exact to
/// ~1e-16) and that no two particles overlap.
fn assert_conserves(dim: Dim, gas: usize, phi: f64, neighbourhood: Neighbourhood, collisions: u64) {
    let mut md = closed_box(dim, gas, phi, neighbourhood);
    let (kinetic, _) = md.energy_momentum();
    let e0 = kinetic + md.potential_energy();
    while md.collisions() < collisions {
        let t = md.time() + 10.0;
        md.advance_to(t, None);
    }
    let (kinetic1, _) = md.energy_momentum();
    let e1 = kinetic1 + md.potential_energy();
    let case = format!("d = {dim}, {neighbourhood}, φ = {phi}");
    assert!(
        (e1 - e0).abs() < 1e-10 * kinetic,
        "{case}: energy {e0} -> {e1} (kinetic {kinetic} -> {kinetic1})"
    );
    // The field did work: the energy moved between the two kinds of energy.
    assert!(
        (kinetic1 - kinetic).abs() > 1e-6 * kinetic,
        "{case}: kinetic {kinetic} -> {kinetic1}"
    );
    let gap = md.smallest_gap();
    assert!(gap > -1e-9, "{case}: overlap {gap}");
}

#[test]
fn elastic_spheres_under_gravity_conserve_kinetic_plus_potential_energy() {
    // 10^6 gas collisions of 2000 spheres and 200 impurities, dilute (φ = 0.0071, where the
    // engine registers cubes) and dense (0.1: with the large impurities last, random
    // insertion fails at 0.2), each way of finding partners.
    for neighbourhood in NEIGHBOURHOODS {
        for phi in [0.0071, 0.1] {
            assert_conserves(Dim::Three, 2000, phi, neighbourhood, 1_000_000);
        }
    }
}

#[test]
fn elastic_disks_under_gravity_conserve_kinetic_plus_potential_energy() {
    for neighbourhood in NEIGHBOURHOODS {
        for phi in [0.0071, 0.3] {
            assert_conserves(Dim::Two, 2000, phi, neighbourhood, 200_000);
        }
    }
}

#[test]
fn a_box_periodic_along_y_refuses_gravity() {
    let mut setup = closed_box(Dim::Three, 100, 0.01, Neighbourhood::Lists).setup().clone();
    setup.boundary = Boundary::Periodic;
    setup.height = None;
    let err = Md::new(setup).unwrap_err();
    assert_eq!(
        err.to_string(),
        "gravity = 0.05 needs walls along y: a box periodic along y has none to hold the gas"
    );
}
