//! Every closed-form collision frequency of VGK14 (A4)–(A10) and ζ0* of (3.6), checked
//! against a direct numerical quadrature of the collision integral that defines it
//! (FORMULAS.md sec. 3.2). The quadrature is deterministic and converged far below the
//! 1e-9 relative tolerance used here (Gauss–Hermite in the centre-of-mass velocity,
//! Gauss–Legendre in the relative speed and the impact direction).

use granseg_theory::cooling::zeta0_star;
use granseg_theory::{CollisionFrequencies, Dim, Mechanics};

mod quadrature {
    //! Weak forms of the Boltzmann–Lorentz (tracer–gas) and Boltzmann (gas–gas) collision
    //! operators between Maxwellians, in units n = n0 = m = T = σ = 1, m0 = μ, T0 = χ:
    //!
    //! ∫ψ(v1) J0[v1|F0,F] = σ̄^{d−1} ∫dv1 dv2 F0(v1) F(v2) ∫dσ̂ Θ(σ̂·g)(σ̂·g) [ψ(v1*) − ψ(v1)],
    //! v1* = v1 − M(1+α0)(σ̂·g)σ̂ (post-collision, eq. 2.17 inverted), g = v1 − v2.
    //!
    //! F0 = φ0·(polynomial), F = φ·(polynomial) with Maxwellians φ0 (mass μ, temperature χ)
    //! and φ (mass 1, temperature 1); the caller's kernel K(v1, v2, v1*) holds the
    //! polynomials and the difference of test functions.

    pub type Vec3 = [f64; 3];

    pub fn dot(a: Vec3, b: Vec3) -> f64 {
        a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    }

    pub fn add_scaled(a: Vec3, s: f64, b: Vec3) -> Vec3 {
        [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
    }

    /// Gauss–Legendre nodes and weights on [−1, 1] (Newton on the three-term recurrence).
    pub fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
        (1..=n)
            .map(|i| {
                let mut x = (std::f64::consts::PI * (i as f64 - 0.25) / (n as f64 + 0.5)).cos();
                let mut derivative = 0.0;
                for _ in 0..100 {
                    let (p, p_prev) = legendre(n, x);
                    derivative = n as f64 * (x * p - p_prev) / (x * x - 1.0);
                    let dx = p / derivative;
                    x -= dx;
                    if dx.abs() < 1e-16 {
                        break;
                    }
                }
                (x, 2.0 / ((1.0 - x * x) * derivative * derivative))
            })
            .collect()
    }

    fn legendre(n: usize, x: f64) -> (f64, f64) {
        let (mut p_prev, mut p) = (1.0, x);
        for k in 1..n {
            let next = ((2 * k + 1) as f64 * x * p - k as f64 * p_prev) / (k + 1) as f64;
            p_prev = p;
            p = next;
        }
        (p, p_prev)
    }

    /// Gauss–Hermite nodes and weights for the weight e^{−x²} (roots of the orthonormal
    /// Hermite function by bracketing and bisection; w = 1/(n ψ_{n−1}(x)²)).
    pub fn gauss_hermite(n: usize) -> Vec<(f64, f64)> {
        let hermite = |x: f64| {
            let (mut prev, mut cur) = (0.0, std::f64::consts::PI.powf(-0.25));
            for k in 0..n {
                let next = (2.0 / (k + 1) as f64).sqrt() * x * cur - (k as f64 / (k + 1) as f64).sqrt() * prev;
                prev = cur;
                cur = next;
            }
            (cur, prev)
        };
        let limit = (2.0 * n as f64 + 1.0).sqrt() + 1.0;
        let steps = 20000;
        let mut nodes = Vec::new();
        let mut x0 = -limit;
        for s in 1..=steps {
            let x1 = -limit + 2.0 * limit * s as f64 / steps as f64;
            if hermite(x0).0 * hermite(x1).0 < 0.0 {
                let (mut lo, mut hi) = (x0, x1);
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if hermite(lo).0 * hermite(mid).0 <= 0.0 {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                let x = 0.5 * (lo + hi);
                let psi = hermite(x).1;
                nodes.push((x, 1.0 / (n as f64 * psi * psi)));
            }
            x0 = x1;
        }
        assert_eq!(nodes.len(), n, "Gauss–Hermite root search");
        nodes
    }

    /// The quadrature grid for one pair of Maxwellians.
    pub struct Grid {
        d: usize,
        hermite: Vec<(f64, f64)>,
        legendre_g: Vec<(f64, f64)>,
        legendre_angle: Vec<(f64, f64)>,
        azimuths: usize,
    }

    impl Grid {
        pub fn new(d: usize) -> Self {
            Grid {
                d,
                hermite: gauss_hermite(8),
                legendre_g: gauss_legendre(48),
                legendre_angle: gauss_legendre(16),
                azimuths: 16,
            }
        }

        /// σ̂ directions of the hemisphere σ̂·ĝ > 0 for ĝ = ẑ (d = 3) or ŷ (d = 2), with
        /// weights summing to the hemisphere's measure.
        fn impact_directions(&self) -> Vec<(Vec3, f64)> {
            let mut out = Vec::new();
            if self.d == 3 {
                for &(x, w) in &self.legendre_angle {
                    let c = 0.5 * (x + 1.0);
                    let s = (1.0 - c * c).sqrt();
                    for k in 0..self.azimuths {
                        let phi = 2.0 * std::f64::consts::PI * k as f64 / self.azimuths as f64;
                        let weight = 0.5 * w * 2.0 * std::f64::consts::PI / self.azimuths as f64;
                        out.push(([s * phi.cos(), s * phi.sin(), c], weight));
                    }
                }
            } else {
                for &(x, w) in &self.legendre_angle {
                    let beta = 0.5 * std::f64::consts::PI * x;
                    out.push(([beta.sin(), beta.cos(), 0.0], 0.5 * std::f64::consts::PI * w));
                }
            }
            out
        }

        /// ∫dv1 dv2 φ_a(v1) φ_b(v2) ∫dσ̂ Θ(σ̂·g)(σ̂·g) K(v1, v2, σ̂, σ̂·g), for Maxwellians
        /// φ_a ∝ exp(−a v²/2), φ_b ∝ exp(−b v²/2) normalised to unit density. Uses
        /// v1 = G + b g/(a+b), v2 = G − a g/(a+b) (unit Jacobian) and the rotational
        /// invariance of the whole integrand to fix the direction of g.
        pub fn integrate(&self, a: f64, b: f64, kernel: impl Fn(Vec3, Vec3, Vec3, f64) -> f64) -> f64 {
            let d = self.d;
            let pi = std::f64::consts::PI;
            let norm = (a * b / (4.0 * pi * pi)).powf(d as f64 / 2.0);
            let sphere = if d == 3 { 4.0 * pi } else { 2.0 * pi };
            let c_g = a + b;
            let c_rel = a * b / (a + b);
            let scale_g = (2.0 / c_g).sqrt();
            let g_max = 10.0 / c_rel.sqrt();
            let directions = self.impact_directions();
            let centres: Vec<(Vec3, f64)> = {
                let h = &self.hermite;
                let mut out = Vec::new();
                for &(x, wx) in h {
                    for &(y, wy) in h {
                        if d == 3 {
                            for &(z, wz) in h {
                                out.push(([x * scale_g, y * scale_g, z * scale_g], wx * wy * wz * scale_g.powi(3)));
                            }
                        } else {
                            out.push(([x * scale_g, y * scale_g, 0.0], wx * wy * scale_g * scale_g));
                        }
                    }
                }
                out
            };
            let axis: Vec3 = if d == 3 { [0.0, 0.0, 1.0] } else { [0.0, 1.0, 0.0] };
            let mut total = 0.0;
            for &(x, wg) in &self.legendre_g {
                let g = 0.5 * g_max * (x + 1.0);
                let radial = 0.5 * g_max * wg * g.powi(d as i32 - 1) * (-0.5 * c_rel * g * g).exp();
                let g_vec = [axis[0] * g, axis[1] * g, axis[2] * g];
                let mut inner = 0.0;
                for &(centre, wc) in &centres {
                    let v1 = add_scaled(centre, b / (a + b), g_vec);
                    let v2 = add_scaled(centre, -a / (a + b), g_vec);
                    for &(sigma, ws) in &directions {
                        let sg = dot(sigma, g_vec);
                        inner += wc * ws * sg * kernel(v1, v2, sigma, sg);
                    }
                }
                total += radial * inner;
            }
            norm * sphere * total
        }
    }
}

use quadrature::{add_scaled, dot, Grid, Vec3};

/// The closed forms and their quadratures at one parameter point.
struct Check {
    m: Mechanics,
    chi: f64,
}

impl Check {
    fn d(&self) -> f64 {
        self.m.dim.d()
    }

    /// S0(v) = μv²/(2χ) − (d+2)/2.
    fn s0(&self, v: Vec3) -> f64 {
        self.m.mu * dot(v, v) / (2.0 * self.chi) - 0.5 * (self.d() + 2.0)
    }

    /// S(v) = v²/2 − (d+2)/2.
    fn s(&self, v: Vec3) -> f64 {
        0.5 * dot(v, v) - 0.5 * (self.d() + 2.0)
    }

    /// σ̄^{d−1} ∫∫ φ0 φ ∫ Θ (σ̂·g) K(v1, v2, v1*), v1* the impurity's post-collision velocity.
    fn tracer(&self, grid: &Grid, kernel: impl Fn(Vec3, Vec3, Vec3) -> f64) -> f64 {
        let m = &self.m;
        let kick = m.mass_fraction_gas() * (1.0 + m.alpha0);
        let value = grid.integrate(m.mu / self.chi, 1.0, |v1, v2, sigma, sg| {
            kernel(v1, v2, add_scaled(v1, -kick * sg, sigma))
        });
        value * m.cross_section_factor()
    }

    /// The same for gas–gas collisions (σ = 1, v1* = v1 − ½(1+α)(σ̂·g)σ̂).
    fn gas(&self, grid: &Grid, kernel: impl Fn(Vec3, Vec3, Vec3) -> f64) -> f64 {
        let kick = 0.5 * (1.0 + self.m.alpha);
        grid.integrate(1.0, 1.0, |v1, v2, sigma, sg| {
            kernel(v1, v2, add_scaled(v1, -kick * sg, sigma))
        })
    }

    /// (ν1…ν7, ζ0*) by quadrature, each reduced by ν = √2 and normalised as in FORMULAS.md 3.2.
    fn quadrature(&self) -> [f64; 8] {
        let grid = Grid::new(self.m.dim.get() as usize);
        let (mu, chi, d) = (self.m.mu, self.chi, self.d());
        let nu = std::f64::consts::SQRT_2;
        let n1 = d * chi;
        let n2 = d * (d + 2.0) * chi / 2.0;
        let n2_gas = d * (d + 2.0) / 2.0;
        let diff = |a: Vec3, b: Vec3| add_scaled(a, -1.0, b);
        let s0v = |v: Vec3| {
            let s = self.s0(v);
            [s * v[0], s * v[1], s * v[2]]
        };
        let sv = |v: Vec3| {
            let s = self.s(v);
            [s * v[0], s * v[1], s * v[2]]
        };
        let nu1 = -mu / (n1 * nu) * self.tracer(&grid, |v1, _, p| dot(v1, diff(p, v1)));
        let nu2 = -mu / (n1 * nu) * self.tracer(&grid, |v1, _, p| self.s0(v1) * dot(v1, diff(p, v1)));
        let nu3 = -mu / (chi * n1 * nu) * self.tracer(&grid, |v1, v2, p| self.s(v2) * dot(v2, diff(p, v1)));
        let nu4 = -mu / (n2 * nu) * self.tracer(&grid, |v1, _, p| self.s0(v1) * dot(v1, diff(s0v(p), s0v(v1))));
        let nu5 = -mu / (n2 * nu) * self.tracer(&grid, |v1, _, p| dot(v1, diff(s0v(p), s0v(v1))));
        let nu6 = -mu / (chi * n2 * nu) * self.tracer(&grid, |v1, v2, p| self.s(v2) * dot(v2, diff(s0v(p), s0v(v1))));
        // L[X] = −(J[fM, X] + J[X, fM]) acting on X = fM S V, tested with S V.
        let nu7 = -1.0 / (n2_gas * nu)
            * self.gas(&grid, |v1, v2, p| {
                (self.s(v1) * dot(v1, diff(sv(p), sv(v1)))) + self.s(v2) * dot(v2, diff(sv(p), sv(v1)))
            });
        let zeta0 = -mu / (d * chi * nu) * self.tracer(&grid, |v1, _, p| dot(p, p) - dot(v1, v1));
        [nu1, nu2, nu3, nu4, nu5, nu6, nu7, zeta0]
    }

    fn closed_form(&self) -> [f64; 8] {
        let f = CollisionFrequencies::new(&self.m, self.chi);
        [
            f.nu1,
            f.nu2,
            f.nu3,
            f.nu4,
            f.nu5,
            f.nu6,
            f.nu7,
            zeta0_star(&self.m, self.chi),
        ]
    }
}

const NAMES: [&str; 8] = ["nu1", "nu2", "nu3", "nu4", "nu5", "nu6", "nu7", "zeta0"];

fn check_point(alpha: f64, alpha0: f64, mu: f64, omega: f64, chi: f64, dim: Dim) {
    let check = Check {
        m: Mechanics::new(alpha, alpha0, mu, omega, dim).unwrap(),
        chi,
    };
    let exact = check.closed_form();
    let numeric = check.quadrature();
    for k in 0..8 {
        let scale = exact[k].abs().max(1e-3);
        let error = (numeric[k] - exact[k]).abs() / scale;
        assert!(
            error < 1e-9,
            "{} at d = {dim}, alpha = {alpha}, alpha0 = {alpha0}, mu = {mu}, omega = {omega}, chi = {chi}: \
             closed form {} vs quadrature {} (relative error {error:e})",
            NAMES[k],
            exact[k],
            numeric[k]
        );
    }
}

/// The parameter points of FORMULAS.md sec. 3.2 (plus ω ≠ 1 and α ≠ α0), for d = 2 and 3.
const POINTS: [(f64, f64, f64, f64, f64); 6] = [
    // (alpha, alpha0, mu, omega, chi)
    (0.8, 0.8, 1.0, 1.0, 1.0),
    (0.7, 0.7, 2.0, 1.0, 1.3),
    (0.3, 0.5, 0.5, 1.0, 0.8),
    (1.0, 0.95, 4.0, 1.0, 2.5),
    (0.9, 1.0, 0.25, 1.0, 0.6),
    (0.6, 0.75, 3.0, 2.0, 1.7),
];

#[test]
fn collision_frequencies_match_quadrature_in_3d() {
    for &(alpha, alpha0, mu, omega, chi) in &POINTS {
        check_point(alpha, alpha0, mu, omega, chi, Dim::Three);
    }
}

#[test]
fn collision_frequencies_match_quadrature_in_2d() {
    for &(alpha, alpha0, mu, omega, chi) in &POINTS {
        check_point(alpha, alpha0, mu, omega, chi, Dim::Two);
    }
}

#[test]
fn quadrature_rules_integrate_polynomials_exactly() {
    // ∫ x^4 e^{−x²} = 3√π/4; ∫_{−1}^{1} x^6 = 2/7.
    let gh: f64 = quadrature::gauss_hermite(8).iter().map(|&(x, w)| w * x.powi(4)).sum();
    assert!((gh - 0.75 * std::f64::consts::PI.sqrt()).abs() < 1e-14);
    let gl: f64 = quadrature::gauss_legendre(16).iter().map(|&(x, w)| w * x.powi(6)).sum();
    assert!((gl - 2.0 / 7.0).abs() < 1e-14);
}
