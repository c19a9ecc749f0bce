//! Tracer diffusion coefficients of the impurity, first and second Sonine approximations
//! (VGK14 eq. 3.2 and appendix A1–A14, the dilute limit of Garzó & Vega Reyes 2012).
//!
//! Two corrections to the printed appendix, both from FORMULAS.md:
//! - T1: "α12" in the Q factor of B (A12) and D (A14) is α0 (checked by quadrature).
//! - T2: the thermostat term in the determinant Δ = ν1ν4 − ν2(ν5 − s) is, by the
//!   Chapman–Enskog derivation with equal ξ², s = μζ*/χ; the appendix prints s = ζ*.
//!   [`Thermostat`] selects it. Λ does not depend on s.

use crate::cooling::zeta_star;
use crate::Mechanics;
use std::fmt;
use std::str::FromStr;

/// The white-noise term s in the (2,1) element of the second-Sonine system.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Thermostat {
    /// s = m0ξ²/(T0ν) = μζ*/χ, as derived for equal ξ² (FORMULAS.md T2). Default.
    #[default]
    Derived,
    /// s = ζ*, as printed in VGK14 (A1)–(A3).
    Printed,
    /// s = 0: no forcing term.
    None,
}

impl Thermostat {
    /// Every variant, in order.
    pub const ALL: [Thermostat; 3] = [Thermostat::Derived, Thermostat::Printed, Thermostat::None];

    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Thermostat::Derived => "derived",
            Thermostat::Printed => "printed",
            Thermostat::None => "none",
        }
    }

    /// The value of s for these parameters and χ.
    pub fn term(self, m: &Mechanics, chi: f64) -> f64 {
        match self {
            Thermostat::Derived => m.mu * zeta_star(m) / chi,
            Thermostat::Printed => zeta_star(m),
            Thermostat::None => 0.0,
        }
    }
}

impl fmt::Display for Thermostat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Thermostat {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Thermostat::ALL
            .into_iter()
            .find(|t| t.name() == s)
            .ok_or_else(|| format!("thermostat = '{s}' is not one of derived, printed, none"))
    }
}

/// The reduced collision frequencies ν1*…ν7* of VGK14 (A4)–(A10), and the auxiliary
/// A, B, C, D of (A11)–(A14), at one χ. FORMULAS.md sec. 3.2 defines each one as a
/// collision integral; the closed forms are checked against quadrature in the tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CollisionFrequencies {
    pub nu1: f64,
    pub nu2: f64,
    pub nu3: f64,
    pub nu4: f64,
    pub nu5: f64,
    pub nu6: f64,
    pub nu7: f64,
    pub a: f64,
    pub b: f64,
    pub c: f64,
    pub d: f64,
}

/// The quantities that every frequency shares: θ = μ/χ, M, M0, λ = M0(1 − 1/χ) and the
/// α0 polynomials Q, E, H of (A11)–(A14) (with α12 → α0).
struct Shared {
    d: f64,
    theta: f64,
    big_m: f64,
    big_m0: f64,
    lambda: f64,
    q: f64,
    e: f64,
    h: f64,
}

impl Shared {
    fn new(m: &Mechanics, chi: f64) -> Self {
        let d = m.dim.d();
        let a0 = m.alpha0;
        let big_m0 = m.mass_fraction_impurity();
        Shared {
            d,
            theta: m.mu / chi,
            big_m: m.mass_fraction_gas(),
            big_m0,
            lambda: big_m0 * (1.0 - 1.0 / chi),
            q: 2.0 * a0 * a0 - 0.5 * (d + 3.0) * a0 + d + 1.0,
            e: (11.0 + d) * a0 - 5.0 * d - 7.0,
            h: 20.0 + d * (15.0 - 7.0 * a0) + d * d * (1.0 - a0) - 28.0 * a0,
        }
    }

    /// A of (A11).
    fn a(&self, a0: f64) -> f64 {
        let Shared {
            d,
            theta: t,
            big_m: mm,
            lambda: l,
            q,
            e,
            h,
            ..
        } = *self;
        let r = (1.0 + t) / t;
        let w = d + 5.0 + (d + 2.0) * t;
        2.0 * mm * mm * r * r * q * w
            - mm * (1.0 + t) * (l / (t * t) * w * e - h / t - (d + 2.0) * (d + 2.0) * (1.0 - a0))
            + 3.0 * (d + 3.0) * l * l / (t * t) * w
            + 2.0 * l / t * (24.0 + 11.0 * d + d * d + (d + 2.0) * (d + 2.0) * t)
            + (d + 2.0) / t * (d + 3.0 + (d + 8.0) * t)
            - (d + 2.0) * (1.0 + t) / (t * t) * (d + 3.0 + (d + 2.0) * t)
    }

    /// B of (A12).
    fn b(&self, a0: f64) -> f64 {
        let Shared {
            d,
            theta: t,
            big_m: mm,
            lambda: l,
            q,
            e,
            ..
        } = *self;
        (d + 2.0) * (1.0 + 2.0 * l)
            + mm * (1.0 + t) * ((d + 2.0) * (1.0 - a0) - e * l / t)
            + 3.0 * (d + 3.0) * l * l / t
            + 2.0 * mm * mm * q / t * (1.0 + t) * (1.0 + t)
            - (d + 2.0) / t * (1.0 + t)
    }

    /// C of (A13).
    fn c(&self, a0: f64) -> f64 {
        let Shared {
            d,
            theta: t,
            big_m: mm,
            lambda: l,
            q,
            e,
            h,
            ..
        } = *self;
        let w = d + 2.0 + (d + 5.0) * t;
        2.0 * mm * mm * (1.0 + t) * (1.0 + t) * q * w
            - mm * (1.0 + t) * (l * w * e + t * h + (d + 2.0) * (d + 2.0) * (1.0 - a0))
            + 3.0 * (d + 3.0) * l * l * w
            - 2.0 * l * ((d + 2.0) * (d + 2.0) + (24.0 + 11.0 * d + d * d) * t)
            + (d + 2.0) * t * (d + 8.0 + (d + 3.0) * t)
            - (d + 2.0) * (1.0 + t) * (d + 2.0 + (d + 3.0) * t)
    }

    /// D of (A14).
    fn d(&self, a0: f64) -> f64 {
        let Shared {
            d,
            theta: t,
            big_m: mm,
            lambda: l,
            q,
            e,
            ..
        } = *self;
        (d + 2.0) * (2.0 * l - t) + mm * (1.0 + t) * ((d + 2.0) * (1.0 - a0) + e * l)
            - 3.0 * (d + 3.0) * l * l
            - 2.0 * mm * mm * q * (1.0 + t) * (1.0 + t)
            + (d + 2.0) * (1.0 + t)
    }
}

/// ν7* = ν_κ* = (8/(d(d+2))) (Γ_d/√2) (1+α) [(d−1)/2 + (3/16)(d+8)(1−α)], the
/// thermal-conductivity collision frequency of the gas (VGK14 A10). Depends on α only.
pub fn nu7(m: &Mechanics) -> f64 {
    let d = m.dim.d();
    8.0 / (d * (d + 2.0)) * m.dim.gamma_d() / std::f64::consts::SQRT_2
        * (1.0 + m.alpha)
        * (0.5 * (d - 1.0) + 3.0 / 16.0 * (d + 8.0) * (1.0 - m.alpha))
}

impl CollisionFrequencies {
    /// Every frequency at temperature ratio χ (VGK14 A4–A14, with α12 → α0).
    pub fn new(m: &Mechanics, chi: f64) -> Self {
        let s = Shared::new(m, chi);
        let (d, t, a0) = (s.d, s.theta, m.alpha0);
        let base = m.dim.gamma_d() / d * m.cross_section_factor() * (1.0 + a0);
        let gas_term = base * s.big_m;
        let cross_term = base * s.big_m * s.big_m / s.big_m0;
        let r = t / (1.0 + t);
        let (a, b, c, dd) = (s.a(a0), s.b(a0), s.c(a0), s.d(a0));
        CollisionFrequencies {
            nu1: 2.0 * gas_term * ((1.0 + t) / t).sqrt(),
            nu2: gas_term / (t * (1.0 + t)).sqrt(),
            nu3: -cross_term * t.powf(2.5) / (1.0 + t).sqrt(),
            nu4: gas_term / (d + 2.0) * r.powf(1.5) * (a - (d + 2.0) * b / r),
            nu5: 2.0 * gas_term / (d + 2.0) * r.sqrt() * b,
            nu6: -cross_term / (d + 2.0) * r.powf(1.5) * (c + (d + 2.0) * (1.0 + t) * dd),
            nu7: nu7(m),
            a,
            b,
            c,
            d: dd,
        }
    }

    /// Λ(Ξ, χ) in closed form, −χν3/ν7 − (ν2/ν4)(1 − χν6/ν7): what (Lrel) gives with the
    /// second-Sonine coefficients (A1)–(A3), in which the determinant cancels.
    pub fn lambda(&self, chi: f64) -> f64 {
        -chi * self.nu3 / self.nu7 - self.nu2 / self.nu4 * (1.0 - chi * self.nu6 / self.nu7)
    }
}

/// The reduced diffusion coefficients D0* = m0²νD0/(ρT), DT* = ρνD^T/(n0T) and
/// D* = m0νD/(n0T) (VGK14 below eq. Lrel).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiffusionCoefficients {
    pub d0: f64,
    pub dt: f64,
    pub d: f64,
}

impl DiffusionCoefficients {
    /// First Sonine approximation (VGK14 eq. 3.2), ν_D* = ν1*:
    /// D0*[1] = χ/ν1, DT*[1] = (χ − μ)/ν1, D*[1] = −μ/ν1. Gives Λ = 0 identically.
    pub fn first_sonine(m: &Mechanics, chi: f64, f: &CollisionFrequencies) -> Self {
        DiffusionCoefficients {
            d0: chi / f.nu1,
            dt: (chi - m.mu) / f.nu1,
            d: -m.mu / f.nu1,
        }
    }

    /// Second Sonine approximation (VGK14 A1–A3) with Δ = ν1ν4 − ν2(ν5 − s):
    /// D0*[2] = ν4χ/Δ, DT*[2] = [ν4(χ − μ − χ²ν3/ν7) − ν2χ(1 − χν6/ν7)]/Δ, D*[2] = −μν4/Δ.
    pub fn second_sonine(m: &Mechanics, chi: f64, f: &CollisionFrequencies, thermostat: Thermostat) -> Self {
        let s = thermostat.term(m, chi);
        let delta = f.nu1 * f.nu4 - f.nu2 * (f.nu5 - s);
        DiffusionCoefficients {
            d0: f.nu4 * chi / delta,
            dt: (f.nu4 * (chi - m.mu - chi * chi * f.nu3 / f.nu7) - f.nu2 * chi * (1.0 - chi * f.nu6 / f.nu7)) / delta,
            d: -m.mu * f.nu4 / delta,
        }
    }

    /// The thermal diffusion factor Λ = (DT* − D0* − D*)/D0* (VGK14 eq. Lrel).
    pub fn lambda(&self) -> f64 {
        (self.dt - self.d0 - self.d) / self.d0
    }
}

/// The names of the values of [`coefficient_row`], in order (the columns of `granseg theory
/// coefficients` and the keys of Python's `diffusion_coefficients`).
pub const COEFFICIENT_NAMES: [&str; 21] = [
    "chi", "zeta", "zeta0", "nu1", "nu2", "nu3", "nu4", "nu5", "nu6", "nu7", "A", "B", "C", "D", "d0_first",
    "dt_first", "d_first", "d0", "dt", "d", "lambda",
];

/// Everything of the tracer's diffusion problem at temperature ratio χ: χ, the cooling rates
/// ζ* (3.5) and ζ0* (3.6), ν1*…ν7* (A4–A10), A, B, C, D (A11–A14), D0*, DT*, D* in the first
/// (3.2) and second (A1–A3) Sonine approximations, and Λ (second Sonine), in the order of
/// [`COEFFICIENT_NAMES`].
pub fn coefficient_row(m: &Mechanics, chi: f64, thermostat: Thermostat) -> [f64; 21] {
    let f = CollisionFrequencies::new(m, chi);
    let first = DiffusionCoefficients::first_sonine(m, chi, &f);
    let second = DiffusionCoefficients::second_sonine(m, chi, &f, thermostat);
    [
        chi,
        zeta_star(m),
        crate::cooling::zeta0_star(m, chi),
        f.nu1,
        f.nu2,
        f.nu3,
        f.nu4,
        f.nu5,
        f.nu6,
        f.nu7,
        f.a,
        f.b,
        f.c,
        f.d,
        first.d0,
        first.dt,
        first.d,
        second.d0,
        second.dt,
        second.d,
        second.lambda(),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Dim;

    #[test]
    fn thermostat_names_round_trip() {
        for t in Thermostat::ALL {
            assert_eq!(t.name().parse::<Thermostat>().unwrap(), t);
        }
        assert!("bogus".parse::<Thermostat>().is_err());
    }

    #[test]
    fn closed_form_lambda_equals_coefficient_lambda() {
        let m = Mechanics::new(0.6, 0.8, 2.5, 1.3, Dim::Three).unwrap();
        let chi = 1.7;
        let f = CollisionFrequencies::new(&m, chi);
        let coeffs = DiffusionCoefficients::second_sonine(&m, chi, &f, Thermostat::Derived);
        assert!((coeffs.lambda() - f.lambda(chi)).abs() < 1e-13);
    }

    #[test]
    fn first_sonine_gives_no_segregation() {
        let m = Mechanics::new(0.6, 0.8, 2.5, 1.3, Dim::Two).unwrap();
        let f = CollisionFrequencies::new(&m, 1.4);
        let c = DiffusionCoefficients::first_sonine(&m, 1.4, &f);
        assert!(c.lambda().abs() < 1e-15);
    }
}
