//! From sums to physics: profiles, the bulk region, χ and Λ with error bars, and the
//! uniformity checks of the uniform-heat-flux state (q_y and P_yy constant, P_xy constant in
//! Case II).
//!
//! Definitions (reduced units of [`crate::UNITS`]):
//! - bulk: bins whose centres are more than `bulk_exclusion` *local* mean free paths from
//!   each wall (λ_local = λ̄ n̄/n at the wall bin; FORMULAS.md sec. 8: the hot-side Knudsen
//!   layer is thicker);
//! - χ = Σ n0 T0 / Σ n0 T over the bulk bins;
//! - Λ from the least-squares slope of ln(n0/n) against ln T over the bulk bins (VGK14 eq.
//!   Lambda: ln(n0/n) = c − Λ ln T);
//! - statistical errors: the standard error of χ and Λ over the blocks of all replicas;
//!   the paper's error bar |Λ_bulk − Λ_whole| is reported beside it;
//! - spreads: standard deviation over the bulk bins divided by the magnitude of the mean;
//!   beside each, its noise: the spread that the bins' statistical errors alone would give
//!   (the rms standard error of their departures from the bulk mean, over the magnitude of
//!   the mean, from the largest blocking batches), so a spread well above its noise is a
//!   profile that is not flat.

pub use crate::moments::BulkMoments;
use crate::moments::TracerMoments;
use crate::sampler::Block;
use granseg_theory::Dim;
use std::fmt;

/// One bin of the time-averaged profiles.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BinProfile {
    pub y: f64,
    pub n: f64,
    pub u_x: f64,
    pub temperature: f64,
    pub p_xx: f64,
    pub p_yy: f64,
    pub p_zz: f64,
    pub p_xy: f64,
    /// Heat flux from the sampled moments (mid-flight velocities).
    pub q_y_sampled: f64,
    /// Heat flux from the exact plane crossings, averaged over the bin's two planes.
    pub q_y: f64,
    /// P_yy from the y-momentum crossing flux.
    pub p_yy_flux: f64,
    /// P_xy from the x-momentum crossing flux.
    pub p_xy_flux: f64,
    /// g times the gas's mass per unit area between the bottom wall and the bin's centre:
    /// under gravity the momentum balance keeps P_yy + this uniform (0 without gravity).
    pub weight_below: f64,
    /// Local cooling rate ζ (energy lost per unit volume and time over (d/2) n T).
    pub cooling_rate: f64,
    /// Local forcing rate (energy injected per unit volume and time over (d/2) n T).
    pub forcing_rate: f64,
    /// Local exchange rate: the energy the gas loses to the impurities in their collisions,
    /// per unit volume and time over (d/2) n T (MD; zero in DSMC's Boltzmann–Lorentz gas).
    /// In Case I the noise makes good cooling and exchange together.
    pub exchange_rate: f64,
    /// ζ/ν with ν = n σ^{d−1} √(2T/m): compare with the theory's ζ*.
    pub zeta_star: f64,
    pub n0: f64,
    pub u0_x: f64,
    pub t0: f64,
    pub chi: f64,
    /// The gas's heat flux along x from the sampled moments (n̄ T−^{3/2} units; nonzero under
    /// shear).
    pub q_x: f64,
    /// The impurity's pressure tensor per impurity, P0_ij/n0 = m0⟨V_i V_j⟩ with V its velocity
    /// relative to the gas's local flow (T− units; P0*_ij = this over the gas's T).
    pub p0_xx: f64,
    pub p0_yy: f64,
    pub p0_zz: f64,
    pub p0_xy: f64,
    /// The impurity's heat flux per impurity, q0_k/n0 = (m0/2)⟨V² V_k⟩, V relative to the
    /// gas's flow (T−^{3/2} units).
    pub q0_x: f64,
    pub q0_y: f64,
}

/// What the analysis found.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    pub profiles: Vec<BinProfile>,
    pub bulk: Bulk,
    pub chi: f64,
    pub chi_err: f64,
    pub lambda: f64,
    pub lambda_err: f64,
    pub lambda_whole: f64,
    pub heat_flux: Spread,
    pub p_yy: Spread,
    pub p_xy: Spread,
    /// Reduced shear rate a* = (∂u_x/∂y)/ν from the bulk fit of u_x against ∫ν dy.
    pub a_star: f64,
    /// Bulk mean of the local ζ*.
    pub zeta_star: f64,
    /// Slope of T^{3/2} against y in the bulk and its rms relative residual.
    pub t32_slope: f64,
    pub t32_residual: f64,
    /// χ and Λ for other bulk exclusions: (exclusion, χ, Λ).
    pub sensitivity: Vec<(f64, f64, f64)>,
    /// Λ from fits over windows of the bulk: (window centre, Λ).
    pub local_lambda: Vec<(f64, f64)>,
    /// Blocks that entered the error estimate.
    pub blocks_used: usize,
    /// The bulk's pressure tensors and heat fluxes of the gas and of the impurity.
    pub moments: BulkMoments,
}

/// The bulk region.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bulk {
    pub exclusion: f64,
    pub y_min: f64,
    pub y_max: f64,
    pub first: usize,
    pub last: usize,
}

/// Mean and relative spread of a profile over the bulk, and the spread its noise alone would
/// give (NaN: too few blocks to tell).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spread {
    pub mean: f64,
    pub spread: f64,
    /// √(mean over the bulk bins of σ_i²)/|mean|, σ_i the standard error of bin i's departure
    /// from the bulk mean: a flat profile's expected spread.
    pub noise: f64,
}

impl Spread {
    /// Whether the spread is both above `least` and more than three times its noise: a
    /// profile that is not flat, beyond what the run's statistics explain. `None` for a
    /// spread above `least` whose noise is unknown (fewer than 4 batches of blocks).
    pub fn not_flat(&self, least: f64) -> Option<bool> {
        if self.spread.is_nan() || self.spread <= least {
            Some(false)
        } else if self.noise.is_finite() {
            Some(self.spread > 3.0 * self.noise)
        } else {
            None
        }
    }
}

/// The fewest bins a bulk region may hold (a line fit with a spread).
pub const MIN_BULK_BINS: usize = 4;

/// Why a profile could not be analysed.
#[derive(Debug, Clone, PartialEq)]
pub enum AnalysisError {
    /// The bulk region holds too few bins.
    ThinBulk { exclusion: f64, bins: usize },
    /// A bulk bin saw no particle.
    EmptyBin { y: f64 },
}

impl fmt::Display for AnalysisError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AnalysisError::ThinBulk { exclusion, bins: 0 } => write!(
                f,
                "the bulk region (excluding {exclusion} local mean free paths at each wall) holds 0 bins: \
                 no bulk, a result of the state (the gas by the walls is so thin that their exclusion spans \
                 the slab), not of the run's length; a lower output.bulk_exclusion analyses it anyway"
            ),
            AnalysisError::ThinBulk { exclusion, bins } => write!(
                f,
                "the bulk region (excluding {exclusion} local mean free paths at each wall) holds {bins} bins; \
                 at least {MIN_BULK_BINS} are needed: sample longer (the walls' densities set the exclusion), \
                 lower output.bulk_exclusion, or raise geometry.h or output.bins"
            ),
            AnalysisError::EmptyBin { y } => write!(
                f,
                "the bin at y = {y} saw no gas or impurity particle: sample longer or use more particles"
            ),
        }
    }
}

impl std::error::Error for AnalysisError {}

/// Per-run constants the analysis needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Context {
    pub dim: Dim,
    /// Impurity mass ratio μ (for T0).
    pub mu: f64,
    pub bulk_exclusion: f64,
    /// The acceleration along −y (`geometry.gravity`).
    pub gravity: f64,
    /// How far the walls reach into the slab, bottom and top, in λ̄: vibrating plates'
    /// strokes (0 for fixed walls).
    pub strokes: [f64; 2],
}

/// The profiles of one block (or of the merged blocks).
pub fn profiles(block: &Block, ctx: &Context) -> Vec<BinProfile> {
    let g = block.geometry;
    let d = ctx.dim.d();
    let width = g.width();
    let rate_norm = 1.0 / (width * block.time.max(f64::MIN_POSITIVE));
    let plane_flux = |k: usize, q: usize| block.planes[k][q] / block.time.max(f64::MIN_POSITIVE);
    let density = |b: usize| block.gas[b][0] / block.gas_particle_snapshots * g.h / width;
    let mut below = 0.0;
    (0..g.bins)
        .map(|b| {
            let weight_below = if ctx.gravity == 0.0 {
                0.0
            } else {
                let centre = below + 0.5 * density(b) * width;
                below += density(b) * width;
                ctx.gravity * centre
            };
            let m = &block.gas[b];
            let c = m[0].max(f64::MIN_POSITIVE);
            let n = density(b);
            let u = [m[1] / c, m[2] / c, m[3] / c];
            let mean_sq = [m[4] / c, m[5] / c, m[6] / c];
            let v2 = mean_sq[0] + mean_sq[1] + mean_sq[2];
            let u2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
            let temperature = (v2 - u2) / d;
            let vxvy = m[7] / c;
            let v2vy = m[8] / c;
            // ⟨V²V_y⟩ = ⟨v²v_y⟩ − 2Σ_i u_i⟨v_i v_y⟩ − u_y⟨v²⟩ + 2u_y u², with u_z = 0 (no flow
            // along z in either case, so ⟨v_z v_y⟩ is not accumulated).
            let uv_vy = u[0] * vxvy + u[1] * mean_sq[1];
            let q_y_sampled = 0.5 * n * (v2vy - 2.0 * uv_vy - u[1] * v2 + 2.0 * u[1] * u2);
            let uv_vx = u[0] * mean_sq[0] + u[1] * vxvy;
            let q_x = 0.5 * n * (m[9] / c - 2.0 * uv_vx - u[0] * v2 + 2.0 * u[0] * u2);
            let p_xy_flux = 0.5 * (plane_flux(b, 1) + plane_flux(b + 1, 1));
            let p_yy_flux = 0.5 * (plane_flux(b, 2) + plane_flux(b + 1, 2));
            let energy_flux = 0.5 * (plane_flux(b, 3) + plane_flux(b + 1, 3));
            let thermal = 0.5 * d * n * temperature;
            let cooling_rate = block.cooling[b] * rate_norm / thermal;
            let nu = n * ctx.dim.mean_free_path_factor() * (2.0 * temperature).sqrt();
            let im = &block.impurity[b];
            let c0 = im[0].max(f64::MIN_POSITIVE);
            let u0 = [im[1] / c0, im[2] / c0, im[3] / c0];
            let t0 = ctx.mu * (im[4] / c0 - (u0[0] * u0[0] + u0[1] * u0[1] + u0[2] * u0[2])) / d;
            let tracer = TracerMoments::about(im, [u[0], u[1]], ctx.mu);
            BinProfile {
                y: g.centre(b),
                n,
                u_x: u[0],
                temperature,
                p_xx: n * (mean_sq[0] - u[0] * u[0]),
                p_yy: n * (mean_sq[1] - u[1] * u[1]),
                p_zz: n * (mean_sq[2] - u[2] * u[2]),
                p_xy: n * (vxvy - u[0] * u[1]),
                q_y_sampled,
                q_y: energy_flux - u[0] * p_xy_flux,
                p_yy_flux,
                p_xy_flux,
                weight_below,
                cooling_rate,
                forcing_rate: block.forcing[b] * rate_norm / thermal,
                exchange_rate: block.exchange[b] * rate_norm / thermal,
                zeta_star: cooling_rate / nu,
                n0: im[0] / block.impurity_particle_snapshots * g.h / width,
                u0_x: u0[0],
                t0,
                chi: t0 / temperature,
                q_x,
                p0_xx: tracer.p[0],
                p0_yy: tracer.p[1],
                p0_zz: tracer.p[2],
                p0_xy: tracer.p[3],
                q0_x: tracer.q[0],
                q0_y: tracer.q[1],
            }
        })
        .collect()
}

/// Least-squares line through (x, y): (slope, intercept).
pub fn fit_line(x: &[f64], y: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    let slope = sxy / sxx;
    (slope, my - slope * mx)
}

fn mean_and_error(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

fn spread(values: &[f64], noise: f64) -> Spread {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
    Spread {
        mean,
        spread: var.sqrt() / mean.abs(),
        noise: noise / mean.abs(),
    }
}

/// The bulk profiles whose flatness is checked: q_y, P_yy and P_xy from the plane fluxes
/// (P_yy with the weight of the gas below, which makes it uniform under gravity too).
const FLAT: [fn(&BinProfile) -> f64; 3] = [|b| b.q_y, |b| b.p_yy_flux + b.weight_below, |b| b.p_xy_flux];

/// √(mean over the bins of σ_i²) for each profile of `FLAT`, σ_i the standard error of bin
/// i's departure from the bulk mean over the batches in `batches` (each the bulk bins of one
/// batch of blocks). The departure, not the value: the level of a whole profile goes up and
/// down from batch to batch (the pressure's most of all), which moves every bin at once and
/// leaves the spread as it is.
fn rms_errors(batches: &[Vec<BinProfile>]) -> [f64; 3] {
    FLAT.map(|quantity| {
        let departures: Vec<Vec<f64>> = batches
            .iter()
            .map(|batch| {
                let values: Vec<f64> = batch.iter().map(quantity).collect();
                let mean = values.iter().sum::<f64>() / values.len() as f64;
                values.iter().map(|v| v - mean).collect()
            })
            .collect();
        let bins = departures[0].len();
        let sum: f64 = (0..bins)
            .map(|i| {
                let values: Vec<f64> = departures.iter().map(|d| d[i]).collect();
                mean_and_error(&values).1.powi(2)
            })
            .sum();
        (sum / bins as f64).sqrt()
    })
}

/// The bulk for an exclusion of `exclusion` local mean free paths at each wall, counted from
/// the wall's farthest reach into the slab (`strokes`: vibrating plates' strokes at the bottom
/// and the top, 0 for fixed walls) with the density of the first bin wholly beyond it.
pub fn bulk(profiles: &[BinProfile], h: f64, exclusion: f64, strokes: [f64; 2]) -> Result<Bulk, AnalysisError> {
    let (lowest, highest) = (-0.5 * h + strokes[0], 0.5 * h - strokes[1]);
    let [first, last] = beyond_strokes(&centres(profiles), h, strokes);
    let (first_n, last_n) = (profiles[first].n, profiles[last].n);
    let y_min = lowest + exclusion / first_n;
    let y_max = highest - exclusion / last_n;
    let inside: Vec<usize> = (0..profiles.len())
        .filter(|&b| profiles[b].y >= y_min && profiles[b].y <= y_max)
        .collect();
    if inside.len() < MIN_BULK_BINS {
        return Err(AnalysisError::ThinBulk {
            exclusion,
            bins: inside.len(),
        });
    }
    Ok(Bulk {
        exclusion,
        y_min,
        y_max,
        first: inside[0],
        last: inside[inside.len() - 1],
    })
}

/// Of equal bins centred at `y`, the first and the last wholly beyond the walls' `strokes`
/// (the outermost bins for fixed walls): the gas's edges.
pub fn beyond_strokes(y: &[f64], h: f64, strokes: [f64; 2]) -> [usize; 2] {
    let (lowest, highest) = (-0.5 * h + strokes[0], 0.5 * h - strokes[1]);
    let half_bin = 0.5 * h / y.len() as f64;
    let first = match strokes[0] > 0.0 {
        true => y.iter().position(|y| y - half_bin >= lowest),
        false => None,
    };
    let last = match strokes[1] > 0.0 {
        true => y.iter().rposition(|y| y + half_bin <= highest),
        false => None,
    };
    [first.unwrap_or(0), last.unwrap_or(y.len() - 1)]
}

/// The bins' centres.
pub fn centres(profiles: &[BinProfile]) -> Vec<f64> {
    profiles.iter().map(|b| b.y).collect()
}

/// χ over a range of bins.
fn chi_over(p: &[BinProfile]) -> f64 {
    p.iter().map(|b| b.n0 * b.t0).sum::<f64>() / p.iter().map(|b| b.n0 * b.temperature).sum::<f64>()
}

/// Λ over a range of bins: minus the slope of ln(n0/n) against ln T.
fn lambda_over(p: &[BinProfile]) -> Result<f64, AnalysisError> {
    if let Some(b) = p.iter().find(|b| !(b.n0 > 0.0 && b.n > 0.0 && b.temperature > 0.0)) {
        return Err(AnalysisError::EmptyBin { y: b.y });
    }
    let x: Vec<f64> = p.iter().map(|b| b.temperature.ln()).collect();
    let y: Vec<f64> = p.iter().map(|b| (b.n0 / b.n).ln()).collect();
    Ok(-fit_line(&x, &y).0)
}

/// Statistical errors from blocking (`blocking_errors`).
struct BlockingErrors {
    chi: f64,
    lambda: f64,
    /// The rms standard error of the bulk bins' departures of each profile of `FLAT`, from
    /// the largest batches. Not the largest over the batch sizes: these departures are of
    /// conserved quantities' fluxes, and what a short batch's departure stores between two
    /// planes the next releases, so short batches overestimate their error (1.6x for q_y and
    /// 2.5x for P_yy in single blocks of `examples/case_I.toml`, against 1.0x and 1.2x in the
    /// largest), while averaging σ_i² over the bins makes even 4 batches enough.
    flat: [f64; 3],
    /// Blocks at the first level (single blocks).
    blocks: usize,
}

/// Statistical errors by blocking (Flyvbjerg & Petersen): the blocks of each replica, in time
/// order, are merged into batches of 1, 2, 3, ... consecutive blocks, and at each level (while
/// at least 4 batches remain) the standard error over all batches of all replicas is taken.
/// For χ and Λ the largest over the levels: the impurity profile relaxes by diffusion across
/// the slab, slowly, so consecutive blocks are correlated and the level-1 error alone would be
/// too small. For the flatness of the fluxes that of the largest batches (see
/// `BlockingErrors::flat`).
fn blocking_errors(replicas: &[Vec<Block>], bulk: &Bulk, ctx: &Context) -> BlockingErrors {
    let mut errors = BlockingErrors {
        chi: f64::NAN,
        lambda: f64::NAN,
        flat: [f64::NAN; 3],
        blocks: 0,
    };
    // The bulk bins of every batch at the largest level so far.
    let mut largest = Vec::new();
    for size in batch_sizes(replicas) {
        let level = Level::of(replicas, size, bulk, ctx);
        if level.chis.len() < 4 {
            break;
        }
        if size == 1 {
            errors.blocks = level.chis.len();
        }
        errors.chi = max_or(errors.chi, mean_and_error(&level.chis).1);
        errors.lambda = max_or(errors.lambda, mean_and_error(&level.lambdas).1);
        largest = level.bins;
    }
    if !largest.is_empty() {
        errors.flat = rms_errors(&largest);
    }
    errors
}

/// The batch sizes of the blocking levels, 1, 2, 3, ... while at least 4 batches remain.
fn batch_sizes(replicas: &[Vec<Block>]) -> std::ops::RangeInclusive<usize> {
    let per_replica = replicas.iter().map(Vec::len).min().unwrap_or(0);
    let largest = (1..=per_replica)
        .take_while(|size| per_replica / size * replicas.len() >= 4)
        .last()
        .unwrap_or(0);
    1..=largest
}

/// One blocking level: χ, Λ and the bulk bins of each batch of `size` consecutive blocks (a
/// batch whose Λ cannot be fitted is left out).
struct Level {
    chis: Vec<f64>,
    lambdas: Vec<f64>,
    bins: Vec<Vec<BinProfile>>,
}

impl Level {
    fn of(replicas: &[Vec<Block>], size: usize, bulk: &Bulk, ctx: &Context) -> Level {
        let mut level = Level {
            chis: Vec::new(),
            lambdas: Vec::new(),
            bins: Vec::new(),
        };
        for blocks in replicas {
            for chunk in blocks.chunks_exact(size) {
                let p = profiles(&merge(chunk), ctx);
                let inner = &p[bulk.first..=bulk.last];
                if let Ok(l) = lambda_over(inner) {
                    level.chis.push(chi_over(inner));
                    level.lambdas.push(l);
                    level.bins.push(inner.to_vec());
                }
            }
        }
        level
    }

    /// Whether every batch of the level entered it.
    fn whole(&self, replicas: &[Vec<Block>], size: usize) -> bool {
        let per_replica = replicas.iter().map(Vec::len).min().unwrap_or(0);
        self.chis.len() == per_replica / size * replicas.len()
    }
}

/// Whether the blocking errors of χ and Λ that [`analyse`] gives are at most `chi_max` and
/// `lambda_max` (a NaN error meets no bound): the same decision at a fraction of the cost.
/// If every single block can be fitted, so can every batch (a sum of blocks has no empty bin
/// where one of them has none), every level enters `analyse`'s errors, and the levels are
/// taken from the largest batches (the fewest, with the largest errors as a rule) down: the
/// first above a bound ends the check. Otherwise, and once every level is within the bounds,
/// `analyse` decides.
pub fn errors_within(merged: &Block, replicas: &[Vec<Block>], ctx: &Context, chi_max: f64, lambda_max: f64) -> bool {
    let decided = || analyse(merged, replicas, ctx).is_ok_and(|a| a.chi_err <= chi_max && a.lambda_err <= lambda_max);
    let Ok(bulk) = bulk(
        &profiles(merged, ctx),
        merged.geometry.h,
        ctx.bulk_exclusion,
        ctx.strokes,
    ) else {
        return false;
    };
    let single = Level::of(replicas, 1, &bulk, ctx);
    if !single.whole(replicas, 1) {
        return decided();
    }
    let above = |values: &[f64], max: f64| {
        let err = mean_and_error(values).1;
        err.is_nan() || err > max
    };
    let mut single = Some(single);
    for size in batch_sizes(replicas).rev() {
        let level = match size {
            1 => single.take().expect("level 1 comes last"),
            _ => Level::of(replicas, size, &bulk, ctx),
        };
        if above(&level.chis, chi_max) || above(&level.lambdas, lambda_max) {
            return false;
        }
    }
    decided()
}

/// Whether the walls' exclusion leaves no bin of bulk at all in `merged`: a result of the
/// state (dilute walls, a strong drive), not of too short a run, so that sampling on to a
/// target error is pointless.
pub fn has_no_bulk(merged: &Block, ctx: &Context) -> bool {
    let profiles = profiles(merged, ctx);
    matches!(
        bulk(&profiles, merged.geometry.h, ctx.bulk_exclusion, ctx.strokes),
        Err(AnalysisError::ThinBulk { bins: 0, .. })
    )
}

fn max_or(a: f64, b: f64) -> f64 {
    if a.is_nan() {
        b
    } else {
        a.max(b)
    }
}

/// The sum of blocks.
pub fn merge(blocks: &[Block]) -> Block {
    let mut total = Block::new(blocks[0].geometry);
    for b in blocks {
        total.merge(b);
    }
    total
}

/// The full analysis of the merged sums; `replicas` holds each replica's blocks in time order.
pub fn analyse(merged: &Block, replicas: &[Vec<Block>], ctx: &Context) -> Result<Analysis, AnalysisError> {
    let h = merged.geometry.h;
    let profiles = profiles(merged, ctx);
    let bulk = bulk(&profiles, h, ctx.bulk_exclusion, ctx.strokes)?;
    let inner = &profiles[bulk.first..=bulk.last];
    let chi = chi_over(inner);
    let lambda = lambda_over(inner)?;
    let lambda_whole = lambda_over(&profiles)?;

    let errors = blocking_errors(replicas, &bulk, ctx);
    let [q_noise, pyy_noise, pxy_noise] = errors.flat;
    let ys: Vec<f64> = inner.iter().map(|b| b.y).collect();
    let t32: Vec<f64> = inner.iter().map(|b| b.temperature.powf(1.5)).collect();
    let (t32_slope, t32_intercept) = fit_line(&ys, &t32);
    let t32_residual = (ys
        .iter()
        .zip(&t32)
        .map(|(y, t)| ((t - (t32_slope * y + t32_intercept)) / t).powi(2))
        .sum::<f64>()
        / ys.len() as f64)
        .sqrt();

    // a*: u_x = a* ∫ν dy + const, ν = n σ^{d−1} √(2T).
    let width = merged.geometry.width();
    let mut cumulative = Vec::with_capacity(inner.len());
    let mut s = 0.0;
    for b in inner {
        s += b.n * ctx.dim.mean_free_path_factor() * (2.0 * b.temperature).sqrt() * width;
        cumulative.push(s);
    }
    let u: Vec<f64> = inner.iter().map(|b| b.u_x).collect();
    let a_star = fit_line(&cumulative, &u).0;

    let sensitivity = [0.5, 1.0, 2.0]
        .iter()
        .filter_map(|f| {
            let x = ctx.bulk_exclusion * f;
            let b = crate::analysis::bulk(&profiles, h, x, ctx.strokes).ok()?;
            let p = &profiles[b.first..=b.last];
            Some((x, chi_over(p), lambda_over(p).ok()?))
        })
        .collect();

    let window = (inner.len() / 3).max(4).min(inner.len());
    let local_lambda = (0..=inner.len() - window)
        .step_by((window / 2).max(1))
        .filter_map(|s| {
            let w = &inner[s..s + window];
            Some((0.5 * (w[0].y + w[window - 1].y), lambda_over(w).ok()?))
        })
        .collect();

    Ok(Analysis {
        bulk,
        chi,
        chi_err: errors.chi,
        lambda,
        lambda_err: errors.lambda,
        lambda_whole,
        heat_flux: spread(&inner.iter().map(FLAT[0]).collect::<Vec<_>>(), q_noise),
        p_yy: spread(&inner.iter().map(FLAT[1]).collect::<Vec<_>>(), pyy_noise),
        p_xy: spread(&inner.iter().map(FLAT[2]).collect::<Vec<_>>(), pxy_noise),
        a_star,
        zeta_star: inner.iter().map(|b| b.zeta_star).sum::<f64>() / inner.len() as f64,
        t32_slope,
        t32_residual,
        sensitivity,
        local_lambda,
        blocks_used: errors.blocks,
        moments: BulkMoments::over(inner),
        profiles,
    })
}

/// Bulk energy balance of Case II: viscous heating −P_xy Δu_x and collisional cooling,
/// both per unit area and time between the centres of the first and last bulk bins. In the
/// uniform-heat-flux state they are equal (VGK14 eq. qbal); their difference is the change
/// of q_y across the bulk.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnergyBalance {
    pub heating: f64,
    pub cooling: f64,
}

impl EnergyBalance {
    /// (heating − cooling)/cooling.
    pub fn imbalance(&self) -> f64 {
        (self.heating - self.cooling) / self.cooling
    }
}

/// The energy balance of one block over the bulk of `bulk`.
pub fn energy_balance(block: &Block, ctx: &Context, bulk: &Bulk) -> EnergyBalance {
    let p = profiles(block, ctx);
    let inner = &p[bulk.first..=bulk.last];
    let p_xy = inner.iter().map(|b| b.p_xy_flux).sum::<f64>() / inner.len() as f64;
    let du = inner[inner.len() - 1].u_x - inner[0].u_x;
    let width = block.geometry.width();
    let time = block.time.max(f64::MIN_POSITIVE);
    let density = |b: usize| block.cooling[b] / (width * time);
    let mut cooling = 0.0;
    for b in bulk.first..bulk.last {
        cooling += 0.5 * (density(b) + density(b + 1)) * width;
    }
    EnergyBalance {
        heating: -p_xy * du,
        cooling,
    }
}

/// Mean and standard error of a sample.
pub fn mean_and_standard_error(values: &[f64]) -> (f64, f64) {
    mean_and_error(values)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampler::Geometry;

    #[test]
    fn flux_noise_ignores_the_level_of_the_whole_profile() {
        // Batches whose q_y is flat at a level that differs from batch to batch: no departure,
        // so no noise, however much the level moves.
        let flat = |level: f64| -> Vec<BinProfile> {
            (0..8)
                .map(|_| BinProfile {
                    q_y: level,
                    ..Default::default()
                })
                .collect()
        };
        let levels: Vec<Vec<BinProfile>> = [1.0, 3.0, -2.0, 0.5].map(flat).into();
        assert_eq!(rms_errors(&levels)[0], 0.0);
        // One bin up by d in half of the batches and down by d in the others: its departure
        // from the bulk mean is ±d·7/8, the others' ∓d/8, and each bin's standard error over 4
        // batches is its departure's amplitude over √3 (the sample deviation of ±a, ±a over
        // √4 is a·√(4/3)/2).
        let d = 0.4;
        let tilted: Vec<Vec<BinProfile>> = [1.0, -1.0, 1.0, -1.0]
            .iter()
            .map(|sign| {
                let mut b = flat(2.0);
                b[0].q_y += sign * d;
                b
            })
            .collect();
        let amplitudes = [7.0 / 8.0 * d].into_iter().chain([d / 8.0; 7]);
        let expected = (amplitudes.map(|a| (a / 3f64.sqrt()).powi(2)).sum::<f64>() / 8.0).sqrt();
        assert!(
            (rms_errors(&tilted)[0] - expected).abs() < 1e-15,
            "{:?} {expected}",
            rms_errors(&tilted)
        );
    }

    #[test]
    fn line_fit_is_exact_on_a_line() {
        let x = [0.0, 1.0, 2.0, 3.0];
        let y = [1.0, 3.0, 5.0, 7.0];
        assert_eq!(fit_line(&x, &y), (2.0, 1.0));
    }

    /// A synthetic block with a prescribed T(y), n ∝ 1/T and n0/n ∝ T^{−Λ}, sampled exactly
    /// (counts proportional to the densities, Maxwellian second moments).
    fn synthetic(lambda: f64, chi: f64) -> Block {
        let g = Geometry { h: 10.0, bins: 20 };
        let mut b = Block::new(g);
        b.time = 1.0;
        for k in 0..g.bins {
            let t = 1.0 + 0.2 * k as f64;
            let n = 1e6 / t;
            let n0 = 1e6 * t.powf(-1.0 - lambda);
            b.gas[k][0] = n;
            for i in 4..7 {
                b.gas[k][i] = n * t;
            }
            b.impurity[k][0] = n0;
            b.impurity[k][4] = n0 * 3.0 * chi * t / 2.0;
            b.gas_particle_snapshots += n;
            b.impurity_particle_snapshots += n0;
        }
        b
    }

    #[test]
    fn recovers_prescribed_lambda_and_chi() {
        let block = synthetic(0.2, 1.3);
        let ctx = Context {
            dim: Dim::Three,
            mu: 2.0,
            bulk_exclusion: 0.0,
            gravity: 0.0,
            strokes: [0.0; 2],
        };
        let a = analyse(&block, &[vec![block.clone(); 2], vec![block.clone(); 2]], &ctx).unwrap();
        assert!((a.lambda - 0.2).abs() < 1e-12, "{}", a.lambda);
        assert!((a.chi - 1.3).abs() < 1e-12, "{}", a.chi);
        assert_eq!(a.chi_err, 0.0);
    }

    /// `errors_within` decides as `analyse`'s errors do, for bounds just below, at and above
    /// them, whatever the number of blocks, with and without a block that has an empty bin.
    #[test]
    fn errors_within_decides_as_the_analysis_does() {
        let ctx = Context {
            dim: Dim::Three,
            mu: 2.0,
            bulk_exclusion: 0.0,
            gravity: 0.0,
            strokes: [0.0; 2],
        };
        // Blocks whose Λ and χ wander (a slow drift and a fast wobble), so that the levels'
        // errors differ.
        let block = |r: usize, k: usize| {
            let x = (r * 37 + k) as f64;
            synthetic(
                0.2 + 0.05 * (0.3 * x).sin() + 0.02 * (2.1 * x).cos(),
                1.3 + 0.01 * (0.7 * x).sin(),
            )
        };
        let mut empty = block(0, 3);
        empty.impurity[10] = [0.0; crate::sampler::IMPURITY_MOMENTS];
        for per_replica in 2..=24 {
            for with_empty in [false, true] {
                let mut replicas: Vec<Vec<Block>> = (0..2)
                    .map(|r| (0..per_replica).map(|k| block(r, k)).collect())
                    .collect();
                if with_empty {
                    replicas[0][per_replica / 2] = empty.clone();
                }
                let merged = merge(&replicas.concat());
                let Ok(a) = analyse(&merged, &replicas, &ctx) else {
                    continue;
                };
                for f in [0.5, 0.999, 1.0, 1.001, 2.0] {
                    for (chi_max, lambda_max) in [
                        (f * a.chi_err, f64::INFINITY),
                        (f64::INFINITY, f * a.lambda_err),
                        (f * a.chi_err, f * a.lambda_err),
                    ] {
                        let expected = a.chi_err <= chi_max && a.lambda_err <= lambda_max;
                        assert_eq!(
                            errors_within(&merged, &replicas, &ctx, chi_max, lambda_max),
                            expected,
                            "{per_replica} blocks per replica, empty bin {with_empty}, bounds {chi_max} {lambda_max}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn thin_bulk_is_an_error() {
        let block = synthetic(0.0, 1.0);
        let ctx = Context {
            dim: Dim::Three,
            mu: 1.0,
            bulk_exclusion: 100.0,
            gravity: 0.0,
            strokes: [0.0; 2],
        };
        assert!(matches!(
            analyse(&block, &[], &ctx),
            Err(AnalysisError::ThinBulk { .. })
        ));
    }
}
