"""A flat punch reciprocating at an angle to the orthotropy axes wears its face.

A 3D block (the punch) is pressed onto the rigid plane by a dead load and its top is
driven forward and back along global x, at θ = 0.5 rad to orthotropy axis 1 of an
elliptic, non-associated law (c1 = 0.4, c2 = 0.2, p = 0.5). The two strokes are the
repeated block of ``[cycles]``. In steady sliding every node slips by the top's
displacement and Σ A p = F, so a cycle wears the volume 2 s γ F d̃(β)^q with
d̃(0) = d̃(π) (eqns 33–36); the stick phases at the reversals make it slightly less.

Run ``python examples/wear_punch_3d.py`` for the table and results/wear_punch_3d.png.
"""

import csv
import tempfile
from pathlib import Path

import numpy as np

from fefric.io.output import read_checkpoint
from fefric.io.scene import scene_from_dict
from fefric.laws import point_rule
from fefric.run import run_scene

SIZES = {
    "small": {"cells": [6, 6, 2], "steps": 6, "cycles": 3},
    "full": {"cells": [16, 16, 6], "steps": 20, "cycles": 10},
}
FORCE, STROKE, GAMMA, Q, THETA = 0.005, 0.1, 0.02, 1.5, 0.5


def scene(size="small"):
    """The punch scene (a dict as in a scene file)."""
    s = SIZES[size]
    press = {"displacement": [0.0, 0.0, "free"], "force": ["free", "free", -FORCE]}
    forward = {"displacement": [STROKE, 0.0, "free"], "force": ["free", "free", -FORCE]}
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
            {"steps": 2, **press},
            {"steps": s["steps"], **forward},
            {"steps": s["steps"], **press},
        ],
        "cycles": {"count": s["cycles"], "first": 2},
    }


def main(size="small", out_dir=None):
    """Run the punch; the worn volume per cycle against 2 s γ F d̃(0)^q, and the profile."""
    data = scene(size)
    sc = scene_from_dict(data)
    shm = Path("/dev/shm")  # run_scene fsyncs every step: tmpfs when there is one
    with tempfile.TemporaryDirectory(dir=shm if shm.is_dir() else None) as tmp:
        folder = Path(out_dir or tmp)
        run_scene(sc, folder, write=False)
        with open(folder / "history.csv", newline="") as f:
            rows = list(csv.DictReader(f))
        arrays, _ = read_checkpoint(folder)
    volume = np.array([float(r["wear_volume"]) for r in rows])
    steps = 2 * SIZES[size]["steps"]
    per_cycle = np.diff(volume[1::steps])
    d_tilde = float(point_rule(sc.law, [0.0]).d[0])
    expected = 2 * STROKE * GAMMA * FORCE * d_tilde**Q
    drift = float(np.mean([float(r["Fy"]) for r in rows[2:]]))
    return {
        "per_cycle": per_cycle,
        "expected_per_cycle": expected,
        "d_tilde": d_tilde,
        "wear": arrays["wear"],
        "position": arrays["tangential_position"],
        "mean_Fy": drift,
    }


if __name__ == "__main__":
    from matplotlib.figure import Figure

    r = main("full")
    print(f"d̃(0) = {r['d_tilde']:.6f}; 2 s γ F d̃^q = {r['expected_per_cycle']:.6e}")
    for c, v in enumerate(r["per_cycle"], 1):
        print(f"cycle {c:2d}: worn volume {v:.6e}  ratio {v / r['expected_per_cycle']:.4f}")
    fig = Figure(figsize=(5, 4), layout="constrained")
    ax = fig.subplots()
    x, y = r["position"].T
    art = ax.tricontourf(x, y, r["wear"], 20)
    fig.colorbar(art, label="wear depth")
    ax.set(xlabel="x", ylabel="y", title="punch face: wear depth after the cycles")
    Path("results").mkdir(exist_ok=True)
    fig.savefig("results/wear_punch_3d.png", dpi=120)
