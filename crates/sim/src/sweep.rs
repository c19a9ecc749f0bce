//! Parameter sweeps: a base input, the parameters to vary (their product, or an explicit
//! list of points), the cases and the engines. Each point gets a seed derived from the sweep
//! seed and the point itself (so adding points never changes the others), runs in its own
//! folder, written atomically when it ends; a rerun skips finished points.
//!
//! ```toml
//! [sweep]
//! seed = 1
//! cases = ["I", "II"]          # default: the base input's case
//! engines = ["dsmc"]           # default: the base input's engine
//! [sweep.vary]                 # product of lists or ranges "start:end:count"
//! "impurity.mu" = [0.5, 2.0]
//! "gas.alpha" = "0.7:0.9:3"
//! # or an explicit list instead of [sweep.vary]:
//! # points = [{ "gas.alpha" = 0.9, "impurity.alpha0" = 0.9 }]
//!
//! [base]                       # a whole `granseg run` input
//! engine = "dsmc"
//! ...
//! ```

use crate::summary::{PointName, Stamp, Summary};
use granseg_core::{output, Config, Parameters};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;

/// A sweep file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    pub sweep: SweepTable,
    pub base: toml::Table,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepTable {
    #[serde(default = "one")]
    pub seed: u64,
    pub cases: Option<Vec<String>>,
    pub engines: Option<Vec<String>>,
    #[serde(default)]
    pub vary: BTreeMap<String, toml::Value>,
    pub points: Option<Vec<BTreeMap<String, toml::Value>>>,
}

fn one() -> u64 {
    1
}

/// A sweep file that cannot be used: the key and why.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepError(pub String);

impl fmt::Display for SweepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SweepError {}

/// One point of a sweep, ready to run.
#[derive(Debug, Clone)]
pub struct Point {
    /// Stable identifier (also the folder name).
    pub id: String,
    /// The assignments that define it, as "key = value" in key order.
    pub label: String,
    pub params: Parameters,
}

/// 64-bit FNV-1a: a hash that is the same on every machine and version.
fn fnv1a(text: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// The most points a sweep may hold per engine and case (a range's count included).
pub const MOST_POINTS: usize = 100_000;

/// The most points run at the same time: each is a thread (100,000 of them froze a 2-core
/// machine for minutes, beyond the reach of SIGTERM).
pub const MOST_JOBS: usize = 1024;

/// The values of one varied key: a list of numbers or a range "start:end:count".
fn values(key: &str, v: &toml::Value) -> Result<Vec<toml::Value>, SweepError> {
    match v {
        toml::Value::Array(items) => Ok(items.clone()),
        toml::Value::String(s) if granseg_core::grid::is_range(s) => granseg_core::grid::parse_range(s)
            .map(|values| values.into_iter().map(toml::Value::Float).collect())
            .map_err(|why| SweepError(format!("sweep.vary.\"{key}\" = \"{s}\": {why}"))),
        other => Ok(vec![other.clone()]),
    }
}

/// For a text value of `sweep.vary` that the input could not take as a number: how a range
/// and a list are written (a text that is not "start:end:count" is a single value, such as
/// "0.8-0.9"). Only for `vary`: `points` takes values as they are.
fn range_hint(vary: &BTreeMap<String, toml::Value>, set: &[(String, toml::Value)], message: &str) -> &'static str {
    let refused = set
        .iter()
        .filter(|(key, _)| vary.contains_key(key))
        .filter_map(|(_, v)| v.as_str())
        .any(|text| message.contains(&format!("invalid type: string \"{text}\"")));
    if refused {
        " (in sweep.vary a range is written \"start:end:count\", such as \"0.5:4:8\", and a list as [0.5, 1.0, 2.0])"
    } else {
        ""
    }
}

/// Set a dotted key ("impurity.mu") in a TOML table.
fn set(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), SweepError> {
    let mut parts: Vec<&str> = key.split('.').collect();
    let last = parts
        .pop()
        .filter(|s| !s.is_empty())
        .ok_or_else(|| SweepError(format!("sweep key \"{key}\" is empty")))?;
    let mut t = table;
    for p in parts {
        t = t
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .ok_or_else(|| SweepError(format!("sweep key \"{key}\": \"{p}\" is not a table of the input")))?;
    }
    t.insert(last.to_string(), value);
    Ok(())
}

/// Every assignment set: the product of `vary`, or the explicit `points`.
fn assignments(s: &SweepTable) -> Result<Vec<Vec<(String, toml::Value)>>, SweepError> {
    if let Some(points) = &s.points {
        if !s.vary.is_empty() {
            return Err(SweepError(
                "sweep: give either sweep.vary or sweep.points, not both".into(),
            ));
        }
        return Ok(points
            .iter()
            .map(|p| p.iter().map(|(k, v)| (k.clone(), v.clone())).collect())
            .collect());
    }
    let lists = s
        .vary
        .iter()
        .map(|(key, v)| Ok((key, values(key, v)?)))
        .collect::<Result<Vec<_>, SweepError>>()?;
    let size = lists
        .iter()
        .try_fold(1usize, |size, (_, vals)| size.checked_mul(vals.len()))
        .filter(|&size| size <= MOST_POINTS);
    if size.is_none() {
        let counts: Vec<String> = lists.iter().map(|(_, vals)| vals.len().to_string()).collect();
        return Err(SweepError(format!(
            "sweep.vary: the product of {} values is above the {MOST_POINTS} points a sweep may hold",
            counts.join(" x ")
        )));
    }
    let mut sets: Vec<Vec<(String, toml::Value)>> = vec![Vec::new()];
    for (key, vals) in lists {
        sets = sets
            .into_iter()
            .flat_map(|set| {
                vals.iter().map(move |val| {
                    let mut next = set.clone();
                    next.push((key.clone(), val.clone()));
                    next
                })
            })
            .collect();
    }
    Ok(sets)
}

fn show(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

impl SweepFile {
    /// Parse a sweep file (unknown keys are errors).
    pub fn from_toml(text: &str) -> Result<Self, SweepError> {
        toml::from_str(text).map_err(|e| SweepError(granseg_core::config::SyntaxError::of(text, &e).to_string()))
    }

    /// Every point, validated: an unknown key or a value out of range is an error naming the
    /// key, before anything runs.
    pub fn points(&self) -> Result<Vec<Point>, SweepError> {
        let base_case = self.base.get("case").map(show);
        let base_engine = self.base.get("engine").map(show);
        let cases: Vec<String> = self
            .sweep
            .cases
            .clone()
            .or(base_case.map(|c| vec![c]))
            .unwrap_or_default();
        let engines: Vec<String> = self
            .sweep
            .engines
            .clone()
            .or(base_engine.map(|e| vec![e]))
            .unwrap_or_default();
        let mut out = Vec::new();
        let mut ids = std::collections::HashSet::new();
        for engine in &engines {
            for case in &cases {
                for set in assignments(&self.sweep)? {
                    let mut table = self.base.clone();
                    table.insert("engine".into(), toml::Value::String(engine.clone()));
                    table.insert("case".into(), toml::Value::String(case.clone()));
                    let mut label = format!("engine = {engine}, case = {case}");
                    for (k, v) in &set {
                        set_checked(&mut table, k, v.clone())?;
                        label.push_str(&format!(", {k} = {}", show(v)));
                    }
                    let seed = fnv1a(&format!("{}|{label}", self.sweep.seed));
                    table.insert("seed".into(), toml::Value::Integer((seed >> 1) as i64));
                    let text = toml::to_string(&table).map_err(|e| SweepError(e.to_string()))?;
                    let config = Config::from_toml(&text).map_err(|e| {
                        SweepError(format!(
                            "point [{label}]: {}{}",
                            e.message,
                            range_hint(&self.sweep.vary, &set, &e.message)
                        ))
                    })?;
                    let params = Parameters::new(&config).map_err(|e| SweepError(format!("point [{label}]: {e}")))?;
                    // The id hashes the point's whole input, so that a rerun after the base
                    // changed runs every point again instead of reusing the old results.
                    let id = format!("{engine}-{case}-{:016x}", fnv1a(&text));
                    if !ids.insert(id.clone()) {
                        return Err(SweepError(format!("sweep: point [{label}] is given twice")));
                    }
                    out.push(Point { id, label, params });
                }
            }
        }
        if out.is_empty() {
            return Err(SweepError(
                "sweep: no points (give base.case and base.engine, or sweep.cases and sweep.engines)".into(),
            ));
        }
        Ok(out)
    }
}

fn set_checked(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), SweepError> {
    if key == "seed" || key == "engine" || key == "case" {
        return Err(SweepError(format!(
            "sweep key \"{key}\": use sweep.seed, sweep.engines or sweep.cases"
        )));
    }
    set(table, key, value)
}

/// A point that finished, or was found finished, with the sweep's counts so far.
#[derive(Debug, Clone, Copy)]
pub struct PointDone<'a> {
    pub done: usize,
    pub running: usize,
    /// The points of this process (its shard).
    pub total: usize,
    pub label: &'a str,
    /// Its run's wall-clock seconds; `None` for a point found finished on disk.
    pub seconds: Option<f64>,
}

/// What a caller sees of a sweep in progress.
pub trait SweepObserver: Sync {
    /// A point starts running; `running` counts it.
    fn point_started(&self, _running: usize, _total: usize, _label: &str) {}
    /// A point finished (or was found finished).
    fn point_done(&self, point: PointDone);
    /// Whether the caller wants the sweep stopped: the points in flight stop at the end of
    /// their current stretch (keeping their checkpoints), and no more start.
    fn cancelled(&self) -> bool {
        false
    }
}

/// How to run a sweep.
#[derive(Debug, Clone, Copy, Default)]
pub struct SweepOptions {
    /// Worker threads (default: all cores).
    pub jobs: Option<usize>,
    /// Only the points with index ≡ i (mod n): (i, n).
    pub shard: Option<(usize, usize)>,
    /// Do not write `results.csv` (another process merges, e.g. MPI rank 0).
    pub skip_merge: bool,
}

/// A point's run: silent, stopped with the sweep.
struct Quiet<'a>(&'a dyn SweepObserver);

impl crate::Observer for Quiet<'_> {
    fn progress(&self, _: u64, _: u64, _: &str) {}
    fn message(&self, _: &str) {}
    fn cancelled(&self) -> bool {
        self.0.cancelled()
    }
}

/// How a point of a sweep ended.
enum PointEnd {
    /// Finished now or before.
    Done,
    /// Stopped with the sweep (its checkpoint keeps what it did), or not started.
    Stopped,
    /// Being run by another process (its lock is held).
    Elsewhere,
}

/// Refuse, before anything runs, a sweep that the process's memory cannot hold: a point
/// too large alone (the error `granseg run` gives it), or the `jobs` largest points run at
/// once (the `jobs` workers of `execute`, or all cores).
pub fn check_memory(points: &[Point], jobs: Option<usize>) -> Result<(), SweepError> {
    for p in points {
        crate::run::check_memory(&p.params).map_err(|e| SweepError(format!("point [{}]: {e}", p.label)))?;
    }
    let jobs = jobs
        .unwrap_or_else(rayon::current_num_threads)
        .clamp(1, points.len().max(1));
    let Some((available, bound)) = granseg_core::memory::headroom(rayon::current_num_threads().max(jobs)) else {
        return Ok(());
    };
    let mut needs: Vec<f64> = points.iter().map(|p| crate::run::memory_needed(&p.params)).collect();
    needs.sort_by(|a, b| b.total_cmp(a));
    let together: f64 = needs.iter().take(jobs).sum();
    if together <= available as f64 {
        return Ok(());
    }
    Err(SweepError(format!(
        "--jobs = {jobs}: the {jobs} largest points run at once need about {}, more than the {} that {} leaves: \
         give a lower --jobs",
        crate::run::bytes_text(together),
        crate::run::bytes_text(available as f64),
        bound.describe()
    )))
}

/// The lock file of a point, held by the process that runs it.
fn point_lock(point: &Point, dir: &Path) -> std::path::PathBuf {
    dir.join("points").join(format!(".{}.lock", point.id))
}

/// Where a point keeps its checkpoint while it runs.
fn point_checkpoint(point: &Point, dir: &Path) -> crate::Checkpoint {
    crate::Checkpoint::at(dir.join("points").join(format!(".{}.checkpoint", point.id)))
}

/// Run one point into `dir/points/<id>` (atomically: a temporary folder renamed at the end),
/// keeping its checkpoint in `dir/points/.<id>.checkpoint` while it runs, so that a point
/// interrupted with the sweep goes on where it stopped.
fn run_point(
    point: &Point,
    dir: &Path,
    observer: &dyn SweepObserver,
) -> Result<PointEnd, Box<dyn std::error::Error + Send + Sync>> {
    let checkpoint = point_checkpoint(point, dir);
    let run = crate::Run::with_checkpoint(&point.params, checkpoint.clone())?;
    let outcome = match run.execute(&Quiet(observer)) {
        Ok(outcome) => outcome,
        // Stopped with the sweep: its checkpoint (if it could keep one) goes on next time.
        Err(crate::RunError::Cancelled { .. }) => return Ok(PointEnd::Stopped),
        // The point ran to its end, but its samples could not be analysed (a bulk too thin,
        // as under strong gravity): its profiles are kept, as `granseg run` keeps them, and
        // going on from the checkpoint would end the same way.
        Err(crate::RunError::Analysis { error, profiles }) => {
            write_point(point, dir, |tmp| {
                let path = tmp.join(output::PROFILES);
                let mut file = std::io::BufWriter::new(std::fs::File::create(&path).map_err(output::named(&path))?);
                output::unanalysed_profiles(&mut file, &point.params, &profiles, &error.to_string())?;
                std::io::Write::flush(&mut file)
            })?;
            checkpoint.remove()?;
            return Err(format!("{error} (its profiles are in {})", point_folder(point, dir).display()).into());
        }
        Err(e) => return Err(e.into()),
    };
    let mut outcome = outcome;
    outcome.summary.point = Some(PointName {
        id: point.id.clone(),
        label: point.label.clone(),
    });
    // If the folder cannot be written, the checkpoint holds the finished point and the next
    // sweep writes it.
    write_point(point, dir, |tmp| outcome.write(tmp, &point.params))?;
    checkpoint.remove()?;
    Ok(PointEnd::Done)
}

/// A point's folder, `dir/points/<id>`.
pub fn point_folder(point: &Point, dir: &Path) -> std::path::PathBuf {
    dir.join("points").join(&point.id)
}

/// Write a point's folder whole or not at all: `write` fills a temporary folder, renamed at
/// the end.
fn write_point(point: &Point, dir: &Path, write: impl FnOnce(&Path) -> std::io::Result<()>) -> std::io::Result<()> {
    let tmp = dir.join("points").join(format!(".{}.tmp", point.id));
    let folder = point_folder(point, dir);
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).map_err(output::named(&tmp))?;
    let written = write(&tmp).and_then(|()| std::fs::rename(&tmp, &folder).map_err(output::named(&folder)));
    if written.is_err() {
        // Nothing half-written is left: the point's checkpoint keeps the finished run.
        let _ = std::fs::remove_dir_all(&tmp);
    }
    written
}

/// Why a point that ran to its end could not be analysed (its folder holds the profiles and
/// no summary); `None` for a point not run, or analysed.
pub fn not_analysed(point: &Point, dir: &Path) -> Option<String> {
    let text = std::fs::read_to_string(point_folder(point, dir).join(output::PROFILES)).ok()?;
    text.lines()
        .take_while(|l| l.starts_with('#'))
        .find_map(|l| l.strip_prefix("# not analysed: "))
        .map(str::to_string)
}

/// The finished points in `dir` that another granseg version computed: (point, that
/// version). A sweep does not mix them with its own points, since an engine's numbers can
/// change from one version to the next (MD Case I's chi did in 0.2.0, when its sampling
/// stopped falling on the kicks).
pub fn other_version_points<'a>(points: &'a [Point], dir: &Path) -> Vec<(&'a Point, String)> {
    let ours = env!("CARGO_PKG_VERSION");
    points
        .iter()
        .filter_map(|p| {
            let version = stamp(p, dir)?.granseg_version.unwrap_or_else(|| "(unknown)".into());
            (version != ours).then_some((p, version))
        })
        .collect()
}

/// `Err` if `dir` holds finished points of another granseg version (`other_version_points`):
/// what they are, and the two ways on. `execute` checks it first; a caller that writes into
/// `dir` before calling `execute` checks it before that.
pub fn refuse_other_versions(points: &[Point], dir: &Path) -> Result<(), SweepError> {
    let stale = other_version_points(points, dir);
    let Some((first, _)) = stale.first() else {
        return refuse_other_version_checkpoints(points, dir);
    };
    let mut versions: Vec<&str> = stale.iter().map(|(_, v)| v.as_str()).collect();
    versions.sort_unstable();
    versions.dedup();
    Err(SweepError(format!(
        "{} holds {} finished point(s) computed by granseg {}, not by this granseg {} (the first: \
         {}, [{}]); a sweep does not mix two versions' numbers: give another output folder, or remove \
         those points' folders from {} (the others are this version's) to run them again",
        dir.display(),
        stale.len(),
        versions.join(", "),
        env!("CARGO_PKG_VERSION"),
        first.id,
        first.label,
        dir.join("points").display()
    )))
}

/// `Err` if an unfinished point of `dir` has a checkpoint that another granseg version wrote:
/// this one could not go on from it, and the point would fail after the others ran.
fn refuse_other_version_checkpoints(points: &[Point], dir: &Path) -> Result<(), SweepError> {
    let stale: Vec<crate::Checkpoint> = points
        .iter()
        .map(|p| point_checkpoint(p, dir))
        .filter(crate::Checkpoint::of_another_version)
        .collect();
    let Some(first) = stale.first() else {
        return Ok(());
    };
    Err(SweepError(format!(
        "{} holds {} checkpoint(s) of unfinished points written by granseg {}, not by this granseg {} \
         (the first: {}); this version cannot go on from them: remove them to run those points afresh, or \
         give another output folder",
        dir.display(),
        stale.len(),
        first.version().unwrap_or_default(),
        env!("CARGO_PKG_VERSION"),
        first.path().display()
    )))
}

/// The text of a finished point's summary.json, if it has one.
fn summary_text(point: &Point, dir: &Path) -> Option<String> {
    std::fs::read_to_string(point_folder(point, dir).join("summary.json")).ok()
}

/// Which version wrote a finished point (whatever else its summary holds).
fn stamp(point: &Point, dir: &Path) -> Option<Stamp> {
    serde_json::from_str(&summary_text(point, dir)?).ok()
}

/// The summary of a point finished by this version.
fn finished(point: &Point, dir: &Path) -> Option<Summary> {
    Summary::from_json(&summary_text(point, dir)?).ok()
}

/// What a sweep produced.
#[derive(Debug, Clone)]
pub struct SweepReport {
    /// The summary of every finished point, in point order (None: not finished, e.g. another
    /// shard's, or failed).
    pub summaries: Vec<Option<Summary>>,
    /// The points that failed (label: error); the others still ran and were written.
    pub failures: Vec<String>,
    /// Points of this shard stopped with the sweep (`SweepObserver::cancelled`) or not
    /// started because of it.
    pub stopped: usize,
    /// Points of this shard that another process was running (their locks were held).
    pub elsewhere: usize,
}

/// Run every point of `points` (of this shard) that has no finished folder in `dir`, in
/// parallel, then write `dir/results.csv` from every finished point. A point that fails is
/// reported and does not stop the others; a stop (`SweepObserver::cancelled`) ends the points
/// in flight at their next stretch, with their checkpoints, and starts no more. A `dir` that
/// holds finished points of another granseg version is refused (a `SweepError`) before
/// anything runs.
pub fn execute(
    points: &[Point],
    dir: &Path,
    options: SweepOptions,
    observer: &dyn SweepObserver,
) -> Result<SweepReport, Box<dyn std::error::Error + Send + Sync>> {
    use rayon::prelude::*;
    use std::sync::atomic::{AtomicUsize, Ordering};
    refuse_other_versions(points, dir)?;
    std::fs::create_dir_all(dir.join("points"))?;
    let mine: Vec<usize> = (0..points.len())
        .filter(|i| options.shard.is_none_or(|(k, n)| i % n == k))
        .collect();
    let total = mine.len();
    let done = AtomicUsize::new(0);
    let running = AtomicUsize::new(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs.unwrap_or(0))
        .build()?;
    let results: Vec<Result<PointEnd, String>> = pool.install(|| {
        mine.par_iter()
            .map(|&i| {
                let p = &points[i];
                if observer.cancelled() {
                    return Ok(PointEnd::Stopped);
                }
                // Held while the point is looked at and run: no two processes run one point.
                let lock = output::Lock::file(&point_lock(p, dir)).map_err(|e| format!("point [{}]: {e}", p.label))?;
                let Some(_lock) = lock else {
                    return Ok(PointEnd::Elsewhere);
                };
                if let Some(why) = not_analysed(p, dir) {
                    // Run before to its end: running it again would end the same way.
                    return Err(format!(
                        "point [{}]: {why} (its profiles are in {})",
                        p.label,
                        point_folder(p, dir).display()
                    ));
                }
                if finished(p, dir).is_some() {
                    // Left if the sweep stopped between finishing the point and removing it.
                    point_checkpoint(p, dir).remove().ok();
                    let d = done.fetch_add(1, Ordering::SeqCst) + 1;
                    observer.point_done(PointDone {
                        done: d,
                        running: running.load(Ordering::SeqCst),
                        total,
                        label: &p.label,
                        seconds: None,
                    });
                    return Ok(PointEnd::Done);
                }
                let now = running.fetch_add(1, Ordering::SeqCst) + 1;
                observer.point_started(now, total, &p.label);
                let start = std::time::Instant::now();
                let r = run_point(p, dir, observer).map_err(|e| format!("point [{}]: {e}", p.label));
                if let Ok(PointEnd::Stopped) = r {
                    running.fetch_sub(1, Ordering::SeqCst);
                    return r;
                }
                running.fetch_sub(1, Ordering::SeqCst);
                let d = done.fetch_add(1, Ordering::SeqCst) + 1;
                observer.point_done(PointDone {
                    done: d,
                    running: running.load(Ordering::SeqCst),
                    total,
                    label: &p.label,
                    seconds: Some(start.elapsed().as_secs_f64()),
                });
                r
            })
            .collect()
    });
    let stopped = results.iter().filter(|r| matches!(r, Ok(PointEnd::Stopped))).count();
    let elsewhere = results.iter().filter(|r| matches!(r, Ok(PointEnd::Elsewhere))).count();
    let failures = results.into_iter().filter_map(Result::err).collect();
    let summaries = if options.skip_merge {
        points.iter().map(|p| finished(p, dir)).collect()
    } else {
        merge(points, dir)?
    };
    Ok(SweepReport {
        summaries,
        failures,
        stopped,
        elsewhere,
    })
}

/// Write `dir/results.csv` from every finished point on disk; returns their summaries. Refused
/// (nothing written) if some were computed by another granseg version.
pub fn merge(points: &[Point], dir: &Path) -> std::io::Result<Vec<Option<Summary>>> {
    // Shards of two versions may have run at once (a job array across an upgrade).
    // One merge at a time (shards and ranks share the folder).
    let _lock = output::Lock::file_waiting(&dir.join(".results.lock"))?;
    refuse_other_versions(points, dir).map_err(|e| std::io::Error::other(e.0))?;
    let summaries: Vec<Option<Summary>> = points.iter().map(|p| finished(p, dir)).collect();
    write_results(&dir.join("results.csv"), points, &summaries)?;
    Ok(summaries)
}

/// The columns of `results.csv`.
pub const RESULT_COLUMNS: [&str; 26] = [
    "id",
    "seed",
    "engine",
    "case",
    "dim",
    "alpha",
    "alpha0",
    "mu",
    "omega",
    "h",
    "t_ratio",
    "particles",
    "chi",
    "chi_err",
    "lambda",
    "lambda_err",
    "chi_theory",
    "lambda_theory",
    "heat_flux_spread",
    "heat_flux_spread_noise",
    "pyy_spread",
    "pyy_spread_noise",
    "sampled",
    "target_reached",
    "wall_seconds",
    "label",
];

fn write_results(path: &Path, points: &[Point], summaries: &[Option<Summary>]) -> std::io::Result<()> {
    output::write_atomically(path, |w| {
        writeln!(
            w,
            "# granseg {} sweep results: one row per finished point",
            env!("CARGO_PKG_VERSION")
        )?;
        writeln!(
            w,
            "# {}",
            points.first().map_or(granseg_core::UNITS, |p| p.params.units())
        )?;
        writeln!(
            w,
            "# seed: the point's own seed (hashed from the sweep seed and the point's values); \
             points/<id>/profiles.csv echoes the point's whole input"
        )?;
        writeln!(
            w,
            "# chi_theory, lambda_theory: the kinetic theory for the point's case (empty: none); \
             t_ratio: T+/T- of the thermal walls (empty: vibrating plates, whose temperatures are measured)"
        )?;
        let mut csv = csv::Writer::from_writer(w);
        csv.write_record(RESULT_COLUMNS)?;
        for (p, s) in points.iter().zip(summaries) {
            let Some(s) = s else { continue };
            let num = |v: Option<f64>| v.map_or(String::new(), granseg_theory::number_text);
            let theory = s.theory.as_ref();
            let m = &p.params.mechanics;
            csv.write_record([
                p.id.clone(),
                p.params.seed.to_string(),
                p.params.engine.name().to_string(),
                p.params.case.name().to_string(),
                m.dim.get().to_string(),
                format!("{}", m.alpha),
                format!("{}", m.alpha0),
                format!("{}", m.mu),
                format!("{}", m.omega),
                format!("{}", p.params.h),
                match p.params.plates {
                    Some(_) => String::new(),
                    None => format!("{}", p.params.t_ratio),
                },
                p.params.particles.to_string(),
                num(s.chi),
                num(s.chi_err),
                num(s.lambda),
                num(s.lambda_err),
                num(theory.map(|t| t.chi)),
                num(theory.and_then(|t| t.lambda)),
                num(s.uniformity.heat_flux.spread),
                num(s.uniformity.heat_flux.noise),
                num(s.uniformity.pyy.spread),
                num(s.uniformity.pyy.noise),
                num(Some(s.sampled)),
                s.target.map_or(String::new(), |t| t.reached.to_string()),
                num(Some(s.wall_seconds)),
                p.label.clone(),
            ])?;
        }
        csv.flush()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const FILE: &str = r#"
[sweep]
seed = 5
cases = ["I", "II"]
[sweep.vary]
"impurity.mu" = [0.5, 2.0]
"gas.alpha" = "0.8:0.9:2"
[base]
engine = "dsmc"
case = "I"
[base.gas]
alpha = 0.9
[base.impurity]
alpha0 = 0.9
mu = 2.0
omega = 1.0
[base.geometry]
h = 10.0
t_ratio = 3.0
[base.run]
particles = 1000
warmup = 1
sample = 2
"#;

    /// `merge` (rank 0 of an MPI sweep, the end of `execute`) writes no results.csv over points
    /// of two versions: shards of two binaries may have finished into one folder.
    #[test]
    fn merge_refuses_points_of_another_version() {
        let points = SweepFile::from_toml(FILE).unwrap().points().unwrap();
        let dir = std::env::temp_dir().join(format!("granseg-merge-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        for (p, version) in points.iter().zip([env!("CARGO_PKG_VERSION"), "0.0.9"]) {
            let folder = dir.join("points").join(&p.id);
            std::fs::create_dir_all(&folder).unwrap();
            let summary = serde_json::json!({"granseg_version": version, "seed": 1});
            std::fs::write(folder.join("summary.json"), summary.to_string()).unwrap();
        }
        let err = merge(&points, &dir).unwrap_err().to_string();
        assert!(err.contains("1 finished point(s) computed by granseg 0.0.9"), "{err}");
        assert!(err.contains(&points[1].id), "{err}");
        assert!(!dir.join("results.csv").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Why the points of a sweep file (valid TOML) are refused.
    fn points_error(text: &str) -> SweepError {
        SweepFile::from_toml(text).unwrap().points().unwrap_err()
    }

    #[test]
    fn product_of_cases_and_values_with_stable_seeds() {
        let s = SweepFile::from_toml(FILE).unwrap();
        let points = s.points().unwrap();
        assert_eq!(points.len(), 2 * 2 * 2);
        let ids: std::collections::BTreeSet<_> = points.iter().map(|p| p.id.clone()).collect();
        assert_eq!(ids.len(), 8, "ids are distinct");
        // Adding a value changes neither the ids nor the seeds of the existing points.
        let more = SweepFile::from_toml(&FILE.replace("[0.5, 2.0]", "[0.5, 2.0, 4.0]"))
            .unwrap()
            .points()
            .unwrap();
        for p in &points {
            let q = more.iter().find(|q| q.id == p.id).expect("same id");
            assert_eq!(q.params.seed, p.params.seed);
        }
    }

    #[test]
    fn a_changed_base_changes_every_id() {
        // So a rerun into the same folder runs the points again instead of reusing results of
        // the old input.
        let ids = |text: &str| -> Vec<String> {
            SweepFile::from_toml(text)
                .unwrap()
                .points()
                .unwrap()
                .into_iter()
                .map(|p| p.id)
                .collect()
        };
        let before = ids(FILE);
        for after in [
            ids(&FILE.replace("particles = 1000", "particles = 3000")),
            ids(&FILE.replace("h = 10.0", "h = 12.0")),
        ] {
            assert!(before.iter().all(|id| !after.contains(id)), "{before:?} {after:?}");
        }
    }

    #[test]
    fn twice_the_same_point_and_too_many_points_are_refused() {
        let e = points_error(&FILE.replace("[0.5, 2.0]", "[0.5, 0.5]"));
        assert!(e.0.contains("impurity.mu = 0.5] is given twice"), "{e}");
        let e = points_error(&FILE.replace("[0.5, 2.0]", "\"1:2:100000000\""));
        assert!(
            e.0.contains("count = 100000000 is outside the allowed range [1, 1000000]"),
            "{e}"
        );
        let e = points_error(&FILE.replace("[0.5, 2.0]", "\"1:2:1000\"\n\"impurity.omega\" = \"0.5:1:1000\""));
        assert!(
            e.0.contains("product of 2 x 1000 x 1000 values is above the 100000"),
            "{e}"
        );
    }

    #[test]
    fn bad_keys_and_values_name_the_key() {
        let e = points_error(&FILE.replace("\"impurity.mu\"", "\"impurity.mass\""));
        assert!(e.0.contains("unknown field `mass`"), "{e}");
        let e = points_error(&FILE.replace("[0.5, 2.0]", "[0.5, -2.0]"));
        assert!(e.0.contains("impurity.mu = -2 is outside the allowed range"), "{e}");
        let e = SweepFile::from_toml(&FILE.replace("seed = 5", "seed = 5\nbogus = 1")).unwrap_err();
        assert!(e.0.contains("unknown field `bogus`"), "{e}");
    }

    #[test]
    fn a_text_that_is_not_a_range_says_how_ranges_are_written() {
        let e = points_error(&FILE.replace("[0.5, 2.0]", "\"0.8-0.9\""));
        assert!(
            e.0.contains("impurity.mu = 0.8-0.9]: invalid type: string \"0.8-0.9\""),
            "{e}"
        );
        assert!(e.0.contains("a range is written \"start:end:count\""), "{e}");
        // A number out of range is not a matter of writing.
        let e = points_error(&FILE.replace("[0.5, 2.0]", "[0.5, -2.0]"));
        assert!(!e.0.contains("start:end:count"), "{e}");
        // Nor is a text among explicit points, which are taken as they are.
        let explicit = FILE.replace(
            "[sweep.vary]\n\"impurity.mu\" = [0.5, 2.0]\n\"gas.alpha\" = \"0.8:0.9:2\"",
            "points = [{ \"impurity.mu\" = \"0.5:4:8\" }]",
        );
        let e = points_error(&explicit);
        assert!(e.0.contains("invalid type: string \"0.5:4:8\""), "{e}");
        assert!(!e.0.contains("in sweep.vary"), "{e}");
    }
}
