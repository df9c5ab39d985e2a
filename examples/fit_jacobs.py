"""Identification of eqn (37) (Jacobs et al., Fig. 6): t_n = a1 + a2 (1 − cos β)³,
wear rate = a3 t_n^q, with a1 = 0.111, a2 = 0.018, a3 = 6.72, q = 2.78.

Points are sampled from (37) on β ∈ [0, π] (the paper's Fig. 6 range), exactly and
with small seeded multiplicative noise, and the four constants recovered by
``fit_jacobs_model``. Run ``python examples/fit_jacobs.py [small|full]`` (25 or 100 points) to
print the table and write results/examples/fit_jacobs/SIZE/fit.png and the samples as CSV.
"""

from pathlib import Path

import numpy as np

from fefric.laws import jacobs_model
from fefric.laws.fitting import fit_jacobs_model, fit_wear

TRUE = {"a1": 0.111, "a2": 0.018, "a3": 6.72, "q": 2.78}
#: the example's own folders, OUT / size (never a shipped scene's results/NAME/)
OUT = Path(__file__).resolve().parents[1] / "results" / "examples" / "fit_jacobs"
SIZES = {"small": 25, "full": 100}


def sample(n_points=25, noise=0.0, seed=1994):
    """(β, t_n, rate) from eqn (37) with relative Gaussian noise of size ``noise``."""
    beta = np.linspace(0.0, np.pi, n_points)
    t_n = jacobs_model(beta, TRUE["a1"], TRUE["a2"])[0]
    rate = TRUE["a3"] * t_n ** TRUE["q"]
    rng = np.random.default_rng(seed)
    t_n = t_n * (1.0 + noise * rng.standard_normal(n_points))
    rate = rate * (1.0 + noise * rng.standard_normal(n_points))
    return beta, t_n, rate


def main(size="small", out_dir=None, n_points=None, noise=0.01, seed=1994):
    """Recovered constants {"exact": {...}, "noisy": {...}, "wear_only": {...}}.

    ``n_points`` overrides the size's number of samples. With ``out_dir`` the picture
    and the samples are written there (:func:`plot`).
    """
    n_points = SIZES[size] if n_points is None else n_points
    results = {"n_points": n_points, "noise": noise, "seed": seed}
    for name, level in (("exact", 0.0), ("noisy", noise)):
        beta, t_n, rate = sample(n_points, level, seed)
        a1, a2, a3, q = fit_jacobs_model(beta, t_n, rate)
        results[name] = {"a1": a1, "a2": a2, "a3": a3, "q": q}
    beta, t_n, rate = sample(n_points, 0.0, seed)
    wear = fit_wear(beta, rate, t_n)
    results["wear_only"] = {"a3": wear.a3, "q": wear.q}
    if out_dir is not None:
        results["picture"] = plot(results, out_dir)
    return results


def plot(results, out_dir):
    """fit.png (samples and fit) and samples.csv (β [rad], t_n, wear rate)."""
    from matplotlib.figure import Figure

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    n, noise = results["n_points"], results["noise"]
    beta, t_n, rate = sample(n, noise, results["seed"])
    np.savetxt(
        out_dir / "samples.csv",
        np.column_stack([beta, t_n, rate]),
        delimiter=",",
        header="beta,t_n,wear_rate",
        comments="",
    )
    fit = results["noisy"]
    fine = np.linspace(0.0, np.pi, 200)
    model_t = jacobs_model(fine, fit["a1"], fit["a2"])[0]
    fig = Figure(figsize=(9, 3.5), layout="constrained")
    ax1, ax2 = fig.subplots(1, 2)
    label = f"samples ({noise:.0%} noise)"
    ax1.plot(np.degrees(beta), t_n, "o", label=label)
    ax1.plot(np.degrees(fine), model_t, label="fit")
    ax1.set(xlabel="β [°]", ylabel="t_n", title="(a) friction coefficient, eqn (37)₁")
    ax2.plot(np.degrees(beta), rate, "o", label=label)
    ax2.plot(np.degrees(fine), fit["a3"] * model_t ** fit["q"], label="fit")
    ax2.set(xlabel="β [°]", ylabel="wear rate", title="(b) wear rate, eqn (37)₂")
    ax1.legend()
    path = out_dir / "fit.png"
    fig.savefig(path, dpi=110)
    return path


if __name__ == "__main__":
    from _common import report, shown, size_from_argv

    size = size_from_argv("fit_jacobs")
    results = main(size, OUT / size)
    print(f"{'':10s}" + "".join(f"{k:>12s}" for k in TRUE))
    print(f"{'true':10s}" + "".join(f"{v:12.6g}" for v in TRUE.values()))
    for name in ("exact", "noisy"):
        print(f"{name:10s}" + "".join(f"{results[name][k]:12.6g}" for k in TRUE))
    picture = results["picture"]
    report(
        [
            f"{shown(picture)}: the samples and the fitted eqn (37)",
            "exact: the constants from noise-free samples (to rounding); noisy: from "
            f"{results['noise']:.0%} multiplicative noise, within a few per cent",
            f"{shown(picture.parent)}/samples.csv: the noisy samples (β in rad)",
        ]
    )
