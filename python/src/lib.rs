//! The Rust core of the `granseg` Python package (the `_granseg` extension module). The
//! theory functions take flat, equally long f64 arrays (the Python layer broadcasts and
//! reshapes) and release the GIL while they compute; simulations take their settings as JSON
//! (the same keys as the TOML input) and release the GIL while the engine runs.

use granseg_core::{Config, Parameters};
use granseg_sim::{Checkpoint, Observer, Run, RunError};
use granseg_theory::diffusion::{coefficient_row, Thermostat, COEFFICIENT_NAMES};
use granseg_theory::shear::{GasShear, TracerShear};
use granseg_theory::{lambda_at, marginal_mu, Case, Dim, LtuProfile, MarginalScan, Mechanics, TheoryError};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

/// Large arrays on transparent huge pages (`granseg_core::memory`).
#[global_allocator]
static ALLOCATOR: granseg_core::memory::HugePages = granseg_core::memory::HugePages;

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A run that failed: ValueError when the settings are to blame (a system that cannot be
/// built, samples that cannot be analysed), MemoryError for one too large for the free
/// memory, RuntimeError otherwise.
fn run_error(e: RunError) -> PyErr {
    match e {
        RunError::Setup(_) | RunError::Analysis { .. } | RunError::Checkpoint(_) => value_error(e),
        RunError::Cancelled { .. } => PyRuntimeError::new_err(e.to_string()),
        RunError::TooLarge { .. } => pyo3::exceptions::PyMemoryError::new_err(e.to_string()),
    }
}

fn case_of(case: &str) -> PyResult<Case> {
    case.parse::<Case>()
        .map_err(|_| value_error(format!("case = '{case}' is not one of 'I', 'II'")))
}

/// Python's integers are signed: a negative `dim` or `points` is taken as the largest unsigned
/// value, so that it is out of range like any other wrong value (a ValueError naming it and the
/// allowed range, not pyo3's OverflowError), and `given` puts the caller's value back in the
/// error.
fn given(e: TheoryError, name: &str, value: i64) -> PyErr {
    match e {
        TheoryError::OutOfRange { name: n, range, .. } if n == name => value_error(TheoryError::OutOfRange {
            name: n,
            value: value as f64,
            range,
        }),
        other => value_error(other),
    }
}

fn dim_of(dim: i64) -> PyResult<Dim> {
    Dim::new(u32::try_from(dim).unwrap_or(u32::MAX)).map_err(|e| given(e, "dim", dim))
}

/// The log-spaced mass ratios a marginal-curve call scans (`points` as for `dim_of`).
fn marginal_scan(mu_min: f64, mu_max: f64, points: i64) -> PyResult<MarginalScan> {
    MarginalScan::new(mu_min, mu_max, usize::try_from(points).unwrap_or(usize::MAX))
        .map_err(|e| given(e, "points", points))
}

/// The mechanics of every point, validated (ValueError naming the first bad parameter).
fn mechanics(a: &[f64], a0: &[f64], mu: &[f64], om: &[f64], dim: Dim) -> PyResult<Vec<Mechanics>> {
    let n = a.len();
    if a0.len() != n || mu.len() != n || om.len() != n {
        return Err(value_error("alpha, alpha0, mu and omega must have the same length"));
    }
    (0..n)
        .map(|i| Mechanics::new(a[i], a0[i], mu[i], om[i], dim).map_err(value_error))
        .collect()
}

fn slice<'a>(x: &'a PyReadonlyArray1<'_, f64>, name: &str) -> PyResult<&'a [f64]> {
    x.as_slice()
        .map_err(|_| value_error(format!("{name} must be a contiguous float64 array")))
}

fn runtime_error(e: TheoryError) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// Validate the four parameter arrays, then evaluate `f` at every point without the GIL. A
/// point the theory cannot solve (no root of χ's equation at an extreme μ or ω) gives `nan`,
/// and one RuntimeWarning says how many and why the first failed, as the CLI marks such rows
/// "-" and warns: the other points of the array are kept.
fn per_point<T: Send + Sync + Clone>(
    py: Python<'_>,
    arrays: [&PyReadonlyArray1<'_, f64>; 4],
    dim: i64,
    nan: T,
    f: impl Fn(&Mechanics) -> Result<T, TheoryError> + Send + Sync,
) -> PyResult<Vec<T>> {
    let [alpha, alpha0, mu, omega] = arrays;
    let (a, a0, m, o) = (
        slice(alpha, "alpha")?,
        slice(alpha0, "alpha0")?,
        slice(mu, "mu")?,
        slice(omega, "omega")?,
    );
    let n = a.len();
    if a0.len() != n || m.len() != n || o.len() != n {
        return Err(value_error("alpha, alpha0, mu and omega must have the same length"));
    }
    let dim = dim_of(dim)?;
    // In chunks, so that beside the inputs and the output only a chunk's worth is held.
    const CHUNK: usize = 1 << 14;
    let chunks: Vec<std::ops::Range<usize>> = (0..n).step_by(CHUNK).map(|s| s..(s + CHUNK).min(n)).collect();
    let done = interruptible(py, &chunks, CHUNK, |range| -> Result<Chunk<T>, TheoryError> {
        let mut chunk = Chunk {
            values: Vec::with_capacity(range.len()),
            failed: 0,
            first: None,
        };
        for i in range.clone() {
            let point = Mechanics::new(a[i], a0[i], m[i], o[i], dim)?;
            match f(&point) {
                Ok(v) => chunk.values.push(v),
                Err(e) => {
                    chunk.failed += 1;
                    chunk.first.get_or_insert(e);
                    chunk.values.push(nan.clone());
                }
            }
        }
        Ok(chunk)
    })?;
    let mut out = Vec::with_capacity(n);
    let (mut failed, mut first) = (0, None);
    for chunk in done {
        let chunk = chunk.map_err(value_error)?;
        out.extend(chunk.values);
        failed += chunk.failed;
        if first.is_none() {
            first = chunk.first;
        }
    }
    if let Some(first) = first {
        let text = format!("{failed} of {n} points have no solution and are NaN: {first}");
        let text = std::ffi::CString::new(text).expect("no NUL in the message");
        let category = py.get_type::<pyo3::exceptions::PyRuntimeWarning>();
        PyErr::warn(py, &category, &text, 2)?;
    }
    Ok(out)
}

/// One chunk of a theory call: its values (NaN where the theory has no solution), how many
/// failed, and why the first did.
struct Chunk<T> {
    values: Vec<T>,
    failed: usize,
    first: Option<TheoryError>,
}

/// χ = T0/T for every point (VGK14 eq. 3.3 for Case I; Grad USF for Case II).
#[pyfunction]
fn chi<'py>(
    py: Python<'py>,
    alpha: PyReadonlyArray1<'py, f64>,
    alpha0: PyReadonlyArray1<'py, f64>,
    mu: PyReadonlyArray1<'py, f64>,
    omega: PyReadonlyArray1<'py, f64>,
    case: &str,
    dim: i64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let case = case_of(case)?;
    let out = per_point(py, [&alpha, &alpha0, &mu, &omega], dim, f64::NAN, |m| {
        granseg_theory::chi(m, case)
    })?;
    Ok(PyArray1::from_vec(py, out))
}

/// Λ for every point, second Sonine (VGK14 eq. Lrel) at χ of the case.
#[pyfunction]
fn thermal_diffusion_factor<'py>(
    py: Python<'py>,
    alpha: PyReadonlyArray1<'py, f64>,
    alpha0: PyReadonlyArray1<'py, f64>,
    mu: PyReadonlyArray1<'py, f64>,
    omega: PyReadonlyArray1<'py, f64>,
    case: &str,
    dim: i64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let case = case_of(case)?;
    let out = per_point(py, [&alpha, &alpha0, &mu, &omega], dim, f64::NAN, |m| {
        granseg_theory::chi(m, case).map(|c| lambda_at(m, c))
    })?;
    Ok(PyArray1::from_vec(py, out))
}

/// The barodiffusion factor Λ_p = (D0* + D*)/D0* = 1 − μ/χ for every point, at χ of the case
/// (docs/theory/GRAVITY.md).
#[pyfunction]
fn barodiffusion_factor<'py>(
    py: Python<'py>,
    alpha: PyReadonlyArray1<'py, f64>,
    alpha0: PyReadonlyArray1<'py, f64>,
    mu: PyReadonlyArray1<'py, f64>,
    omega: PyReadonlyArray1<'py, f64>,
    case: &str,
    dim: i64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let case = case_of(case)?;
    let out = per_point(py, [&alpha, &alpha0, &mu, &omega], dim, f64::NAN, |m| {
        granseg_theory::gravity::barodiffusion(m, case)
    })?;
    Ok(PyArray1::from_vec(py, out))
}

/// p(y)/p(y[0]) of the gas at temperatures `t` under gravity g along −y (trapezoidal rule).
#[pyfunction]
fn hydrostatic_pressure<'py>(
    py: Python<'py>,
    y: PyReadonlyArray1<'py, f64>,
    t: PyReadonlyArray1<'py, f64>,
    g: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (y, t) = (slice(&y, "y")?, slice(&t, "T")?);
    if y.len() != t.len() {
        return Err(value_error("y and T must have the same length"));
    }
    if !y.windows(2).all(|w| w[1] > w[0]) {
        return Err(value_error("y must increase"));
    }
    if let Some(bad) = t.iter().find(|t| !(**t > 0.0 && t.is_finite())) {
        return Err(value_error(format!("T = {bad} is outside the allowed range (0, inf)")));
    }
    if !g.is_finite() {
        return Err(value_error(format!("g = {g} is outside the allowed range (-inf, inf)")));
    }
    Ok(PyArray1::from_vec(
        py,
        granseg_theory::gravity::hydrostatic_pressure(y, t, g),
    ))
}

/// (n0/n)/(N0/N) = C T^−Λ p^−Λ_p over bins of equal width (docs/theory/GRAVITY.md eq. 6).
#[pyfunction]
fn gravity_impurity_fraction<'py>(
    py: Python<'py>,
    n: PyReadonlyArray1<'py, f64>,
    t: PyReadonlyArray1<'py, f64>,
    p: PyReadonlyArray1<'py, f64>,
    lambda_: f64,
    lambda_p: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (n, t, p) = (slice(&n, "n")?, slice(&t, "T")?, slice(&p, "p")?);
    if n.len() != t.len() || t.len() != p.len() || n.is_empty() {
        return Err(value_error("n, T and p must have the same, nonzero length"));
    }
    for (name, values) in [("n", n), ("T", t), ("p", p)] {
        if let Some(bad) = values.iter().find(|v| !(**v > 0.0 && v.is_finite())) {
            return Err(value_error(format!(
                "{name} = {bad} is outside the allowed range (0, inf)"
            )));
        }
    }
    let out = granseg_theory::gravity::impurity_fraction(n, t, p, lambda_, lambda_p);
    Ok(PyArray1::from_vec(py, out))
}

/// Collision frequencies and diffusion coefficients (first and second Sonine) as a dict of
/// arrays, at χ of the case.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn diffusion_coefficients<'py>(
    py: Python<'py>,
    alpha: PyReadonlyArray1<'py, f64>,
    alpha0: PyReadonlyArray1<'py, f64>,
    mu: PyReadonlyArray1<'py, f64>,
    omega: PyReadonlyArray1<'py, f64>,
    case: &str,
    dim: i64,
    thermostat: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let case = case_of(case)?;
    let thermostat: Thermostat = thermostat.parse().map_err(value_error)?;
    let rows = per_point(py, [&alpha, &alpha0, &mu, &omega], dim, [f64::NAN; 21], |m| {
        Ok(coefficient_row(m, granseg_theory::chi(m, case)?, thermostat))
    })?;
    let dict = PyDict::new(py);
    for (k, key) in COEFFICIENT_NAMES.iter().enumerate() {
        dict.set_item(key, PyArray1::from_vec(py, rows.iter().map(|r| r[k]).collect()))?;
    }
    Ok(dict)
}

/// The primary root μ_c of Λ(μ) = 0 for every (ω, α, α0), NaN where there is none in the scan.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn marginal_mu_primary<'py>(
    py: Python<'py>,
    omega: PyReadonlyArray1<'py, f64>,
    alpha: PyReadonlyArray1<'py, f64>,
    alpha0: PyReadonlyArray1<'py, f64>,
    case: &str,
    dim: i64,
    mu_min: f64,
    mu_max: f64,
    points: i64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (o, a, a0) = (
        slice(&omega, "omega")?,
        slice(&alpha, "alpha")?,
        slice(&alpha0, "alpha0")?,
    );
    let ones = vec![1.0; o.len()];
    let ms = mechanics(a, a0, &ones, o, dim_of(dim)?)?;
    let case = case_of(case)?;
    let scan = marginal_scan(mu_min, mu_max, points)?;
    let out = interruptible(py, &ms, scan.points, |m| {
        Ok(marginal_mu(m, case, &scan)?.first().copied().unwrap_or(f64::NAN))
    })?;
    let out: Result<Vec<f64>, TheoryError> = out.into_iter().collect();
    Ok(PyArray1::from_vec(
        py,
        out.map_err(|e| PyRuntimeError::new_err(e.to_string()))?,
    ))
}

/// Every root μ_c of Λ(μ) = 0 for one (ω, α, α0), in increasing order (empty where the scan
/// finds none).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn marginal_mu_roots<'py>(
    py: Python<'py>,
    omega: f64,
    alpha: f64,
    alpha0: f64,
    case: &str,
    dim: i64,
    mu_min: f64,
    mu_max: f64,
    points: i64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let m = Mechanics::new(alpha, alpha0, 1.0, omega, dim_of(dim)?).map_err(value_error)?;
    let case = case_of(case)?;
    let scan = marginal_scan(mu_min, mu_max, points)?;
    let roots = interruptible(py, &[m], scan.points, |m| marginal_mu(m, case, &scan))?;
    let roots = roots
        .into_iter()
        .next()
        .expect("one point")
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok(PyArray1::from_vec(py, roots))
}

/// Uniform-heat-flux profiles at positions y (mean free paths) for one point.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn profiles<'py>(
    py: Python<'py>,
    y: PyReadonlyArray1<'py, f64>,
    alpha: f64,
    alpha0: f64,
    mu: f64,
    omega: f64,
    case: &str,
    dim: i64,
    t_ratio: f64,
    h: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let m = Mechanics::new(alpha, alpha0, mu, omega, dim_of(dim)?).map_err(value_error)?;
    let case = case_of(case)?;
    let geometry = LtuProfile::new(t_ratio, h).map_err(value_error)?;
    let ys = slice(&y, "y")?;
    if let Some(bad) = ys.iter().find(|v| v.is_nan() || v.abs() > 0.5 * h) {
        return Err(value_error(format!(
            "y = {bad} is outside the allowed range [-h/2, h/2] = [{}, {}]",
            -0.5 * h,
            0.5 * h
        )));
    }
    let chi = granseg_theory::chi(&m, case).map_err(runtime_error)?;
    let lambda = lambda_at(&m, chi);
    let dict = PyDict::new(py);
    let field = |f: &dyn Fn(f64) -> f64| PyArray1::from_vec(py, ys.iter().map(|&y| f(y)).collect());
    dict.set_item("temperature", field(&|y| geometry.temperature(y)))?;
    dict.set_item("density", field(&|y| geometry.density(y)))?;
    dict.set_item("impurity_fraction", field(&|y| geometry.impurity_fraction(lambda, y)))?;
    match case {
        Case::I => dict.set_item("noise_intensity", field(&|y| geometry.noise_intensity(&m, y)))?,
        Case::II => {
            dict.set_item("flow_velocity", field(&|y| geometry.flow_velocity(&m, y)))?;
            dict.set_item("wall_speed_difference", geometry.wall_speed_difference(&m))?;
        }
    }
    dict.set_item("chi", chi)?;
    dict.set_item("lambda", lambda)?;
    dict.set_item("pressure", geometry.pressure())?;
    Ok(dict)
}

/// The Case II uniform-shear-flow state (Grad) of one point: a*, gas and impurity tensors.
#[pyfunction]
fn usf<'py>(py: Python<'py>, alpha: f64, alpha0: f64, mu: f64, omega: f64, dim: i64) -> PyResult<Bound<'py, PyDict>> {
    let m = Mechanics::new(alpha, alpha0, mu, omega, dim_of(dim)?).map_err(value_error)?;
    let chi = granseg_theory::chi(&m, Case::II).map_err(runtime_error)?;
    let gas = GasShear::new(&m);
    let tracer = TracerShear::new(&m, &gas, chi);
    let dict = PyDict::new(py);
    for (k, v) in [
        ("chi", chi),
        ("a_star", gas.a_star),
        ("nu_eta", gas.nu_eta),
        ("eta", gas.eta),
        ("p_xx", gas.p_xx),
        ("p_yy", gas.p_yy),
        ("p_xy", gas.p_xy),
        ("p0_xx", tracer.p0_xx),
        ("p0_yy", tracer.p0_yy),
        ("p0_xy", tracer.p0_xy),
    ] {
        dict.set_item(k, v)?;
    }
    Ok(dict)
}

/// The parameters of a settings JSON text (the keys of the TOML input), or ValueError. The
/// JSON is read as the TOML input it stands for, so that an error quotes the offending
/// `key = value` rather than a position in the JSON text.
fn parameters(settings: &str) -> PyResult<Parameters> {
    let mut value: serde_json::Value =
        serde_json::from_str(settings).map_err(|e| value_error(format!("settings: {e}")))?;
    drop_nulls(&mut value);
    let text = toml::to_string(&value).map_err(|e| value_error(format!("settings: {e}")))?;
    let config = Config::from_toml(&text).map_err(|e| {
        if e.text.is_empty() {
            value_error(format!("settings: {}", e.message))
        } else {
            value_error(format!("settings: `{}`: {}", e.text, e.message))
        }
    })?;
    Parameters::new(&config).map_err(value_error)
}

/// Remove the keys whose value is null (None in Python): unset, as in a summary's `input` and
/// `resolved`, which TOML has no way to write.
fn drop_nulls(value: &mut serde_json::Value) {
    if let serde_json::Value::Object(map) = value {
        map.retain(|_, v| !v.is_null());
        map.values_mut().for_each(drop_nulls);
    }
}

/// Check settings without running them; returns the TOML text of the input. What the run
/// ignores (the table of the engine not chosen, the Case I forcing's keys in another case) is a
/// UserWarning, as `granseg run` warns: its values are checked, and ignored.
#[pyfunction]
fn validate(py: Python<'_>, settings: &str) -> PyResult<String> {
    let params = parameters(settings)?;
    for warning in params.warnings() {
        let text = warning.strip_prefix("warning: ").unwrap_or(&warning);
        let text = std::ffi::CString::new(text).expect("no NUL in the warning");
        // Stack level 2: the line that made the Simulation, not granseg's own.
        let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
        PyErr::warn(py, &category, &text, 2)?;
    }
    Ok(params.config.to_toml())
}

/// Calls the Python callback (with the GIL); `cancel` is also set by Ctrl-C (`watch`).
struct PyObserver {
    callback: Option<Py<PyAny>>,
    cancel: AtomicBool,
    /// The exception the callback raised, raised again when the run has stopped.
    error: Mutex<Option<PyErr>>,
}

impl Observer for PyObserver {
    fn progress(&self, done: u64, total: u64, _phase: &str) {
        let Some(cb) = &self.callback else { return };
        Python::attach(|py| match cb.call1(py, (done, total)) {
            Ok(r) if r.extract::<bool>(py).ok() == Some(false) => self.cancel.store(true, Ordering::Relaxed),
            Ok(_) => {}
            Err(e) => {
                self.error.lock().expect("callback error slot").get_or_insert(e);
                self.cancel.store(true, Ordering::Relaxed);
            }
        });
    }
    fn message(&self, _line: &str) {}
    fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
}

/// How far a long call has come: `done` of `total` items. [`watch`] logs it (Python's
/// `logging`, logger "granseg", level INFO) after 2 s and every 5 s after.
struct Tally<'a> {
    done: &'a AtomicUsize,
    total: usize,
}

impl Tally<'_> {
    fn log(&self, py: Python<'_>, seconds: f64) -> PyResult<()> {
        let done = self.done.load(Ordering::Relaxed);
        let text = format!(
            "{done} of {} parts done ({:.0}%) in {seconds:.0} s",
            self.total,
            100.0 * done as f64 / self.total.max(1) as f64
        );
        py.import("logging")?
            .call_method1("getLogger", ("granseg",))?
            .call_method1("info", (text,))?;
        Ok(())
    }
}

/// Run `work` on a thread of its own while this (Python's main) thread watches for Ctrl-C
/// without the GIL: signals are seen only here, not on the engine's threads. On Ctrl-C,
/// `cancel` is set (the work stops at its next check) and KeyboardInterrupt is returned once
/// `work` has ended. The end of `work` is seen at once (a channel, not a polling sleep). With
/// a `tally`, its progress is logged as the work goes.
fn watch<T: Send>(
    py: Python<'_>,
    cancel: &AtomicBool,
    tally: Option<Tally>,
    work: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    use std::sync::mpsc::{channel, RecvTimeoutError};
    use std::time::{Duration, Instant};
    let start = Instant::now();
    let mut next_log = Duration::from_secs(2);
    std::thread::scope(|scope| {
        let (done, mut finished) = channel();
        scope.spawn(move || {
            // Only this thread sends, once; the receiver waits for it.
            let _ = done.send(work());
        });
        let mut interrupt = None;
        loop {
            // The receiver goes to the GIL-free closure and comes back (it is Send, not Sync).
            let (got, back) = py.detach(move || {
                let got = finished.recv_timeout(std::time::Duration::from_millis(50));
                (got, finished)
            });
            finished = back;
            match got {
                Ok(out) => return interrupt.map_or(Ok(out), Err),
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => panic!("the work's thread panicked"),
            }
            if let Err(e) = py.check_signals() {
                cancel.store(true, Ordering::Relaxed);
                interrupt.get_or_insert(e);
            }
            if let Some(tally) = tally.as_ref().filter(|_| start.elapsed() >= next_log) {
                tally.log(py, start.elapsed().as_secs_f64())?;
                next_log += Duration::from_secs(5);
            }
        }
    })
}

/// Evaluate `f` on every item without the GIL. Many items (a long call) are evaluated on a
/// thread of their own under [`watch`], so that Ctrl-C stops them at the next item with
/// KeyboardInterrupt and their progress is logged (see [`Tally`]); a few are evaluated at
/// once, without the cost of a thread.
fn interruptible<M: Sync, T: Send>(
    py: Python<'_>,
    items: &[M],
    cost: usize,
    f: impl Fn(&M) -> T + Sync,
) -> PyResult<Vec<T>> {
    const LONG: usize = 1 << 16;
    let cancel = AtomicBool::new(false);
    let done = AtomicUsize::new(0);
    let evaluate = || {
        items
            .iter()
            .map_while(|m| {
                (!cancel.load(Ordering::Relaxed)).then(|| {
                    let value = f(m);
                    done.fetch_add(1, Ordering::Relaxed);
                    value
                })
            })
            .collect::<Vec<T>>()
    };
    if items.len().saturating_mul(cost) < LONG {
        Ok(py.detach(evaluate))
    } else {
        let tally = Tally {
            done: &done,
            total: items.len(),
        };
        watch(py, &cancel, Some(tally), evaluate)
    }
}

/// What a run gives Python: summary JSON, profiles dict of arrays, snapshot dicts.
type RunResult<'py> = (String, Bound<'py, PyDict>, Vec<Bound<'py, PyDict>>);

/// One run of a sweep: its result, or why it failed.
type SweepEntry<'py> = (Option<RunResult<'py>>, Option<String>);

/// Run one simulation; returns (summary JSON, profiles dict of arrays, snapshots). With a
/// `checkpoint` path the run goes on from the checkpoint there (if it is one of these
/// settings), saves its state there as it goes, and removes it at the end.
#[pyfunction]
#[pyo3(signature = (settings, callback=None, checkpoint=None))]
fn run<'py>(
    py: Python<'py>,
    settings: &str,
    callback: Option<Py<PyAny>>,
    checkpoint: Option<std::path::PathBuf>,
) -> PyResult<RunResult<'py>> {
    let params = parameters(settings)?;
    if let Some(cb) = &callback {
        if !cb.bind(py).is_callable() {
            return Err(PyTypeError::new_err(
                "callback must be callable as callback(done, total)",
            ));
        }
    }
    let observer = PyObserver {
        callback,
        cancel: AtomicBool::new(false),
        error: Mutex::new(None),
    };
    let checkpoint = checkpoint.map(Checkpoint::at);
    let outcome = watch(py, &observer.cancel, None, || {
        let run = match &checkpoint {
            Some(c) => Run::with_checkpoint(&params, c.clone()),
            None => Run::new(&params),
        };
        run.and_then(|r| r.execute(&observer))
    })?;
    if let Some(e) = observer.error.lock().expect("callback error slot").take() {
        return Err(e);
    }
    if let (Some(c), Ok(_) | Err(RunError::Analysis { .. })) = (&checkpoint, &outcome) {
        // The run ended (analysed or not): going on from the checkpoint would end the same way.
        c.remove()
            .map_err(|e| PyRuntimeError::new_err(format!("{}: {e}", c.path().display())))?;
    }
    result(py, &outcome.map_err(run_error)?)
}

fn result<'py>(py: Python<'py>, o: &granseg_sim::Outcome) -> PyResult<RunResult<'py>> {
    let snapshots = o
        .snapshots
        .iter()
        .map(|s| snapshot_dict(py, s))
        .collect::<PyResult<_>>()?;
    let summary = serde_json::to_string(&o.summary).expect("a summary always serialises");
    Ok((summary, profile_dict(py, &o.analysis)?, snapshots))
}

/// One snapshot: time (mean free times), box lengths and periodic axes, and per particle
/// kind (0 gas, 1 impurity), radius, positions and velocities as (N, 3) arrays.
fn snapshot_dict<'py>(py: Python<'py>, s: &granseg_core::Snapshot) -> PyResult<Bound<'py, PyDict>> {
    use numpy::IntoPyArray;
    let n = s.particles.len();
    let rows = |f: &dyn Fn(&granseg_core::SnapshotParticle) -> [f64; 3]| {
        let flat: Vec<f64> = s.particles.iter().flat_map(f).collect();
        numpy::ndarray::Array2::from_shape_vec((n, 3), flat).map(|a| a.into_pyarray(py))
    };
    let dict = PyDict::new(py);
    dict.set_item("time", s.time)?;
    dict.set_item("lengths", PyArray1::from_vec(py, s.lengths.to_vec()))?;
    dict.set_item("periodic", s.periodic.to_vec())?;
    dict.set_item(
        "kind",
        PyArray1::from_vec(py, s.particles.iter().map(|p| p.kind).collect()),
    )?;
    dict.set_item(
        "radius",
        PyArray1::from_vec(py, s.particles.iter().map(|p| p.radius).collect()),
    )?;
    dict.set_item(
        "positions",
        rows(&|p| p.r).map_err(|e| PyRuntimeError::new_err(e.to_string()))?,
    )?;
    dict.set_item(
        "velocities",
        rows(&|p| p.v).map_err(|e| PyRuntimeError::new_err(e.to_string()))?,
    )?;
    Ok(dict)
}

/// The profiles as profiles.csv has them: one array per column, and `in_bulk`.
fn profile_dict<'py>(py: Python<'py>, a: &granseg_core::analysis::Analysis) -> PyResult<Bound<'py, PyDict>> {
    use granseg_core::output::{IN_BULK, PROFILE_COLUMNS};
    let dict = PyDict::new(py);
    let p = &a.profiles;
    for (name, value) in PROFILE_COLUMNS {
        dict.set_item(name, PyArray1::from_vec(py, p.iter().map(value).collect()))?;
    }
    let bulk: Vec<bool> = (0..p.len()).map(|i| i >= a.bulk.first && i <= a.bulk.last).collect();
    dict.set_item(IN_BULK, numpy::PyArray1::from_vec(py, bulk))?;
    Ok(dict)
}

/// Run many simulations on all cores; returns, in order, ((summary JSON, profiles,
/// snapshots), None) for each run that ended and (None, "settings[k]: why") for each that
/// failed.
#[pyfunction]
fn sweep<'py>(py: Python<'py>, settings: Vec<String>) -> PyResult<Vec<SweepEntry<'py>>> {
    use rayon::prelude::*;
    let params: Vec<Parameters> = settings
        .iter()
        .enumerate()
        .map(|(k, s)| parameters(s).map_err(|e| value_error(format!("settings[{k}]: {}", e.value(py)))))
        .collect::<PyResult<_>>()?;
    /// Silent, stopped by Ctrl-C.
    struct Stoppable<'a>(&'a AtomicBool);
    impl Observer for Stoppable<'_> {
        fn progress(&self, _: u64, _: u64, _: &str) {}
        fn message(&self, _: &str) {}
        fn cancelled(&self) -> bool {
            self.0.load(Ordering::Relaxed)
        }
    }
    let cancel = AtomicBool::new(false);
    let outcomes: Vec<Result<granseg_sim::Outcome, RunError>> = watch(py, &cancel, None, || {
        params
            .par_iter()
            .map(|p| Run::new(p).and_then(|r| r.execute(&Stoppable(&cancel))))
            .collect()
    })?;
    outcomes
        .into_iter()
        .enumerate()
        .map(|(k, o)| match o {
            Ok(o) => Ok((Some(result(py, &o)?), None)),
            Err(e) => Ok((None, Some(format!("settings[{k}]: {e}")))),
        })
        .collect()
}

#[pymodule]
fn _granseg(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(chi, m)?)?;
    m.add_function(wrap_pyfunction!(thermal_diffusion_factor, m)?)?;
    m.add_function(wrap_pyfunction!(diffusion_coefficients, m)?)?;
    m.add_function(wrap_pyfunction!(barodiffusion_factor, m)?)?;
    m.add_function(wrap_pyfunction!(hydrostatic_pressure, m)?)?;
    m.add_function(wrap_pyfunction!(gravity_impurity_fraction, m)?)?;
    m.add_function(wrap_pyfunction!(marginal_mu_primary, m)?)?;
    m.add_function(wrap_pyfunction!(marginal_mu_roots, m)?)?;
    m.add_function(wrap_pyfunction!(profiles, m)?)?;
    m.add_function(wrap_pyfunction!(usf, m)?)?;
    m.add_function(wrap_pyfunction!(validate, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
