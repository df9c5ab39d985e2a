"""Error of the wear profile against run time: a fixed cycle factor k against an error
tolerance (``[cycles] accelerate`` against ``[cycles] tolerance``).

Two scenes, each run to the same number of cycles:

- ``cylinder``: the reciprocating cylinder of examples/wear_cylinder_2d.py (the half disc
  of meshes/half_cylinder_2d.msh, dead load, γ = 0.5, 4 steps a stroke), 1000 cycles;
- ``pin``: the pin on a turning disc of examples/pin_on_disc_3d.py (``small``: 6 × 6 × 3,
  8 steps a turn), 300 turns (past its steady state).

The reference of each is the run that computes every cycle (k = 1, named in the table).
Error = max |w − w_ref| / max w_ref over the contact nodes, w the block's final wear
depth. Every row gives its seconds and its computed cycles; the ratios are against the
reference run of the same scene, in the same session.

``--long``: the cylinder to 10⁵ cycles at tolerance 1e-2 and at 2.5e-3 (the error of the
first against the second), with the example's γ = 0.5 (worn deeper than the block after
about 1.4·10⁴ cycles: fefric warns, and the run describes no body from there on) and
with γ = 0.005 (the depth of 10³ cycles at 0.5), and the pin on the 12 × 12 × 6 block
(``full``) from its first contact to its steady state (``until = "steady"``), with their
seconds.

Run: ``python benchmarks/wear_jumping.py [--scene cylinder|pin|both|none] [--long]`` → tables,
results/bench/wear_jumping.csv and wear_jumping.png.
"""

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np
from _common import RESULTS, machine, scratch_folder, table, write_csv

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
import pin_on_disc_3d  # noqa: E402
import wear_cylinder_2d  # noqa: E402

from fefric.io.history import read_history  # noqa: E402
from fefric.io.output import read_checkpoint  # noqa: E402
from fefric.io.scene import scene_from_dict  # noqa: E402
from fefric.run import run_scene  # noqa: E402

FACTORS = (1, 2, 4, 8, 16, 32, 64)
TOLERANCES = (1e-1, 3e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4)


def cylinder(count, cycles, gamma=None):
    """The reciprocating cylinder to ``count`` cycles, ``cycles`` the rest of [cycles]
    (``gamma``: its wear coefficient, default the example's 0.5)."""
    d = wear_cylinder_2d.scene("small")
    for segment in d["load"][1:]:
        segment["steps"] = 4
    d["cycles"] = {"first": 2, "count": count, **cycles}
    if gamma is not None:
        d["wear"]["gamma"] = gamma
    return d


def pin(count, cycles, size="small"):
    """The pin on the disc to ``count`` turns."""
    d = pin_on_disc_3d.scene(size)
    d["cycles"] = {"first": 2, "count": count, **cycles}
    return d


SCENES = {"cylinder": (cylinder, 1000), "pin": (pin, 300)}


def run(d):
    """(final wear, seconds, computed cycles, represented cycles) of the scene ``d``."""
    sc = scene_from_dict(d)
    steps = sum(segment.steps for segment in sc.loads[sc.cycles.first - 1 :])
    press = sum(segment.steps for segment in sc.loads[: sc.cycles.first - 1])
    with scratch_folder() as folder:
        start = time.perf_counter()
        summary = run_scene(sc, folder, write=False)
        seconds = time.perf_counter() - start
        wear = read_checkpoint(folder)[0]["contact.wear"]
        represented = float(read_history(folder)["cycles"][-1])
    return wear, seconds, (summary.steps - press) / steps, represented


def study(name, count=None, factors=FACTORS[1:], tolerances=TOLERANCES):
    """The rows of one scene: the reference, fixed factors, tolerances."""
    make, default = SCENES[name]
    count = count or default
    reference, ref_seconds, ref_cycles, _ = run(make(count, {}))
    rows = []
    for kind, values in (("accelerate", (1, *factors)), ("tolerance", tolerances)):
        for value in values:
            if kind == "accelerate" and value == 1:
                wear, seconds, computed = reference, ref_seconds, ref_cycles
            else:
                wear, seconds, computed, represented = run(make(count, {kind: value}))
                assert math.isclose(represented, count, rel_tol=1e-9), represented
            error = float(np.max(np.abs(wear - reference)) / np.max(reference))
            row = {
                "scene": name,
                "cycles": count,
                "mode": kind,
                "value": value,
                "error": error,
                "wall_s": seconds,
                "computed": computed,
                "fewer_cycles": ref_cycles / computed,
                "speedup": ref_seconds / seconds,
            }
            rows.append(row)
            print(row, flush=True)
    return rows


def long_runs(count=100_000):
    """The cylinder to ``count`` cycles at 1e-2 and 2.5e-3, with the example's γ (which
    wears it deeper than the block long before 10⁵ cycles) and with γ scaled by
    1000 / ``count`` (the depth of 10³ cycles of the example); the full pin to its
    steady state."""
    rows = []
    for gamma, label in ((None, "γ = 0.5"), (0.5 * 1000 / count, f"γ = {0.5e3 / count:g}")):
        wear, seconds, computed, _ = run(cylinder(count, {"tolerance": 1e-2}, gamma))
        print({"cylinder tol 1e-2": count, "wall_s": seconds, "computed": computed}, flush=True)
        fine, fine_seconds, fine_computed, _ = run(cylinder(count, {"tolerance": 2.5e-3}, gamma))
        name = f"cylinder, {count:g} cycles, {label}, max depth {np.max(fine):.3g}"
        error = float(np.max(np.abs(wear - fine)) / np.max(fine))
        rows.append({"run": f"{name}, tol 1e-2", "wall_s": seconds, "computed": computed,
                     "error_vs_2.5e-3": error})  # fmt: skip
        rows.append({"run": f"{name}, tol 2.5e-3", "wall_s": fine_seconds,
                     "computed": fine_computed})  # fmt: skip
        print(rows[-2:], flush=True)
    d = pin(100_000, {"tolerance": 1e-2, "until": "steady"}, size="full")
    _, seconds, computed, represented = run(d)
    rows.append(
        {
            "run": "pin 12x12x6 to its steady state",
            "wall_s": seconds,
            "computed": computed,
            "represented": represented,
        }
    )
    return rows


def picture(rows):
    from matplotlib.figure import Figure
    from matplotlib.ticker import NullFormatter

    scenes = sorted({r["scene"] for r in rows})
    fig = Figure(figsize=(5.5 * len(scenes), 4.2), layout="constrained")
    for ax, name in zip(np.atleast_1d(fig.subplots(1, len(scenes))), scenes, strict=True):
        for kind, marker in (("accelerate", "s-"), ("tolerance", "o-")):
            mine = [r for r in rows if r["scene"] == name and r["mode"] == kind and r["error"] > 0]
            ax.loglog(
                [r["wall_s"] for r in mine],
                [r["error"] for r in mine],
                marker,
                label="fixed factor k" if kind == "accelerate" else "tolerance",
            )
            for r in mine:
                label = f"k={r['value']:g}" if kind == "accelerate" else f"{r['value']:g}"
                ax.annotate(
                    label,
                    (r["wall_s"], r["error"]),
                    fontsize=7,
                    textcoords="offset points",
                    # k above its point, a tolerance below: the two series cross
                    xytext=(3, 3) if kind == "accelerate" else (3, -9),
                )
        reference = next(r for r in rows if r["scene"] == name and r["value"] == 1)
        ax.axvline(reference["wall_s"], color="0.6", ls=":", label="k = 1 (the reference)")
        ax.set(xlabel="run time (s)", ylabel="wear profile error (max, / max depth)")
        ax.xaxis.set_minor_formatter(NullFormatter())  # the decades only: no crowded labels
        ax.set_title(f"{name}: {reference['cycles']} cycles", fontsize=10)
        ax.legend(fontsize=8)
    path = RESULTS / "wear_jumping.png"
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--scene", choices=("cylinder", "pin", "both", "none"), default="both")
    parser.add_argument("--long", action="store_true")
    parser.add_argument("--count", type=int, help="the cylinder's cycles (default 1000)")
    parser.add_argument("--factors", type=float, nargs="+", default=FACTORS[1:])
    parser.add_argument("--tolerances", type=float, nargs="+", default=TOLERANCES)
    parser.add_argument("--long-count", type=int, default=100_000)
    args = parser.parse_args()
    print(machine())
    names = {"both": ("cylinder", "pin"), "none": ()}.get(args.scene, (args.scene,))
    counts = {"cylinder": args.count}
    rows = [
        row
        for name in names
        for row in study(name, counts.get(name), tuple(args.factors), tuple(args.tolerances))
    ]
    columns = [
        "scene",
        "cycles",
        "mode",
        "value",
        "error",
        "wall_s",
        "computed",
        "fewer_cycles",
        "speedup",
    ]
    if rows:
        table(rows, columns, "error of the final wear profile against run time")
        write_csv("wear_jumping.csv", rows, columns)
        picture(rows)
    if args.long:
        long = long_runs(args.long_count)
        table(long, ["run", "wall_s", "computed", "error_vs_2.5e-3", "represented"], "long runs")


if __name__ == "__main__":
    main()
