//! Validated run parameters: every value of a [`Config`] checked against its allowed range,
//! defaults filled in, derived quantities computed. An engine never sees an invalid value.

mod dsmc;
mod engine;
mod md;
mod plates;
mod target;

pub use dsmc::DsmcSettings;
pub use engine::Engine;
pub use md::{MdSettings, DEFAULT_CELL_OCCUPANCY};
pub use plates::{PlateDrive, Plates};
pub use target::{Target, MIN_TARGET_BLOCKS};

use crate::analysis::MIN_BULK_BINS;
use crate::config::{Config, GasConfig, GeometryConfig, ImpurityConfig, OutputConfig, RunConfig};
use granseg_theory::{Case, Dim, Mechanics};
use std::fmt;

/// A value outside its allowed range: the key (as in the TOML file), the value and the range.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterError {
    pub key: String,
    pub value: String,
    pub allowed: String,
}

/// The value of a [`ParameterError`] for a key that is not given.
const MISSING: &str = "(missing)";

impl fmt::Display for ParameterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.value == MISSING {
            return write!(f, "{} is missing: {}", self.key, self.allowed);
        }
        write!(
            f,
            "{} = {} is outside the allowed range: {}",
            self.key, self.value, self.allowed
        )
    }
}

/// A key that must be given and is not; `why` says what it is and when it is needed.
fn missing(key: &str, why: &str) -> ParameterError {
    bad(key, MISSING, why)
}

/// A bound of an allowed range as read: the shortest form that gives the number back if it
/// is short, else six significant digits (20/h = 1.33333, not 1.3333333333333333).
fn bound(x: f64) -> String {
    let exact = x.to_string();
    if exact.len() <= 10 {
        return exact;
    }
    let digits = (5 - x.abs().log10().floor() as i32).max(0) as usize;
    let short = format!("{x:.digits$}");
    if short.contains('.') {
        short.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        short
    }
}

impl std::error::Error for ParameterError {}

fn bad(key: &str, value: impl fmt::Display, allowed: &str) -> ParameterError {
    ParameterError {
        key: key.to_string(),
        value: crate::config::clip(&value.to_string(), crate::config::ECHO),
        allowed: allowed.to_string(),
    }
}

/// Which steady state is driven (written "I", "II" or "none").
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum FlowCase {
    /// Case I: white-noise forcing keeps the heat flux uniform.
    I,
    /// Case II: the walls shear the gas.
    II,
    /// Walls only (elastic Fourier flow when α = 1).
    #[serde(rename = "none")]
    None,
}

impl FlowCase {
    /// "I", "II" or "none".
    pub fn name(self) -> &'static str {
        match self {
            FlowCase::I => "I",
            FlowCase::II => "II",
            FlowCase::None => "none",
        }
    }

    /// The theory case whose χ and Λ a run is compared with: Case I and II as they are; walls
    /// only with an elastic gas is Case I without forcing (ζ* = 0); otherwise none.
    pub fn theory_case(self, alpha: f64) -> Option<Case> {
        match self {
            FlowCase::I => Some(Case::I),
            FlowCase::II => Some(Case::II),
            FlowCase::None if alpha == 1.0 => Some(Case::I),
            FlowCase::None => None,
        }
    }
}

/// Wall speeds along x.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WallSpeeds {
    /// U+ = U− = 0 (Cases I and none).
    AtRest,
    /// Given by the user (Case II).
    Fixed { u_plus: f64, u_minus: f64 },
    /// Case II: U± = ±ΔU/2 with ΔU found by the energy balance, starting from the theory's
    /// bulk estimate.
    Calibrated { initial_difference: f64 },
}

impl WallSpeeds {
    /// (U+, U−) of walls whose speeds differ by `difference`, symmetric about 0: ±ΔU/2.
    pub fn split(difference: f64) -> (f64, f64) {
        (0.5 * difference, -0.5 * difference)
    }

    /// (U+, U−) at the start of a run.
    pub fn initial(self) -> (f64, f64) {
        match self {
            WallSpeeds::AtRest => (0.0, 0.0),
            WallSpeeds::Fixed { u_plus, u_minus } => (u_plus, u_minus),
            WallSpeeds::Calibrated { initial_difference } => Self::split(initial_difference),
        }
    }
}

/// Sampling and analysis settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutputSettings {
    pub bins: usize,
    pub bulk_exclusion: f64,
    pub blocks: usize,
    pub sample_every: usize,
    /// Write `snapshots.xyz` (MD only).
    pub snapshots: bool,
}

/// Everything a run needs, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameters {
    pub engine: Engine,
    pub case: FlowCase,
    pub seed: u64,
    pub mechanics: Mechanics,
    /// Wall separation in mean free paths.
    pub h: f64,
    /// T+/T− of the thermal walls (T− = 1); 1 with plates, which set no temperature.
    pub t_ratio: f64,
    /// Vibrating plates instead of the thermal walls (MD), if the input has them.
    pub plates: Option<Plates>,
    /// Acceleration along −y in units of T−/(m λ) (`geometry.gravity`; 0 without gravity).
    pub gravity: f64,
    pub walls: WallSpeeds,
    pub particles: usize,
    pub warmup: f64,
    /// Collisions per gas particle sampled (with a target: at most).
    pub sample: f64,
    pub replicas: usize,
    /// Sampling to a target error, if asked for.
    pub target: Option<Target>,
    pub dsmc: DsmcSettings,
    pub md: MdSettings,
    pub output: OutputSettings,
    /// The input as given, echoed in output headers.
    pub config: Config,
}

/// Mean speed √(8T/(πm)) at T = T− = 1.
pub fn mean_speed_cold() -> f64 {
    (8.0 / std::f64::consts::PI).sqrt()
}

/// A coefficient of restitution, in (0, 1] (the theory's check, with the input's key).
fn restitution(key: &str, v: f64) -> Result<f64, ParameterError> {
    granseg_theory::mechanics_check::check_restitution("alpha", v).map_err(|e| bad(key, v, e.allowed()))
}

/// A value in (0, `most`].
fn above_zero(key: &str, v: f64, most: f64) -> Result<f64, ParameterError> {
    if v > 0.0 && v <= most {
        Ok(v)
    } else {
        Err(bad(key, v, &format!("(0, {most:e}]")))
    }
}

fn within(key: &str, v: f64, lo: f64, hi: f64) -> Result<f64, ParameterError> {
    if v >= lo && v <= hi {
        Ok(v)
    } else {
        Err(bad(key, v, &format!("[{}, {}]", bound(lo), bound(hi))))
    }
}

/// `geometry.gravity`: at most 20/h in magnitude (an isothermal gas at T− then thins by e^−20
/// from wall to wall).
fn gravity(g: Option<f64>, h: f64) -> Result<f64, ParameterError> {
    let Some(g) = g else { return Ok(0.0) };
    let most = 20.0 / h;
    if g.is_nan() || g.abs() > most {
        return Err(bad(
            "geometry.gravity",
            g,
            &format!(
                "[-{0}, {0}] (20/h: an isothermal gas at T- thins by at most e^-20 from wall to wall)",
                bound(most)
            ),
        ));
    }
    Ok(g)
}

fn count(key: &str, v: u64, lo: u64, hi: u64) -> Result<usize, ParameterError> {
    if (lo..=hi).contains(&v) {
        Ok(v as usize)
    } else {
        Err(bad(key, v, &format!("[{lo}, {hi}] (a whole number)")))
    }
}

impl Parameters {
    /// The units statement of this run's outputs: T− is the bottom wall's temperature between
    /// thermal walls, and only the unit of the plates' frequencies between vibrating plates.
    pub fn units(&self) -> &'static str {
        match self.plates {
            Some(_) => crate::PLATE_UNITS,
            None => crate::UNITS,
        }
    }

    /// Check every value of `config`, fill in the defaults, and derive the rest.
    pub fn new(config: &Config) -> Result<Self, ParameterError> {
        let engine = Engine::parse(&config.engine)?;
        let dim = match config.dim {
            2 => Dim::Two,
            3 => Dim::Three,
            d => return Err(bad("dim", d, "2 or 3")),
        };
        let case = match config.case.as_str() {
            "I" => FlowCase::I,
            "II" => FlowCase::II,
            "none" => FlowCase::None,
            other => return Err(bad("case", format!("\"{other}\""), "\"I\", \"II\" or \"none\"")),
        };
        let mechanics = Mechanics {
            alpha: restitution("gas.alpha", config.gas.alpha)?,
            alpha0: restitution("impurity.alpha0", config.impurity.alpha0)?,
            mu: within("impurity.mu", config.impurity.mu, 1e-3, 1e3)?,
            omega: within("impurity.omega", config.impurity.omega, 1e-2, 1e2)?,
            dim,
        };
        let g = &config.geometry;
        let h = within("geometry.h", g.h, 1.0, 1e4)?;
        let plates = config
            .plates
            .as_ref()
            .map(|p| Plates::new(p, h, engine, case))
            .transpose()?;
        let t_ratio = match (g.t_ratio, plates) {
            (Some(t), None) => within("geometry.t_ratio", t, 1e-2, 1e2)?,
            (None, None) => {
                return Err(missing(
                    "geometry.t_ratio",
                    "T+/T- of the thermal walls, [1e-2, 1e2] (required unless [plates] replaces the walls)",
                ))
            }
            (Some(t), Some(_)) => {
                return Err(bad(
                    "geometry.t_ratio",
                    t,
                    "absent with [plates] (the plates' drive sets the temperatures, which the run measures)",
                ))
            }
            (None, Some(_)) => 1.0,
        };
        let gravity = gravity(g.gravity, h)?;
        let walls = wall_speeds(config, case, &mechanics, h, t_ratio)?;
        let particles = count("run.particles", config.run.particles, 100, 100_000_000)?;
        let warmup = within("run.warmup", config.run.warmup, 0.0, 1e7)?;
        let sample = above_zero("run.sample", config.run.sample, 1e7)?;
        let replicas = count("run.replicas", u64::from(config.run.replicas.unwrap_or(2)), 1, 1024)?;
        let dsmc = DsmcSettings::new(&config.dsmc, h, particles)?;
        let md = MdSettings::new(&config.md, dim, particles)?;
        if plates.is_some() && md.tc == 0.0 {
            return Err(bad(
                "md.tc",
                md.tc,
                "above 0 with [plates] (the TC model keeps a particle at rest on a plate from an endless run of \
                 ever smaller bounces)",
            ));
        }
        let output = output_settings(config, h, t_ratio)?;
        let target = target::target(&config.run, sample, output.blocks)?;
        if output.snapshots && !engine.has_snapshots() {
            return Err(bad(
                "output.snapshots",
                true,
                "false with engine = \"dsmc\" (snapshots are of MD runs)",
            ));
        }
        Ok(Parameters {
            engine,
            case,
            seed: config.seed,
            mechanics,
            h,
            t_ratio,
            plates,
            gravity,
            walls,
            particles,
            warmup,
            sample,
            replicas,
            target,
            dsmc,
            md,
            output,
            config: config.clone(),
        })
    }

    /// Collisions per gas particle in each sampling block.
    pub fn block_length(&self) -> f64 {
        self.target.map_or(self.sample / self.output.blocks as f64, |t| t.block)
    }

    /// The sampling blocks per replica at most (without a target: exactly).
    pub fn max_blocks(&self) -> usize {
        self.target.map_or(self.output.blocks, |t| t.max_blocks)
    }

    pub fn dim(&self) -> Dim {
        self.mechanics.dim
    }

    /// Whether the slab has a temperature gradient to drive segregation: thermal walls at
    /// different temperatures, or plates (whose temperatures are measured).
    pub fn has_gradient(&self) -> bool {
        self.plates.is_some() || self.t_ratio != 1.0
    }

    /// What the input gives that this run ignores (its values were checked): the table of the
    /// engine it does not use (`[md]` with engine = "dsmc", `[dsmc]` with engine = "md"), and
    /// the Case I forcing's keys in another case. One line each, to show also with --quiet.
    pub fn warnings(&self) -> Vec<String> {
        let c = &self.config;
        let mut out: Vec<String> = self
            .engine
            .unused_table(c)
            .map(|table| {
                format!(
                    "warning: [{table}] is not used by engine = \"{}\" (its values were checked, and are ignored)",
                    self.engine.name()
                )
            })
            .into_iter()
            .collect();
        let ignored = if self.case == FlowCase::I {
            Vec::new()
        } else {
            self.engine.forcing_keys(c)
        };
        out.extend(ignored.iter().map(|key| {
            format!(
                "warning: {key} is the Case I white-noise forcing's, not used with case = \"{}\" (checked, and ignored)",
                self.case.name()
            )
        }));
        out
    }

    /// The input with every default filled in: a complete, valid input that runs the same
    /// simulation to the last bit (echoed in the outputs beside the input as given). Only the
    /// engine's own table is kept; Case II wall speeds left to the calibration stay unset (the
    /// calibration finds them again the same way).
    pub fn resolved(&self) -> Config {
        let m = &self.mechanics;
        let (u_plus, u_minus) = match self.walls {
            WallSpeeds::Fixed { u_plus, u_minus } => (Some(u_plus), Some(u_minus)),
            WallSpeeds::AtRest | WallSpeeds::Calibrated { .. } => (None, None),
        };
        let whole = |x: usize| u32::try_from(x).expect("validated counts fit in u32");
        let (dsmc, md) = self.engine.resolved_tables(&self.dsmc, &self.md);
        let o = &self.output;
        Config {
            engine: self.engine.name().to_string(),
            dim: m.dim.get(),
            case: self.case.name().to_string(),
            seed: self.seed,
            gas: GasConfig { alpha: m.alpha },
            impurity: ImpurityConfig {
                alpha0: m.alpha0,
                mu: m.mu,
                omega: m.omega,
            },
            geometry: GeometryConfig {
                h: self.h,
                t_ratio: self.plates.is_none().then_some(self.t_ratio),
                u_plus,
                u_minus,
                gravity: (self.gravity != 0.0).then_some(self.gravity),
            },
            run: RunConfig {
                particles: self.particles as u64,
                warmup: self.warmup,
                sample: self.sample,
                replicas: Some(whole(self.replicas)),
                target_lambda_err: self.target.and_then(|t| t.lambda_err),
                target_chi_err: self.target.and_then(|t| t.chi_err),
                block: self.target.map(|t| t.block),
            },
            dsmc,
            md,
            output: OutputConfig {
                bins: Some(whole(o.bins)),
                bulk_exclusion: Some(o.bulk_exclusion),
                blocks: Some(whole(o.blocks)),
                sample_every: Some(whole(o.sample_every)),
                snapshots: Some(o.snapshots),
            },
            plates: self.plates.map(|p| p.resolved()),
        }
    }
}

fn wall_speeds(
    config: &Config,
    case: FlowCase,
    mechanics: &Mechanics,
    h: f64,
    t_ratio: f64,
) -> Result<WallSpeeds, ParameterError> {
    let g = &config.geometry;
    match (case, g.u_plus, g.u_minus) {
        (FlowCase::II, None, None) => {
            let profile = granseg_theory::LtuProfile::new(t_ratio, h).map_err(|_| {
                bad(
                    "geometry.t_ratio",
                    t_ratio,
                    "a value other than 1 in Case II (the wall-speed estimate needs a gradient)",
                )
            })?;
            Ok(WallSpeeds::Calibrated {
                initial_difference: profile.wall_speed_difference(mechanics),
            })
        }
        (FlowCase::II, Some(up), Some(um)) => {
            let up = within("geometry.u_plus", up, -1e3, 1e3)?;
            let um = within("geometry.u_minus", um, -1e3, 1e3)?;
            Ok(WallSpeeds::Fixed {
                u_plus: up,
                u_minus: um,
            })
        }
        (FlowCase::II, Some(_), None) => Err(missing(
            "geometry.u_minus",
            "geometry.u_plus is given, and Case II's wall speeds are given both or neither (neither: \
             found by the bulk energy balance)",
        )),
        (FlowCase::II, None, Some(_)) => Err(missing(
            "geometry.u_plus",
            "geometry.u_minus is given, and Case II's wall speeds are given both or neither (neither: \
             found by the bulk energy balance)",
        )),
        (_, Some(u), _) => Err(bad(
            "geometry.u_plus",
            u,
            "only in case = \"II\" (the walls are at rest otherwise)",
        )),
        (_, _, Some(u)) => Err(bad(
            "geometry.u_minus",
            u,
            "only in case = \"II\" (the walls are at rest otherwise)",
        )),
        _ => Ok(WallSpeeds::AtRest),
    }
}

/// The bins of the bulk region (more than `exclusion` local mean free paths from each wall,
/// measured at the outermost bins, as `analysis::bulk` does) for the density of the
/// uniform-heat-flux profile. The analysis finds the bulk from the measured density, which
/// the temperature jumps at the walls make differ a little.
/// Also the width of the bulk (negative if the two exclusions overlap).
fn predicted_bulk(h: f64, t_ratio: f64, bins: usize, exclusion: f64) -> (usize, f64) {
    let geometry = crate::Geometry { h, bins };
    let density = |y: f64| granseg_theory::LtuProfile::new(t_ratio, h).map_or(1.0, |p| p.density(y));
    let y_min = -0.5 * h + exclusion / density(geometry.centre(0));
    let y_max = 0.5 * h - exclusion / density(geometry.centre(bins - 1));
    let inside = (0..bins)
        .filter(|&b| (y_min..=y_max).contains(&geometry.centre(b)))
        .count();
    (inside, y_max - y_min)
}

fn output_settings(config: &Config, h: f64, t_ratio: f64) -> Result<OutputSettings, ParameterError> {
    let o = &config.output;
    let bins = count(
        "output.bins",
        u64::from(o.bins.unwrap_or((4.0 * h).round().max(8.0) as u32)),
        8,
        100_000,
    )?;
    let bulk_exclusion = within("output.bulk_exclusion", o.bulk_exclusion.unwrap_or(2.0), 0.0, 1e3)?;
    let (bulk_bins, bulk_width) = predicted_bulk(h, t_ratio, bins, bulk_exclusion);
    if bulk_bins < MIN_BULK_BINS {
        let remedy = if bulk_width > 0.0 {
            "lower output.bulk_exclusion, or raise geometry.h or output.bins"
        } else {
            "lower output.bulk_exclusion or raise geometry.h"
        };
        return Err(bad(
            "output.bulk_exclusion",
            bulk_exclusion,
            &format!(
                "it leaves {bulk_bins} of the {bins} bins in the bulk for geometry.h = {h} and \
                 t_ratio = {t_ratio} (uniform-heat-flux profile), and at least {MIN_BULK_BINS} are \
                 needed: {remedy}"
            ),
        ));
    }
    let blocks = count("output.blocks", u64::from(o.blocks.unwrap_or(10)), 2, 10_000)?;
    let sample_every = count(
        "output.sample_every",
        u64::from(o.sample_every.unwrap_or(4)),
        1,
        1_000_000,
    )?;
    Ok(OutputSettings {
        bins,
        bulk_exclusion,
        blocks,
        sample_every,
        snapshots: o.snapshots.unwrap_or(false),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The check before a run counts the bins that `analysis::bulk` finds in the ideal
    /// uniform-heat-flux profile, for gradients, exclusions and bin counts around the limit.
    #[test]
    fn predicted_bulk_is_the_analysis_bulk_of_the_ideal_profile() {
        for (h, t_ratio) in [(10.0, 3.0), (15.0, 5.0), (4.0, 20.0), (30.0, 1.0)] {
            for bins in [8, 13, 40] {
                for exclusion in [0.0, 0.5, 1.0, 2.0, 4.0] {
                    let geometry = crate::Geometry { h, bins };
                    let ideal = granseg_theory::LtuProfile::new(t_ratio, h).ok();
                    let profiles: Vec<_> = (0..bins)
                        .map(|b| {
                            let y = geometry.centre(b);
                            let n = ideal.map_or(1.0, |p| p.density(y));
                            crate::analysis::BinProfile {
                                y,
                                n,
                                ..Default::default()
                            }
                        })
                        .collect();
                    let (predicted, _) = predicted_bulk(h, t_ratio, bins, exclusion);
                    let case = format!("h {h}, T+/T- {t_ratio}, {bins} bins, exclusion {exclusion}");
                    match crate::analysis::bulk(&profiles, h, exclusion, [0.0; 2]) {
                        Ok(b) => assert_eq!(predicted, b.last - b.first + 1, "{case}"),
                        Err(_) => assert!(predicted < MIN_BULK_BINS, "{case}"),
                    }
                }
            }
        }
    }

    #[test]
    fn gravity_is_bounded_in_both_engines() {
        let p = Parameters::new(&config(|c| c.geometry.gravity = Some(0.5))).unwrap();
        assert_eq!(p.gravity, 0.5);
        assert_eq!(p.resolved().geometry.gravity, Some(0.5));
        assert_eq!(Parameters::new(&config(|_| {})).unwrap().gravity, 0.0);
        let too_strong = Parameters::new(&config(|c| c.geometry.gravity = Some(2.0))).unwrap_err();
        assert!(
            too_strong
                .to_string()
                .contains("geometry.gravity = 2 is outside the allowed range: [-1.33333, 1.33333]"),
            "{too_strong}"
        );
        let md = Parameters::new(&config(|c| {
            c.engine = "md".into();
            c.geometry.gravity = Some(0.1);
        }))
        .unwrap();
        assert_eq!(md.gravity, 0.1);
    }

    #[test]
    fn plates_replace_the_thermal_walls_in_md_without_shear() {
        use crate::config::{PlateConfig, PlatesConfig};
        let plates = |c: &mut Config| {
            let plate = PlateConfig {
                amplitude: 0.1,
                frequency: 2.0,
                restitution: None,
                phase: None,
            };
            c.engine = "md".into();
            c.case = "none".into();
            c.geometry.t_ratio = None;
            c.plates = Some(PlatesConfig {
                bottom: plate,
                top: PlateConfig {
                    restitution: Some(0.9),
                    ..plate
                },
            });
        };
        let p = Parameters::new(&config(plates)).unwrap();
        let drive = p.plates.expect("plates");
        assert_eq!((drive.bottom.restitution, drive.top.restitution), (1.0, 0.9));
        assert_eq!(drive.bottom.stroke(), 0.2);
        assert!(p.has_gradient(), "the plates' temperatures are measured");
        let resolved = p.resolved();
        assert_eq!(resolved.geometry.t_ratio, None);
        assert_eq!(Parameters::new(&resolved).unwrap().plates, p.plates);
        let sheared = Parameters::new(&config(|c| {
            plates(c);
            c.case = "II".into();
        }))
        .unwrap_err();
        assert!(sheared.to_string().contains("absent with case = \"II\""), "{sheared}");
    }

    fn config(edit: impl FnOnce(&mut Config)) -> Config {
        let mut c = Config::from_toml(
            r#"
engine = "dsmc"
case = "II"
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
"#,
        )
        .unwrap();
        edit(&mut c);
        c
    }

    #[test]
    fn defaults_and_derived_values() {
        let p = Parameters::new(&config(|_| {})).unwrap();
        assert_eq!(p.dsmc.cells, 150);
        assert_eq!(p.output.bins, 60);
        assert_eq!(p.dsmc.impurities, 10000);
        assert_eq!(p.replicas, 2);
        match p.walls {
            WallSpeeds::Calibrated { initial_difference } => assert!((initial_difference - 11.1).abs() < 0.1),
            w => panic!("{w:?}"),
        }
    }

    /// The resolved input is complete (every optional key set, but for the wall speeds the
    /// calibration finds and the MD impurity restitution whose absence means "pass through"),
    /// survives TOML, and gives the same parameters again.
    #[test]
    fn the_resolved_input_gives_the_same_parameters() {
        let configs = [
            config(|_| {}),
            config(|c| {
                c.case = "I".into();
                c.dim = 2;
                c.dsmc.cells = Some(40);
                c.output.bulk_exclusion = Some(1.5);
            }),
            config(|c| {
                c.engine = "md".into();
                c.run.particles = 3000;
                c.geometry.u_plus = Some(4.0);
                c.geometry.u_minus = Some(-4.5);
                c.md.impurity_alpha = Some(0.8);
                c.dsmc.cells = Some(40);
            }),
            config(|c| {
                c.engine = "md".into();
                c.case = "none".into();
                c.md.phi = Some(0.02);
                c.output.snapshots = Some(true);
            }),
        ];
        for c in configs {
            let p = Parameters::new(&c).unwrap();
            let resolved = p.resolved();
            let text = resolved.to_toml();
            assert_eq!(Config::from_toml(&text).unwrap(), resolved, "{text}");
            let again = Parameters::new(&resolved).unwrap();
            // The other engine's settings are not echoed (they may be set, and unused).
            let unused = match p.engine {
                Engine::Dsmc => Parameters {
                    md: p.md,
                    ..again.clone()
                },
                Engine::Md => Parameters {
                    dsmc: p.dsmc,
                    ..again.clone()
                },
            };
            assert_eq!(
                Parameters {
                    config: c.clone(),
                    ..unused
                },
                p,
                "{text}"
            );
            assert_eq!(again.resolved(), resolved);
            // Only the engine's own table, with every key.
            let (own, other) = match p.engine {
                Engine::Dsmc => ("[dsmc]", "[md]"),
                Engine::Md => ("[md]", "[dsmc]"),
            };
            assert!(text.contains(own) && !text.contains(other), "{text}");
            assert!(text.contains("replicas = 2") && text.contains("bins = "), "{text}");
            let walls_set = matches!(p.walls, WallSpeeds::Fixed { .. });
            assert_eq!(text.contains("u_plus"), walls_set, "{text}");
        }
    }

    /// A target makes `run.sample` the cap of blocks of `run.block` (default sample/100), at
    /// least `output.blocks`; the resolved input keeps it.
    #[test]
    fn a_target_error_sets_the_blocks() {
        let p = Parameters::new(&config(|c| c.run.target_lambda_err = Some(0.02))).unwrap();
        let t = p.target.expect("a target");
        assert_eq!((t.block, t.min_blocks, t.max_blocks), (10.0, 10, 100));
        assert_eq!((p.block_length(), p.max_blocks()), (10.0, 100));
        assert!(t.met(1.0, 0.02) && !t.met(0.0, 0.021) && !t.met(0.0, f64::NAN));
        assert_eq!(
            Parameters::new(&p.resolved()).unwrap(),
            Parameters {
                config: p.resolved(),
                ..p.clone()
            }
        );
        let whole = Parameters::new(&config(|c| c.run.sample = 1000.0)).unwrap();
        assert_eq!(
            (whole.target, whole.block_length(), whole.max_blocks()),
            (None, 100.0, 10)
        );
    }

    #[test]
    fn every_range_is_checked() {
        type Edit = Box<dyn Fn(&mut Config)>;
        let cases: Vec<(Edit, &str)> = vec![
            (
                Box::new(|c| c.gas.alpha = 1.5),
                "gas.alpha = 1.5 is outside the allowed range: (0, 1]",
            ),
            (Box::new(|c| c.impurity.alpha0 = 0.0), "impurity.alpha0 = 0"),
            (Box::new(|c| c.impurity.mu = -1.0), "impurity.mu = -1"),
            (Box::new(|c| c.impurity.omega = f64::NAN), "impurity.omega = NaN"),
            (
                Box::new(|c| c.geometry.h = 0.5),
                "geometry.h = 0.5 is outside the allowed range: [1, 10000]",
            ),
            (Box::new(|c| c.geometry.t_ratio = Some(0.0)), "geometry.t_ratio = 0"),
            (Box::new(|c| c.run.particles = 10), "run.particles = 10"),
            (Box::new(|c| c.run.sample = 0.0), "run.sample = 0"),
            (Box::new(|c| c.run.warmup = -1.0), "run.warmup = -1"),
            (Box::new(|c| c.run.replicas = Some(0)), "run.replicas = 0"),
            (Box::new(|c| c.dim = 4), "dim = 4"),
            (Box::new(|c| c.case = "III".into()), "case = \"III\""),
            (Box::new(|c| c.engine = "lammps".into()), "engine = \"lammps\""),
            (
                Box::new(|c| c.md.phi = Some(0.6)),
                "md.phi = 0.6 is outside the allowed range: [0.000001, 0.45]",
            ),
            (
                Box::new(|c| {
                    c.engine = "md".into();
                    c.md.impurities = Some(20001)
                }),
                "md.impurities = 20001 is outside the allowed range: [1, 20000]",
            ),
            (Box::new(|c| c.dsmc.time_step = Some(2.0)), "dsmc.time_step = 2"),
            (Box::new(|c| c.dsmc.cells = Some(20000)), "dsmc.cells = 20000"),
            (Box::new(|c| c.output.bins = Some(2)), "output.bins = 2"),
            (
                Box::new(|c| c.geometry.u_plus = Some(1.0)),
                "geometry.u_minus is missing: geometry.u_plus is given",
            ),
            (
                Box::new(|c| {
                    c.case = "I".into();
                    c.geometry.u_plus = Some(1.0)
                }),
                "geometry.u_plus = 1 is outside the allowed range: only in case = \"II\"",
            ),
            (
                Box::new(|c| c.run.target_lambda_err = Some(0.0)),
                "run.target_lambda_err = 0 is outside the allowed range: (0, 10]",
            ),
            (
                Box::new(|c| c.run.target_chi_err = Some(f64::NAN)),
                "run.target_chi_err = NaN",
            ),
            (
                Box::new(|c| c.run.block = Some(10.0)),
                "run.block = 10 is outside the allowed range: unset without run.target_lambda_err",
            ),
            (
                Box::new(|c| {
                    c.run.target_lambda_err = Some(0.02);
                    c.output.blocks = Some(5)
                }),
                "output.blocks = 5 is outside the allowed range: [10, 10000] with a target error",
            ),
            (
                Box::new(|c| {
                    c.run.target_chi_err = Some(0.001);
                    c.run.block = Some(200.0)
                }),
                "run.block = 200 is outside the allowed range: (0, 100]",
            ),
        ];
        for (edit, expected) in cases {
            let e = Parameters::new(&config(edit)).unwrap_err().to_string();
            assert!(e.starts_with(expected), "{e} (expected {expected})");
        }
    }
}
