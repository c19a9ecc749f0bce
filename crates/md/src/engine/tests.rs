//! Unit tests of the engine's internals.

use super::cubes::Cubes;
use super::events::Finder;
use super::lists::CellLists;
use super::*;

/// A slab between thermal walls with impurities (which pass through each other) and
/// white-noise kicks, d = 3 or 2, a few collisions per particle in.
fn slab(dim: Dim, seed: u64, neighbourhood: Neighbourhood) -> Md {
    let wall = |temperature| Wall {
        temperature,
        speed: 0.0,
    };
    let mut md = Md::new(MdSetup {
        dim,
        gas: 3000,
        impurities: 300,
        phi: 0.05,
        height: Some(20.0),
        boundary: Boundary::Walls {
            bottom: wall(1.0),
            top: wall(3.0),
        },
        alpha: 0.9,
        alpha0: 0.8,
        mu: 2.0,
        omega: 1.5,
        tc: 1e-5,
        neighbourhood,
        kicks: Some(Kicks {
            interval: 0.3,
            memory: 10.0,
        }),
        seed,
        ..MdSetup::default()
    })
    .expect("placement");
    md.advance_to(5.0, None);
    md
}

/// Between walls moving at U− = −2 and U+ = +2 at one temperature, the gas starts with
/// the Couette profile u_x = 4y/L_y: over the upper quarter of the box (~750 of 3000
/// particles, thermal spread 1 per component) its mean is 1.5, to 4 standard errors ~0.15.
#[test]
fn moving_walls_start_the_flow_profile() {
    let wall = |speed| Wall {
        temperature: 1.0,
        speed,
    };
    let md = Md::new(MdSetup {
        gas: 3000,
        impurities: 1,
        phi: 0.05,
        height: Some(20.0),
        boundary: Boundary::Walls {
            bottom: wall(-2.0),
            top: wall(2.0),
        },
        alpha: 0.9,
        alpha0: 0.9,
        tc: 1e-5,
        seed: 4,
        ..MdSetup::default()
    })
    .expect("placement");
    let quarter = 0.25 * md.length[1];
    let upper: Vec<f64> = md.p.iter().filter(|p| p.r[1] > quarter).map(|p| p.v[0]).collect();
    let mean = upper.iter().sum::<f64>() / upper.len() as f64;
    let tolerance = 4.0 / (upper.len() as f64).sqrt();
    assert!(
        (mean - 1.5).abs() < tolerance,
        "mean u_x {mean} over {} particles",
        upper.len()
    );
}

/// The predictions made for all particles at once (each pair once, at the start and at every
/// kick) are those of predicting each particle on its own against its whole block (cubes:
/// against the particles registered in its cells): the same partners, counters and events,
/// and the same contact times but for rounding (a pair's separation is r_i − r_j from one
/// side and r_j − r_i from the other, and a grazing contact amplifies its last bits): at most
/// 7.4e-14 of the delay here, bounded at 1e-12.
#[test]
fn predicting_all_at_once_equals_predicting_each() {
    for (dim, seed) in [(Dim::Three, 1), (Dim::Two, 2)] {
        all_at_once_equals_each::<CellLists>(slab(dim, seed, Neighbourhood::Lists));
        all_at_once_equals_each::<Cubes>(slab(dim, seed, Neighbourhood::Cubes));
    }
}

fn all_at_once_equals_each<F: Finder>(mut all: Md) {
    for i in 0..all.p.len() {
        all.sync::<F>(i, &mut None);
    }
    let mut each = all.clone();
    F::predict_all(&mut all);
    for i in 0..each.p.len() {
        each.predict::<F>(i);
    }
    let mut partners = 0;
    for (a, e) in all.plan.iter().zip(&each.plan) {
        assert_eq!(a.partner, e.partner);
        assert_eq!(a.partner_count, e.partner_count);
        if a.partner != NONE {
            partners += 1;
            let scale = (a.coll_time - all.now).abs().max(1e-12);
            assert!((a.coll_time - e.coll_time).abs() <= 1e-12 * scale, "{a:?} {e:?}");
        }
        assert_eq!(a.event, e.event);
    }
    assert!(partners > all.p.len() / 10, "{partners} particles with a partner");
}

/// One sphere under gravity g = 0.5 on a bottom plate vibrating with A = 0.5, ω = 2
/// (Γ = Aω²/g = 4) and e = 0.8, in a box too tall for it to reach the top: the bouncing-ball
/// map. From each bounce the engine gives, the next is found independently (the gap
/// y(t) − r − plate(t) stepped in 1/4000 of a period, its first sign change bisected), and the
/// engine's next bounce time and velocity agree with it (each bounce from the engine's own
/// state: the map is chaotic, and round-off would grow along a whole orbit).
#[test]
fn a_ball_on_a_vibrating_plate_follows_the_bouncing_ball_map() {
    let (g, plate) = (
        0.5,
        Plate {
            amplitude: 0.5,
            angular_frequency: 2.0,
            phase: 0.3,
            restitution: 0.8,
        },
    );
    let still = Plate {
        amplitude: 0.0,
        angular_frequency: 0.0,
        phase: 0.0,
        restitution: 1.0,
    };
    let mut md = Md::new(MdSetup {
        gas: 1,
        phi: 0.0005,
        height: Some(60.0),
        boundary: Boundary::Plates {
            bottom: plate,
            top: still,
        },
        gravity: g,
        seed: 2,
        ..MdSetup::default()
    })
    .expect("placement");
    let floor = -0.5 * md.length[1] + 0.5;
    let surface = |t: f64| floor + plate.lift(t).0;
    let mut bounces = 0;
    let mut last: Option<(f64, f64, f64)> = None;
    while bounces < 60 {
        let (_, t) = md.calendar.min();
        let bounce = md.plan[0].event == Event::Wall { top: false };
        md.advance_to(t, None);
        assert_ne!(md.plan[0].event, Event::Wall { top: true }, "the ball reached the top");
        if !bounce {
            continue;
        }
        let (y, v) = (md.position_at(0, md.now)[1], md.velocity_at(0, md.now)[1]);
        assert!(
            (y - surface(md.now)).abs() < 1e-9,
            "bounce {bounces} off the plate: {y}"
        );
        if let Some((t0, y0, v0)) = last {
            let gap = |t: f64| y0 + v0 * (t - t0) - 0.5 * g * (t - t0).powi(2) - surface(t);
            let step = std::f64::consts::TAU / plate.angular_frequency / 4000.0;
            let mut a = t0 + step;
            while gap(a + step) > 0.0 {
                a += step;
            }
            let mut b = a + step;
            for _ in 0..100 {
                let mid = 0.5 * (a + b);
                if gap(mid) > 0.0 {
                    a = mid;
                } else {
                    b = mid;
                }
            }
            let u = plate.lift(b).1;
            let arriving = v0 - g * (b - t0);
            let leaving = u - plate.restitution * (arriving - u);
            assert!((md.now - b).abs() < 1e-9, "bounce {bounces}: at {} against {b}", md.now);
            assert!((v - leaving).abs() < 1e-8, "bounce {bounces}: v {v} against {leaving}");
        }
        last = Some((md.now, y, v));
        bounces += 1;
    }
}

/// The gas's energy bookkeeping in a periodic box with 10% impurities of mass 2 (restitution
/// 0.8 with the gas) and the Case I noise: what the gas's kinetic energy changed by over a
/// sampled stretch is what the kicks gave it, less what it lost in collisions with itself
/// (`cooling`) and to the impurities (`exchange`), to round-off; and the exchange is a
/// share of it that matters, so that a noise blind to it leaves the gas short.
#[test]
fn the_gas_energy_changes_by_forcing_less_cooling_and_exchange() {
    let mut md = Md::new(MdSetup {
        gas: 3000,
        impurities: 300,
        phi: 0.05,
        alpha: 0.9,
        alpha0: 0.8,
        mu: 2.0,
        kicks: Some(Kicks {
            interval: 0.3,
            memory: 10.0,
        }),
        seed: 9,
        ..MdSetup::default()
    })
    .expect("placement");
    md.advance_to(md.time() + 20.0, None);
    let gas_energy = |md: &Md| -> f64 {
        md.p.iter()
            .zip(md.velocities())
            .filter(|(p, _)| p.kind == 0)
            .map(|(_, v)| 0.5 * md.kinds[0].mass * dot(v, v))
            .sum()
    };
    let lam = md.setup.mean_free_path;
    let mut block = granseg_core::Block::new(granseg_core::Geometry {
        h: md.length[1] / lam,
        bins: 8,
    });
    let e0 = gas_energy(&md);
    md.advance_to(md.time() + 40.0, Some(&mut block));
    let e1 = gas_energy(&md);
    let total = |sums: &[f64]| sums.iter().sum::<f64>() / md.weight();
    let (forcing, cooling, exchange) = (total(&block.forcing), total(&block.cooling), total(&block.exchange));
    assert!(
        (e1 - e0 - (forcing - cooling - exchange)).abs() < 1e-9 * e0,
        "ΔE = {} against forcing {forcing} − cooling {cooling} − exchange {exchange}",
        e1 - e0
    );
    assert!(
        exchange > 0.02 * cooling,
        "exchange {exchange} against cooling {cooling}"
    );
}
