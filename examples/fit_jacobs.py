"""Identification of eqn (37) (Jacobs et al., Fig. 6): t_n = a1 + a2 (1 − cos β)³,
wear rate = a3 t_n^q, with a1 = 0.111, a2 = 0.018, a3 = 6.72, q = 2.78.

Points are sampled from (37) on β ∈ [0, π] (ERRATA §3.9), exactly and with small seeded
multiplicative noise, and the four constants recovered by ``fit_jacobs_model``.
Run ``python examples/fit_jacobs.py`` to print the table and write results/fit_jacobs.png.
"""

from pathlib import Path

import numpy as np

from fefric.laws import jacobs_model
from fefric.laws.fitting import fit_jacobs_model, fit_wear

TRUE = {"a1": 0.111, "a2": 0.018, "a3": 6.72, "q": 2.78}


def sample(n_points=25, noise=0.0, seed=1994):
    """(β, t_n, rate) from eqn (37) with relative Gaussian noise of size ``noise``."""
    beta = np.linspace(0.0, np.pi, n_points)
    t_n = jacobs_model(beta, TRUE["a1"], TRUE["a2"])[0]
    rate = TRUE["a3"] * t_n ** TRUE["q"]
    rng = np.random.default_rng(seed)
    t_n = t_n * (1.0 + noise * rng.standard_normal(n_points))
    rate = rate * (1.0 + noise * rng.standard_normal(n_points))
    return beta, t_n, rate


def main(n_points=25, noise=0.01, seed=1994):
    """Recovered constants {"exact": {...}, "noisy": {...}, "wear_only": {...}}."""
    results = {}
    for name, level in (("exact", 0.0), ("noisy", noise)):
        beta, t_n, rate = sample(n_points, level, seed)
        a1, a2, a3, q = fit_jacobs_model(beta, t_n, rate)
        results[name] = {"a1": a1, "a2": a2, "a3": a3, "q": q}
    beta, t_n, rate = sample(n_points, 0.0, seed)
    wear = fit_wear(beta, rate, t_n)
    results["wear_only"] = {"a3": wear.a3, "q": wear.q}
    return results


if __name__ == "__main__":
    from matplotlib.figure import Figure

    results = main()
    print(f"{'':10s}" + "".join(f"{k:>12s}" for k in TRUE))
    print(f"{'true':10s}" + "".join(f"{v:12.6g}" for v in TRUE.values()))
    for name in ("exact", "noisy"):
        print(f"{name:10s}" + "".join(f"{results[name][k]:12.6g}" for k in TRUE))
    beta, t_n, rate = sample(25, 0.01, 1994)
    fit = results["noisy"]
    fine = np.linspace(0.0, np.pi, 200)
    model_t = jacobs_model(fine, fit["a1"], fit["a2"])[0]
    fig = Figure(figsize=(9, 3.5), layout="constrained")
    ax1, ax2 = fig.subplots(1, 2)
    ax1.plot(beta, t_n, "o", label="samples (1 % noise)")
    ax1.plot(fine, model_t, label="fit")
    ax1.set(xlabel="β [rad]", ylabel="t_n", title="(a) friction coefficient, eqn (37)₁")
    ax2.plot(beta, rate, "o", label="samples (1 % noise)")
    ax2.plot(fine, fit["a3"] * model_t ** fit["q"], label="fit")
    ax2.set(xlabel="β [rad]", ylabel="wear rate", title="(b) wear rate, eqn (37)₂")
    ax1.legend()
    out = Path("results/fit_jacobs.png")
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")
