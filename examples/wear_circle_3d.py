"""A block driven around a circle: every sliding direction occurs, and the wear rate
follows j(β) = d̃(β)^q around the track (eqn 35).

The top of a 3D block pressed by a dead load moves on a circle (``[[load]] arc``). In a
step the block slides along the chord of the arc, direction β; its worn volume per unit
normal force and unit distance is then γ d̃(β)^q (Σ A p = F, all nodes slide alike),
so the rate measured at each step traces j(β) of the elliptic law over a full turn:
largest along orthotropy axis 1 (θ), smallest along axis 2, π-periodic.

Run ``python examples/wear_circle_3d.py`` for results/wear_circle_3d.png.
"""

import csv
import tempfile
from pathlib import Path

import numpy as np

from fefric.io.scene import scene_from_dict
from fefric.laws import point_rule
from fefric.run import run_scene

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


def main(size="small", out_dir=None):
    """Measured wear rate per step on the circle against γ j(β) of the chord direction."""
    sc = scene_from_dict(scene(size))
    shm = Path("/dev/shm")
    with tempfile.TemporaryDirectory(dir=shm if shm.is_dir() else None) as tmp:
        folder = Path(out_dir or tmp)
        run_scene(sc, folder, write=False)
        with open(folder / "history.csv", newline="") as f:
            rows = list(csv.DictReader(f))
    n = SIZES[size]["steps"]
    volume = np.array([float(r["wear_volume"]) for r in rows])[-(n + 1) :]
    angle = 2 * np.pi * np.arange(n + 1) / n
    top = RADIUS * np.column_stack([np.cos(angle), np.sin(angle)])
    chord = np.diff(top, axis=0)
    beta = np.arctan2(chord[:, 1], chord[:, 0])
    rate = np.diff(volume) / (FORCE * np.linalg.norm(chord, axis=1))
    return {
        "beta": beta,
        "rate": rate,
        "expected": GAMMA * point_rule(sc.law, beta).d ** Q,
    }


if __name__ == "__main__":
    from matplotlib.figure import Figure

    r = main("full")
    err = np.abs(r["rate"] / r["expected"] - 1)
    late = err[len(err) // 2 :].max()
    print(f"rate / γ j(β): max deviation {err.max():.3%}, over the last half turn {late:.3%}")
    fig = Figure(figsize=(5, 4), layout="constrained")
    ax = fig.subplots(subplot_kw={"projection": "polar"})
    ax.plot(r["beta"], r["rate"], "o", ms=3, label="FE, per step")
    ax.plot(r["beta"], r["expected"], "-", label="γ d̃(β)^q")
    ax.legend()
    Path("results").mkdir(exist_ok=True)
    fig.savefig("results/wear_circle_3d.png", dpi=120)
