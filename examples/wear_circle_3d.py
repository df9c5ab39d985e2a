"""A block driven around a circle: every sliding direction occurs, and the wear rate
follows j(β) = d̃(β)^q around the track (eqn 35).

The top of a 3D block pressed by a dead load F moves on a circle (``[[load]] arc``).
In a step the bottom of the block slides by Δs in a direction β; its worn volume per
unit normal force and unit slip distance is then γ d̃(β)^q (Σ A p = F, all nodes slide
alike), so the rate measured at each step traces j(β) of the elliptic law over a full
turn: largest along orthotropy axis 1 (θ), smallest along axis 2, π-periodic.

The rate is measured against the slip of the bottom (the mean increment of the
contact nodes' ``slip``), not against the travel of the top. The two differ by the
elastic shear of the block, whose direction follows the friction force: at the start
of the turn the shear built up by the radial approach (along x) turns by 90° within a
few steps, so the bottom slips farther than the top travels (+34 % on the second step
of the full size, whose steps are short compared with the shear); along the turn the
shear keeps rotating with the force direction α(β) ≠ β, so the top's chord and the
bottom's slip differ in length and direction by a few per cent, π-periodically
(``rate_per_travel`` below). Against the bottom's mean slip the rate follows γ j(β)
to about 1 % once the turn has started (the nodes do not slide exactly alike).

Run ``python examples/wear_circle_3d.py [small|full]``; the run and the picture go to
results/examples/wear_circle_3d/SIZE/.
"""

from pathlib import Path

import meshio
import numpy as np

from fefric.io.output import read_pvd
from fefric.io.scene import scene_from_dict
from fefric.laws import point_rule
from fefric.run import run_scene

#: the example's own folders, OUT / size (never a shipped scene's results/NAME/)
OUT = Path(__file__).resolve().parents[1] / "results" / "examples" / "wear_circle_3d"
FORCE, RADIUS, GAMMA, Q, THETA = 0.005, 0.1, 0.01, 2.0, 0.5
SIZES = {"small": {"cells": [4, 4, 2], "steps": 36}, "full": {"cells": [12, 12, 4], "steps": 180}}


def scene(size="small"):
    s = SIZES[size]
    dead = {"force": ["free", "free", -FORCE]}
    return {
        "mesh": {"box": [1.0, 1.0, 0.5], "cells": s["cells"]},
        "material": {"E": 1.0, "nu": 0.3},
        "contact": {"penalty_normal": 10.0, "penalty_tangential": 100.0},
        "friction": {
            "limit": "elliptic",
            "c1": 0.4,
            "c2": 0.2,
            "theta": THETA,
            "potential": "elliptic",
            "p": 0.5,
        },
        "wear": {"gamma": GAMMA, "q": Q},
        "load": [
            {"steps": 2, "displacement": [0.0, 0.0, "free"], **dead},
            {"steps": s["steps"] // 8, "displacement": [RADIUS, 0.0, "free"], **dead},
            {
                "steps": s["steps"],
                "displacement": [RADIUS, 0.0, "free"],
                **dead,
                "arc": {"center": [0.0, 0.0], "turns": 1.0},
            },
        ],
    }


def _mean_slip(out_dir):
    """Mean accumulated slip (x, y) of the contact face's nodes at every written step."""
    means = []
    for _, name in read_pvd(out_dir):
        mesh = meshio.read(Path(out_dir) / name)
        bottom = np.isclose(mesh.points[:, 2], 0.0)
        means.append(mesh.point_data["slip"][bottom, :2].mean(axis=0))
    return np.array(means)


def main(size="small", out_dir=None):
    """Measured wear rate per step of the turn against γ j(β) of the slip direction."""
    out_dir = Path(out_dir or OUT / size)
    sc = scene_from_dict(scene(size))
    run_scene(sc, out_dir, overwrite=True)
    history = np.genfromtxt(out_dir / "history.csv", delimiter=",", names=True)
    n = SIZES[size]["steps"]
    volume = history["wear_volume"][-(n + 1) :]
    slip = np.diff(_mean_slip(out_dir)[-(n + 1) :], axis=0)  # per step of the turn
    beta = np.arctan2(slip[:, 1], slip[:, 0])
    rate = np.diff(volume) / (FORCE * np.linalg.norm(slip, axis=1))
    angle = 2 * np.pi * np.arange(n + 1) / n
    chord = np.diff(RADIUS * np.column_stack([np.cos(angle), np.sin(angle)]), axis=0)
    beta_top = np.arctan2(chord[:, 1], chord[:, 0])
    return {
        "beta": beta,
        "rate": rate,
        "expected": GAMMA * point_rule(sc.law, beta).d ** Q,
        "beta_top": beta_top,
        "rate_per_travel": np.diff(volume) / (FORCE * np.linalg.norm(chord, axis=1)),
        "expected_top": GAMMA * point_rule(sc.law, beta_top).d ** Q,
        "out_dir": out_dir,
    }


def plot(r):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(5.5, 5.5), layout="constrained")
    ax = fig.subplots(subplot_kw={"projection": "polar"})
    ax.plot(r["beta"], r["rate"], "o", ms=3, label="FE: ΔV / (F |Δs|), per step")
    order = np.argsort(r["beta"])
    ax.plot(r["beta"][order], r["expected"][order], "-", label="γ j(β) = γ d̃(β)^q")
    # three labels of the rate, on a white ground where they cross the curve
    top = float(np.max(r["expected"]))
    ax.set_rticks(np.round(top * np.array([1 / 3, 2 / 3, 1.0]), 5))
    ax.set_rlabel_position(np.degrees(THETA) + 90.0)  # along axis 2, the curve's waist
    ax.tick_params(axis="y", labelsize=7)
    for label in ax.get_yticklabels():
        label.set_bbox({"facecolor": "white", "edgecolor": "none", "alpha": 0.8, "pad": 1})
    ax.set_title(
        "wear rate (per unit N and slip) against the slip direction β [°]", fontsize=10, pad=14
    )
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.06), ncol=2, fontsize=8)
    path = Path(r["out_dir"]) / "wear_rate.png"
    fig.savefig(path, dpi=110)
    return path


if __name__ == "__main__":
    from _common import report, shown, size_from_argv

    r = main(size_from_argv("wear_circle_3d"))
    err = np.abs(r["rate"] / r["expected"] - 1)
    top = r["rate_per_travel"] / r["expected_top"] - 1
    print("wear rate per unit normal force and slip distance, against γ j(β) of eqn (35):")
    print(f"  against the bottom's slip: max deviation {err[2:].max():.2e} (from the 3rd step)")
    print(
        f"  against the top's travel:  {top.min():+.1%} to {top.max():+.1%} (elastic shear of "
        f"the block: first steps {', '.join(f'{t:+.1%}' for t in top[:3])}, then ±"
        f"{np.abs(top[len(top) // 4 :]).max():.1%} along the turn)"
    )
    picture = plot(r)
    out = shown(r["out_dir"])
    report(
        [
            f"{shown(picture)}: measured rate (dots) on the law's j(β) (line)",
            f"ParaView: {out}/results.pvd, colour by wear_depth; step through the turn: "
            "the worn face darkens fastest while the block slides along axis 1 (θ = 0.5)",
            f"{out}/history.csv: wear_volume per step (the rate is its increment / (F |Δs|))",
        ]
    )
