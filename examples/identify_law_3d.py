"""Identification: recover θ and p of a hidden law from a sweep's sliding forces.

A block with a hidden anisotropic, non-associated law (elliptic limit c1 = 0.35,
c2 = 0.2, axes at θ = 0.7 rad, elliptic potential p = 0.4, eqn 42) is slid in n
directions β over half a turn (the law is centrally symmetric) by one ``fefric.sweep``.
Its forces are the measurements, as from a tribometer that slides a specimen in
several directions: T = −(Ft1, Ft2) gives t_n(β) = T·e_β/N and t_t(β) = T·e_β⊥/N.

The law is then identified from them, with the fitting helpers of
:mod:`fefric.laws.fitting`:

1. θ by a scan: for each trial θ, :func:`~fefric.laws.fitting.fit_limit` fits c1, c2
   and p to t_n(β − θ) (the procedure of Fig. 11, in the law's axes); the θ with the
   smallest residual is kept;
2. c1, c2, θ and p together by least squares on t_n and t_t (eqns 29–31), the model
   being :func:`~fefric.laws.fitting.limit_law` turned by θ.

An ellipse at θ with axes (c1, c2) is the one at θ + π/2 with (c2, c1), and θ is
defined modulo π: the result is given with c1 ≥ c2 and θ in [0, π).

Run ``python examples/identify_law_3d.py [small|full]``; outputs in
results/examples/identify_law_3d/SIZE/.
"""

import dataclasses
import math
import shutil
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

import fefric
from fefric.laws import point_rule
from fefric.laws.fitting import fit_limit, limit_law

ROOT = Path(__file__).resolve().parents[1]
#: the example's own folders, OUT / size (never a shipped scene's results/NAME/)
OUT = ROOT / "results" / "examples" / "identify_law_3d"
HIDDEN = {"c1": 0.35, "c2": 0.2, "theta": 0.7, "p": 0.4}
#: per size: mesh cells, number of sliding directions, trial θ of the scan
SIZES = {"small": ([4, 4, 2], 6, 6), "full": ([8, 8, 4], 18, 24)}


def scene(cells, law=HIDDEN):
    """The block with the (hidden) law, pressed, then slid 0.12 (direction swept)."""
    return {
        "mesh": {"box": [1.0, 1.0, 0.5], "cells": list(cells)},
        "friction": {"limit": "elliptic", "potential": "elliptic", **law},
        "load": [
            {"steps": 2, "displacement": [0.0, 0.0, -0.01]},
            {"steps": 40, "displacement": [0.12, 0.0, -0.01]},
        ],
    }


def measure(cells, n_directions, out_dir, client=None):
    """The sweep: β, t_n and t_t of each direction from the final forces."""
    grid = {"load.1.direction": {"start": 0.0, "stop": math.pi, "num": n_directions}}
    grid["load.1.direction"]["endpoint"] = False
    shutil.rmtree(out_dir, ignore_errors=True)
    rows = fefric.sweep(scene(cells), grid, client=client, out=out_dir, write_vtu=False)
    bad = [r for r in rows if r["status"] != "ok"]
    if bad:
        raise RuntimeError(f"{bad[0]['variant']}: {bad[0]['message']}")
    beta = np.array([r["load.1.direction"] for r in rows])
    T = -np.array([[r["Ft1"], r["Ft2"]] for r in rows]) / np.array([r["Fn"] for r in rows])[:, None]
    t_n = T[:, 0] * np.cos(beta) + T[:, 1] * np.sin(beta)
    t_t = -T[:, 0] * np.sin(beta) + T[:, 1] * np.cos(beta)
    return beta, t_n, t_t


def model(x):
    """The law of x = (c1, c2, θ, p): limit_law in its axes, turned by θ."""
    c1, c2, theta, p = x
    return dataclasses.replace(limit_law("elliptic", [c1, c2], p), theta=float(theta))


def scan_theta(beta, t_n, n_trials):
    """Step 1: fit_limit (c1, c2, p) in the axes of each trial θ; (rms, θ, fit) per θ."""
    scan = []
    for theta in np.linspace(0.0, math.pi, n_trials, endpoint=False):
        fit = fit_limit(beta - theta, t_n, limit="elliptic", p=None)
        scan.append((fit.rms, float(theta), fit))
    return scan


def identify(beta, t_n, t_t, n_trials):
    """c1, c2, θ, p from t_n(β) and t_t(β) (steps 1 and 2)."""
    scan = scan_theta(beta, t_n, n_trials)
    _, theta0, fit = min(scan, key=lambda s: s[0])
    x0 = [fit.table["c1"], fit.table["c2"], theta0, fit.table["p"]]

    def residual(x):
        r = point_rule(model(x), beta)
        return np.concatenate([r.t_n - t_n, r.t_t - t_t])

    sol = least_squares(
        residual,
        x0,
        bounds=([1e-6, 1e-6, -np.inf, 0.0], [np.inf, np.inf, np.inf, 1.0]),
        xtol=1e-14,
        ftol=1e-14,
        gtol=1e-14,
    )
    c1, c2, theta, p = sol.x
    if c2 > c1:  # the same ellipse with its axes named the other way
        c1, c2, theta = c2, c1, theta + 0.5 * math.pi
    found = {"c1": float(c1), "c2": float(c2), "theta": float(theta % math.pi), "p": float(p)}
    rms = float(np.sqrt(np.mean(sol.fun**2)))
    return found, rms, scan


def main(size="small", out_dir=None, client=None):
    """Measure with a sweep, identify, and compare with the hidden law."""
    out_dir = Path(out_dir or OUT / size)
    cells, n_directions, n_trials = SIZES[size]
    beta, t_n, t_t = measure(cells, n_directions, out_dir / "sweep", client)
    found, rms, scan = identify(beta, t_n, t_t, n_trials)
    errors = {k: found[k] - HIDDEN[k] for k in HIDDEN}
    return {
        "beta": beta,
        "t_n": t_n,
        "t_t": t_t,
        "found": found,
        "errors": errors,
        "rms": rms,
        "scan": [(theta, rms) for rms, theta, _ in scan],
        "out_dir": out_dir,
    }


def plot(r):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    beta = np.linspace(0.0, math.pi, 361)
    hidden = point_rule(model([HIDDEN[k] for k in ("c1", "c2", "theta", "p")]), beta)
    found = point_rule(model([r["found"][k] for k in ("c1", "c2", "theta", "p")]), beta)
    deg = np.degrees  # the pictures in degrees, as every fefric picture
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.5))
    ax1.plot(deg(beta), hidden.t_n, "k-", lw=3, alpha=0.3, label="hidden law")
    ax1.plot(deg(beta), found.t_n, "C0-", label="identified $t_n$")
    ax1.plot(deg(beta), found.t_t, "C1-", label="identified $t_t$")
    ax1.plot(deg(beta), hidden.t_t, "k-", lw=3, alpha=0.3)
    ax1.plot(deg(r["beta"]), r["t_n"], "o", color="C0", label="FE sweep $t_n$")
    ax1.plot(deg(r["beta"]), r["t_t"], "s", color="C1", label="FE sweep $t_t$")
    ax1.set_xlabel("sliding direction β [°]")
    ax1.set_ylabel("force / N")
    f = r["found"]
    ax1.set_title(
        f"θ = {f['theta']:.4f} rad (hidden {HIDDEN['theta']}), p = {f['p']:.4f} "
        f"(hidden {HIDDEN['p']})",
        fontsize=9,
    )
    ax1.legend(fontsize=8)
    theta, rms = np.array(r["scan"]).T
    ax2.semilogy(deg(theta), rms, "o-")
    ax2.axvline(deg(HIDDEN["theta"]), color="k", ls=":")
    ax2.set_xlabel("trial θ [°]")
    ax2.set_ylabel("rms of fit_limit on $t_n$")
    ax2.set_title("step 1: the scan over θ", fontsize=9)
    fig.tight_layout()
    fig.savefig(r["out_dir"] / "identify.png", dpi=120)


if __name__ == "__main__":
    from _common import report, shown, size_from_argv

    results = main(size_from_argv("identify_law_3d"))
    print(f"{len(results['beta'])} sliding directions; rms of the fit {results['rms']:.2e}")
    for key in HIDDEN:
        print(
            f"{key:>6}: identified {results['found'][key]:.6f}, hidden {HIDDEN[key]}, "
            f"error {results['errors'][key]:.1e}"
        )
    plot(results)
    out = shown(results["out_dir"])
    report(
        [
            f"{out}/identify.png: the sweep's t_n, t_t (dots), the identified law's curves "
            "over the hidden law's (thick grey), and the scan over θ of step 1",
            f"{out}/sweep/summary.csv: the forces of each sliding direction (the 'measurements')",
            "the errors above: identified − hidden, for c1, c2, θ (rad) and p",
        ]
    )
