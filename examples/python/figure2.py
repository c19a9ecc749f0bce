"""VGK14 Fig. 2 from Python: the theory's Lambda against alpha = alpha0 for mu = 1/2 and 2
(Cases I and II), and one short DSMC run at alpha = 0.9, mu = 2 (Case I). Plots with
matplotlib when it is installed; prints the numbers either way. From the repository root,
with the package installed in a virtual environment (README, Python):

    python3 -m venv .venv && .venv/bin/pip install ./python
    .venv/bin/python examples/python/figure2.py
"""

import numpy as np

import granseg

alpha = np.linspace(0.5, 1.0, 11)
print("alpha   " + "  ".join(f"mu={mu:<4} {case:<3}" for mu in (0.5, 2.0) for case in ("I", "II")))
lines = {}
for mu in (0.5, 2.0):
    for case in ("I", "II"):
        lines[(mu, case)] = granseg.thermal_diffusion_factor(alpha, alpha, mu, 1.0, case=case)
for i, a in enumerate(alpha):
    print(f"{a:.2f}  " + "  ".join(f"{lines[k][i]:+.5f}   " for k in lines))

sim = granseg.Simulation(
    engine="dsmc", case="I", seed=1,
    gas={"alpha": 0.9}, impurity={"alpha0": 0.9, "mu": 2.0, "omega": 1.0},
    geometry={"h": 15.0, "t_ratio": 5.0}, run={"particles": 5000, "warmup": 50, "sample": 100},
)
result = sim.run()
print(f"DSMC, Case I, alpha = 0.9, mu = 2: Lambda = {result.lambda_:.4f} ± {result.lambda_err:.4f}"
      f" (theory {result.theory['lambda']:.4f}), chi = {result.chi:.4f} (theory {result.theory['chi']:.4f})")

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: no plot")
else:
    fine = np.linspace(0.5, 1.0, 101)
    for mu, color in ((0.5, "tab:blue"), (2.0, "tab:red")):
        for case, style in (("I", "--"), ("II", "-")):
            plt.plot(fine, granseg.thermal_diffusion_factor(fine, fine, mu, 1.0, case=case), style, color=color,
                     label=f"mu = {mu}, case {case}")
    plt.errorbar([0.9], [result.lambda_], yerr=[result.lambda_err], fmt="s", mfc="none", color="tab:red", label="DSMC")
    plt.xlabel("alpha = alpha0")
    plt.ylabel("Lambda")
    plt.legend()
    plt.savefig("figure2.png", dpi=120)
    print("wrote figure2.png")
