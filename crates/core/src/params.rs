//! Validated run parameters: every value of a [`Config`] checked against its allowed range,
//! defaults filled in, derived quantities computed. An engine never sees an invalid value.

use crate::analysis::MIN_BULK_BINS;
use crate::config::{Config, DsmcConfig, GasConfig, GeometryConfig, ImpurityConfig, MdConfig, OutputConfig, RunConfig};
use granseg_theory::{Case, Dim, Mechanics};
use std::fmt;

/// A value outside its allowed range: the key (as in the TOML file), the value and the range.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterError {
    pub key: String,
    pub value: String,
    pub allowed: String,
}

impl fmt::Display for ParameterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} = {} is outside the allowed range: {}",
            self.key, self.value, self.allowed
        )
    }
}

impl std::error::Error for ParameterError {}

fn bad(key: &str, value: impl fmt::Display, allowed: &str) -> ParameterError {
    ParameterError {
        key: key.to_string(),
        value: value.to_string(),
        allowed: allowed.to_string(),
    }
}

/// Which engine solves the problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Engine {
    /// Direct simulation Monte Carlo of the Boltzmann + Boltzmann–Lorentz equations.
    Dsmc,
    /// Event-driven molecular dynamics of inelastic hard spheres or disks.
    Md,
}

impl Engine {
    /// "dsmc" or "md".
    pub fn name(self) -> &'static str {
        match self {
            Engine::Dsmc => "dsmc",
            Engine::Md => "md",
        }
    }
}

/// Which steady state is driven.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FlowCase {
    /// Case I: white-noise forcing keeps the heat flux uniform.
    I,
    /// Case II: the walls shear the gas.
    II,
    /// Walls only (elastic Fourier flow when α = 1).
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

/// DSMC settings, all validated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DsmcSettings {
    pub impurities: usize,
    pub cells: usize,
    /// Time step in units of λ̄/√(T−/m).
    pub time_step: f64,
    /// The same in units of the mean free time at n̄ and T−.
    pub time_step_mft: f64,
    pub forcing_memory: usize,
}

/// Default mean number of particles per MD cell of the cell lists: `granseg bench md
/// --cell-occupancy` measured 0.5-0.7 fastest at φ = 0.0071, 0.1 and 0.3 (10-30% above 1
/// particle per cell), and with the calendar queue 0.3-0.8 alike at φ = 0.0071; cells are
/// never narrower than a contact distance. The cubes of dilute gases (φ below 0.03) are
/// sized for ten times as many (granseg_md::CUBE_OCCUPANCY_FACTOR).
pub const DEFAULT_CELL_OCCUPANCY: f64 = 0.6;

/// MD settings, all validated; times in mean free times τ̄ = λ̄/√(8T−/(πm)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MdSettings {
    pub phi: f64,
    pub impurities: usize,
    pub impurity_alpha: Option<f64>,
    pub tc: f64,
    pub cell_occupancy: f64,
    pub kick_interval: f64,
    /// Kicks in the running average of the energy lost per slab behind the Case I noise.
    pub forcing_memory: f64,
    pub sample_interval: f64,
}

impl MdSettings {
    /// λ̄ in units of σ: 1/(√2 π n σ²) (d = 3) or 1/(2√2 n σ) (d = 2), n = φ/v_σ.
    pub fn mean_free_path(&self, dim: Dim) -> f64 {
        match dim {
            Dim::Three => {
                let n = self.phi / (std::f64::consts::PI / 6.0);
                1.0 / (std::f64::consts::SQRT_2 * std::f64::consts::PI * n)
            }
            Dim::Two => {
                let n = self.phi / (std::f64::consts::PI / 4.0);
                1.0 / (2.0 * std::f64::consts::SQRT_2 * n)
            }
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
    /// T+/T− (T− = 1).
    pub t_ratio: f64,
    pub walls: WallSpeeds,
    pub particles: usize,
    pub warmup: f64,
    pub sample: f64,
    pub replicas: usize,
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

fn restitution(key: &str, v: f64) -> Result<f64, ParameterError> {
    if v > 0.0 && v <= 1.0 {
        Ok(v)
    } else {
        Err(bad(key, v, "(0, 1]"))
    }
}

fn positive(key: &str, v: f64, allowed: &str) -> Result<f64, ParameterError> {
    if v > 0.0 && v.is_finite() {
        Ok(v)
    } else {
        Err(bad(key, v, allowed))
    }
}

fn within(key: &str, v: f64, lo: f64, hi: f64) -> Result<f64, ParameterError> {
    if v >= lo && v <= hi {
        Ok(v)
    } else {
        Err(bad(key, v, &format!("[{lo}, {hi}]")))
    }
}

fn count(key: &str, v: u64, lo: u64, hi: u64) -> Result<usize, ParameterError> {
    if (lo..=hi).contains(&v) {
        Ok(v as usize)
    } else {
        Err(bad(key, v, &format!("[{lo}, {hi}] (a whole number)")))
    }
}

impl Parameters {
    /// Check every value of `config`, fill in the defaults, and derive the rest.
    pub fn new(config: &Config) -> Result<Self, ParameterError> {
        let engine = match config.engine.as_str() {
            "dsmc" => Engine::Dsmc,
            "md" => Engine::Md,
            other => return Err(bad("engine", format!("\"{other}\""), "\"dsmc\" or \"md\"")),
        };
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
        let t_ratio = within("geometry.t_ratio", g.t_ratio, 1e-2, 1e2)?;
        let walls = wall_speeds(config, case, &mechanics, h, t_ratio)?;
        let particles = count("run.particles", config.run.particles, 100, 100_000_000)?;
        let warmup = within("run.warmup", config.run.warmup, 0.0, 1e7)?;
        let sample = positive("run.sample", config.run.sample, "(0, 1e7]")?;
        within("run.sample", sample, 0.0, 1e7)?;
        let replicas = count("run.replicas", u64::from(config.run.replicas.unwrap_or(2)), 1, 1024)?;
        let dsmc = dsmc_settings(config, h, particles)?;
        let md = md_settings(config, dim, particles)?;
        let output = output_settings(config, h, t_ratio)?;
        if output.snapshots && engine != Engine::Md {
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
            walls,
            particles,
            warmup,
            sample,
            replicas,
            dsmc,
            md,
            output,
            config: config.clone(),
        })
    }

    pub fn dim(&self) -> Dim {
        self.mechanics.dim
    }

    /// What the input gives that this run ignores (its values were checked): the table of the
    /// engine it does not use (`[md]` with engine = "dsmc", `[dsmc]` with engine = "md"), and
    /// the Case I forcing's keys in another case. One line each, to show also with --quiet.
    pub fn warnings(&self) -> Vec<String> {
        let c = &self.config;
        let unused = match self.engine {
            Engine::Dsmc => (c.md != MdConfig::default()).then_some("md"),
            Engine::Md => (c.dsmc != DsmcConfig::default()).then_some("dsmc"),
        };
        let mut out: Vec<String> = unused
            .map(|table| {
                format!(
                    "warning: [{table}] is not used by engine = \"{}\" (its values were checked, and are ignored)",
                    self.engine.name()
                )
            })
            .into_iter()
            .collect();
        let forcing = [
            (Engine::Dsmc, "dsmc.forcing_memory", c.dsmc.forcing_memory.is_some()),
            (Engine::Md, "md.kick_interval", c.md.kick_interval.is_some()),
            (Engine::Md, "md.forcing_memory", c.md.forcing_memory.is_some()),
        ];
        let ignored = forcing
            .iter()
            .filter(|&&(engine, _, given)| self.case != FlowCase::I && engine == self.engine && given);
        out.extend(ignored.map(|(_, key, _)| {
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
        let (d, md) = (&self.dsmc, &self.md);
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
                t_ratio: self.t_ratio,
                u_plus,
                u_minus,
            },
            run: RunConfig {
                particles: self.particles as u64,
                warmup: self.warmup,
                sample: self.sample,
                replicas: Some(whole(self.replicas)),
            },
            dsmc: match self.engine {
                Engine::Dsmc => DsmcConfig {
                    impurities: Some(d.impurities as u64),
                    cells: Some(whole(d.cells)),
                    time_step: Some(d.time_step_mft),
                    forcing_memory: Some(whole(d.forcing_memory)),
                },
                Engine::Md => DsmcConfig::default(),
            },
            md: match self.engine {
                Engine::Md => MdConfig {
                    phi: Some(md.phi),
                    impurities: Some(md.impurities as u64),
                    impurity_alpha: md.impurity_alpha,
                    tc: Some(md.tc),
                    cell_occupancy: Some(md.cell_occupancy),
                    kick_interval: Some(md.kick_interval),
                    forcing_memory: Some(md.forcing_memory),
                    sample_interval: Some(md.sample_interval),
                },
                Engine::Dsmc => MdConfig::default(),
            },
            output: OutputConfig {
                bins: Some(whole(o.bins)),
                bulk_exclusion: Some(o.bulk_exclusion),
                blocks: Some(whole(o.blocks)),
                sample_every: Some(whole(o.sample_every)),
                snapshots: Some(o.snapshots),
            },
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
        (FlowCase::II, Some(_), None) => Err(bad("geometry.u_minus", "(missing)", "given together with u_plus")),
        (FlowCase::II, None, Some(_)) => Err(bad("geometry.u_plus", "(missing)", "given together with u_minus")),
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

fn dsmc_settings(config: &Config, h: f64, particles: usize) -> Result<DsmcSettings, ParameterError> {
    let d = &config.dsmc;
    let impurities = count(
        "dsmc.impurities",
        d.impurities.unwrap_or((particles as u64 / 2).max(1)),
        1,
        100_000_000,
    )?;
    let default_cells = (10.0 * h).round() as u64;
    let max_cells = (particles / 2) as u64;
    let cells = count(
        "dsmc.cells",
        d.cells.map_or(default_cells.min(max_cells), u64::from),
        1,
        max_cells,
    )?;
    let time_step_mft = within("dsmc.time_step", d.time_step.unwrap_or(0.05), 1e-4, 1.0)?;
    let forcing_memory = count(
        "dsmc.forcing_memory",
        u64::from(d.forcing_memory.unwrap_or(100)),
        1,
        1_000_000,
    )?;
    Ok(DsmcSettings {
        impurities,
        cells,
        time_step: time_step_mft / mean_speed_cold(),
        time_step_mft,
        forcing_memory,
    })
}

fn md_settings(config: &Config, dim: Dim, particles: usize) -> Result<MdSettings, ParameterError> {
    let m = &config.md;
    let max_phi = match dim {
        Dim::Three => 0.45,
        Dim::Two => 0.6,
    };
    let phi = within("md.phi", m.phi.unwrap_or(0.0071), 1e-6, max_phi)?;
    // Impurities are a minority: at most as many as gas particles.
    let impurities = count(
        "md.impurities",
        m.impurities.unwrap_or((particles as u64 / 50).max(1)),
        1,
        particles as u64,
    )?;
    let impurity_alpha = m
        .impurity_alpha
        .map(|a| restitution("md.impurity_alpha", a))
        .transpose()?;
    Ok(MdSettings {
        phi,
        impurities,
        impurity_alpha,
        tc: within("md.tc", m.tc.unwrap_or(1e-5), 0.0, 1.0)?,
        cell_occupancy: within(
            "md.cell_occupancy",
            m.cell_occupancy.unwrap_or(DEFAULT_CELL_OCCUPANCY),
            0.01,
            100.0,
        )?,
        kick_interval: within("md.kick_interval", m.kick_interval.unwrap_or(0.1), 1e-4, 10.0)?,
        forcing_memory: within("md.forcing_memory", m.forcing_memory.unwrap_or(10.0), 1.0, 1e6)?,
        sample_interval: within("md.sample_interval", m.sample_interval.unwrap_or(0.2), 1e-4, 100.0)?,
    })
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
                    match crate::analysis::bulk(&profiles, h, exclusion) {
                        Ok(b) => assert_eq!(predicted, b.last - b.first + 1, "{case}"),
                        Err(_) => assert!(predicted < MIN_BULK_BINS, "{case}"),
                    }
                }
            }
        }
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
            (Box::new(|c| c.geometry.t_ratio = 0.0), "geometry.t_ratio = 0"),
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
                "geometry.u_minus = (missing)",
            ),
            (
                Box::new(|c| {
                    c.case = "I".into();
                    c.geometry.u_plus = Some(1.0)
                }),
                "geometry.u_plus = 1 is outside the allowed range: only in case = \"II\"",
            ),
        ];
        for (edit, expected) in cases {
            let e = Parameters::new(&config(edit)).unwrap_err().to_string();
            assert!(e.starts_with(expected), "{e} (expected {expected})");
        }
    }
}
