"""Tests of the Python package against the Rust command line and the engines.

The `granseg` binary is found through $GRANSEG_BIN, else target/release/granseg of the
repository; the theory values must equal what the CLI prints to the last digit (JSON carries
shortest round-trip floats, so 1e-14 relative is a loose bound).
"""

import json
import os
import pathlib
import signal
import subprocess
import threading
import time

import numpy as np
import pytest

import granseg

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = os.environ.get("GRANSEG_BIN", str(ROOT / "target" / "release" / "granseg"))


def cli(*args):
    out = subprocess.run([BIN, *args], check=True, capture_output=True, text=True)
    return out.stdout


def cli_rows(*args):
    """The rows of a theory command's JSON document (beside them: version, command, units)."""
    document = json.loads(cli(*args))
    assert "sigma = m = 1" in document["units"]
    return document["rows"]


@pytest.mark.parametrize("case", ["I", "II"])
@pytest.mark.parametrize("dim", [2, 3])
def test_theory_equals_cli(case, dim):
    rows = cli_rows("theory", "lambda", "--alpha", "0.5:1:6", "--alpha0", "0.7,0.9", "--mu", "0.5,2",
                    "--omega", "1.5", "--case", case, "--dim", str(dim), "--format", "json")
    a = np.array([r["alpha"] for r in rows])
    a0 = np.array([r["alpha0"] for r in rows])
    mu = np.array([r["mu"] for r in rows])
    chi = granseg.chi(a, a0, mu, 1.5, case=case, dim=dim)
    lam = granseg.thermal_diffusion_factor(a, a0, mu, 1.5, case=case, dim=dim)
    np.testing.assert_allclose(chi, [r["chi"] for r in rows], rtol=1e-14, atol=0)
    np.testing.assert_allclose(lam, [r["lambda"] for r in rows], rtol=1e-14, atol=1e-16)


def test_coefficients_and_marginal_equal_cli():
    rows = cli_rows("theory", "coefficients", "--alpha", "0.8", "--alpha0", "0.6", "--mu", "3", "--omega", "2",
                    "--case", "I", "--thermostat", "printed", "--format", "json")
    c = granseg.diffusion_coefficients(0.8, 0.6, 3.0, 2.0, case="I", thermostat="printed")
    assert sorted(c) == sorted(k for k in rows[0] if k not in ("alpha", "alpha0", "mu", "omega", "dim", "case",
                                                                 "thermostat")), "the CLI's columns"
    for key in c:
        assert c[key] == pytest.approx(rows[0][key], rel=1e-14), key
    rows = cli_rows("theory", "marginal", "--alpha", "0.9", "--alpha0", "0.7", "--omega", "0.5,1,2",
                    "--case", "II", "--format", "json")
    mu_c = granseg.marginal_mu(np.array([0.5, 1.0, 2.0]), 0.9, 0.7, case="II")
    np.testing.assert_allclose(mu_c, [r["mu_c"] for r in rows], rtol=1e-14)
    # Every root: at alpha = alpha0 = 0.5, omega = 2 Lambda changes sign twice.
    rows = cli_rows("theory", "marginal", "--alpha", "0.5", "--alpha0", "0.5", "--omega", "2", "--format", "json")
    roots = granseg.marginal_mu_roots(2.0, 0.5, 0.5)
    assert len(roots) == 2 and roots[0] == granseg.marginal_mu(2.0, 0.5, 0.5)
    np.testing.assert_allclose(roots, rows[0]["roots"], rtol=1e-14)
    assert len(granseg.marginal_mu_roots(0.2, 0.5, 0.5)) == 0


def test_an_unsolvable_point_is_nan_and_the_others_are_kept():
    # No chi root is bracketed at mu = 1e300 (nor for Case II, whose search starts at Case I's);
    # the CLI prints "-" for that row.
    with pytest.warns(RuntimeWarning, match=r"1 of 3 points have no solution and are NaN: no root of") as caught:
        out = granseg.thermal_diffusion_factor(0.9, 0.9, [2.0, 1e300, 0.5], 1.0, case="II")
    assert caught[0].filename == __file__
    assert np.isnan(out[1]) and np.isfinite(out[[0, 2]]).all()
    assert out[0] == granseg.thermal_diffusion_factor(0.9, 0.9, 2.0, 1.0, case="II")
    with pytest.warns(RuntimeWarning, match="1 of 2 points"):
        d0 = granseg.diffusion_coefficients(0.9, 0.9, [2.0, 1e300], 1.0, case="II")["d0"]
    assert np.isnan(d0[1]) and np.isfinite(d0[0])


def test_broadcasting_shapes():
    out = granseg.chi(np.linspace(0.5, 1, 4)[:, None], 0.9, np.array([0.5, 1.0, 2.0]), 1.0)
    assert out.shape == (4, 3)
    assert np.ndim(granseg.thermal_diffusion_factor(0.9, 0.9, 2.0, 1.0)) == 0
    c = granseg.diffusion_coefficients([0.7, 0.9], 0.9, 2.0, 1.0)
    assert c["d0"].shape == (2,)
    p = granseg.profiles(0.9, 0.9, 2.0, 1.0, case="II", y=[-7.5, 0.0, 7.5])
    assert p["temperature"][0] == pytest.approx(1.0) and p["temperature"][-1] == pytest.approx(5.0)
    assert p["wall_speed_difference"] > 0
    u = granseg.usf(0.9, 0.9, 2.0, 1.0)
    assert u["a_star"] > 0 and u["p_xy"] < 0


@pytest.mark.parametrize("kwargs, message", [
    (dict(alpha=1.5, alpha0=0.9, mu=2.0, omega=1.0), "alpha = 1.5 is outside the allowed range (0, 1]"),
    (dict(alpha=0.9, alpha0=0.9, mu=np.nan, omega=1.0), "mu = NaN is outside the allowed range"),
    (dict(alpha=0.9, alpha0=0.9, mu=2.0, omega=-1.0), "omega = -1 is outside the allowed range"),
])
def test_bad_values_raise_value_error(kwargs, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)").replace("[", r"\[")):
        granseg.chi(**kwargs)
    with pytest.raises(ValueError):
        granseg.thermal_diffusion_factor(**kwargs, case="III")


TINY = {
    "engine": "dsmc", "case": "I", "seed": 5,
    "gas": {"alpha": 0.9},
    "impurity": {"alpha0": 0.9, "mu": 2.0, "omega": 1.0},
    "geometry": {"h": 10.0, "t_ratio": 3.0},
    "run": {"particles": 2000, "warmup": 5, "sample": 10, "replicas": 2},
}


def test_simulation_equals_granseg_run(tmp_path):
    sim = granseg.Simulation(TINY)
    calls = []
    result = sim.run(callback=lambda done, total: calls.append((done, total)))
    assert calls, "the callback was called"
    toml = tmp_path / "in.toml"
    toml.write_text("""engine = "dsmc"\ncase = "I"\nseed = 5\n[gas]\nalpha = 0.9\n[impurity]\nalpha0 = 0.9\nmu = 2.0
omega = 1.0\n[geometry]\nh = 10.0\nt_ratio = 3.0\n[run]\nparticles = 2000\nwarmup = 5\nsample = 10\nreplicas = 2\n""")
    cli("run", str(toml), "--out", str(tmp_path / "out"), "--quiet")
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    for key in ["chi", "chi_err", "lambda", "lambda_err", "collisions", "heat_flux"]:
        assert result.summary[key] == summary[key], key
    assert result.chi == summary["chi"] and result.lambda_ == summary["lambda"]
    assert result.heat_flux_spread_noise == summary["heat_flux_spread_noise"] > 0
    assert result.pyy_spread_noise == summary["pyy_spread_noise"] > 0
    assert result.profiles["T"].shape == result.profiles["n0"].shape == (40,)
    # Result.profiles has the columns of profiles.csv, in order, with the same numbers.
    lines = [l for l in (tmp_path / "out" / "profiles.csv").read_text().splitlines() if not l.startswith("#")]
    assert list(result.profiles) == lines[0].split(",")
    table = np.array([[float(x) for x in l.split(",")] for l in lines[1:]])
    for k, column in enumerate(result.profiles):
        np.testing.assert_array_equal(result.profiles[column], table[:, k], err_msg=column)
    # The same from the TOML file and from keyword arguments with dotted keys: a dotted key
    # replaces its one setting (the others kept), and the run follows it.
    assert granseg.Simulation.from_toml(str(toml)).run().chi == result.chi
    heavier = granseg.Simulation(TINY, **{"impurity.mu": 3.0})
    assert heavier.settings["impurity"] == {"alpha0": 0.9, "mu": 3.0, "omega": 1.0}
    assert heavier.run().chi != result.chi
    kw = granseg.Simulation({**TINY, "impurity": {"alpha0": 0.9, "mu": 3.0, "omega": 1.0}}, **{"impurity.mu": 2.0})
    assert kw.run().lambda_ == result.lambda_


def test_bad_settings_and_stopping():
    with pytest.raises(ValueError, match="gas.alpha = 1.5 is outside the allowed range"):
        granseg.Simulation(TINY, **{"gas.alpha": 1.5})
    with pytest.raises(ValueError, match="unknown field `bogus`"):
        granseg.Simulation(TINY, bogus=1)
    # A callback that returns False stops the run.
    with pytest.raises(RuntimeError, match="cancelled"):
        granseg.Simulation(TINY, **{"run.sample": 2000}).run(callback=lambda done, total: False)


def test_an_unused_engine_table_is_a_warning():
    # As `granseg run` warns: the table of the engine not chosen is checked, and ignored.
    with pytest.warns(UserWarning, match=r'\[md\] is not used by engine = "dsmc"') as caught:
        granseg.Simulation(TINY, **{"md.kick_interval": 0.05})
    assert caught[0].filename == __file__, "the warning points at the caller's line"
    with pytest.warns(UserWarning, match=r'settings\[1\]: \[md\] is not used by engine = "dsmc"') as caught:
        granseg.sweep([TINY, {**TINY, "md.kick_interval": 0.05}])
    assert [w.filename for w in caught] == [__file__], "once, at the caller's line"
    with pytest.raises(ValueError, match="md.kick_interval"):
        granseg.Simulation(TINY, **{"md.kick_interval": -1.0})
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        granseg.Simulation(TINY)


def test_a_file_that_is_not_toml_is_a_value_error_naming_it(tmp_path):
    # As `granseg run` says it: the file, then what is wrong with it.
    binary = tmp_path / "binary.toml"
    binary.write_bytes(bytes(range(256)))
    with pytest.raises(ValueError, match=r"binary\.toml: not a text file \(byte 128 is not UTF-8\)"):
        granseg.Simulation.from_toml(binary)
    broken = tmp_path / "broken.toml"
    broken.write_text("engine = \n")
    with pytest.raises(ValueError, match=r"broken\.toml: "):
        granseg.Simulation.from_toml(broken)
    out = subprocess.run([BIN, "run", str(binary), "--out", str(tmp_path / "out")], capture_output=True, text=True)
    assert out.returncode == 2 and "binary.toml: not a text file (byte 128 is not UTF-8)" in out.stderr


def test_wrong_kinds_of_settings_are_named():
    with pytest.raises(TypeError, match=r"settings must be a dict of the TOML input's tables, not str \(a TOML file: Simulation.from_toml"):
        granseg.Simulation("case_I.toml")
    # A 0-d array is a number, and Simulations may be swept.
    s = granseg.Simulation(TINY, **{"gas.alpha": np.array(0.8)})
    assert s.settings["gas"]["alpha"] == 0.8
    with pytest.raises(ValueError, match=r"checkpoint = .* is a folder: give a file path, such as"):
        s.run(checkpoint=ROOT)
    [a, b] = granseg.sweep([s, dict(TINY, **{"run": dict(TINY["run"], particles=2000)})])
    assert a.summary["resolved"]["gas"]["alpha"] == 0.8 and b.summary["resolved"]["gas"]["alpha"] == 0.9


def test_settings_errors_name_the_key():
    with pytest.raises(ValueError, match=r"settings: `particles = 1.5`: invalid value: floating point `1.5`, expected a whole number"):
        granseg.Simulation(TINY, **{"run.particles": 1.5})
    # Whole numbers in floating-point form are counts, as a physicist writes them.
    whole = granseg.Simulation(TINY, **{"run.particles": 3e3})
    assert "particles = 3000\n" in granseg._granseg.validate(json.dumps(whole.settings))
    with pytest.raises(ValueError, match="gas.alpha = nan is not a finite number"):
        granseg.Simulation(TINY, **{"gas.alpha": float("nan")})
    # NumPy scalars are numbers, and dotted keys work inside a dict too.
    s = granseg.Simulation({**TINY, "gas.alpha": np.float64(0.8)}, **{"run.particles": np.int64(3000)})
    assert s.settings["gas"] == {"alpha": 0.8} and s.settings["run"]["particles"] == 3000
    with pytest.raises(TypeError, match="a list of settings dicts"):
        granseg.sweep(TINY)
    with pytest.raises(ValueError, match=r"settings\[1\]: gas.alpha = 1.5 is outside"):
        granseg.sweep([TINY, dict(TINY, gas={"alpha": 1.5})])


def ctrl_c_stops(call, after):
    """Send SIGINT `after` seconds into `call()`, check that it raises KeyboardInterrupt, and
    return the seconds it took. Python's own SIGINT handler is installed for it, also where the
    test runs in the background (a shell starts background jobs with SIGINT ignored, and Python
    then installs none)."""
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        timer = threading.Timer(after, lambda: os.kill(os.getpid(), signal.SIGINT))
        start = time.monotonic()
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            call()
        return time.monotonic() - start
    finally:
        signal.signal(signal.SIGINT, before)


def test_callback_errors_and_ctrl_c_stop_the_run():
    def fail(done, total):
        raise ZeroDivisionError("from the callback")

    with pytest.raises(ZeroDivisionError, match="from the callback"):
        granseg.Simulation(TINY).run(callback=fail)
    with pytest.raises(TypeError, match="callback must be callable"):
        granseg.Simulation(TINY).run(callback=5)
    # Ctrl-C half a second into a run of ~30 s stops it at its next check (a tenth of the
    # warmup, ~1 s here) and raises KeyboardInterrupt.
    long = granseg.Simulation(TINY, run={"particles": 20000, "warmup": 1000, "sample": 1000})
    assert ctrl_c_stops(long.run, after=0.5) < 15


def test_ctrl_c_stops_a_long_theory_call():
    # A marginal scan of 4000 omegas by 5000 mass ratios takes ~12 s; Ctrl-C 0.3 s into it
    # stops it at the next omega and raises KeyboardInterrupt (small calls run without a thread).
    omegas = np.linspace(0.2, 5.0, 4000)
    assert ctrl_c_stops(lambda: granseg.marginal_mu(omegas, 0.9, 0.7, points=5000), after=0.3) < 3
    # Not interrupted, a call long enough for its own thread (200 x 400 scan points) gives the
    # roots of small calls, evaluated at once.
    many = np.linspace(0.5, 2.0, 200)
    long_call = granseg.marginal_mu(many, 0.9, 0.7)
    assert np.isfinite(long_call).all()
    assert np.array_equal(long_call[::50], [granseg.marginal_mu(o, 0.9, 0.7) for o in many[::50]])


def test_short_md_run_without_error_bars_prints():
    # Too few sampling blocks for error bars, and for judging the fluxes' flatness: it says so.
    with pytest.warns(UserWarning, match="the noise is unknown"):
        r = granseg.Simulation(TINY, engine="md", run={"particles": 2000, "warmup": 2, "sample": 6}).run()
    assert r.chi_err is None and "± None" in repr(r)
    assert r.summary["heat_flux_flat"] is None


def test_profiles_take_the_shape_of_y():
    assert granseg.profiles(0.9, 0.9, 2.0, 1.0, y=[[0.0, 1.0], [2.0, 3.0]])["temperature"].shape == (2, 2)
    assert granseg.profiles(0.9, 0.9, 2.0, 1.0, y=0.0)["temperature"].shape == ()
    with pytest.raises(ValueError, match=r"points = 1e12 is outside the allowed range \[2, 1000000\]"):
        granseg.marginal_mu(1.0, 0.9, 0.7, points=10**12)
    # Negative integers are out of range too (a ValueError, not an OverflowError).
    with pytest.raises(ValueError, match=r"points = -1 is outside the allowed range \[2, 1000000\]"):
        granseg.marginal_mu(1.0, 0.9, 0.7, points=-1)
    for call in (lambda: granseg.chi(0.9, 0.9, 2.0, 1.0, dim=-1), lambda: granseg.usf(0.9, 0.9, 2.0, 1.0, dim=-1)):
        with pytest.raises(ValueError, match=r"dim = -1 is outside the allowed range \{2, 3\}"):
            call()


def test_sweep_on_all_cores():
    results = granseg.sweep([TINY, dict(TINY, case="II")])
    assert len(results) == 2
    assert results[0].summary["case"] == "I" and results[1].summary["case"] == "II"
    assert results[0].chi == granseg.Simulation(TINY).run().chi


def test_md_snapshots_as_arrays(tmp_path):
    settings = dict(TINY, engine="md", run={"particles": 500, "warmup": 5, "sample": 10, "replicas": 2})
    settings["output"] = {"blocks": 2, "snapshots": True}
    settings["md"] = {"impurities": 50}
    result = granseg.Simulation(settings).run()
    # A frame at the start of sampling and after each of the 2 blocks; 500 gas + 50 impurities.
    assert len(result.snapshots) == 3
    times = [s["time"] for s in result.snapshots]
    assert times == sorted(times) and times[0] < times[-1]
    frame = result.snapshots[-1]
    assert frame["positions"].shape == frame["velocities"].shape == (550, 3)
    assert list(frame["kind"]).count(1) == 50 and frame["periodic"] == [True, False, True]
    half = 0.5 * frame["lengths"][1]
    assert (abs(frame["positions"][:, 1]) <= half - frame["radius"] + 1e-9).all()
    # The same frames as the CLI's snapshots.xyz.
    toml = tmp_path / "in.toml"
    toml.write_text("""engine = "md"\ncase = "I"\nseed = 5\n[gas]\nalpha = 0.9\n[impurity]\nalpha0 = 0.9\nmu = 2.0
omega = 1.0\n[geometry]\nh = 10.0\nt_ratio = 3.0\n[run]\nparticles = 500\nwarmup = 5\nsample = 10\nreplicas = 2
[md]\nimpurities = 50\n[output]\nblocks = 2\nsnapshots = true\n""")
    cli("run", str(toml), "--out", str(tmp_path / "out"), "--quiet")
    lines = (tmp_path / "out" / "snapshots.xyz").read_text().splitlines()
    last = [list(map(float, line.split()[1:4])) for line in lines[-550:]]
    assert abs(frame["positions"] - last).max() < 1e-9


def test_a_stopped_run_goes_on_from_its_checkpoint(tmp_path):
    # ~2 s; the callback stops it once some collisions are done, at the next stretch.
    sim = granseg.Simulation(TINY, run={"particles": 5000, "warmup": 20, "sample": 200})
    whole = sim.run()
    path = tmp_path / "run.checkpoint"
    with pytest.raises(RuntimeError, match="cancelled"):
        sim.run(callback=lambda done, total: done == 0, checkpoint=path)
    assert path.exists()
    with pytest.raises(ValueError, match="another input"):
        granseg.Simulation(sim.settings, gas={"alpha": 0.8}).run(checkpoint=path)
    resumed = sim.run(checkpoint=str(path))
    assert not path.exists()
    assert (resumed.chi, resumed.lambda_) == (whole.chi, whole.lambda_)
    for column in ["n", "T", "n0", "chi"]:
        np.testing.assert_array_equal(resumed.profiles[column], whole.profiles[column])


def test_a_sweep_with_a_failed_run_keeps_the_others():
    # One impurity in 40 bins leaves bins it never visits: that run cannot be analysed.
    lonely = dict(TINY, engine="md", md={"impurities": 1})
    with pytest.raises(granseg.SweepError, match=r"settings\[1\]: .*no gas or impurity particle.*1 of 3 runs failed") as e:
        granseg.sweep([TINY, lonely, dict(TINY, case="II")])
    assert isinstance(e.value, ValueError)
    assert list(e.value.errors) == [1]
    first, failed, third = e.value.results
    assert failed is None and third.summary["case"] == "II"
    alone = granseg.Simulation(TINY).run()
    assert (first.chi, first.lambda_) == (alone.chi, alone.lambda_)


def test_a_summary_input_runs_again_and_errors_pickle():
    import pickle
    first = granseg.Simulation(TINY).run()
    # The resolved input holds nulls (unset wall speeds): they read as unset.
    again = granseg.Simulation(first.summary["resolved"]).run()
    assert (again.chi, again.lambda_) == (first.chi, first.lambda_)
    flat = granseg.Simulation(TINY, geometry={"t_ratio": 1.0}).run()
    assert flat.lambda_ is None and "no temperature gradient" in flat.lambda_undefined
    assert "lambda=undefined" in repr(flat)
    e = pickle.loads(pickle.dumps(granseg.SweepError([first, None], {1: "settings[1]: why"})))
    assert e.errors == {1: "settings[1]: why"} and e.results[0].chi == first.chi and "1 of 2" in str(e)


def test_a_target_error_stops_the_run_as_the_cli_does(tmp_path):
    # A target the run reaches within its cap: it stops at the first block (at least 10) whose
    # errors meet it, as `granseg run` of the same input does.
    target = {**TINY, "run": {**TINY["run"], "sample": 200, "block": 5, "target_lambda_err": 0.3}}
    result = granseg.Simulation(target).run()
    s = result.summary
    assert s["target"] == {"lambda_err": 0.3, "chi_err": None, "reached": True}
    assert 50 <= s["sampled"] < 200 and s["lambda_err"] <= 0.3
    toml = tmp_path / "in.toml"
    toml.write_text(
        'engine = "dsmc"\ncase = "I"\nseed = 5\n[gas]\nalpha = 0.9\n[impurity]\nalpha0 = 0.9\nmu = 2.0\n'
        "omega = 1.0\n[geometry]\nh = 10.0\nt_ratio = 3.0\n[run]\nparticles = 2000\nwarmup = 5\n"
        "sample = 200\nreplicas = 2\nblock = 5\ntarget_lambda_err = 0.3\n"
    )
    cli("run", str(toml), "--out", str(tmp_path / "out"), "--quiet")
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    for key in ["sampled", "target", "lambda", "lambda_err", "chi", "collisions"]:
        assert s[key] == summary[key], key
    with pytest.raises(ValueError, match="run.block = 5 is outside the allowed range"):
        granseg.Simulation(TINY, **{"run.block": 5})


def test_a_long_theory_call_logs_its_progress(caplog):
    # Case II on 2e6 points runs for ~5 s on the project's machine (chi's Grad equations at
    # every point, ~2.5 us each): its progress is logged after 2 s, as parts done of all.
    n = 2_000_000
    alpha = np.linspace(0.5, 1.0, n)
    with caplog.at_level("INFO", logger="granseg"):
        start = time.monotonic()
        out = granseg.thermal_diffusion_factor(alpha, 0.9, 2.0, 1.0, case="II")
        seconds = time.monotonic() - start
    assert out.shape == (n,) and np.isfinite(out).all()
    if seconds < 2.5:
        pytest.skip(f"the call took {seconds:.1f} s, too short to log (after 2 s)")
    lines = [r.getMessage() for r in caplog.records if r.name == "granseg"]
    assert lines and " parts done (" in lines[0], lines
    assert all(r.levelname == "INFO" for r in caplog.records if r.name == "granseg")


def test_gravity_theory_equals_cli_and_its_limits():
    rows = cli_rows("theory", "gravity", "--alpha", "0.7,0.9", "--mu", "0.5,4", "--case", "II", "--gravity", "0.02",
                    "--format", "json")
    a = np.array([r["alpha"] for r in rows])
    mu = np.array([r["mu"] for r in rows])
    lp = granseg.barodiffusion_factor(a, 0.9, mu, 1.0, case="II")
    np.testing.assert_allclose(lp, [r["lambda_p"] for r in rows], rtol=1e-14, atol=1e-16)
    # Lambda_p = 1 - mu/chi (docs/theory/GRAVITY.md sec. 4).
    np.testing.assert_allclose(lp, 1 - mu / granseg.chi(a, 0.9, mu, 1.0, case="II"), rtol=1e-12)
    # An elastic isothermal gas: n0/n proportional to exp(-(m0 - m) g y / T), exactly.
    y = np.linspace(-7.5, 7.5, 31)
    T = np.full_like(y, 1.7)
    mu0, g = 3.0, 0.05
    lam = granseg.thermal_diffusion_factor(1.0, 1.0, mu0, 1.0)
    prof = granseg.gravity_profile(y, T, float(lam), float(granseg.barodiffusion_factor(1.0, 1.0, mu0, 1.0)), g=g)
    f = prof["impurity_fraction"]
    np.testing.assert_allclose(np.log(f / f[0]), -(mu0 - 1) * g * (y - y[0]) / 1.7, rtol=0, atol=1e-12)
    # g = 0: VGK14's profile, to the last digit.
    Tg = 1 + 0.2 * (y - y[0])
    zero = granseg.gravity_profile(y, Tg, -0.2, 0.45, g=0.0)
    assert np.array_equal(zero["impurity_fraction"], zero["impurity_fraction_no_gravity"])
    with pytest.raises(ValueError, match="exactly one of g"):
        granseg.gravity_profile(y, T, 0.1, 0.2)
    with pytest.raises(ValueError, match="T = -1"):
        granseg.gravity_profile(y, -np.ones_like(y), 0.1, 0.2, g=0.1)
