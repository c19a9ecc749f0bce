//! `summary.json`: what a run found, as one typed [`Summary`] that is written as it is and
//! read back by every consumer (the printed summary, a sweep's results.csv, `reproduce`,
//! Python), so that the compiler checks every key. docs/OUTPUTS.md documents each key (a
//! test checks both ways).
//!
//! A value that a run could not give (an error bar of too short a run, Λ at T+ = T−) is
//! `None`, written `null`.

use crate::run::Round;
use granseg_core::analysis::{self, Analysis, Context, Spread};
use granseg_core::{Block, Config, Engine, FlowCase, Parameters, Replica, WallSpeeds};
use granseg_theory::{cooling, Case, GasShear};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Why a run at T+ = T− has no Λ (`lambda_undefined`).
pub const LAMBDA_UNDEFINED: &str = "T+ = T- (t_ratio = 1): no temperature gradient, so no thermal diffusion to \
measure; chi is the homogeneous state's";

/// Everything `summary.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub granseg_version: String,
    pub engine: Engine,
    pub case: FlowCase,
    pub dim: u32,
    pub seed: u64,
    pub units: String,
    /// The input as given.
    pub input: Config,
    /// The input with every default filled in.
    pub resolved: Config,
    /// χ = Σ n0T0 / Σ n0T over the bulk bins, and its blocking error.
    pub chi: Option<f64>,
    pub chi_err: Option<f64>,
    /// Λ = −(slope of ln(n0/n) against ln T) over the bulk (VGK14 eq. Lambda), and its
    /// blocking error.
    pub lambda: Option<f64>,
    pub lambda_err: Option<f64>,
    /// Λ over all bins, and its distance from the bulk's (the paper's error bar).
    pub lambda_whole: Option<f64>,
    pub lambda_bulk_minus_whole: Option<f64>,
    /// Why there is no Λ (T+ = T−); absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lambda_undefined: Option<String>,
    /// The kinetic theory for the run's case (none for walls only with α < 1).
    pub theory: Option<Theory>,
    #[serde(flatten)]
    pub uniformity: Uniformity,
    /// Reduced shear rate a* = (∂u_x/∂y)/ν over the bulk, and the theory's (Case II).
    pub a_star: Option<f64>,
    pub a_star_theory: Option<f64>,
    /// Bulk mean of the local ζ*, and the theory's ζ* (eq. 3.5).
    pub zeta_star: Option<f64>,
    pub zeta_star_theory: f64,
    /// Slope of T^{3/2} against y over the bulk, and the rms relative residual of that line.
    pub t32_slope: Option<f64>,
    pub t32_residual: Option<f64>,
    pub bulk: BulkRegion,
    /// The bulk's reduced pressure tensors of the gas and the impurity (about the gas's flow)
    /// and its mean heat fluxes q_x, q0_x/n0, q0_y/n0.
    pub moments: Moments,
    /// χ and Λ for half, once and twice the bulk exclusion.
    pub sensitivity: Vec<Sensitivity>,
    /// Λ over windows of a third of the bulk.
    pub local_lambda: Vec<LocalLambda>,
    /// Sampling blocks (of all replicas) that entered the error bars.
    pub blocks: usize,
    /// Collisions per gas particle sampled (by each replica).
    pub sampled: f64,
    /// A run with a target error: the targets and whether the errors reached them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target: Option<TargetOutcome>,
    /// Case II: the bulk's energy balance and the wall-speed calibration.
    pub energy_balance: Option<EnergyBalance>,
    /// With vibrating plates: the temperatures they gave, measured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plates: Option<PlateTemperatures>,
    /// The wall speeds the run ended with.
    pub u_plus: f64,
    pub u_minus: f64,
    /// Per replica, and the number of replicas.
    pub particles: usize,
    pub impurities: usize,
    pub replicas: usize,
    /// Of replica 0, in λ̄/√(T−/m).
    pub simulated_time: f64,
    /// Gas–gas and impurity–gas collisions, all replicas.
    pub collisions: u64,
    pub impurity_collisions: u64,
    /// Wall-clock time (every session of a resumed run) and the gas collision rate.
    pub wall_seconds: f64,
    pub collisions_per_second: Option<f64>,
    /// The engine's own counters (all replicas).
    pub engine_counters: BTreeMap<String, f64>,
    /// What makes the results doubtful, one sentence each.
    pub warnings: Vec<String>,
    #[serde(flatten)]
    pub work: Work,
    /// In a sweep: the point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point: Option<PointName>,
}

/// What vibrating plates made of the gas's temperature (units of T−, which the drive's units
/// define): the effective wall temperatures are measured, not set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlateTemperatures {
    /// T of the first bins wholly beyond the bottom and the top plate's stroke.
    pub bottom: f64,
    pub top: f64,
    /// T at the top edge of the bulk over T at its bottom edge (the bulk's ratio, as
    /// t_ratio is the thermal walls').
    pub bulk_ratio: f64,
}

impl PlateTemperatures {
    fn measured(a: &Analysis, params: &Parameters, plates: granseg_core::params::Plates) -> Self {
        let t = |b: usize| a.profiles[b].temperature;
        let strokes = [plates.bottom.stroke(), plates.top.stroke()];
        let [bottom, top] =
            granseg_core::analysis::beyond_strokes(&granseg_core::analysis::centres(&a.profiles), params.h, strokes);
        PlateTemperatures {
            bottom: t(bottom),
            top: t(top),
            bulk_ratio: t(a.bulk.last) / t(a.bulk.first),
        }
    }
}

/// The targets of a run that sampled to a target error (`None`: not asked), and whether
/// `chi_err` and `lambda_err` reached them within `run.sample`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TargetOutcome {
    pub lambda_err: Option<f64>,
    pub chi_err: Option<f64>,
    pub reached: bool,
}

/// The kinetic theory's values for a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Theory {
    pub case: Case,
    pub chi: f64,
    pub lambda: Option<f64>,
    /// Λ at the measured χ.
    pub lambda_at_measured_chi: Option<f64>,
}

/// One bulk profile that the uniform-heat-flux state holds constant: its bulk mean, its
/// relative spread, the spread its noise alone would give, and whether it is flat (`None`:
/// not judged).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Flatness {
    pub mean: Option<f64>,
    pub spread: Option<f64>,
    pub noise: Option<f64>,
    pub flat: Option<bool>,
}

/// The flatness of q_y (`heat_flux_*`), P_yy (`pyy_*`) and P_xy (`pxy_*`), written as
/// their flat keys.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(from = "FlatKeys", into = "FlatKeys")]
pub struct Uniformity {
    pub heat_flux: Flatness,
    pub pyy: Flatness,
    pub pxy: Flatness,
}

/// [`Uniformity`] as `summary.json` has it.
#[derive(Clone, Copy, Serialize, Deserialize)]
struct FlatKeys {
    heat_flux: Option<f64>,
    heat_flux_spread: Option<f64>,
    heat_flux_spread_noise: Option<f64>,
    heat_flux_flat: Option<bool>,
    pyy: Option<f64>,
    pyy_spread: Option<f64>,
    pyy_spread_noise: Option<f64>,
    pyy_flat: Option<bool>,
    pxy: Option<f64>,
    pxy_spread: Option<f64>,
    pxy_spread_noise: Option<f64>,
    pxy_flat: Option<bool>,
}

impl From<FlatKeys> for Uniformity {
    fn from(k: FlatKeys) -> Self {
        let f = |mean, spread, noise, flat| Flatness {
            mean,
            spread,
            noise,
            flat,
        };
        Uniformity {
            heat_flux: f(
                k.heat_flux,
                k.heat_flux_spread,
                k.heat_flux_spread_noise,
                k.heat_flux_flat,
            ),
            pyy: f(k.pyy, k.pyy_spread, k.pyy_spread_noise, k.pyy_flat),
            pxy: f(k.pxy, k.pxy_spread, k.pxy_spread_noise, k.pxy_flat),
        }
    }
}

impl From<Uniformity> for FlatKeys {
    fn from(u: Uniformity) -> Self {
        let (q, yy, xy) = (u.heat_flux, u.pyy, u.pxy);
        FlatKeys {
            heat_flux: q.mean,
            heat_flux_spread: q.spread,
            heat_flux_spread_noise: q.noise,
            heat_flux_flat: q.flat,
            pyy: yy.mean,
            pyy_spread: yy.spread,
            pyy_spread_noise: yy.noise,
            pyy_flat: yy.flat,
            pxy: xy.mean,
            pxy_spread: xy.spread,
            pxy_spread_noise: xy.noise,
            pxy_flat: xy.flat,
        }
    }
}

/// The bulk region: the exclusion (local mean free paths), its ends and its bins.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BulkRegion {
    pub exclusion: f64,
    pub y_min: f64,
    pub y_max: f64,
    pub bins: usize,
}

/// A symmetric tensor's components in the slab's axes (zz is 0 in d = 2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Tensor {
    pub xx: Option<f64>,
    pub yy: Option<f64>,
    pub zz: Option<f64>,
    pub xy: Option<f64>,
}

impl Tensor {
    fn of(c: [f64; 4]) -> Self {
        Tensor {
            xx: finite(c[0]),
            yy: finite(c[1]),
            zz: finite(c[2]),
            xy: finite(c[3]),
        }
    }
}

/// The bulk's stresses and heat fluxes (`granseg_core::analysis::BulkMoments`): P*_ij =
/// Σ P_ij/Σ nT, P0*_ij = Σ n0 (P0_ij/n0)/Σ n0 T (the impurity's stress about the gas's flow, in
/// the gas's temperature), and the bulk means of q_x (n̄ T−^{3/2}), q0_x/n0 and q0_y/n0
/// (T−^{3/2}).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Moments {
    pub gas_pressure: Tensor,
    pub impurity_pressure: Tensor,
    pub q_x: Option<f64>,
    pub q0_x: Option<f64>,
    pub q0_y: Option<f64>,
}

/// χ and Λ for one bulk exclusion.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sensitivity {
    pub exclusion: f64,
    pub chi: Option<f64>,
    pub lambda: Option<f64>,
}

/// Λ over a window of the bulk centred at `y`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LocalLambda {
    pub y: f64,
    pub lambda: Option<f64>,
}

/// Case II: the bulk's viscous heating and collisional cooling (VGK14 eq. qbal), their
/// relative difference and its error, and the rounds of the wall-speed calibration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnergyBalance {
    pub heating: f64,
    pub cooling: f64,
    pub relative_imbalance: Option<f64>,
    pub relative_imbalance_err: Option<f64>,
    pub calibration_rounds: Vec<CalibrationRound>,
}

/// One round of the Case II wall-speed calibration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CalibrationRound {
    pub u_difference: f64,
    pub heating: f64,
    pub cooling: f64,
    pub imbalance_err: Option<f64>,
}

/// The work an engine did, and its resolution settings (DSMC: particle moves, cells and
/// time step; MD: events and packing fraction, with a null particle-step rate for tables
/// that name it).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Work {
    Dsmc {
        particle_steps: f64,
        particle_steps_per_second: Option<f64>,
        cells: usize,
        time_step: f64,
        time_step_mean_free_times: f64,
    },
    Md {
        events: f64,
        events_per_second: Option<f64>,
        packing_fraction: f64,
        /// Always null: MD does its work in events.
        particle_steps_per_second: Option<()>,
    },
}

impl Work {
    /// The work per second and its unit, for a log line.
    pub fn rate(&self) -> (Option<f64>, &'static str) {
        match *self {
            Work::Dsmc {
                particle_steps_per_second,
                ..
            } => (particle_steps_per_second, "particle steps/s"),
            Work::Md { events_per_second, .. } => (events_per_second, "events/s"),
        }
    }
}

/// A sweep's point: its folder and its assignments.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointName {
    pub id: String,
    pub label: String,
}

/// The first keys of a summary, which every granseg version writes: enough to tell which
/// version wrote a file and what input it ran, whatever else it holds.
#[derive(Debug, Clone, Deserialize)]
pub struct Stamp {
    #[serde(default)]
    pub granseg_version: Option<String>,
    #[serde(default)]
    pub resolved: Option<serde_json::Value>,
}

/// `Some(x)` for a finite x.
pub(crate) fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

impl Summary {
    /// Read a `summary.json` text.
    pub fn from_json(text: &str) -> serde_json::Result<Summary> {
        serde_json::from_str(text)
    }

    /// The summary as `summary.json` holds it.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a summary always serialises")
    }

    /// Whether the run has error bars for χ and (where it is defined) Λ.
    pub fn has_error_bars(&self) -> bool {
        self.chi_err.is_some() && (self.lambda_err.is_some() || self.lambda_undefined.is_some())
    }
}

/// What a finished run hands over to its summary.
pub(crate) struct Finished<'a> {
    pub params: &'a Parameters,
    pub replicas: &'a [Box<dyn Replica>],
    pub ctx: &'a Context,
    pub analysis: &'a Analysis,
    pub merged: &'a Block,
    pub blocks: &'a [Block],
    pub rounds: &'a [Round],
    pub wall_seconds: f64,
}

impl Finished<'_> {
    /// The summary of the run.
    pub fn summary(&self) -> Summary {
        let (params, a) = (self.params, self.analysis);
        let m = &params.mechanics;
        let replicas = self.replicas;
        let collisions: u64 = replicas.iter().map(|e| e.collisions()).sum();
        let (u_plus, u_minus) = replicas[0].wall_speeds();
        let energy_balance = (params.case == FlowCase::II).then(|| self.energy_balance());
        let mut summary = Summary {
            granseg_version: env!("CARGO_PKG_VERSION").to_string(),
            engine: params.engine,
            case: params.case,
            dim: m.dim.get(),
            seed: params.seed,
            units: params.units().to_string(),
            input: params.config.clone(),
            resolved: params.resolved(),
            chi: finite(a.chi),
            chi_err: finite(a.chi_err),
            lambda: finite(a.lambda),
            lambda_err: finite(a.lambda_err),
            lambda_whole: finite(a.lambda_whole),
            lambda_bulk_minus_whole: finite((a.lambda - a.lambda_whole).abs()),
            lambda_undefined: None,
            theory: self.theory(),
            uniformity: Uniformity {
                heat_flux: measured(a.heat_flux),
                pyy: measured(a.p_yy),
                pxy: measured(a.p_xy),
            },
            a_star: finite(a.a_star),
            a_star_theory: (params.case == FlowCase::II).then(|| GasShear::new(m).a_star),
            zeta_star: finite(a.zeta_star),
            zeta_star_theory: cooling::zeta_star(m),
            t32_slope: finite(a.t32_slope),
            t32_residual: finite(a.t32_residual),
            bulk: BulkRegion {
                exclusion: a.bulk.exclusion,
                y_min: a.bulk.y_min,
                y_max: a.bulk.y_max,
                bins: a.bulk.last - a.bulk.first + 1,
            },
            moments: Moments {
                gas_pressure: Tensor::of(a.moments.gas_pressure),
                impurity_pressure: Tensor::of(a.moments.impurity_pressure),
                q_x: finite(a.moments.q_x),
                q0_x: finite(a.moments.q0_x),
                q0_y: finite(a.moments.q0_y),
            },
            sensitivity: a
                .sensitivity
                .iter()
                .map(|&(exclusion, chi, lambda)| Sensitivity {
                    exclusion,
                    chi: finite(chi),
                    lambda: finite(lambda),
                })
                .collect(),
            local_lambda: a
                .local_lambda
                .iter()
                .map(|&(y, lambda)| LocalLambda {
                    y,
                    lambda: finite(lambda),
                })
                .collect(),
            blocks: a.blocks_used,
            sampled: (self.blocks.len() / params.replicas) as f64 * params.block_length(),
            target: params.target.map(|t| TargetOutcome {
                lambda_err: t.lambda_err,
                chi_err: t.chi_err,
                reached: t.met(a.chi_err, a.lambda_err),
            }),
            energy_balance,
            plates: params.plates.map(|p| PlateTemperatures::measured(a, params, p)),
            u_plus,
            u_minus,
            particles: params.particles,
            impurities: params.engine.impurities(params),
            replicas: params.replicas,
            simulated_time: replicas[0].time(),
            collisions,
            impurity_collisions: replicas.iter().map(|e| e.impurity_collisions()).sum(),
            wall_seconds: self.wall_seconds,
            collisions_per_second: finite(collisions as f64 / self.wall_seconds),
            engine_counters: counters(replicas),
            warnings: Vec::new(),
            work: crate::engines::work(params, replicas.iter().map(|e| e.work()).sum(), self.wall_seconds),
            point: None,
        };
        if !params.has_gradient() {
            summary.drop_lambda();
        }
        let checks = flat_checks(a, &summary, params);
        for c in &checks {
            (c.flatness)(&mut summary.uniformity).flat = c.spread.not_flat(c.least).map(|uneven| !uneven);
        }
        summary.warnings = imbalance_warning(&summary, params)
            .into_iter()
            .chain(flatness_warnings(&checks))
            .chain(target_warning(&summary, params))
            .chain(gravity_note(params))
            .collect();
        summary
    }

    fn theory(&self) -> Option<Theory> {
        let m = &self.params.mechanics;
        let case = self.params.case.theory_case(m.alpha)?;
        let chi = granseg_theory::chi(m, case).ok()?;
        let measured = self.analysis.chi;
        Some(Theory {
            case,
            chi,
            lambda: finite(granseg_theory::lambda_at(m, chi)),
            lambda_at_measured_chi: measured
                .is_finite()
                .then(|| granseg_theory::lambda_at(m, measured))
                .and_then(finite),
        })
    }

    /// The bulk's energy balance over the whole run, and the spread of its blocks' relative
    /// imbalances for the error.
    fn energy_balance(&self) -> EnergyBalance {
        let (ctx, bulk) = (self.ctx, &self.analysis.bulk);
        let whole = analysis::energy_balance(self.merged, ctx, bulk);
        let diffs: Vec<f64> = self
            .blocks
            .iter()
            .map(|b| {
                let e = analysis::energy_balance(b, ctx, bulk);
                (e.heating - e.cooling) / whole.cooling
            })
            .collect();
        EnergyBalance {
            heating: whole.heating,
            cooling: whole.cooling,
            relative_imbalance: finite(whole.imbalance()),
            relative_imbalance_err: finite(analysis::mean_and_standard_error(&diffs).1),
            calibration_rounds: self
                .rounds
                .iter()
                .map(|r| CalibrationRound {
                    u_difference: r.difference,
                    heating: r.balance.heating,
                    cooling: r.balance.cooling,
                    imbalance_err: finite(r.error),
                })
                .collect(),
        }
    }
}

impl Summary {
    /// T+ = T−: Λ = −d ln(n0/n)/d ln T has nothing to measure without a temperature gradient
    /// (the fit's slope is of noise over noise, its blocking error meaningless).
    fn drop_lambda(&mut self) {
        self.lambda = None;
        self.lambda_err = None;
        self.lambda_whole = None;
        self.lambda_bulk_minus_whole = None;
        for s in &mut self.sensitivity {
            s.lambda = None;
        }
        for l in &mut self.local_lambda {
            l.lambda = None;
        }
        self.lambda_undefined = Some(LAMBDA_UNDEFINED.to_string());
    }
}

/// A profile's bulk mean, spread and noise (flatness judged later).
fn measured(s: Spread) -> Flatness {
    Flatness {
        mean: finite(s.mean),
        spread: finite(s.spread),
        noise: finite(s.noise),
        flat: None,
    }
}

/// The engines' counters, summed over the replicas (sizes taken as they are).
fn counters(replicas: &[Box<dyn Replica>]) -> BTreeMap<String, f64> {
    let mut out = BTreeMap::new();
    for e in replicas {
        for counter in e.counters() {
            let (name, value, summed) = counter.parts();
            let entry = out.entry(name.to_string()).or_insert(0.0);
            *entry = if summed { *entry + value } else { value };
        }
    }
    out
}

/// Case II: a warning if the bulk's viscous heating and collisional cooling differ by more
/// than 10% (and by more than three standard errors): the bulk is then not the steady
/// uniform-heat-flux state that the theory's χ and Λ describe (wall speeds given by hand that
/// are too slow or too fast).
fn imbalance_warning(summary: &Summary, params: &Parameters) -> Option<String> {
    let balance = summary.energy_balance.as_ref()?;
    let imbalance = balance.relative_imbalance?;
    let err = balance.relative_imbalance_err.unwrap_or(0.0);
    if imbalance.abs() <= 0.1 || imbalance.abs() <= 3.0 * err {
        return None;
    }
    Some(format!(
        "the bulk's viscous heating and collisional cooling differ by {:.0}% (energy_balance.relative_imbalance = \
         {imbalance:.3}): it is not the uniform-heat-flux state of the Case II theory; {}",
        100.0 * imbalance.abs(),
        calibration_remedy(params)
    ))
}

/// One flatness check of the uniform-heat-flux state: the profile, its summary key, its bulk
/// spread, the spread it must exceed to be called uneven, and what to do about it.
struct FlatCheck {
    name: &'static str,
    key: &'static str,
    flatness: fn(&mut Uniformity) -> &mut Flatness,
    spread: Spread,
    least: f64,
    remedy: String,
}

/// The bulk profiles that the uniform-heat-flux state holds constant: q_y within 5% (the
/// theory's state has it uniform; not checked without a temperature difference), P_yy within
/// 1% (momentum balance: constant in any steady state), in Case II also P_xy within 1%.
fn flat_checks(a: &Analysis, summary: &Summary, params: &Parameters) -> Vec<FlatCheck> {
    let not_steady = "the run has not reached its steady state: lengthen run.warmup".to_string();
    let mut checks = vec![FlatCheck {
        name: "P_yy",
        key: "pyy",
        flatness: |u| &mut u.pyy,
        spread: a.p_yy,
        least: 0.01,
        remedy: not_steady.clone(),
    }];
    if params.t_ratio != 1.0 {
        let balance = summary.energy_balance.as_ref();
        let why = match balance.map(|b| (b.relative_imbalance, b.relative_imbalance_err)) {
            Some((Some(x), Some(err))) => format!(
                "the bulk's viscous heating and collisional cooling differ by {:.1}% ± {:.1}% \
                 (energy_balance.relative_imbalance): {}",
                100.0 * x,
                100.0 * err,
                calibration_remedy(params)
            ),
            _ => "the run may not have reached its steady state: lengthen run.warmup".to_string(),
        };
        checks.push(FlatCheck {
            name: "q_y",
            key: "heat_flux",
            flatness: |u| &mut u.heat_flux,
            spread: a.heat_flux,
            least: 0.05,
            remedy: format!(
                "it is not the uniform-heat-flux state of the theory, whose chi and Lambda it need not share; {why}"
            ),
        });
    }
    if params.case == FlowCase::II {
        checks.push(FlatCheck {
            name: "P_xy",
            key: "pxy",
            flatness: |u| &mut u.pxy,
            spread: a.p_xy,
            least: 0.01,
            remedy: not_steady,
        });
    }
    checks
}

/// A warning if the run's target error was not reached within `run.sample`.
fn target_warning(summary: &Summary, params: &Parameters) -> Option<String> {
    let target = summary.target.filter(|t| !t.reached)?;
    let error = |name: &str, err: Option<f64>, asked: Option<f64>| {
        asked.map(|t| match err {
            Some(e) => format!("{name} = {e:.2e} (target {t:.2e})"),
            None => format!("{name} could not be estimated (target {t:.2e})"),
        })
    };
    let errors: Vec<String> = [
        error("lambda_err", summary.lambda_err, target.lambda_err),
        error("chi_err", summary.chi_err, target.chi_err),
    ]
    .into_iter()
    .flatten()
    .collect();
    Some(format!(
        "the target error was not reached within run.sample = {} collisions per particle: {}; a larger run.sample, run.particles or run.replicas reaches it",
        params.sample,
        errors.join(", ")
    ))
}

/// Under gravity the measured Λ, the slope of ln(n0/n) against ln T, holds the pressure
/// term too, which the theory's Λ does not (docs/theory/GRAVITY.md).
fn gravity_note(params: &Parameters) -> Option<String> {
    (params.gravity != 0.0 && params.has_gradient()).then(|| {
        format!(
            "with gravity (geometry.gravity = {}) lambda is the slope of ln(n0/n) against ln T, which holds the \
             hydrostatic pressure's term -Lambda_p d ln p/dy beside the theory's -Lambda d ln T/dy: compare the \
             profiles with `granseg theory gravity-profile` (docs/theory/GRAVITY.md)",
            params.gravity
        )
    })
}

/// What brings a Case II bulk's heating and cooling together.
fn calibration_remedy(params: &Parameters) -> &'static str {
    match params.walls {
        WallSpeeds::Fixed { .. } => "leave geometry.u_plus and u_minus unset to have them calibrated",
        _ => "a longer run.warmup gives the wall-speed calibration more time to balance them",
    }
}

/// A warning for each profile of `checks` that is not flat, and one for those whose large
/// spread cannot be judged (their noise unknown).
fn flatness_warnings(checks: &[FlatCheck]) -> Vec<String> {
    let mut warnings = Vec::new();
    let mut unjudged = Vec::new();
    for c in checks {
        let s = c.spread;
        match s.not_flat(c.least) {
            Some(false) => {}
            Some(true) => warnings.push(format!(
                "{} varies over the bulk by {:.1}% ({}_spread = {:.3}, {:.1} times the {:.3} its noise alone would give): {}",
                c.name,
                100.0 * s.spread,
                c.key,
                s.spread,
                s.spread / s.noise,
                s.noise,
                c.remedy
            )),
            None => unjudged.push(format!("{} by {:.1}%", c.name, 100.0 * s.spread)),
        }
    }
    if !unjudged.is_empty() {
        warnings.push(format!(
            "{} over the bulk, more than a flat profile may, but with fewer than 4 batches of sampling blocks \
             the noise is unknown: give more output.blocks or run.replicas to tell noise from an uneven profile",
            unjudged.join(" and ") + if unjudged.len() == 1 { " varies" } else { " vary" }
        ));
    }
    warnings
}
