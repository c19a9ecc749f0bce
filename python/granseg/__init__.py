"""granseg: impurity segregation in a driven dilute granular gas.

The kinetic theory and the DSMC and event-driven MD engines of Vega Reyes, Garzó & Khalil,
PRE 89, 052206 (2014) ("VGK14"), from Python. Everything is computed by the Rust core; this
module only broadcasts NumPy arrays and wraps results.

Reduced units: sigma = m = 1 for the gas; temperatures in units of the gas temperature T
(theory) or of the bottom wall T- (profiles, simulations); lengths in mean free paths;
rates in units of nu = n sigma^(d-1) sqrt(2T/m).

A point of a theory array that has no solution (no root of chi's equation, at extreme mu or
omega) is NaN, and a RuntimeWarning says how many and why; the other points are kept. A
theory call that runs for more than 2 s logs its progress every 5 s to the "granseg" logger
at level INFO (`logging.basicConfig(level=logging.INFO)` shows it); Ctrl-C stops it.
"""

from __future__ import annotations

import json
import os
import sys
import warnings
from typing import Any, Callable, Dict, List, Mapping, Optional

import numpy as np

from . import _granseg

__version__ = _granseg.__version__

__all__ = [
    "chi",
    "thermal_diffusion_factor",
    "barodiffusion_factor",
    "gravity_profile",
    "diffusion_coefficients",
    "marginal_mu",
    "marginal_mu_roots",
    "profiles",
    "usf",
    "Simulation",
    "Result",
    "sweep",
    "SweepError",
]


def _broadcast(**arrays: Any):
    """Broadcast the named arguments together; return (shape, flat float64 arrays)."""
    names = list(arrays)
    values = np.broadcast_arrays(*[np.asarray(arrays[n], dtype=np.float64) for n in names])
    shape = values[0].shape
    return shape, [np.ascontiguousarray(v.ravel()) for v in values]


def chi(alpha, alpha0, mu, omega, case: str = "I", dim: int = 3) -> np.ndarray:
    """Temperature ratio chi = T0/T (VGK14 eq. 3.3 for Case I; Grad's uniform-shear-flow
    solution for Case II). Arguments broadcast together; alpha, alpha0 in (0, 1]; mu = m0/m
    and omega = sigma0/sigma positive. Raises ValueError naming a bad parameter."""
    shape, (a, a0, m, o) = _broadcast(alpha=alpha, alpha0=alpha0, mu=mu, omega=omega)
    return _granseg.chi(a, a0, m, o, case, dim).reshape(shape)


def thermal_diffusion_factor(alpha, alpha0, mu, omega, case: str = "I", dim: int = 3) -> np.ndarray:
    """Thermal diffusion factor Lambda (VGK14 eq. Lrel, second Sonine) at chi of the case.
    Lambda < 0: the impurity goes to the hot wall; Lambda > 0: to the cold wall."""
    shape, (a, a0, m, o) = _broadcast(alpha=alpha, alpha0=alpha0, mu=mu, omega=omega)
    return _granseg.thermal_diffusion_factor(a, a0, m, o, case, dim).reshape(shape)


def barodiffusion_factor(alpha, alpha0, mu, omega, case: str = "I", dim: int = 3) -> np.ndarray:
    """Barodiffusion factor Lambda_p = (D0* + D*)/D0* = 1 - mu/chi at chi of the case: under
    gravity, d ln(n0/n)/dy = -Lambda d ln T/dy - Lambda_p d ln p/dy (docs/theory/GRAVITY.md)."""
    shape, (a, a0, m, o) = _broadcast(alpha=alpha, alpha0=alpha0, mu=mu, omega=omega)
    return _granseg.barodiffusion_factor(a, a0, m, o, case, dim).reshape(shape)


def gravity_profile(
    y, T, lambda_: float, lambda_p: float, g: Optional[float] = None, n=None, p=None
) -> Dict[str, np.ndarray]:
    """The theory's n0/n along a profile under gravity (docs/theory/GRAVITY.md eq. 6):
    n0/n = C T^-Lambda p^-Lambda_p over bins of equal width at increasing positions y, with C
    such that sum(n * n0/n) = sum(n) (n0/n in units of its global N0/N).

    Give the pressure p (for example n*T of a simulation's profiles), or gravity g along -y
    (in units of T-/(m lambda), lengths in mean free paths), from which p is hydrostatic,
    d ln p/dy = -g/T. n defaults to p/T. Returns a dict of "p" and "impurity_fraction"
    (with the pressure term) and "impurity_fraction_no_gravity" (C T^-Lambda, VGK14)."""
    y = np.ascontiguousarray(y, dtype=np.float64)
    t = np.ascontiguousarray(T, dtype=np.float64)
    if (g is None) == (p is None):
        raise ValueError("give exactly one of g (hydrostatic pressure) and p (a measured pressure)")
    if p is None:
        p = _granseg.hydrostatic_pressure(y, t, float(g))
    p = np.ascontiguousarray(p, dtype=np.float64)
    n = p / t if n is None else np.ascontiguousarray(n, dtype=np.float64)
    flat = np.ones_like(p)
    return {
        "p": p,
        "impurity_fraction": _granseg.gravity_impurity_fraction(n, t, p, lambda_, lambda_p),
        "impurity_fraction_no_gravity": _granseg.gravity_impurity_fraction(n, t, flat, lambda_, lambda_p),
    }


def diffusion_coefficients(
    alpha, alpha0, mu, omega, case: str = "I", dim: int = 3, thermostat: str = "derived"
) -> Dict[str, np.ndarray]:
    """The columns of `granseg theory coefficients`: chi, the cooling rates zeta* (eq. 3.5) and
    zeta0* (eq. 3.6, at chi) in units of nu = n sigma^(d-1) sqrt(2T/m), the collision
    frequencies nu1..nu7 (VGK14 A4-A10) and A, B, C, D (A11-A14), the reduced diffusion
    coefficients D0*, DT*, D* in the first (eq. 3.2: d0_first, dt_first, d_first) and second
    (A1-A3: d0, dt, d) Sonine approximations, and Lambda. `thermostat` selects the determinant's
    forcing term: "derived" (mu zeta*/chi), "printed" (zeta*, as in the appendix) or "none"."""
    shape, (a, a0, m, o) = _broadcast(alpha=alpha, alpha0=alpha0, mu=mu, omega=omega)
    out = _granseg.diffusion_coefficients(a, a0, m, o, case, dim, thermostat)
    return {k: v.reshape(shape) for k, v in out.items()}


def marginal_mu(
    omega, alpha, alpha0, case: str = "I", dim: int = 3, mu_min: float = 0.01, mu_max: float = 100.0, points: int = 400
) -> np.ndarray:
    """The primary (lowest) mass ratio mu_c at which Lambda = 0 (VGK14 Fig. 4), NaN where the
    scan finds no sign change of Lambda in [mu_min, mu_max] (0 < mu_min < mu_max) on `points`
    log-spaced mass ratios, in [2, 1000000] (too few can step over a pair of roots). Note the
    order: omega first, then alpha and alpha0."""
    shape, (o, a, a0) = _broadcast(omega=omega, alpha=alpha, alpha0=alpha0)
    return _granseg.marginal_mu_primary(o, a, a0, case, dim, mu_min, mu_max, points).reshape(shape)


def marginal_mu_roots(
    omega: float, alpha: float, alpha0: float, case: str = "I", dim: int = 3, mu_min: float = 0.01,
    mu_max: float = 100.0, points: int = 400
) -> np.ndarray:
    """Every mass ratio mu_c in [mu_min, mu_max] at which Lambda changes sign, for one (omega,
    alpha, alpha0), in increasing order (the first is `marginal_mu`'s primary root; empty where
    there is none), as `granseg theory marginal` lists them: the scan of `marginal_mu`, each
    sign change refined by Brent's method."""
    return _granseg.marginal_mu_roots(float(omega), float(alpha), float(alpha0), case, dim, mu_min, mu_max, points)


def profiles(
    alpha: float,
    alpha0: float,
    mu: float,
    omega: float,
    case: str = "I",
    dim: int = 3,
    t_ratio: float = 5.0,
    h: float = 15.0,
    y=None,
) -> Dict[str, Any]:
    """Uniform-heat-flux bulk profiles between the walls (T+/T- = t_ratio, h in mean free
    paths): temperature (units of T-), density (units of the mean), impurity_fraction
    (n0/n over N0/N), the Case I noise_intensity xi^2 or the Case II flow_velocity, at positions
    y (default 31 from -h/2 to h/2), with chi, lambda and the pressure."""
    y = np.linspace(-h / 2, h / 2, 31) if y is None else np.asarray(y, dtype=np.float64)
    ys = np.ascontiguousarray(y.ravel())
    out = dict(_granseg.profiles(ys, float(alpha), float(alpha0), float(mu), float(omega), case, dim, t_ratio, h))
    # The arrays take the shape of y (a scalar y gives 0-d arrays).
    out = {k: (v.reshape(y.shape) if isinstance(v, np.ndarray) and v.shape == ys.shape else v) for k, v in out.items()}
    out["y"] = y
    return out


def usf(alpha: float, alpha0: float, mu: float, omega: float, dim: int = 3) -> Dict[str, float]:
    """The Case II uniform-shear-flow state in Grad's approximation: chi, the reduced shear
    rate a_star, the gas pressure tensor p_ij (units of nT) and the impurity's p0_ij (units of
    n0 T)."""
    return dict(_granseg.usf(float(alpha), float(alpha0), float(mu), float(omega), dim))


def _merge(base: Dict[str, Any], extra: Mapping[str, Any]) -> Dict[str, Any]:
    out = {k: (dict(v) if isinstance(v, dict) else v) for k, v in base.items()}
    for k, v in extra.items():
        if "." in k:
            table, key = k.split(".", 1)
            out = _merge(out, {table: {key: v}})
        elif isinstance(v, Mapping) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = _merge({}, v) if isinstance(v, Mapping) else v
    return out


def _plain(settings: Mapping[str, Any], prefix: str = "") -> Dict[str, Any]:
    """The settings with NumPy scalars as Python numbers; a NaN or infinite number is a
    ValueError naming its key (JSON cannot carry it)."""
    out: Dict[str, Any] = {}
    for k, v in settings.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            v = _plain(v, key + ".")
        elif isinstance(v, np.generic) or (isinstance(v, np.ndarray) and v.ndim == 0):
            v = v.item()
        if isinstance(v, float) and not np.isfinite(v):
            raise ValueError(f"{key} = {v} is not a finite number")
        out[k] = v
    return out


class Result:
    """A finished simulation: `summary` (the summary.json content), `profiles` (NumPy arrays
    per bin, the columns of profiles.csv: y in mean free paths, n, u_x, T, P_xx, P_yy, P_zz
    (0 in d = 2), P_xy, q_y, q_y_sampled, P_yy_flux, P_xy_flux, cooling_rate, forcing_rate, exchange_rate,
    zeta_star, n0, u0_x, T0, chi, q_x, P0_xx, P0_yy, P0_zz, P0_xy, q0_x, q0_y, in_bulk: the impurity's
    stress P0_ij/n0 and heat flux q0/n0 per impurity, about the gas's flow), `snapshots` (MD runs with ``output.snapshots = True``: one dict per frame of
    replica 0 with time in mean free times, lengths (sigma) and periodic axes of the box, and
    per particle kind (0 gas, 1 impurity), radius, positions and velocities as (N, 3) arrays
    in sigma and sqrt(T-/m), y from -L_y/2 to L_y/2 with L_y the wall separation in sigma),
    and the main numbers as attributes (None where a run was too short for an error bar, and
    Lambda None where it is undefined: `lambda_undefined` says why)."""

    def __init__(
        self,
        summary: Dict[str, Any],
        profiles: Dict[str, np.ndarray],
        snapshots: Optional[List[Dict[str, Any]]] = None,
    ):
        self.summary = summary
        self.profiles = profiles
        self.snapshots = snapshots or []

    chi = property(lambda self: self.summary["chi"], doc="Temperature ratio T0/T in the bulk.")
    chi_err = property(lambda self: self.summary["chi_err"], doc="Statistical error of chi.")
    lambda_ = property(
        lambda self: self.summary["lambda"],
        doc="Thermal diffusion factor Lambda in the bulk (None with T+ = T-: see lambda_undefined).",
    )
    lambda_undefined = property(
        lambda self: self.summary.get("lambda_undefined"),
        doc="Why there is no Lambda (T+ = T-: no temperature gradient), else None.",
    )
    lambda_err = property(lambda self: self.summary["lambda_err"], doc="Statistical error of Lambda.")
    theory = property(lambda self: self.summary["theory"], doc="The theory's chi and lambda for this case (or None).")
    heat_flux_spread = property(lambda self: self.summary["heat_flux_spread"], doc="Relative spread of q_y in the bulk.")
    pyy_spread = property(lambda self: self.summary["pyy_spread"], doc="Relative spread of P_yy in the bulk.")
    heat_flux_spread_noise = property(
        lambda self: self.summary["heat_flux_spread_noise"],
        doc="The spread of q_y that the run's noise alone would give (a flat q_y's expected spread).",
    )
    moments = property(
        lambda self: self.summary["moments"],
        doc="The bulk's reduced pressure tensors of the gas (gas_pressure: P*_ij = sum P_ij / sum nT) and of "
        "the impurity about the gas's flow (impurity_pressure: P0*_ij = sum n0 P0_ij/n0 / sum n0 T), each with "
        "xx, yy, zz, xy, and the bulk means of q_x, q0_x/n0, q0_y/n0.",
    )
    pyy_spread_noise = property(
        lambda self: self.summary["pyy_spread_noise"],
        doc="The spread of P_yy that the run's noise alone would give.",
    )

    def dataframe(self):
        """The profiles as a pandas DataFrame (pandas must be installed)."""
        try:
            import pandas as pd
        except ImportError as e:
            raise ImportError("Result.dataframe needs pandas: pip install pandas") from e
        return pd.DataFrame(self.profiles)

    def __repr__(self) -> str:
        def show(x: Optional[float]) -> str:
            return "None" if x is None else f"{x:.5f}"

        lam = "undefined" if self.lambda_undefined else f"{show(self.lambda_)} ± {show(self.lambda_err)}"
        return f"Result(chi={show(self.chi)} ± {show(self.chi_err)}, lambda={lam})"


class Simulation:
    """A DSMC or MD run with the settings of the TOML input (`granseg run --help` lists the
    keys), given as a dict, as keyword arguments (nested dicts or dotted keys such as
    ``**{"gas.alpha": 0.9}``), or from a TOML file with `Simulation.from_toml`. The settings are
    validated at once (ValueError naming the key, value and allowed range; what the run
    ignores, the table of the engine not chosen or the Case I forcing's keys in another case,
    is a UserWarning); what only building
    the system can tell (MD: the particles fit, the box holds three cells) is checked by
    `run`."""

    def __init__(self, settings: Optional[Mapping[str, Any]] = None, **kwargs: Any):
        """`settings` as the TOML input's tables (dotted keys allowed), updated by `kwargs`."""
        if settings is not None and not isinstance(settings, Mapping):
            raise TypeError(
                f"settings must be a dict of the TOML input's tables, not {type(settings).__name__}"
                " (a TOML file: Simulation.from_toml(path))"
            )
        self.settings = _plain(_merge(_merge({}, settings or {}), kwargs))
        _granseg.validate(json.dumps(self.settings))

    @classmethod
    def from_toml(cls, path: "os.PathLike[str] | str") -> "Simulation":
        """The settings of a `granseg run` input file."""
        if sys.version_info >= (3, 11):
            import tomllib
        else:  # pragma: no cover
            import tomli as tomllib
        with open(path, "rb") as f:
            data = f.read()
        # As `granseg run` words it: the file, then what is wrong with it.
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError as e:
            raise ValueError(
                f"{os.fspath(path)}: not a text file (byte {e.start} is not UTF-8): the input is a TOML text file"
            ) from None
        try:
            settings = tomllib.loads(text)
        except tomllib.TOMLDecodeError as e:
            raise ValueError(f"{os.fspath(path)}: {e}") from None
        return cls(settings)

    def run(
        self,
        callback: Optional[Callable[[int, int], Optional[bool]]] = None,
        progress: bool = False,
        checkpoint: "Optional[os.PathLike[str] | str]" = None,
    ) -> Result:
        """Run to the end. `callback(done, total)` is called a few times a second with the
        gas collisions done and planned; returning False stops the run (RuntimeError "the
        run was cancelled"), and an exception it raises stops the run and is raised again.
        `progress=True` prints a progress line. The GIL is released while the engine runs;
        Ctrl-C stops the run (at the end of the current sampling block, warmup tenth or Case II
        calibration round) and raises KeyboardInterrupt. `checkpoint` (a file path) keeps the run's state there as
        `granseg run` keeps DIR/checkpoint.bin: a run stopped by Ctrl-C or the callback goes
        on from it when run again with the same settings, to the numbers of an uninterrupted
        run; a checkpoint of other settings is a ValueError; the file is removed at the end.
        Returns a `Result`."""
        cb = callback
        if progress:
            def cb(done: int, total: int) -> Optional[bool]:  # noqa: E306
                print(f"\r{100 * done / max(total, 1):5.1f}% of {total} collisions", end="", file=sys.stderr)
                return callback(done, total) if callback else None
        try:
            path = None if checkpoint is None else os.fspath(checkpoint)
            if path is not None and os.path.isdir(path):
                raise ValueError(
                    f"checkpoint = {path} is a folder: give a file path, such as {os.path.join(path, 'checkpoint.bin')}"
                )
            summary, prof, snapshots = _granseg.run(json.dumps(self.settings), cb, path)
        finally:
            if progress:
                print(file=sys.stderr)
        summary = json.loads(summary)
        for warning in summary.get("warnings", []):
            warnings.warn(warning, UserWarning, stacklevel=2)
        return Result(summary, dict(prof), list(snapshots))


class SweepError(ValueError):
    """Some runs of a `sweep` failed. `results` holds every run's Result in the order of the
    settings (None where it failed), so the runs that ended are not lost; `errors` maps the
    index of each failed entry to why."""

    def __init__(self, results: List[Optional[Result]], errors: Dict[int, str]):
        first = errors[min(errors)]
        super().__init__(f"{first} ({len(errors)} of {len(results)} runs failed; the others are in .results)")
        self.results = results
        self.errors = errors

    def __reduce__(self):
        # Pickled (multiprocessing, concurrent.futures) with what it was made from.
        return (SweepError, (self.results, self.errors))


def sweep(settings: "List[Mapping[str, Any] | Simulation]") -> List[Result]:
    """Run many simulations (a list of settings dicts as for `Simulation`, or Simulations) on all cores; the
    Results in the same order. Every entry is validated first (a ValueError names the entry,
    ``settings[k]``); if runs fail, `SweepError` (a ValueError naming the first failed entry)
    is raised once all have ended, with the Results of the others in its `results`; Ctrl-C
    stops them all and raises KeyboardInterrupt."""
    if isinstance(settings, Mapping):
        raise TypeError("sweep takes a list of settings dicts, not one dict")
    texts = []
    for k, s in enumerate(settings):
        try:
            # What a setting ignores warns at the caller's line, naming the entry.
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                simulation = s if isinstance(s, Simulation) else Simulation(s)
        except ValueError as e:
            raise ValueError(f"settings[{k}]: {e}") from None
        for w in caught:
            warnings.warn(f"settings[{k}]: {w.message}", w.category, stacklevel=2)
        texts.append(json.dumps(simulation.settings))
    results: List[Optional[Result]] = []
    errors: Dict[int, str] = {}
    for k, (ran, error) in enumerate(_granseg.sweep(texts)):
        if ran is None:
            results.append(None)
            errors[k] = str(error)
        else:
            summary, prof, snapshots = ran
            summary = json.loads(summary)
            for warning in summary.get("warnings", []):
                warnings.warn(f"settings[{k}]: {warning}", UserWarning, stacklevel=2)
            results.append(Result(summary, dict(prof), list(snapshots)))
    if errors:
        raise SweepError(results, errors)
    return [r for r in results if r is not None]
