"""A pin on a turning disc (the ASTM G99 tribometer) runs in to its steady state of wear.

A 3D block (the pin, 1 × 1 × 0.5, E = 1, ν = 0.3) is pressed onto the plane by a dead
load P and held in x and y (clamped in rotation: its top moves as a rigid translation);
the plane (the disc) turns under it about the axis through ``CENTRE``, 2 from the pin's
centre, one turn per cycle (``[[load]] counterface``). Every contact node slides with
its own speed ω r, r its distance to the disc's axis, so an isotropic Archard law wears
the outer part faster at first. The pin wears until the wear added per turn is the same
at every node (``[cycles] until = "steady"``): then it only approaches the disc, and

    p(x) = P / (r(x) ∫ dA / r),

the steady pressure of a clamped pin with a counterface that does not wear. The cycles
are jumped with an error tolerance (``[cycles] tolerance``).

Run ``python examples/pin_on_disc_3d.py [small|full]``; the run, the table and the
picture go to results/examples/pin_on_disc_3d/SIZE/.
"""

from pathlib import Path

import numpy as np

from fefric.io.history import read_history
from fefric.io.output import read_series
from fefric.io.scene import scene_from_dict
from fefric.run import run_scene
from fefric.solve.model import build_model

ROOT = Path(__file__).resolve().parents[1]
#: the example's own folders, OUT / size (never a shipped scene's results/NAME/)
OUT = ROOT / "results" / "examples" / "pin_on_disc_3d"
FORCE, RADIUS = 0.01, 2.0
#: the axis of the disc: the pin's centre (0.5, 0.5) is RADIUS from it
CENTRE = [0.5 - RADIUS, 0.5, 0.0]
SIZES = {
    "small": {"cells": [6, 6, 3], "steps": 8, "tolerance": 1e-2},
    "full": {"cells": [12, 12, 6], "steps": 16, "tolerance": 1e-2},
}


def scene(size="small", gamma=0.02, friction=None, turns=1.0):
    """The pin-on-disc scene (a dict as in a scene file)."""
    s = SIZES[size]
    held = {"displacement": [0.0, 0.0, "free"], "force": ["free", "free", -FORCE]}
    turning = {"center": CENTRE, "turns": turns}
    return {
        "mesh": {"box": [1.0, 1.0, 0.5], "cells": s["cells"]},
        "material": {"E": 1.0, "nu": 0.3},
        "friction": friction or {"limit": "coulomb", "mu": 0.3},
        "wear": {"gamma": gamma, "q": 1.0},
        "load": [
            {"steps": 2, **held},
            {"steps": s["steps"], **held, "counterface": turning},
        ],
        "cycles": {
            "first": 2,
            "count": 100_000,
            "tolerance": s["tolerance"],
            "until": "steady",
        },
        "output": {"every": 1000},
    }


def steady_pressure(radius, areas):
    """p_i = P / (r_i Σ_j A_j / r_j): uniform wear per turn, γ p_i 2π r_i, at every node
    and the load carried, Σ A p = P."""
    return FORCE / (radius * np.sum(areas / radius))


def main(size="small", out_dir=None):
    """Run the pin to its steady state: its pressure against P / (r ∫ dA / r), the
    cycles it took and what they cost."""
    out_dir = Path(out_dir or OUT / size)
    sc = scene_from_dict(scene(size))
    summary = run_scene(sc, out_dir, overwrite=True)
    history = read_history(out_dir)
    last = read_series(out_dir)[-1][1]
    model = build_model(sc)
    node_to_plane, nodes = model.node_to_plane, model.block.contact_nodes
    x = node_to_plane.coordinates
    radius = np.hypot(x[:, 0] - CENTRE[0], x[:, 1] - CENTRE[1])
    return {
        "x": x,
        "radius": radius,
        "pressure": last.point_data["contact_pressure"][nodes],
        "steady": steady_pressure(radius, node_to_plane.areas),
        "inside": np.all((x[:, :2] > 1e-9) & (x[:, :2] < 1 - 1e-9), axis=1),
        "turns": float(history["cycles"][-1]),
        "computed": (summary.steps - 2) / SIZES[size]["steps"],
        "history": history,
        "wall_s": summary.wall_seconds,
        "tolerance": sc.cycles.tolerance,
        "out_dir": out_dir,
    }


def plot(r):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(14, 4.2), layout="constrained")
    face, radial, history = fig.subplots(1, 3)
    x, y = r["x"][:, 0], r["x"][:, 1]
    art = face.tricontourf(x, y, r["pressure"], 20)
    fig.colorbar(art, ax=face, label="contact pressure p (E = 1)")
    face.annotate("", xy=(0.1, 0.5), xytext=(0.4, 0.5), arrowprops={"arrowstyle": "->"})
    face.text(0.1, 0.55, "to the disc's axis", fontsize=8)
    face.set(xlabel="x (length)", ylabel="y (length)", aspect="equal")
    face.set_title("the pin's face at its steady state", fontsize=10)
    order = np.argsort(r["radius"])
    radial.plot(r["radius"], r["pressure"], "o", ms=3, label="fefric, at the steady state")
    radial.plot(r["radius"][order], r["steady"][order], "k-", lw=1, label="P / (r Σ A/r)")
    radial.set(xlabel="distance r from the disc's axis (length)", ylabel="contact pressure p")
    radial.set_title("steady pressure against the radius", fontsize=10)
    radial.legend(fontsize=8)
    h = r["history"]
    # the profiles the run stands for: the ends of computed cycles and of accepted jumps
    # (a jump's second cycle is computed from a trial profile)
    kept = (h["cycles"] > 0) & (h["jump"] == 0) | (h["jump_error"] > 0)
    kept &= h["jump_error"] <= r["tolerance"]
    history.semilogx(h["cycles"][kept], 1e3 * h["max_wear_depth"][kept], ".-")
    history.set(xlabel="turns represented", ylabel="largest wear depth (10⁻³ length)")
    history.set_title(f"{r['computed']:.0f} turns computed for {r['turns']:.0f}", fontsize=10)
    path = Path(r["out_dir"]) / "pin_on_disc.png"
    fig.savefig(path, dpi=110)
    return path


if __name__ == "__main__":
    from _common import report, shown, size_from_argv

    r = main(size_from_argv("pin_on_disc_3d"))
    inside = r["inside"]
    deviation = np.abs(r["pressure"] - r["steady"]) / r["steady"]
    print(
        f"steady after {r['turns']:.0f} turns ({r['computed']:.0f} computed, {r['wall_s']:.0f} s)"
    )
    print(
        f"pressure against P / (r Σ A/r): {100 * deviation.max():.2f} % at most "
        f"({100 * deviation[inside].max():.2f} % away from the face's edge)"
    )
    picture = plot(r)
    out = shown(r["out_dir"])
    report(
        [
            f"{shown(picture)}: the steady pressure falls as 1/r across the pin; the worn depth",
            f"ParaView: {out}/contact_face/results.pvd, colour by contact_pressure or wear_depth",
            f"{out}/history.csv: cycles (turns represented), jump, jump_error of each jump",
        ]
    )
