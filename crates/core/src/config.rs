//! The TOML input of `granseg run`, shared by the DSMC and MD engines. Unknown keys are
//! errors; every value is checked in [`crate::params`].

use serde::{Deserialize, Serialize};

/// A whole input file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// "dsmc" or "md".
    pub engine: String,
    /// 2 (disks) or 3 (spheres); default 3.
    #[serde(default = "default_dim", deserialize_with = "whole::required")]
    pub dim: u32,
    /// "I" (white noise), "II" (shear) or "none" (walls only).
    pub case: String,
    /// Seed of the random number streams, a whole number in [0, 2^64 − 1]; default 1.
    #[serde(default = "default_seed", deserialize_with = "whole::seed")]
    pub seed: u64,
    pub gas: GasConfig,
    pub impurity: ImpurityConfig,
    pub geometry: GeometryConfig,
    pub run: RunConfig,
    #[serde(default, skip_serializing_if = "is_unset")]
    pub dsmc: DsmcConfig,
    #[serde(default, skip_serializing_if = "is_unset")]
    pub md: MdConfig,
    #[serde(default, skip_serializing_if = "is_unset")]
    pub output: OutputConfig,
    /// MD only: vibrating plates instead of the thermal walls (`geometry.t_ratio` absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plates: Option<PlatesConfig>,
}

/// The two vibrating plates (`[plates.bottom]`, `[plates.top]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlatesConfig {
    pub bottom: PlateConfig,
    pub top: PlateConfig,
}

/// One plate's drive: its surface moves into the box by A(1 + sin(2πft + phase)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlateConfig {
    /// Amplitude A in mean free paths of the mean density.
    pub amplitude: f64,
    /// Frequency f in cycles per mean free time λ̄/√(8T−/(πm)).
    pub frequency: f64,
    /// Restitution e against the plate, in (0, 1]; default 1.
    pub restitution: Option<f64>,
    /// Phase at t = 0 in radians, in [0, 2π]; default 0.
    pub phase: Option<f64>,
}

/// A table none of whose keys is set (not echoed).
fn is_unset<T: Default + PartialEq>(table: &T) -> bool {
    *table == T::default()
}

fn default_dim() -> u32 {
    3
}

fn default_seed() -> u64 {
    1
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GasConfig {
    /// Gas–gas coefficient of restitution α, in (0, 1].
    pub alpha: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImpurityConfig {
    /// Impurity–gas coefficient of restitution α0, in (0, 1].
    pub alpha0: f64,
    /// Mass ratio μ = m0/m.
    pub mu: f64,
    /// Diameter ratio ω = σ0/σ.
    pub omega: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeometryConfig {
    /// Wall separation in mean free paths of the mean density.
    pub h: f64,
    /// T+/T− of the thermal walls; absent with vibrating plates (`[plates]`).
    pub t_ratio: Option<f64>,
    /// Top wall speed along x (Case II only; with `u_minus`). Default: found automatically.
    pub u_plus: Option<f64>,
    /// Bottom wall speed along x (Case II only; with `u_plus`).
    pub u_minus: Option<f64>,
    /// Gravity: the acceleration along −y (towards the bottom wall, at T−), in units of
    /// T−/(m λ) with λ the mean free path of the mean density. Default 0.
    pub gravity: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    /// Simulated gas particles per replica.
    #[serde(deserialize_with = "whole::required")]
    pub particles: u64,
    /// Collisions per gas particle before sampling starts.
    pub warmup: f64,
    /// Collisions per gas particle while sampling.
    pub sample: f64,
    /// Independent replicas (different random streams of the same seed), run in parallel and
    /// merged; default 2.
    #[serde(default, deserialize_with = "whole::optional")]
    pub replicas: Option<u32>,
    /// Sample until the blocking error of Λ is at most this (`run.sample` is then the cap).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_lambda_err: Option<f64>,
    /// Sample until the blocking error of χ is at most this (`run.sample` is then the cap).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_chi_err: Option<f64>,
    /// With a target: collisions per gas particle in each sampling block; default
    /// run.sample/100.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub block: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DsmcConfig {
    /// Simulated impurity (tracer) particles per replica; default particles/2.
    #[serde(default, deserialize_with = "whole::optional")]
    pub impurities: Option<u64>,
    /// Collision cells across the slab; default 10 per mean free path (150 for h = 15).
    #[serde(default, deserialize_with = "whole::optional")]
    pub cells: Option<u32>,
    /// Time step in units of the mean free time at the mean density and T−,
    /// λ̄/√(8T−/(πm)); default 0.05.
    pub time_step: Option<f64>,
    /// Memory of the Case I forcing's running average of the local collisional loss, in
    /// time steps; default 100.
    #[serde(default, deserialize_with = "whole::optional")]
    pub forcing_memory: Option<u32>,
}

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MdConfig {
    /// Packing fraction of the gas; default 0.0071 (VGK14 sec. IV).
    pub phi: Option<f64>,
    /// Impurities per replica; default 2% of the gas particles (at least 1).
    #[serde(default, deserialize_with = "whole::optional")]
    pub impurities: Option<u64>,
    /// Restitution of impurity–impurity collisions; default: they pass through each other.
    pub impurity_alpha: Option<f64>,
    /// TC model: a collision within this time (mean free times) of a particle's previous one
    /// is elastic; default 1e-5.
    pub tc: Option<f64>,
    /// Mean number of particles per cell; default 0.6 (`params::DEFAULT_CELL_OCCUPANCY`).
    pub cell_occupancy: Option<f64>,
    /// Case I: time between white-noise kicks, in mean free times; default 0.1.
    pub kick_interval: Option<f64>,
    /// Case I: memory of the running averages behind the noise, in kicks; default 10.
    pub forcing_memory: Option<f64>,
    /// Time between samples of the moments, in mean free times; default 0.2.
    pub sample_interval: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputConfig {
    /// Sampling bins across the slab; default 4 per mean free path (60 for h = 15).
    #[serde(default, deserialize_with = "whole::optional")]
    pub bins: Option<u32>,
    /// Bulk region: this many *local* mean free paths are excluded at each wall; default 2.
    pub bulk_exclusion: Option<f64>,
    /// Sampling blocks for the statistical errors; default 10.
    #[serde(default, deserialize_with = "whole::optional")]
    pub blocks: Option<u32>,
    /// Moments are sampled every this many time steps (fluxes through the planes and the
    /// collisional and forcing energies are counted at every step); default 4.
    #[serde(default, deserialize_with = "whole::optional")]
    pub sample_every: Option<u32>,
    /// MD only: write `snapshots.xyz` (extended XYZ, for OVITO) with a frame of replica 0 at
    /// the start of sampling and after each sampling block; default false.
    pub snapshots: Option<bool>,
}

/// Counts (particles, replicas, cells, bins, seed, ...) written as integers or as whole
/// numbers in floating-point form: `particles = 2e4` reads as 20000, as a physicist writes
/// it; `2.5e3` or `"2000"` is an error that says what is expected.
mod whole {
    use serde::de::{self, Deserializer, Visitor};
    use std::marker::PhantomData;

    /// A count of type `T`, described as `expected` in errors.
    struct Whole<T> {
        expected: &'static str,
        kind: PhantomData<T>,
    }

    /// What a count is, in errors.
    const EXPECTED: &str = "a whole number (such as 20000 or 2e4)";

    impl<T: TryFrom<u64>> Whole<T> {
        fn new(expected: &'static str) -> Self {
            Whole {
                expected,
                kind: PhantomData,
            }
        }

        fn fit<E: de::Error>(self, v: u64, shown: &dyn std::fmt::Display) -> Result<T, E> {
            T::try_from(v).map_err(|_| E::custom(format!("{shown} is too large: expected {}", self.expected)))
        }
    }

    impl<T: TryFrom<u64>> Visitor<'_> for Whole<T> {
        type Value = T;

        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str(self.expected)
        }

        fn visit_u64<E: de::Error>(self, v: u64) -> Result<T, E> {
            self.fit(v, &v)
        }

        fn visit_i64<E: de::Error>(self, v: i64) -> Result<T, E> {
            match u64::try_from(v) {
                Ok(u) => self.fit(u, &v),
                Err(_) => Err(E::invalid_value(de::Unexpected::Signed(v), &self)),
            }
        }

        fn visit_f64<E: de::Error>(self, v: f64) -> Result<T, E> {
            // Below 2^64 and whole: exactly one integer (every such f64 converts exactly).
            if (0.0..18_446_744_073_709_551_616.0).contains(&v) && v.fract() == 0.0 {
                self.fit(v as u64, &v)
            } else {
                Err(E::invalid_value(de::Unexpected::Float(v), &self))
            }
        }
    }

    pub fn required<'de, D: Deserializer<'de>, T: TryFrom<u64>>(d: D) -> Result<T, D::Error> {
        d.deserialize_any(Whole::new(EXPECTED))
    }

    /// The seed: any whole number a u64 holds.
    pub fn seed<'de, D: Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
        d.deserialize_any(Whole::new(
            "a whole number in [0, 18446744073709551615] (such as 1 or 2014)",
        ))
    }

    /// An optional count: a whole number, or null (JSON's unset, as in a summary's `input`;
    /// TOML has no null).
    struct Optional<T>(PhantomData<T>);

    impl<'de, T: TryFrom<u64>> Visitor<'de> for Optional<T> {
        type Value = Option<T>;

        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str(EXPECTED)
        }

        fn visit_none<E: de::Error>(self) -> Result<Option<T>, E> {
            Ok(None)
        }

        fn visit_unit<E: de::Error>(self) -> Result<Option<T>, E> {
            Ok(None)
        }

        fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<Option<T>, D::Error> {
            required(d).map(Some)
        }
    }

    pub fn optional<'de, D: Deserializer<'de>, T: TryFrom<u64>>(d: D) -> Result<Option<T>, D::Error> {
        d.deserialize_option(Optional(PhantomData))
    }
}

/// A TOML input that could not be read, with its position and the text of that line (empty
/// for an error of the whole input, such as a missing table, whose position says nothing).
#[derive(Debug, Clone, PartialEq)]
pub struct SyntaxError {
    pub line: usize,
    pub column: usize,
    pub text: String,
    pub message: String,
}

impl std::fmt::Display for SyntaxError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.text.is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(
                f,
                "line {}, column {} (`{}`): {}",
                self.line, self.column, self.text, self.message
            )
        }
    }
}

/// `text` cut to about `most` characters (whole characters, "…" where it was cut), so that an
/// error echoing a value stays one readable line.
pub fn clip(text: &str, most: usize) -> String {
    match text.char_indices().nth(most) {
        Some((end, _)) => format!("{}…", &text[..end]),
        None => text.to_string(),
    }
}

/// The most characters of a value or line an error echoes.
pub const ECHO: usize = 80;

impl SyntaxError {
    /// The error of reading `text` as TOML, at its line and column.
    pub fn of(text: &str, e: &toml::de::Error) -> Self {
        let span = e.span().unwrap_or(0..text.len());
        let before = &text[..span.start.min(text.len())];
        let line = before.matches('\n').count() + 1;
        let column = before.len() - before.rfind('\n').map_or(0, |p| p + 1) + 1;
        let message = e.message().replace('\n', " ").trim().to_string();
        // A field missing at the top level is reported at the start of the input.
        let whole = span.start == 0 && (span.end >= text.trim_end().len() || message.starts_with("missing field"));
        SyntaxError {
            line,
            column,
            text: if whole {
                String::new()
            } else {
                clip(text.lines().nth(line - 1).unwrap_or("").trim(), ECHO)
            },
            // The message quotes the value it could not take: a long one is cut too.
            message: clip(&message, 3 * ECHO),
        }
    }
}

impl Config {
    /// Parse a TOML text; the error is one line with its position.
    pub fn from_toml(text: &str) -> Result<Self, SyntaxError> {
        toml::from_str(text).map_err(|e| SyntaxError::of(text, &e))
    }

    /// The input as TOML, for the headers of output files.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a Config always serialises")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    pub const MINIMAL: &str = r#"
engine = "dsmc"
case = "I"
[gas]
alpha = 0.9
[impurity]
alpha0 = 0.9
mu = 2.0
omega = 1.0
[geometry]
h = 15.0
t_ratio = 5.0
[run]
particles = 20000
warmup = 200
sample = 1000
"#;

    #[test]
    fn minimal_input_parses_with_defaults() {
        let c = Config::from_toml(MINIMAL).unwrap();
        assert_eq!(c.dim, 3);
        assert_eq!(c.seed, 1);
        assert_eq!(c.dsmc, DsmcConfig::default());
        assert_eq!(c.md, MdConfig::default());
        let again = Config::from_toml(&c.to_toml()).unwrap();
        assert_eq!(again, c);
    }

    #[test]
    fn counts_may_be_written_as_whole_floats() {
        let text = MINIMAL.replace("particles = 20000", "particles = 2e4\nreplicas = 4.0") + "[output]\nbins = 6e1\n";
        let c = Config::from_toml(&text).unwrap();
        assert_eq!(
            (c.run.particles, c.run.replicas, c.output.bins),
            (20000, Some(4), Some(60))
        );
        assert!(
            c.to_toml().contains("particles = 20000\n"),
            "written back as an integer"
        );
        for (value, what) in [
            ("2000.5", "invalid value: floating point `2000.5`"),
            ("\"2000\"", "invalid type: string \"2000\""),
            ("-5", "invalid value: integer `-5`"),
        ] {
            let e =
                Config::from_toml(&MINIMAL.replace("particles = 20000", &format!("particles = {value}"))).unwrap_err();
            assert_eq!(
                e.message,
                format!("{what}, expected a whole number (such as 20000 or 2e4)")
            );
        }
        let e = Config::from_toml(&(MINIMAL.to_string() + "[output]\nbins = 5e9\n")).unwrap_err();
        assert!(e.message.starts_with("5000000000 is too large"), "{e}");
    }

    #[test]
    fn errors_quote_their_line_or_name_the_missing_table() {
        let e = Config::from_toml(&MINIMAL.replace("alpha = 0.9", "alpha = \"0.9\"")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "line 5, column 9 (`alpha = \"0.9\"`): invalid type: string \"0.9\", expected f64"
        );
        let e = Config::from_toml(&MINIMAL.replace("[gas]\nalpha = 0.9\n", "")).unwrap_err();
        assert_eq!(e.to_string(), "missing field `gas`");
    }

    #[test]
    fn unknown_key_is_reported_with_position() {
        let text = MINIMAL.replace("h = 15.0", "hh = 15.0");
        let e = Config::from_toml(&text).unwrap_err();
        assert!(e.message.contains("unknown field `hh`"), "{e}");
        assert_eq!(e.line, 11);
    }

    #[test]
    fn missing_key_is_reported() {
        let text = MINIMAL.replace("alpha = 0.9\n", "");
        let e = Config::from_toml(&text).unwrap_err();
        assert!(e.message.contains("missing field `alpha`"), "{e}");
    }
}
