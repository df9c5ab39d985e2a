"""Error of the wear profile against wall time: steps per stroke and cycle jumping.

The 2D block of tests/test_wear_evolution.py (10 × 3 cells, dead load, finite friction, Archard
wear strong enough to redistribute the pressure) slides back and forth for 8 cycles.
The reference has 64 steps per stroke and no jumping. Rows: (a) steps per stroke
n = 2 … 32 without jumping; (b) n = 8 with ``accelerate`` k = 1 … 8 (8/k computed
cycles). Error = max |w − w_ref| / max w_ref over the contact nodes.

Run: ``python benchmarks/wear_error_vs_time.py`` → table,
results/bench/wear_error_vs_time.csv and .png.
"""

import csv
import time
from pathlib import Path

import numpy as np
from _common import scratch_folder

from fefric.io.output import read_checkpoint
from fefric.io.scene import scene_from_dict
from fefric.run import run_scene

CYCLES, STROKE, GAMMA, FORCE = 8, 0.1, 2.0, 0.02


def scene(steps, accelerate=1.0, penalty=1.0):
    hold = {"force": ["free", -FORCE]}
    return scene_from_dict(
        {
            "mesh": {"box": [2.0, 0.5], "cells": [10, 3]},
            "material": {"E": 1.0, "nu": 0.0},
            "contact": {"penalty_normal": penalty, "penalty_tangential": 100.0},
            "friction": {"limit": "elliptic", "c1": 0.4, "c2": 0.2, "theta": 0.3},
            "wear": {"gamma": GAMMA},
            "load": [
                {"steps": 2, "displacement": [0.0, "free"], **hold},
                {"steps": steps, "displacement": [STROKE, "free"], **hold},
                {"steps": steps, "displacement": [0.0, "free"], **hold},
            ],
            "cycles": {"count": CYCLES, "first": 2, "accelerate": accelerate},
        }
    )


def timed(sc):
    with scratch_folder() as d:
        start = time.perf_counter()
        run_scene(sc, d, write=False)
        wall = time.perf_counter() - start
        return read_checkpoint(d)[0]["contact.wear"], wall


def main():
    reference, ref_wall = timed(scene(64))
    rows = [("reference", 64, 1, 0.0, ref_wall)]
    for n in (2, 4, 8, 16, 32):
        w, wall = timed(scene(n))
        rows.append(("steps", n, 1, float(np.max(np.abs(w - reference)) / reference.max()), wall))
    for k in (2, 4, 8):
        w, wall = timed(scene(8, float(k)))
        rows.append(
            ("accelerate", 8, k, float(np.max(np.abs(w - reference)) / reference.max()), wall)
        )
    return rows


if __name__ == "__main__":
    rows = main()
    print(f"{'study':>10s} {'steps/stroke':>12s} {'k':>3s} {'error':>10s} {'wall [s]':>9s}")
    for study, n, k, err, wall in rows:
        print(f"{study:>10s} {n:12d} {k:3d} {err:10.3e} {wall:9.2f}")
    steps = [r for r in rows if r[0] == "steps"]
    order = -np.polyfit(np.log([r[1] for r in steps]), np.log([r[3] for r in steps]), 1)[0]
    print(f"observed order in the steps per stroke: {order:.2f}")
    out = Path("results/bench")
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "wear_error_vs_time.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["study", "steps_per_stroke", "accelerate", "error", "wall_s"])
        writer.writerows(rows)
    from matplotlib.figure import Figure

    fig = Figure(figsize=(5, 4), layout="constrained")
    ax = fig.subplots()
    for study, marker in (("steps", "o-"), ("accelerate", "s-")):
        sel = [r for r in rows if r[0] == study]
        ax.loglog([r[4] for r in sel], [r[3] for r in sel], marker, label=study)
        for r in sel:
            ax.annotate(f"n={r[1]}" if study == "steps" else f"k={r[2]}", (r[4], r[3]))
    ax.set(xlabel="wall time [s]", ylabel="max wear error / max wear", title="wear: error vs time")
    ax.legend()
    fig.savefig(out / "wear_error_vs_time.png", dpi=120)
