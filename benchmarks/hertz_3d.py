"""3D Hertz (the sphere of examples/hertz_3d.py): error against mesh size and run time,
linear tetrahedra (tet1) against quadratic hexahedra (hex2), and the fitted order.

Each run presses the sphere (R = 1, E = 1, ν = 0.45, a = 0.1 R) in the example's
geometric ramp; the error of a run is the larger of |a/a_Hertz − 1| and |p0/p0_Hertz − 1|
(both from the fitted profile p² against r²). The order of each element is the slope of
log(error of a) against log(h) over its meshes. Wall seconds are the whole run
(meshing, assembly, every step).

Run: ``.venv/bin/python benchmarks/hertz_3d.py [--quick]``; results/bench/hertz_3d.csv
and hertz_3d.png.
"""

import argparse
import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from _common import RESULTS, machine, table, write_csv  # noqa: E402
from matplotlib.ticker import NullFormatter  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "examples"))
from hertz_3d import solve  # noqa: E402

#: (element, a/h) per run
FULL = [("tet1", r) for r in (4, 5, 7, 10, 14)] + [("hex2", r) for r in (2, 2.5, 3.5, 5)]
QUICK = [("tet1", 4), ("tet1", 5), ("tet1", 7), ("hex2", 2), ("hex2", 2.5)]
COLUMNS = [
    "element",
    "a_over_h",
    "nodes",
    "seconds",
    "a_error",
    "p0_error",
    "peak_error",
    "error",
    "newton_max",
]


def run(cases):
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for element, ratio in cases:
            r = solve(element, ratio, Path(tmp) / f"{element}_{ratio}")
            row = {k: r[k] for k in ("element", "a_over_h", "nodes", "seconds")}
            row.update({k: abs(r[k]) for k in ("a_error", "p0_error", "peak_error")})
            row["error"] = max(row["a_error"], row["p0_error"])
            row["newton_max"] = int(r["newton_iterations"].max())
            rows.append(row)
            table([row], COLUMNS)
    return rows


def orders(rows):
    """The slope of log(a error) and log(p0 error) against log(h), per element."""
    out = []
    for element in sorted({r["element"] for r in rows}):
        own = [r for r in rows if r["element"] == element]
        h = np.log([1.0 / r["a_over_h"] for r in own])
        fit = {"element": element}
        for key in ("a_error", "p0_error", "error"):
            fit[f"order_{key}"] = float(np.polyfit(h, np.log([r[key] for r in own]), 1)[0])
        out.append(fit)
    return out


def plot(rows):
    fig, (ax_h, ax_t) = plt.subplots(1, 2, figsize=(10, 4))
    for element, marker in (("tet1", "o-"), ("hex2", "s-")):
        own = [r for r in rows if r["element"] == element]
        if not own:
            continue
        h = [1.0 / r["a_over_h"] for r in own]
        ax_h.loglog(h, [r["a_error"] for r in own], marker, label=f"{element}: a")
        ax_h.loglog(h, [r["p0_error"] for r in own], marker, mfc="none", label=f"{element}: p0")
        seconds = [r["seconds"] for r in own]
        ax_t.loglog(seconds, [r["error"] for r in own], marker, label=element)
    ax_h.set_xlabel("element size at the contact h / a")
    ax_h.set_ylabel("relative error against Hertz")
    ax_t.set_xlabel("wall time of the run [s]")
    ax_t.set_ylabel("max(|a error|, |p0 error|)")
    for ax in (ax_h, ax_t):
        ax.xaxis.set_minor_formatter(NullFormatter())  # the minor labels overlap
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    fig.suptitle("3D Hertz: a sphere on a rigid plane, linear against quadratic elements")
    fig.tight_layout()
    RESULTS.mkdir(parents=True, exist_ok=True)
    path = RESULTS / "hertz_3d.png"
    fig.savefig(path, dpi=120)
    print(f"wrote {path}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer, coarser meshes")
    args = parser.parse_args()
    print(machine())
    rows = run(QUICK if args.quick else FULL)
    table(rows, COLUMNS, title="3D Hertz: error and wall time")
    table(orders(rows), ["element", "order_a_error", "order_p0_error", "order_error"])
    write_csv("hertz_3d.csv", rows, COLUMNS)
    plot(rows)


if __name__ == "__main__":
    main()
