//! The MD engine as a replica of a run: built from the validated parameters, run collision by
//! collision, saved and restored for checkpoints.

use super::{Boundary, Kicks, Md, MdError, MdSetup, Neighbourhood, Plate, Wall};
use granseg_core::Block;

impl Md {
    /// Replica `replica` of a slab run: φ, h in mean free paths, walls at T− = 1 and T+,
    /// kicks for Case I; times of the input (in mean free times τ̄) converted to σ units.
    pub fn from_params(params: &granseg_core::Parameters, replica: usize) -> Result<Self, MdError> {
        use granseg_core::FlowCase;
        let md = &params.md;
        let m = &params.mechanics;
        let lambda = md.mean_free_path(m.dim);
        let tau = lambda / granseg_core::params::mean_speed_cold();
        let (u_plus, u_minus) = params.walls.initial();
        Md::new(MdSetup {
            dim: m.dim,
            gas: params.particles,
            impurities: md.impurities,
            phi: md.phi,
            height: Some(params.h * lambda),
            boundary: match params.plates {
                None => Boundary::Walls {
                    bottom: Wall {
                        temperature: 1.0,
                        speed: u_minus,
                    },
                    top: Wall {
                        temperature: params.t_ratio,
                        speed: u_plus,
                    },
                },
                Some(p) => {
                    // From mean free paths and cycles per mean free time to σ and radians per
                    // σ/√(T−/m).
                    let plate = |d: granseg_core::params::PlateDrive| Plate {
                        amplitude: d.amplitude * lambda,
                        angular_frequency: std::f64::consts::TAU * d.frequency / tau,
                        phase: d.phase,
                        restitution: d.restitution,
                    };
                    Boundary::Plates {
                        bottom: plate(p.bottom),
                        top: plate(p.top),
                    }
                }
            },
            alpha: m.alpha,
            alpha0: m.alpha0,
            mu: m.mu,
            omega: m.omega,
            impurity_alpha: md.impurity_alpha,
            // From T−/(m λ̄) to T−/(m σ).
            gravity: params.gravity / lambda,
            tc: md.tc * tau,
            cell_occupancy: md.cell_occupancy,
            neighbourhood: Neighbourhood::for_phi(md.phi),
            kicks: (params.case == FlowCase::I).then_some(Kicks {
                interval: md.kick_interval * tau,
                memory: md.forcing_memory,
            }),
            mean_free_path: lambda,
            sample_interval: md.sample_interval * tau,
            seed: params.seed,
            stream: replica,
        })
    }
}

impl granseg_core::Replica for Md {
    fn run_collisions(
        &mut self,
        per_particle: f64,
        mut block: Option<&mut Block>,
        counter: Option<&std::sync::atomic::AtomicU64>,
    ) {
        let target = self.collisions + (0.5 * per_particle * self.setup.gas as f64).round() as u64;
        let chunk = self.setup.mean_free_path / granseg_core::params::mean_speed_cold();
        while self.collisions < target {
            let before = self.collisions;
            // A tenth of a mean free time per chunk keeps the overshoot of the target small.
            let end = self.now + 0.1 * chunk;
            self.advance_to(end, block.as_deref_mut());
            if let Some(c) = counter {
                c.fetch_add(self.collisions - before, std::sync::atomic::Ordering::Relaxed);
            }
        }
    }
    fn set_wall_speeds(&mut self, u_plus: f64, u_minus: f64) {
        Md::set_wall_speeds(self, u_plus, u_minus);
    }
    fn wall_speeds(&self) -> (f64, f64) {
        Md::wall_speeds(self)
    }
    fn collisions(&self) -> u64 {
        self.collisions
    }
    fn impurity_collisions(&self) -> u64 {
        self.impurity_collisions
    }
    fn work(&self) -> f64 {
        self.events as f64
    }
    fn time(&self) -> f64 {
        self.now / self.setup.mean_free_path
    }
    fn counters(&self) -> Vec<granseg_core::Counter> {
        use granseg_core::Counter::{Count, Size};
        vec![
            Count("events", self.events as f64),
            Count("tc_collisions", self.tc_collisions as f64),
            // In σ, unlike the summary's lengths in mean free paths: the names say so.
            Size("box_x_sigma", self.length[0]),
            Size("box_y_sigma", self.length[1]),
            Size("box_z_sigma", self.length[2]),
            Size("cells_x", self.cells[0] as f64),
            Size("cells_y", self.cells[1] as f64),
            Size("cells_z", self.cells[2] as f64),
        ]
    }
    fn snapshot(&self) -> Option<granseg_core::Snapshot> {
        Some(Md::snapshot(self))
    }
    fn save(&self) -> Vec<u8> {
        postcard::to_stdvec(self).expect("an MD replica always serialises")
    }
}

impl Md {
    /// A replica from the bytes of [`granseg_core::Replica::save`]: positions, velocities,
    /// plans, cell lists, the event calendar and the RNG, so that it goes on exactly as the
    /// saved one would have.
    pub fn restore(bytes: &[u8]) -> Result<Self, postcard::Error> {
        postcard::from_bytes(bytes)
    }
}
