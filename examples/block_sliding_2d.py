"""Plane strain block with asymmetric asperities: forward and backward friction differ.

Wedge asperities with faces at φ1 = 0.5 and φ2 = 0.2 (two-face sums, eqns 8–9) give a
friction coefficient μ⁺ = t_n(β = 0) sliding forward and μ⁻ = t_n(β = π) backward
(``law.in_plane_coefficients()``). A 2D block is pressed onto the plane, slid forward
and then back: −Ft1/Fn of the plane's force on the block settles at μ⁺ and then at
−μ⁻.

Run ``python examples/block_sliding_2d.py [small|full]``; outputs in
results/examples/block_sliding_2d/SIZE/.
"""

from pathlib import Path

import numpy as np

from fefric.io.scene import scene_from_dict
from fefric.run import run_scene

#: the example's own folders, OUT / size (never a shipped scene's results/NAME/)
OUT = Path(__file__).resolve().parents[1] / "results" / "examples" / "block_sliding_2d"
SIZES = {"small": ([20, 5], 10), "full": ([80, 20], 40)}
FRICTION = {"limit": "asperity", "mu": 0.3, "phi1": 0.5, "phi2": 0.2, "theta": 0.0}


def scene_dict(size="small"):
    cells, steps = SIZES[size]
    return {
        "mesh": {"box": [2.0, 0.5], "cells": cells, "element": "quad1"},
        "material": {"E": 1.0, "nu": 0.3},
        "plane": {"point": [0.0, 0.0], "normal": [0.0, 1.0]},
        "contact": {"penalty_normal": 100.0, "penalty_tangential": 100.0},
        "friction": dict(FRICTION),
        "load": [
            {"steps": 2, "displacement": [0.0, -0.01]},
            {"steps": steps, "displacement": [0.1, -0.01]},  # forward
            {"steps": 2 * steps, "displacement": [-0.1, -0.01]},  # and back
        ],
    }


def main(size="small", out_dir=None):
    """Force history and the two coefficients of the law."""
    out_dir = Path(out_dir or OUT / size)
    scene = scene_from_dict(scene_dict(size))
    summary = run_scene(scene, out_dir, overwrite=True)
    h = np.genfromtxt(out_dir / "history.csv", delimiter=",", names=True)
    mu_forward, mu_backward = scene.law.in_plane_coefficients()
    _, steps = SIZES[size]
    end_forward = 2 + steps - 1  # index of the last forward step
    ratio = -h["Ft1"] / h["Fn"]
    return {
        "time": h["time"],
        "ratio": ratio,
        "forward": float(ratio[end_forward]),
        "backward": float(ratio[-1]),
        "mu_forward": mu_forward,
        "mu_backward": mu_backward,
        "n_slip": h["n_slip"],
        "n_contact": h["n_contact"],
        "newton_iterations": np.asarray(summary.newton_iterations),
        "out_dir": out_dir,
    }


if __name__ == "__main__":
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from _common import report, shown, size_from_argv

    r = main(size_from_argv("block_sliding_2d"))
    print(f"forward:  -Ft1/Fn = {r['forward']:.6f}, mu+ = {r['mu_forward']:.6f}")
    print(f"backward: -Ft1/Fn = {r['backward']:.6f}, -mu- = {-r['mu_backward']:.6f}")
    its = r["newton_iterations"]
    print(f"Newton iterations per step: mean {its.mean():.2f}, max {its.max()}")
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(r["time"], r["ratio"], "o-", label="−Ft1/Fn (FE)")
    ax.axhline(r["mu_forward"], color="k", ls="--", label="μ⁺ (rule, β = 0)")
    ax.axhline(-r["mu_backward"], color="k", ls=":", label="−μ⁻ (rule, β = π)")
    ax.set_xlabel("time")
    ax.set_ylabel("friction force / normal force")
    ax.legend()
    fig.tight_layout()
    picture = r["out_dir"] / "force_history.png"
    fig.savefig(picture, dpi=120)
    out = shown(r["out_dir"])
    report(
        [
            f"{shown(picture)}: -Ft1/Fn settles at μ⁺ sliding forward and at -μ⁻ sliding back",
            f"ParaView: {out}/results.pvd, colour by contact_pressure or contact_status "
            "(2 = slip); the run's first steps press, the next slide forward, the last back",
            f"fefric plot {out} --field contact_pressure --out {out}/pictures/: p(x), q(x) "
            "curves along the contact face",
        ]
    )
