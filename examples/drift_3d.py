"""Drift: a block pushed in x with y free slides at the angle the rule gives for α = 0.

The top of a 3D block is driven in x, its y displacement free (zero force) and pressed
by a dead load. In steady sliding the friction force can have no y component, so its
direction is α = 0 and the block slides (drifts) at β = ``law.slip_direction(0)``,
eqn (29): β = −arctan(g′/g) at α = 0 in global axes. Shown for a few orientations θ of
the elliptic non-associated law.

Run ``python examples/drift_3d.py [small|full]``; outputs in results/examples/drift_3d/SIZE/.
"""

from pathlib import Path

import meshio
import numpy as np

from fefric.io.output import step_file
from fefric.io.scene import scene_from_dict
from fefric.run import run_scene

#: the example's own folders, OUT / size (never a shipped scene's results/NAME/)
OUT = Path(__file__).resolve().parents[1] / "results" / "examples" / "drift_3d"
SIZES = {
    "small": ([6, 6, 2], (0.0, 0.5, 1.0)),
    "full": ([12, 12, 4], tuple(np.linspace(0, 1.5, 7))),
}


def scene_dict(theta, cells):
    force = ["free", "free", -0.02]
    return {
        "mesh": {"box": [1.0, 1.0, 0.25], "cells": list(cells)},
        "material": {"E": 1.0, "nu": 0.3},
        "contact": {"penalty_normal": 100.0, "penalty_tangential": 100.0},
        "friction": {
            "limit": "elliptic",
            "c1": 0.4,
            "c2": 0.2,
            "theta": float(theta),
            "potential": "elliptic",
            "p": 0.5,
        },
        "load": [
            {"steps": 2, "displacement": [0.0, "free", "free"], "force": force},
            {"steps": 10, "displacement": [0.1, "free", "free"], "force": force},
        ],
    }


def drift_angle(out_dir, n_steps):
    """Direction of the mean displacement increment of the bottom in the last step."""
    a = meshio.read(out_dir / step_file(n_steps - 1))
    b = meshio.read(out_dir / step_file(n_steps))
    bottom = np.isclose(a.points[:, 2], 0.0)
    du = (b.point_data["displacement"][bottom] - a.point_data["displacement"][bottom]).mean(0)
    return float(np.arctan2(du[1], du[0]))


def main(size="small", out_dir=None):
    """Drift angle (FE) and the rule's slip direction at α = 0, per θ."""
    out_dir = Path(out_dir or OUT / size)
    cells, thetas = SIZES[size]
    rows = []
    for theta in thetas:
        folder = out_dir / f"theta_{theta:.3f}"
        scene = scene_from_dict(scene_dict(theta, cells))
        summary = run_scene(scene, folder, overwrite=True)
        n = scene.total_steps
        rows.append(
            {
                "theta": float(theta),
                "drift_fe": drift_angle(folder, n),
                "drift_rule": float(scene.law.slip_direction(0.0)),
                "newton_mean": float(np.mean(summary.newton_iterations)),
            }
        )
    return {"rows": rows, "out_dir": out_dir}


if __name__ == "__main__":
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from _common import report, shown, size_from_argv

    r = main(size_from_argv("drift_3d"))
    print(f"{'theta':>8} {'drift FE':>12} {'rule':>12} {'diff':>10} {'Newton/step':>12}")
    for row in r["rows"]:
        diff = row["drift_fe"] - row["drift_rule"]
        print(
            f"{row['theta']:8.3f} {row['drift_fe']:12.6f} {row['drift_rule']:12.6f} "
            f"{diff:10.1e} {row['newton_mean']:12.2f}"
        )
    th = [row["theta"] for row in r["rows"]]
    fig, ax = plt.subplots(figsize=(5, 4))
    th = np.degrees(th)
    rule = np.degrees([row["drift_rule"] for row in r["rows"]])
    ax.plot(th, rule, "k-", label="rule: β(α = 0)")
    ax.plot(th, np.degrees([row["drift_fe"] for row in r["rows"]]), "o", label="FE drift")
    ax.set_xlabel("orientation θ of axis 1 [°]")
    ax.set_ylabel("drift angle [°]")
    ax.legend()
    fig.tight_layout()
    picture = r["out_dir"] / "drift.png"
    fig.savefig(picture, dpi=120)
    out = shown(r["out_dir"])
    report(
        [
            f"{shown(picture)}: the drift angle of the block against θ, FE (dots) on the rule",
            f"ParaView: {out}/theta_*/results.pvd (one run per θ), Warp By Vector "
            "(displacement) seen from above: the block moves off the x axis",
            "the drift angle is atan2(u_y, u_x) of the mean increment of the bottom's "
            "displacement in the last step, from the global x axis (rad in the table, "
            "degrees in the picture)",
        ]
    )
