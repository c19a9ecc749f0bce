"""Coverage of granseg's blocking error bars, with and without a target error
(docs/VALIDATION.md, "Error bars, and runs to a target error").

usage: python3 docs/studies/error_bars.py ENGINE CASE MODE SEEDS  (MODE: truth | fixed | target)
with ENGINE dsmc or md, CASE I; run MODE truth first. Runs granseg once per seed (two at a time,
one thread each) in $STUDY_DIR (default ./error_bars_study) and prints, for chi and Lambda, the
fraction of runs whose value lies within 1 and 2 of its own error bars of the truth; TARGET
sets target_lambda_err (the table used 0.04 for DSMC, 0.13 for MD). The binary is $GRANSEG_BIN
(default target/release/granseg).
"""
import json, os, subprocess, sys, concurrent.futures as cf, statistics

BIN = os.environ.get("GRANSEG_BIN", "target/release/granseg")
HERE = os.environ.get("STUDY_DIR", "error_bars_study")

BASE = """engine = "{engine}"
case = "{case}"
seed = {seed}
[gas]
alpha = 0.9
[impurity]
alpha0 = 0.9
mu = 2.0
omega = 1.0
[geometry]
h = 10.0
t_ratio = 3.0
[run]
particles = {particles}
warmup = {warmup}
sample = {sample}
replicas = 2
{run_extra}
{tables}
"""

SETTINGS = {
    "dsmc": dict(particles=2000, warmup=100, tables=""),
    "md": dict(particles=1000, warmup=100, tables="[md]\nimpurities = 100\n"),
}
MODES = {
    # sample, extra [run] keys
    "fixed": (200, ""),
    "target": (2000, "block = 20\ntarget_lambda_err = {target}\n"),
    "truth": (20000, ""),
}


def run(engine, case, mode, seed, target):
    """The summary of one run (run once: an existing summary is read back)."""
    s = SETTINGS[engine]
    sample, extra = MODES[mode]
    text = BASE.format(engine=engine, case=case, seed=seed, sample=sample,
                       run_extra=extra.format(target=target), **s)
    if mode == "truth":
        text += "[output]\nblocks = 40\n"
    d = os.path.join(HERE, "runs", f"{engine}_{case}_{mode}_{seed}")
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, "in.toml"), "w") as f:
        f.write(text)
    if not os.path.exists(os.path.join(d, "out", "summary.json")):
        threads = "2" if mode == "truth" else "1"
        subprocess.run([BIN, "run", os.path.join(d, "in.toml"), "--out", os.path.join(d, "out"),
                        "--quiet", "--threads", threads], check=True, capture_output=True)
    with open(os.path.join(d, "out", "summary.json")) as f:
        return json.load(f)


def main():
    os.makedirs(HERE, exist_ok=True)
    engine, case, mode, seeds = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
    target = float(os.environ.get("TARGET", "0.05"))
    if mode == "truth":
        s = run(engine, case, "truth", 1000, target)
        truth = {k: s[k] for k in ["chi", "chi_err", "lambda", "lambda_err", "sampled"]}
        with open(os.path.join(HERE, f"truth_{engine}_{case}.json"), "w") as f:
            json.dump(truth, f)
        print(truth)
        return
    with open(os.path.join(HERE, f"truth_{engine}_{case}.json")) as f:
        truth = json.load(f)
    with cf.ThreadPoolExecutor(2) as ex:
        runs = list(ex.map(lambda k: run(engine, case, mode, k, target), range(1, seeds + 1)))
    out = {"engine": engine, "case": case, "mode": mode, "runs": len(runs), "target": target if mode == "target" else None}
    for key in ["chi", "lambda"]:
        z = [abs(r[key] - truth[key]) / r[key + "_err"] for r in runs]
        out[key + "_within_1"] = sum(x <= 1 for x in z) / len(z)
        out[key + "_within_2"] = sum(x <= 2 for x in z) / len(z)
        out[key + "_err_median"] = statistics.median(r[key + "_err"] for r in runs)
        out[key + "_spread"] = statistics.stdev(r[key] for r in runs)
    out["sampled_median"] = statistics.median(r["sampled"] for r in runs)
    out["reached"] = sum(bool(r.get("target", {}) and r["target"]["reached"]) for r in runs)
    print(json.dumps(out))
    with open(os.path.join(HERE, "results.jsonl"), "a") as f:
        f.write(json.dumps(out) + "\n")


main()
