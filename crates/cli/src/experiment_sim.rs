//! `granseg experiment --simulate`: the laboratory set-up of VGK14 sec. V run by MD
//! (docs/EXPERIMENT.md). Steel balls in a box (h/2) x (h/2) x h, periodic sideways, between a
//! hot plate vibrated from below (A, f) and a cold, lossy plate at the top driven at a fraction
//! of f, under gravity, with a few impurities; walls only and with the Case I white noise.
//! Every point of a range of Γ/g = Aω²/g at A fixed (varying f) is the same drive in the
//! reduced units of that drive, with gravity g λ/(Aω)² = (λ/A)/(Γ/g): the sweep varies
//! `geometry.gravity` only.
//!
//! Reduced units of each point: lengths in the mean free path λ (VGK14 sec. IV), speeds in Aω
//! of its hot plate, temperatures in m(Aω)², times in the mean free time λ/√(8T/(πm)) at that
//! temperature. In the MD input the hot plate is granseg's bottom plate (y = −h/2) and gravity
//! points to it (along −y): the lab's floor.

use crate::experiment::Estimate;
use crate::plot::{self, Figure, Line, Marker};
use crate::table::{Cell, Format, Table};
use crate::theory_gravity::{BulkFractions, ProfilesFile};
use crate::UsageError;
use anyhow::Result;
use clap::Args;
use granseg_core::analysis::fit_line;
use granseg_core::output::{write_atomically, IN_BULK};
use granseg_sim::sweep::{self, SweepFile, SweepOptions};
use granseg_sim::Summary;
use granseg_theory::gravity::{barodiffusion_at, hydrostatic_pressure};
use granseg_theory::temperature_ratio::chi;
use granseg_theory::{lambda_at, Case, Dim, Mechanics};
use plotters::style::RGBColor;
use serde_json::json;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// The most Γ/g values of one simulation.
const MOST_GAMMAS: usize = 20;

/// The gravity term's share below which gravity counts as negligible (the 10%).
const NEGLIGIBLE: f64 = 0.1;

/// √(8/π): the mean speed over √(T/m) of a Maxwellian, which turns the mean free path into
/// the mean free time.
fn mean_speed() -> f64 {
    (8.0 / PI).sqrt()
}

#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Output folder of --simulate: experiment.toml (the MD sweep it runs), sweep/, lab.csv,
    /// profiles.csv, summary.json and the figures.
    #[arg(long, default_value = "granseg-experiment", requires = "simulate")]
    pub out: PathBuf,
    /// Impurity over ball mass, mu = m0/m, in [1e-3, 1e3] (--simulate; VGK14 Fig. 2's 2).
    #[arg(long, default_value_t = 2.0, allow_hyphen_values = true, requires = "simulate")]
    pub mu: f64,
    /// Impurity over ball diameter, omega = sigma0/sigma, in [1e-2, 1e2] (--simulate).
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true, requires = "simulate")]
    pub omega: f64,
    /// Impurity-ball restitution alpha0, in (0, 1] (--simulate; default: the balls' alpha).
    #[arg(long, allow_hyphen_values = true, requires = "simulate")]
    pub alpha0: Option<f64>,
    /// Impurities in the box, in [1, balls] (--simulate; default 4% of the balls).
    #[arg(long, requires = "simulate")]
    pub impurities: Option<u64>,
    /// The Gamma/g values simulated besides the paper's drive (--frequency) and zero gravity,
    /// at the amplitude fixed (the frequency follows), each in (h/(20 A), inf): a list such as
    /// 100,1000 (--simulate).
    #[arg(
        long,
        default_value = "100,300,1000,3000",
        value_delimiter = ',',
        allow_hyphen_values = true,
        requires = "simulate"
    )]
    pub gamma_over_g: Vec<f64>,
    /// Restitution of the balls against the hot (bottom) plate, in (0, 1] (--simulate).
    #[arg(long, default_value_t = 0.95, allow_hyphen_values = true, requires = "simulate")]
    pub hot_restitution: f64,
    /// Restitution against the cold (top) plate, in (0, 1] (--simulate): a lossy lining that
    /// takes the heat out.
    #[arg(long, default_value_t = 0.5, allow_hyphen_values = true, requires = "simulate")]
    pub cold_restitution: f64,
    /// The cold plate's frequency over the hot plate's, same amplitude, in (0, 1]
    /// (--simulate; 1/6 makes the plates' temperature ratio about 5 without gravity).
    #[arg(long, default_value_t = 1.0 / 6.0, allow_hyphen_values = true, requires = "simulate")]
    pub cold_frequency_ratio: f64,
    /// Sample briefly, without the target error of Lambda (--simulate; for a first look and CI).
    #[arg(long, requires = "simulate")]
    pub quick: bool,
    /// Points run at the same time, in [1, 1024] (--simulate; default: all cores).
    #[arg(long, requires = "simulate")]
    pub jobs: Option<usize>,
    /// The sweep's seed (--simulate).
    #[arg(long, default_value_t = 1, requires = "simulate")]
    pub seed: u64,
}

/// How long each point runs, in collisions per ball.
struct Sampling {
    warmup: f64,
    sample: f64,
    /// Sample until Λ's blocking error is this (`sample` is the cap), judged after each
    /// block of `block` collisions per ball.
    target: Option<Target>,
}

struct Target {
    lambda_err: f64,
    block: f64,
}

/// The cap lets the strongest gravity reach the target too: it flattens the temperature
/// profile, and Λ, a slope against ln T, needs the longest sampling there.
const FULL: Sampling = Sampling {
    warmup: 300.0,
    sample: 16000.0,
    target: Some(Target {
        lambda_err: 0.03,
        block: 40.0,
    }),
};

const QUICK: Sampling = Sampling {
    warmup: 100.0,
    sample: 200.0,
    target: None,
};

/// The set-up in the reduced units of its drive, and what turns them back into SI.
pub struct Lab {
    /// The mean free path λ (m) and the mean number density (m⁻³).
    pub lambda: f64,
    pub density: f64,
    /// Wall separation h/λ, balls and impurities.
    pub h: f64,
    pub balls: u64,
    pub impurities: u64,
    /// A/λ, and each plate's frequency in cycles per mean free time (the same at every Γ/g).
    pub amplitude: f64,
    pub hot_frequency: f64,
    pub cold_frequency: f64,
    /// A (m) and g (m/s²).
    pub amplitude_si: f64,
    pub g: f64,
}

impl Lab {
    fn new(e: &Estimate, a: &SimulateArgs, amplitude_si: f64, g: f64) -> Result<Self> {
        let amplitude = amplitude_si / e.lambda_exact;
        let h = 1.0 / e.b;
        let balls = e.particles_exact.round() as u64;
        if !(100..=100_000_000).contains(&balls) {
            return Err(UsageError(format!(
                "the box holds {balls} balls (from --sigma, --phi and --b), outside the range MD takes, [100, 1e8]"
            ))
            .into());
        }
        let impurities = a.impurities.unwrap_or(((0.04 * balls as f64).round() as u64).max(1));
        if impurities == 0 || impurities > balls {
            return Err(UsageError(format!(
                "--impurities = {impurities} is outside the allowed range [1, {balls}] (the balls in the box)"
            ))
            .into());
        }
        if amplitude > h / 8.0 {
            return Err(UsageError(format!(
                "--amplitude = {amplitude_si} m is above h/8 = {:.6} m: the two plates' strokes must leave half the box",
                e.height_exact / 8.0
            ))
            .into());
        }
        let hot_frequency = 1.0 / (2.0 * PI * mean_speed() * amplitude);
        Ok(Lab {
            lambda: e.lambda_exact,
            density: 6.0 * e.phi / (PI * e.sigma.powi(3)),
            h,
            balls,
            impurities,
            amplitude,
            hot_frequency,
            cold_frequency: hot_frequency * a.cold_frequency_ratio,
            amplitude_si,
            g,
        })
    }

    /// Gravity in T/(mλ) at Γ/g (0 at Γ/g = ∞).
    pub fn gravity(&self, gamma: f64) -> f64 {
        1.0 / (self.amplitude * gamma)
    }

    /// Γ/g of a point with gravity `g` in T/(mλ) (∞ without gravity).
    pub fn gamma(&self, gravity: f64) -> f64 {
        1.0 / (self.amplitude * gravity)
    }

    /// The hot plate's frequency (Hz) at Γ/g: Aω² = Γ (∞ without gravity: no frequency is set).
    pub fn frequency_hz(&self, gamma: f64) -> f64 {
        (gamma * self.g / self.amplitude_si).sqrt() / (2.0 * PI)
    }

    /// The speed unit Aω (m/s) at Γ/g (∞ without gravity).
    pub fn speed(&self, gamma: f64) -> f64 {
        (gamma * self.g * self.amplitude_si).sqrt()
    }

    /// The smallest Γ/g the engine takes: |g| ≤ 20/h.
    fn least_gamma(&self) -> f64 {
        self.h / (20.0 * self.amplitude)
    }
}

/// The sweep file of the simulation: one MD input, its gravity varied, both cases.
fn sweep_text(lab: &Lab, e: &Estimate, a: &SimulateArgs, gammas: &[f64], sampling: &Sampling) -> String {
    let alpha0 = a.alpha0.unwrap_or(e.alpha);
    let gravities: Vec<String> = gammas
        .iter()
        .map(|&gamma| granseg_theory::number_text(lab.gravity(gamma)))
        .collect();
    let target = sampling.target.as_ref().map_or(String::new(), |t| {
        format!("target_lambda_err = {}\nblock = {}\n", t.lambda_err, t.block)
    });
    format!(
        "# The laboratory set-up of VGK14 sec. V in MD, as `granseg experiment --simulate{quick}` writes and runs it;\n\
         # `granseg sweep` runs it as it is. SI set-up: sigma = {sigma} m, m = {mass} kg, alpha = {alpha}, phi = {phi},\n\
         # B = lambda/h = {b}: lambda = {lambda:.6e} m, h = {height:.6e} m, box (h/2) x (h/2) x h periodic sideways,\n\
         # {balls} balls and {impurities} impurities (mu = {mu}, omega = {omega}, alpha0 = {alpha0}).\n\
         # Hot plate (MD's bottom, the lab's floor): A = {amp} m, restitution {hot}; cold plate (top): the same A,\n\
         # {ratio:.4} times the frequency, restitution {cold}. Gamma/g = A omega^2/g of the hot plate, per point:\n\
         # {gammas}.\n\
         # Reduced units of each point: lengths in lambda, speeds in A omega (of its hot plate), temperatures in\n\
         # m (A omega)^2, times in the mean free time lambda/sqrt(8 T/(pi m)); so the plates' drive is the same at\n\
         # every Gamma/g and gravity = (lambda/A)/(Gamma/g) in T/(m lambda), along -y (towards the hot plate).\n\
         # A point whose bulk holds no bin (walls only at the paper's drive: two local mean free paths at each\n\
         # plate span the slab) is a result, \"no bulk\": it ends after the fewest blocks, its profiles kept unanalysed.\n\
         [sweep]\nseed = {seed}\ncases = [\"none\", \"I\"]\n[sweep.vary]\n\"geometry.gravity\" = [{gravities}]\n\n\
         [base]\nengine = \"md\"\ncase = \"none\"\ndim = 3\n[base.gas]\nalpha = {alpha}\n\
         [base.impurity]\nalpha0 = {alpha0}\nmu = {mu}\nomega = {omega}\n\
         [base.geometry]\nh = {h}\n\
         [base.run]\nparticles = {balls}\nwarmup = {warmup}\nsample = {sample}\nreplicas = 2\n{target}\
         [base.md]\nphi = {phi}\nimpurities = {impurities}\n\
         # A ball riding a plate costs an event per tc; 1e-3 mean free times is still far below the\n\
         # time between collisions, even in the dense layer by the hot plate.\n\
         tc = 1e-3\n\
         [base.plates.bottom]\namplitude = {amplitude}\nfrequency = {hot_f}\nrestitution = {hot}\n\
         [base.plates.top]\namplitude = {amplitude}\nfrequency = {cold_f}\nrestitution = {cold}\n",
        quick = if a.quick { " --quick" } else { "" },
        sigma = e.sigma,
        mass = e.mass,
        alpha = e.alpha,
        phi = e.phi,
        b = e.b,
        lambda = lab.lambda,
        height = e.height_exact,
        balls = lab.balls,
        impurities = lab.impurities,
        mu = a.mu,
        omega = a.omega,
        amp = lab.amplitude_si,
        hot = a.hot_restitution,
        ratio = a.cold_frequency_ratio,
        cold = a.cold_restitution,
        gammas = gammas.iter().map(|g| format!("{g:.4}")).collect::<Vec<_>>().join(", "),
        seed = a.seed,
        gravities = gravities.join(", "),
        h = granseg_theory::number_text(lab.h),
        warmup = sampling.warmup,
        sample = sampling.sample,
        amplitude = granseg_theory::number_text(lab.amplitude),
        hot_f = granseg_theory::number_text(lab.hot_frequency),
        cold_f = granseg_theory::number_text(lab.cold_frequency),
    )
}

/// The Γ/g values of the simulation: zero gravity, the paper's drive, then the asked ones,
/// from the weakest gravity to the strongest.
fn gammas(lab: &Lab, paper: f64, asked: &[f64]) -> Result<Vec<f64>> {
    if asked.len() > MOST_GAMMAS {
        return Err(UsageError(format!(
            "--gamma-over-g holds {} values, above the {MOST_GAMMAS} one simulation takes",
            asked.len()
        ))
        .into());
    }
    let least = lab.least_gamma();
    let why = format!("[{least:.4}, inf): h/(20 A), where gravity reaches the engine's bound |g| <= 20/h");
    if let Some(bad) = asked.iter().find(|&&g| !(g.is_finite() && g >= least)) {
        return Err(UsageError(format!("--gamma-over-g = {bad} is outside the allowed range {why}")).into());
    }
    if paper < least {
        return Err(UsageError(format!(
            "--frequency = {:.6} Hz gives Gamma/g = {paper:.4}, outside the allowed range {why}",
            lab.frequency_hz(paper)
        ))
        .into());
    }
    let mut all: Vec<f64> = asked.iter().copied().chain([paper, f64::INFINITY]).collect();
    all.sort_by(|a, b| b.total_cmp(a));
    all.dedup();
    Ok(all)
}

/// The theory's Case I values for the impurity (VGK14 eqs. Lrel and GRAVITY.md eq. 5).
#[derive(Debug, Clone, Copy)]
struct Theory {
    chi: f64,
    lambda: f64,
    lambda_p: f64,
}

impl Theory {
    fn new(alpha: f64, alpha0: f64, mu: f64, omega: f64) -> Result<Self> {
        let m = Mechanics::new(alpha, alpha0, mu, omega, Dim::Three).map_err(|e| UsageError(format!("--{e}")))?;
        let chi = chi(&m, Case::I)?;
        Ok(Theory {
            chi,
            lambda: lambda_at(&m, chi),
            lambda_p: barodiffusion_at(&m, chi),
        })
    }
}

/// One simulated point, read back from its folder.
struct Point {
    case: &'static str,
    gamma: f64,
    /// In T/(mλ).
    gravity: f64,
    profile: Profile,
    /// The measured Λ (fitted against ln T, VGK14 eq. Lambda) and its blocking error.
    lambda: Option<(f64, f64)>,
    summary: Option<Summary>,
    /// Why it has no bulk to analyse.
    not_analysed: Option<String>,
}

/// A point's profiles (reduced units).
struct Profile {
    y: Vec<f64>,
    n: Vec<f64>,
    t: Vec<f64>,
    n0: Vec<f64>,
    in_bulk: Vec<f64>,
}

impl Profile {
    fn read(path: &Path) -> Result<Self> {
        let f = ProfilesFile::read(path)?;
        let bins = f.column("y")?.len();
        Ok(Profile {
            y: f.column("y")?,
            n: f.column("n")?,
            t: f.column("T")?,
            n0: f.column("n0")?,
            in_bulk: f.column(IN_BULK).unwrap_or_else(|_| vec![0.0; bins]),
        })
    }
}

/// What the theory says of a point's bulk, from its measured n(y) and T(y).
struct Judged {
    fractions: BulkFractions,
    /// s_p: the least-squares slope of ln p against ln T over the bulk.
    pressure_slope: f64,
    /// The measured Λ (fitted against ln T, VGK14 eq. Lambda) and its error.
    lambda: Option<(f64, f64)>,
    /// Λ with the pressure term taken out: Λ_fit − Λ_p s_p.
    lambda_thermal: Option<f64>,
    /// What the theory says the fit gives under gravity: Λ + Λ_p s_p.
    lambda_apparent: f64,
    /// The gravity term over the thermal one in the fit: |Λ_p s_p / Λ|.
    gravity_share: f64,
}

/// The theory beside a point: its pressure is the hydrostatic one of the measured T(y),
/// ln p = −g ∫dy/T (GRAVITY.md eq. 3), uniform without gravity. The least-squares fit of a
/// bulk's ln(n0/n) against ln T is linear in its data: with ln(n0/n) = c − Λ ln T − Λ_p ln p,
/// it gives −(Λ + Λ_p s_p).
fn judge(p: &Point, theory: &Theory) -> Option<Judged> {
    let pressure = hydrostatic_pressure(&p.profile.y, &p.profile.t, p.gravity);
    let fractions = BulkFractions::new(
        &p.profile.n,
        &p.profile.t,
        &pressure,
        &p.profile.n0,
        &p.profile.in_bulk,
        theory.lambda,
        theory.lambda_p,
    )?;
    let ln_t: Vec<f64> = fractions.bins.iter().map(|&i| p.profile.t[i].ln()).collect();
    let ln_p: Vec<f64> = fractions.pressure.iter().map(|p| p.ln()).collect();
    let pressure_slope = fit_line(&ln_t, &ln_p).0;
    let lambda = p.lambda;
    let correction = theory.lambda_p * pressure_slope;
    Some(Judged {
        fractions,
        pressure_slope,
        lambda_thermal: lambda.map(|(l, _)| l - correction),
        lambda,
        lambda_apparent: theory.lambda + correction,
        gravity_share: (correction / theory.lambda).abs(),
    })
}

/// The Γ/g at which gravity's term is `NEGLIGIBLE` of the thermal one for an impurity, from a
/// zero-gravity bulk: there ln p = −g ∫dy/T (GRAVITY.md eq. 3) makes s_p = g c with c the
/// slope of −∫dy/T against ln T, so the share |Λ_p s_p/Λ| falls as 1/(Γ/g).
fn negligible_gamma(lab: &Lab, zero_g: &Point, theory: &Theory) -> Option<f64> {
    let bins: Vec<usize> = (0..zero_g.profile.y.len())
        .filter(|&i| zero_g.profile.in_bulk[i] == 1.0)
        .collect();
    if bins.len() < 2 {
        return None;
    }
    let y: Vec<f64> = bins.iter().map(|&i| zero_g.profile.y[i]).collect();
    let t: Vec<f64> = bins.iter().map(|&i| zero_g.profile.t[i]).collect();
    let ln_p = hydrostatic_pressure(&y, &t, 1.0);
    let ln_p: Vec<f64> = ln_p.iter().map(|p| p.ln()).collect();
    let ln_t: Vec<f64> = t.iter().map(|t| t.ln()).collect();
    let c = fit_line(&ln_t, &ln_p).0;
    // |Λ_p c g/Λ| = NEGLIGIBLE with g = 1/(A Γ/g).
    Some((theory.lambda_p * c / theory.lambda).abs() / (NEGLIGIBLE * lab.amplitude))
}

/// The units line of the simulation's tables.
fn units(lab: &Lab) -> String {
    format!(
        "reduced: lengths in the mean free path lambda = {:.6e} m, temperatures in m (A omega)^2 of each point's hot \
         plate, densities in units of the balls' mean density {:.6e} m^-3 (the impurities not counted), gravity in \
         T/(m lambda); SI: z in m above the hot \
         plate's lowest position, T/m in (m/s)^2, n in m^-3, f in Hz",
        lab.lambda, lab.density
    )
}

pub fn run(e: &Estimate, amplitude: f64, frequency: f64, g: f64, a: &SimulateArgs) -> Result<()> {
    for (name, v) in [
        ("hot-restitution", a.hot_restitution),
        ("cold-restitution", a.cold_restitution),
        ("cold-frequency-ratio", a.cold_frequency_ratio),
    ] {
        if !(v > 0.0 && v <= 1.0) {
            return Err(UsageError(format!("--{name} = {v} is outside the allowed range (0, 1]")).into());
        }
    }
    let lab = Lab::new(e, a, amplitude, g)?;
    let paper = amplitude * (2.0 * PI * frequency).powi(2) / g;
    let gammas = gammas(&lab, paper, &a.gamma_over_g)?;
    let theory = Theory::new(e.alpha, a.alpha0.unwrap_or(e.alpha), a.mu, a.omega)?;
    let masses = Answer::masses(e, a)?;
    let sampling = if a.quick { QUICK } else { FULL };
    let text = sweep_text(&lab, e, a, &gammas, &sampling);
    let file = SweepFile::from_toml(&text).map_err(|err| UsageError(format!("the simulation's input: {err}")))?;
    let points = file
        .points()
        .map_err(|err| UsageError(format!("the simulation's input: {err}")))?;
    let out = &a.out;
    let dir = out.join("sweep");
    sweep::refuse_other_versions(&points, &dir).map_err(|err| UsageError(err.0))?;
    crate::output::create_out(out)?;
    write_atomically(&out.join("experiment.toml"), |w| w.write_all(text.as_bytes()))?;
    eprintln!(
        "[granseg] experiment: {} MD points ({} balls, {} impurities each, 2 replicas) in {}",
        points.len(),
        lab.balls,
        lab.impurities,
        dir.display()
    );
    let progress = crate::points::Points::new(
        points.len(),
        a.jobs,
        false,
        "experiment point",
        crate::interrupt::Stop::install(crate::interrupt::SWEEP_KEPT)?,
    );
    let report = sweep::execute(
        &points,
        &dir,
        SweepOptions {
            jobs: a.jobs,
            shard: None,
            skip_merge: false,
        },
        &progress,
    )
    .map_err(crate::sweep_cmd::execute_error);
    progress.finish();
    let report = report?;
    if report.stopped > 0 {
        return Err(crate::Interrupted(format!(
            "interrupted: {} of {} points stopped or not started; the points in flight keep their checkpoints, and \
             the same command goes on from them",
            report.stopped,
            points.len()
        ))
        .into());
    }
    let observed: Vec<Point> = points
        .iter()
        .zip(report.summaries)
        .filter_map(|(p, summary)| {
            let folder = sweep::point_folder(p, &dir);
            let profile = Profile::read(&folder.join(granseg_core::output::PROFILES)).ok()?;
            Some(Point {
                case: p.params.case.name(),
                gamma: lab.gamma(p.params.gravity),
                gravity: p.params.gravity,
                profile,
                lambda: summary
                    .as_ref()
                    .and_then(|s| Some((s.lambda?, s.lambda_err.unwrap_or(f64::NAN)))),
                summary,
                not_analysed: sweep::not_analysed(p, &dir),
            })
        })
        .collect();
    for failure in &report.failures {
        eprintln!("warning: {failure}");
    }
    let judged: Vec<Option<Judged>> = observed.iter().map(|p| judge(p, &theory)).collect();
    let answer = Answer::new(&lab, &observed, &masses);
    let table = lab_table(&lab, &observed, &judged, &theory);
    write_atomically(&out.join("lab.csv"), |w| {
        table.write(w, Format::Csv, &crate::command_line(), &units(&lab))
    })?;
    write_profiles(out, &lab, &observed, &judged)?;
    write_summary(out, &lab, &observed, &judged, &theory, &answer, &gammas)?;
    write_figures(out, &lab, &observed, &judged, &theory, (paper, a.mu))?;
    print(&lab, &table, &theory, &answer, out)?;
    if !report.failures.is_empty() && observed.len() < points.len() {
        return Err(anyhow::anyhow!(
            "{} of {} points failed (above); the others are in {}",
            points.len() - observed.len(),
            points.len(),
            out.display()
        ));
    }
    Ok(())
}

/// At what Γ/g gravity's term falls to `NEGLIGIBLE` of the thermal one, for the simulated
/// impurity and for VGK14 Fig. 2's two masses, from each case's zero-gravity temperature
/// profile.
struct Answer {
    rows: Vec<AnswerRow>,
}

struct AnswerRow {
    case: &'static str,
    mu: f64,
    theory: Theory,
    gamma: Option<f64>,
    frequency_hz: Option<f64>,
}

impl Answer {
    /// The theory of the simulated impurity and of VGK14 Fig. 2's μ = 1/2 and 2 (Case I's
    /// for both cases: the walls-only state has no theory of its own, and Case I's is the
    /// reference).
    fn masses(e: &Estimate, a: &SimulateArgs) -> Result<Vec<(f64, Theory)>> {
        let mut mus = vec![a.mu];
        mus.extend([0.5, 2.0].into_iter().filter(|&m| m != a.mu));
        mus.into_iter()
            .map(|mu| Ok((mu, Theory::new(e.alpha, a.alpha0.unwrap_or(e.alpha), mu, a.omega)?)))
            .collect()
    }

    fn new(lab: &Lab, observed: &[Point], masses: &[(f64, Theory)]) -> Self {
        let mut rows = Vec::new();
        for zero_g in observed.iter().filter(|p| p.gamma.is_infinite()) {
            for &(mu, theory) in masses {
                let gamma = negligible_gamma(lab, zero_g, &theory);
                rows.push(AnswerRow {
                    case: zero_g.case,
                    mu,
                    theory,
                    gamma,
                    frequency_hz: gamma.map(|g| lab.frequency_hz(g)),
                });
            }
        }
        Answer { rows }
    }
}

/// The height above the hot plate's lowest position, in m.
fn height_si(lab: &Lab, y: f64) -> f64 {
    (y + 0.5 * lab.h) * lab.lambda
}

/// lab.csv: one row per point.
fn lab_table(lab: &Lab, observed: &[Point], judged: &[Option<Judged>], theory: &Theory) -> Table {
    let mut t = Table::new(
        "the simulated laboratory set-up, one row per point: plates' temperatures (measured next to their strokes), \
         chi and Lambda of the bulk (Lambda fitted against ln T, VGK14 eq. Lambda), the pressure term s_p = slope of ln p \
         against ln T over the bulk, Lambda_thermal = Lambda - Lambda_p s_p, the theory's (Case I) Lambda and \
         Lambda + Lambda_p s_p, and gravity's share |Lambda_p s_p / Lambda|",
        vec![
            "case",
            "gamma_over_g",
            "frequency_hz",
            "cold_frequency_hz",
            "gravity",
            "speed_unit_m_s",
            "t_hot",
            "t_cold",
            "plate_ratio",
            "bulk_bins",
            "chi",
            "chi_err",
            "chi_theory",
            "lambda",
            "lambda_err",
            "lambda_theory",
            "lambda_p",
            "pressure_slope",
            "lambda_thermal",
            "lambda_apparent_theory",
            "gravity_share",
            "not_analysed",
        ],
    );
    for (p, j) in observed.iter().zip(judged) {
        let s = p.summary.as_ref();
        let plates = s.and_then(|s| s.plates);
        let (t_hot, t_cold) = match plates {
            Some(pl) => (pl.bottom, pl.top),
            None => edge_temperatures(&p.profile, lab),
        };
        // Without gravity (Γ/g = ∞) the frequency and the speed unit are not set: null.
        let f = lab.frequency_hz(p.gamma);
        t.push(vec![
            p.case.into(),
            p.gamma.into(),
            f.into(),
            Cell::from(f * lab.cold_frequency / lab.hot_frequency),
            lab.gravity(p.gamma).into(),
            lab.speed(p.gamma).into(),
            t_hot.into(),
            t_cold.into(),
            Cell::from(t_hot / t_cold),
            Cell::Int(j.as_ref().map_or(0, |j| j.fractions.bins.len() as i64)),
            s.and_then(|s| s.chi).into(),
            s.and_then(|s| s.chi_err).into(),
            theory.chi.into(),
            j.as_ref().and_then(|j| j.lambda).map(|l| l.0).into(),
            j.as_ref().and_then(|j| j.lambda).map(|l| l.1).into(),
            theory.lambda.into(),
            theory.lambda_p.into(),
            j.as_ref().map(|j| j.pressure_slope).into(),
            j.as_ref().and_then(|j| j.lambda_thermal).into(),
            j.as_ref().map(|j| j.lambda_apparent).into(),
            j.as_ref().map(|j| j.gravity_share).into(),
            p.not_analysed.as_deref().unwrap_or("").into(),
        ]);
    }
    t
}

/// T of the first and the last bin wholly beyond the plates' strokes, for a point without a
/// summary.
fn edge_temperatures(p: &Profile, lab: &Lab) -> (f64, f64) {
    let stroke = 2.0 * lab.amplitude;
    let [first, last] = granseg_core::analysis::beyond_strokes(&p.y, lab.h, [stroke; 2]);
    (p.t[first], p.t[last])
}

fn write_profiles(out: &Path, lab: &Lab, observed: &[Point], judged: &[Option<Judged>]) -> Result<()> {
    let mut t = Table::new(
        "the simulated laboratory set-up's profiles, one row per point and bin: gas density, temperature and the \
         impurity fraction n0/n (divided by its bulk mean), beside the theory's n0/n from the measured T(y) with the \
         hydrostatic pressure ln p = -g int dy/T and without the pressure term (docs/theory/GRAVITY.md eqs. 3, 6; \
         bulk bins only)",
        vec![
            "case",
            "gamma_over_g",
            "y",
            "z_m",
            "n",
            "n_per_m3",
            "T",
            "T_over_m_m2_s2",
            "n0_over_n",
            "theory",
            "theory_no_gravity",
            "in_bulk",
        ],
    );
    for (p, j) in observed.iter().zip(judged) {
        // Infinite without gravity: no SI temperature (null).
        let speed2 = lab.speed(p.gamma).powi(2);
        // n0/n over its mean over the bulk (Σn0/Σn there), or over the box without a bulk.
        let bins: Vec<usize> = match j {
            Some(j) => j.fractions.bins.clone(),
            None => (0..p.profile.y.len()).collect(),
        };
        let global =
            bins.iter().map(|&i| p.profile.n0[i]).sum::<f64>() / bins.iter().map(|&i| p.profile.n[i]).sum::<f64>();
        for i in 0..p.profile.y.len() {
            let k = j.as_ref().and_then(|j| j.fractions.bins.iter().position(|&b| b == i));
            let pick = |f: fn(&BulkFractions) -> &Vec<f64>| -> Cell {
                match (j, k) {
                    (Some(j), Some(k)) => f(&j.fractions)[k].into(),
                    _ => Cell::Null,
                }
            };
            t.push(vec![
                p.case.into(),
                p.gamma.into(),
                p.profile.y[i].into(),
                height_si(lab, p.profile.y[i]).into(),
                p.profile.n[i].into(),
                Cell::from(p.profile.n[i] * lab.density),
                p.profile.t[i].into(),
                Cell::from(p.profile.t[i] * speed2),
                Cell::from(p.profile.n0[i] / p.profile.n[i] / global),
                pick(|f| &f.theory),
                pick(|f| &f.theory_no_gravity),
                Cell::Int(p.profile.in_bulk[i] as i64),
            ]);
        }
    }
    write_atomically(&out.join("profiles.csv"), |w| {
        t.write(w, Format::Csv, &crate::command_line(), &units(lab))
    })?;
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn write_summary(
    out: &Path,
    lab: &Lab,
    observed: &[Point],
    judged: &[Option<Judged>],
    theory: &Theory,
    answer: &Answer,
    gammas: &[f64],
) -> Result<()> {
    let points: Vec<_> = observed
        .iter()
        .zip(judged)
        .map(|(p, j)| {
            json!({
                "case": p.case,
                "gamma_over_g": p.gamma.is_finite().then_some(p.gamma),
                "frequency_hz": p.gamma.is_finite().then(|| lab.frequency_hz(p.gamma)),
                "gravity": lab.gravity(p.gamma),
                "plates": p.summary.as_ref().and_then(|s| s.plates).map(|pl| json!({
                    "t_hot": pl.bottom, "t_cold": pl.top, "bulk_ratio": pl.bulk_ratio
                })),
                "chi": p.summary.as_ref().and_then(|s| s.chi),
                "chi_err": p.summary.as_ref().and_then(|s| s.chi_err),
                "lambda": j.as_ref().and_then(|j| j.lambda).map(|l| l.0),
                "lambda_err": j.as_ref().and_then(|j| j.lambda).map(|l| l.1),
                "local_lambda": p.summary.as_ref().map(|s| &s.local_lambda),
                "pressure_slope": j.as_ref().map(|j| j.pressure_slope),
                "lambda_thermal": j.as_ref().and_then(|j| j.lambda_thermal),
                "lambda_apparent_theory": j.as_ref().map(|j| j.lambda_apparent),
                "gravity_share": j.as_ref().map(|j| j.gravity_share),
                "pyy_spread": p.summary.as_ref().map(|s| s.uniformity.pyy.spread),
                "pyy_flat": p.summary.as_ref().and_then(|s| s.uniformity.pyy.flat),
                "not_analysed": p.not_analysed,
                "warnings": p.summary.as_ref().map(|s| &s.warnings),
            })
        })
        .collect();
    let answers: Vec<_> = answer
        .rows
        .iter()
        .map(|r| {
            json!({
                "case": r.case, "mu": r.mu, "chi": r.theory.chi, "lambda": r.theory.lambda,
                "lambda_p": r.theory.lambda_p, "gamma_over_g": r.gamma, "frequency_hz": r.frequency_hz,
            })
        })
        .collect();
    let doc = json!({
        "granseg_version": env!("CARGO_PKG_VERSION"),
        "command": crate::command_line(),
        "units": units(lab),
        "balls": lab.balls,
        "impurities": lab.impurities,
        "h": lab.h,
        "amplitude": lab.amplitude,
        "hot_frequency": lab.hot_frequency,
        "cold_frequency": lab.cold_frequency,
        "gamma_over_g": gammas.iter().map(|g| g.is_finite().then_some(*g)).collect::<Vec<_>>(),
        "theory": {"case": "I", "chi": theory.chi, "lambda": theory.lambda, "lambda_p": theory.lambda_p},
        "points": points,
        "negligible_gravity": {
            "share": NEGLIGIBLE,
            "how": "gravity's term |Lambda_p s_p| over the thermal |Lambda| in the fit of ln(n0/n) against ln T, \
                    with s_p = g c from the zero-gravity bulk's temperature profile (c the slope of -int dy/T against \
                    ln T): the Gamma/g at which it is 0.1",
            "rows": answers,
        },
    });
    write_atomically(&out.join("summary.json"), |w| {
        serde_json::to_writer_pretty(&mut *w, &doc)?;
        writeln!(w)
    })?;
    Ok(())
}

/// Colours of the Γ/g values, from zero gravity to the strongest.
const COLORS: [RGBColor; 7] = [
    RGBColor(0, 0, 0),
    RGBColor(0, 0, 200),
    RGBColor(0, 140, 0),
    RGBColor(200, 120, 0),
    RGBColor(200, 0, 0),
    RGBColor(140, 0, 140),
    RGBColor(100, 100, 100),
];

fn gamma_label(gamma: f64) -> String {
    if gamma.is_finite() {
        format!("Γ/g = {gamma:.0}")
    } else {
        "no gravity".into()
    }
}

/// Walls only (open) or with the white noise (filled).
fn lab_legend(_triangle: bool, filled: bool) -> String {
    if filled { "MD, Case I noise" } else { "MD, walls only" }.into()
}

fn write_figures(
    out: &Path,
    lab: &Lab,
    observed: &[Point],
    judged: &[Option<Judged>],
    theory: &Theory,
    (paper, mu): (f64, f64),
) -> Result<()> {
    let color = |gamma: f64| {
        let rank = observed.iter().filter(|p| p.case == "none" && p.gamma > gamma).count();
        COLORS[rank % COLORS.len()]
    };
    // Gas density and temperature against the height, walls only.
    for (stem, title, y_label, value) in [
        (
            "density",
            "gas density, walls only",
            "n / mean density",
            (|p: &Profile, i: usize| p.n[i]) as fn(&Profile, usize) -> f64,
        ),
        (
            "temperature",
            "gas temperature, walls only",
            "T / m(Aω)²",
            |p: &Profile, i: usize| p.t[i],
        ),
    ] {
        let lines = observed
            .iter()
            .filter(|p| p.case == "none")
            .map(|p| Line {
                series: gamma_label(p.gamma),
                label: gamma_label(p.gamma),
                color: color(p.gamma),
                dashed: false,
                points: (0..p.profile.y.len())
                    .map(|i| (height_si(lab, p.profile.y[i]) * 1e3, value(&p.profile, i)))
                    .collect(),
            })
            .collect();
        let fig = Figure {
            title: format!("The experiment of VGK14 sec. V in MD: {title}"),
            x_label: "height above the hot plate (mm)".into(),
            y_label: y_label.into(),
            x_log: false,
            lines,
            markers: vec![],
            marker_legend: lab_legend,
        };
        plot::write(&fig, &out.join(stem))?;
    }
    // n0/n over the bulk against the theory with and without gravity, one figure per Γ/g.
    for gamma in observed.iter().filter(|p| p.case == "none").map(|p| p.gamma) {
        let mut lines = Vec::new();
        let mut markers = Vec::new();
        for (p, j) in observed.iter().zip(judged).filter(|(p, _)| p.gamma == gamma) {
            let Some(j) = j else { continue };
            let noise = p.case == "I";
            let z = |k: usize| height_si(lab, p.profile.y[j.fractions.bins[k]]) * 1e3;
            let case = if noise { "Case I noise" } else { "walls only" };
            let (with, without) = if noise {
                (RGBColor(200, 0, 0), RGBColor(240, 150, 150))
            } else {
                (RGBColor(0, 0, 200), RGBColor(150, 150, 240))
            };
            let theory = |name: &str, color: RGBColor, dashed: bool, values: &[f64]| Line {
                series: format!("{name}, {case}"),
                label: format!("{name}, {case}"),
                color,
                dashed,
                points: values.iter().enumerate().map(|(k, &v)| (z(k), v)).collect(),
            };
            lines.push(theory("theory with gravity", with, false, &j.fractions.theory));
            lines.push(theory(
                "theory without gravity",
                without,
                true,
                &j.fractions.theory_no_gravity,
            ));
            markers.extend((0..j.fractions.bins.len()).map(|k| Marker {
                color: with,
                filled: noise,
                triangle: true,
                x: z(k),
                y: j.fractions.simulation[k],
                err: 0.0,
            }));
        }
        if lines.is_empty() {
            continue;
        }
        let stem = if gamma.is_finite() {
            format!("fraction_gamma_{gamma:.0}")
        } else {
            "fraction_no_gravity".into()
        };
        let fig = Figure {
            title: format!(
                "n0/n (bulk mean 1), {}{}, μ = {}",
                gamma_label(gamma),
                if gamma == paper { " (the paper's drive)" } else { "" },
                mu
            ),
            x_label: "height above the hot plate (mm)".into(),
            y_label: "n0/n".into(),
            x_log: false,
            lines,
            markers,
            marker_legend: lab_legend,
        };
        plot::write(&fig, &out.join(stem))?;
    }
    lambda_figure(out, observed, judged, theory)
}

/// The measured Λ against Γ/g (zero gravity drawn at twice the largest finite Γ/g), beside
/// the theory's Λ and its Λ + Λ_p s_p at the measured pressure slope.
fn lambda_figure(out: &Path, observed: &[Point], judged: &[Option<Judged>], theory: &Theory) -> Result<()> {
    let largest = observed
        .iter()
        .map(|p| p.gamma)
        .filter(|g| g.is_finite())
        .fold(1.0, f64::max);
    let x = |gamma: f64| if gamma.is_finite() { gamma } else { 2.0 * largest };
    let mut markers = Vec::new();
    let mut lines = Vec::new();
    for (case, color) in [("none", RGBColor(0, 0, 200)), ("I", RGBColor(200, 0, 0))] {
        let mut apparent = Vec::new();
        for (p, j) in observed.iter().zip(judged).filter(|(p, _)| p.case == case) {
            let Some(j) = j else { continue };
            if let Some((l, err)) = j.lambda {
                markers.push(Marker {
                    color,
                    filled: case == "I",
                    triangle: true,
                    x: x(p.gamma),
                    y: l,
                    err,
                });
            }
            apparent.push((x(p.gamma), j.lambda_apparent));
        }
        apparent.sort_by(|a, b| a.0.total_cmp(&b.0));
        let name = if case == "I" { "Case I noise" } else { "walls only" };
        lines.push(Line {
            series: format!("theory with gravity, {name}"),
            label: format!("theory Λ + Λp sp, {name}"),
            color,
            dashed: case == "none",
            points: apparent,
        });
    }
    let xs: Vec<f64> = lines.iter().flat_map(|l| l.points.iter().map(|p| p.0)).collect();
    let (lo, hi) = xs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
    if lo.is_finite() {
        lines.push(Line {
            series: "theory without gravity".into(),
            label: "theory Λ (Case I, no gravity)".into(),
            color: RGBColor(0, 0, 0),
            dashed: false,
            points: vec![(lo, theory.lambda), (hi, theory.lambda)],
        });
    }
    let fig = Figure {
        title: "Λ fitted against ln T, against Γ/g (rightmost: no gravity)".into(),
        x_label: "Γ/g".into(),
        y_label: "Λ".into(),
        x_log: true,
        lines,
        markers,
        marker_legend: lab_legend,
    };
    plot::write(&fig, &out.join("lambda"))
}

/// The columns of lab.csv printed at the end.
const PRINTED: [&str; 10] = [
    "case",
    "gamma_over_g",
    "frequency_hz",
    "plate_ratio",
    "bulk_bins",
    "lambda",
    "lambda_err",
    "lambda_thermal",
    "lambda_apparent_theory",
    "gravity_share",
];

fn print(lab: &Lab, table: &Table, theory: &Theory, answer: &Answer, out: &Path) -> Result<()> {
    println!(
        "The experiment of VGK14 sec. V in MD: {} balls, {} impurities, h = {} mean free paths; theory (Case I): \
         chi = {:.4}, Lambda = {:.4}, Lambda_p = {:.4}",
        lab.balls, lab.impurities, lab.h, theory.chi, theory.lambda, theory.lambda_p
    );
    table
        .select(&PRINTED)
        .write(&mut std::io::stdout().lock(), Format::Table, "", "")?;
    for r in &answer.rows {
        match (r.gamma, r.frequency_hz) {
            (Some(g), Some(f)) => println!(
                "gravity's term is {:.0}% of the thermal one at Gamma/g = {g:.0} (f = {f:.0} Hz at A = {} m): mu = {}, \
                 {} temperature profile",
                100.0 * NEGLIGIBLE,
                lab.amplitude_si,
                r.mu,
                if r.case == "I" { "Case I noise" } else { "walls only" }
            ),
            _ => println!(
                "mu = {}, case {}: no zero-gravity bulk to judge gravity's share from",
                r.mu, r.case
            ),
        }
    }
    println!(
        "wrote {0}/lab.csv, {0}/profiles.csv, {0}/summary.json, the figures and {0}/experiment.toml",
        out.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::{estimate, ExperimentArgs};
    use clap::Parser;

    #[derive(Parser)]
    struct Command {
        #[command(flatten)]
        args: ExperimentArgs,
    }

    fn paper() -> (Estimate, Lab) {
        let a = Command::parse_from(["experiment", "--simulate"]).args;
        let e = estimate(&a).unwrap();
        let lab = Lab::new(&e, &a.sim, a.amplitude, a.g).unwrap();
        (e, lab)
    }

    #[test]
    fn the_reduced_drive_is_the_lab_drive() {
        let (e, lab) = paper();
        // The hot plate's peak speed 2πfA, in λ per mean free time λ/√(8T/(πm)) with
        // T = m(Aω)², is Aω/√(8T/(πm)) = 1/√(8/π).
        let peak = 2.0 * PI * lab.hot_frequency * lab.amplitude;
        assert!((peak * mean_speed() - 1.0).abs() < 1e-12, "{peak}");
        // At f = 80 Hz, A = 1 mm: Γ/g = Aω²/g and gravity g λ/(Aω)², from the SI numbers.
        let omega = 2.0 * PI * 80.0;
        let gamma = 1e-3 * omega * omega / 9.81;
        let g = 9.81 * e.lambda_exact / (1e-3 * omega).powi(2);
        assert!((lab.gravity(gamma) / g - 1.0).abs() < 1e-12);
        assert!((lab.frequency_hz(gamma) / 80.0 - 1.0).abs() < 1e-12);
        assert!((lab.speed(gamma) / (1e-3 * omega) - 1.0).abs() < 1e-12);
        assert!((lab.gamma(lab.gravity(gamma)) / gamma - 1.0).abs() < 1e-12);
        // The box (h/2) x (h/2) x h of sec. V holds the balls at the mean density, to one ball.
        let volume = lab.balls as f64 / lab.density;
        let expected = e.height_exact.powi(3) / 4.0;
        assert!(
            (volume / expected - 1.0).abs() < 1.0 / lab.balls as f64,
            "{volume} {expected}"
        );
        assert!((lab.h - 10.0).abs() < 1e-12 && lab.impurities == (0.04 * lab.balls as f64).round() as u64);
    }

    #[test]
    fn the_example_is_what_the_command_writes() {
        let a = Command::parse_from(["experiment", "--simulate"]).args;
        let (e, lab) = paper();
        let paper = a.amplitude * (2.0 * PI * a.frequency).powi(2) / a.g;
        let text = sweep_text(
            &lab,
            &e,
            &a.sim,
            &gammas(&lab, paper, &a.sim.gamma_over_g).unwrap(),
            &FULL,
        );
        assert_eq!(text, include_str!("../../../examples/experiment_sec_V.toml"));
        assert!(SweepFile::from_toml(&text).unwrap().points().unwrap().len() == 12);
    }

    #[test]
    fn gravity_beyond_the_engines_bound_is_refused() {
        let (_, lab) = paper();
        let least = lab.least_gamma();
        assert!((lab.gravity(least) - 20.0 / lab.h).abs() < 1e-12);
        let e = gammas(&lab, 25.0, &[0.5 * least]).unwrap_err().to_string();
        assert!(e.contains("outside the allowed range") && e.contains("h/(20 A)"), "{e}");
        let all = gammas(&lab, 25.0, &[100.0, 25.0]).unwrap();
        assert_eq!(all, vec![f64::INFINITY, 100.0, 25.0]);
    }

    /// A profile that the theory with gravity makes, in a temperature gradient: T(y) given,
    /// p hydrostatic, n = p/T, n0/n = T^−Λ p^−Λp.
    fn theory_point(lab: &Lab, theory: &Theory, gravity: f64) -> Point {
        let y: Vec<f64> = (0..40).map(|i| -4.875 + 0.25 * f64::from(i)).collect();
        let t: Vec<f64> = y.iter().map(|y| (3.0 - 0.18 * y).powf(2.0 / 3.0)).collect();
        let p = hydrostatic_pressure(&y, &t, gravity);
        let n: Vec<f64> = p.iter().zip(&t).map(|(p, t)| p / t).collect();
        let n0: Vec<f64> = (0..y.len())
            .map(|i| n[i] * t[i].powf(-theory.lambda) * p[i].powf(-theory.lambda_p))
            .collect();
        let in_bulk: Vec<f64> = y.iter().map(|y| f64::from(u8::from(y.abs() < 3.0))).collect();
        // Λ as the run's analysis fits it: minus the slope of ln(n0/n) against ln T, bulk only.
        let bulk: Vec<usize> = (0..y.len()).filter(|&i| in_bulk[i] == 1.0).collect();
        let ln_t: Vec<f64> = bulk.iter().map(|&i| t[i].ln()).collect();
        let ln_f: Vec<f64> = bulk.iter().map(|&i| (n0[i] / n[i]).ln()).collect();
        let fitted = -fit_line(&ln_t, &ln_f).0;
        Point {
            case: "I",
            gamma: lab.gamma(gravity),
            gravity,
            profile: Profile { y, n, t, n0, in_bulk },
            lambda: Some((fitted, 0.01)),
            summary: None,
            not_analysed: None,
        }
    }

    #[test]
    fn the_fit_splits_into_the_thermal_and_the_pressure_terms() {
        let (_, lab) = paper();
        let theory = Theory::new(0.95, 0.95, 2.0, 1.0).unwrap();
        let (g, zero) = (0.2, theory_point(&lab, &theory, 0.0));
        let point = theory_point(&lab, &theory, g);
        let j = judge(&point, &theory).unwrap();
        // The profile is the theory's: taking the pressure term out of the fit gives Λ, and the
        // theory's n0/n with gravity is the profile's, bin by bin.
        assert!((j.lambda_thermal.unwrap() - theory.lambda).abs() < 1e-12);
        assert!((j.lambda.unwrap().0 - j.lambda_apparent).abs() < 1e-12);
        for (sim, th) in j.fractions.simulation.iter().zip(&j.fractions.theory) {
            assert!((sim / th - 1.0).abs() < 1e-12);
        }
        assert!(
            j.gravity_share > 1.0,
            "g = 0.2 in a gradient this weak: {}",
            j.gravity_share
        );
        // Without gravity there is no pressure term.
        let j0 = judge(&zero, &theory).unwrap();
        assert_eq!((j0.pressure_slope, j0.gravity_share), (0.0, 0.0));
        // The share falls as 1/(Γ/g) on the same T(y): negligible_gamma's Γ/g is where it is 10%.
        let negligible = negligible_gamma(&lab, &zero, &theory).unwrap();
        let share = NEGLIGIBLE * negligible / point.gamma;
        assert!(
            (j.gravity_share / share - 1.0).abs() < 1e-9,
            "{} {share}",
            j.gravity_share
        );
    }
}
