"""A flat punch reciprocating at an angle to the orthotropy axes wears its face.

A 3D block (the punch) is pressed onto the rigid plane by a dead load and its top is
driven forward and back along global x, at θ = 0.5 rad to orthotropy axis 1 of an
elliptic, non-associated law (c1 = 0.4, c2 = 0.2, p = 0.5). The two strokes are the
repeated block of ``[cycles]``. In steady sliding every node slips by the top's
displacement and Σ A p = F, so a cycle wears the volume 2 s γ F d̃(β)^q with
d̃(0) = d̃(π) (eqns 33–36); the stick phases at the reversals make it slightly less.

The scene is examples/scenes/wear_punch_3d.toml (the ``small`` size); ``full`` refines
the mesh and the strokes and runs ten cycles.

Run ``python examples/wear_punch_3d.py [small|full]``; the run, the table and the
picture go to results/examples/wear_punch_3d/SIZE/.
"""

from pathlib import Path

import numpy as np

from fefric.io.output import read_checkpoint
from fefric.io.scene import read_toml, scene_from_dict
from fefric.laws import point_rule
from fefric.run import run_scene

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "examples" / "scenes" / "wear_punch_3d.toml"
#: the example's own folders, OUT / size (never a shipped scene's results/NAME/)
OUT = ROOT / "results" / "examples" / "wear_punch_3d"
#: the full size: a finer mesh, finer strokes and more cycles than the scene file's
FULL = {"cells": [16, 16, 6], "steps": 20, "cycles": 10}


def scene(size="small"):
    """The punch scene (a dict as in a scene file): the shipped file, refined for full."""
    data = read_toml(SCENE)
    if size == "full":
        data["mesh"]["cells"] = FULL["cells"]
        for segment in data["load"][1:]:
            segment["steps"] = FULL["steps"]
        data["cycles"]["count"] = FULL["cycles"]
    elif size != "small":
        raise ValueError(f"size = {size!r}: must be 'small' or 'full'")
    return data


def _constants(data):
    """Load F, stroke s, γ and q of the scene."""
    force = -data["load"][0]["force"][2]
    stroke = data["load"][1]["displacement"][0]
    return force, stroke, data["wear"]["gamma"], data["wear"]["q"]


def main(size="small", out_dir=None):
    """Run the punch; the worn volume per cycle against 2 s γ F d̃(0)^q, and the profile."""
    out_dir = Path(out_dir or OUT / size)
    data = scene(size)
    sc = scene_from_dict(data, file=str(SCENE), base_dir=SCENE.parent)
    run_scene(sc, out_dir, overwrite=True)
    history = np.genfromtxt(out_dir / "history.csv", delimiter=",", names=True)
    arrays, _ = read_checkpoint(out_dir)
    volume = history["wear_volume"]
    steps = 2 * data["load"][1]["steps"]
    per_cycle = np.diff(volume[1::steps])
    force, stroke, gamma, q = _constants(data)
    d_tilde = float(point_rule(sc.law, [0.0]).d[0])
    expected = 2 * stroke * gamma * force * d_tilde**q
    drift = float(np.mean(history["Fy"][2:]))
    return {
        "per_cycle": per_cycle,
        "expected_per_cycle": expected,
        "d_tilde": d_tilde,
        "wear": arrays["contact.wear"],
        "position": arrays["contact.tangential_position"],
        "mean_Fy": drift,
        "out_dir": out_dir,
    }


def plot(r):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(5.5, 4.5), layout="constrained")
    ax = fig.subplots()
    x, y = r["position"].T
    art = ax.tricontourf(x, y, r["wear"], 20)
    fig.colorbar(art, label="wear depth (length)")
    ax.set(xlabel="x (length)", ylabel="y (length)", aspect="equal")
    ax.set_title("punch face after the cycles: wear depth", fontsize=10)
    path = Path(r["out_dir"]) / "wear_depth.png"
    fig.savefig(path, dpi=110)
    return path


if __name__ == "__main__":
    from _common import report, shown, size_from_argv

    r = main(size_from_argv("wear_punch_3d"))
    print(f"d̃(0) = {r['d_tilde']:.6f}; 2 s γ F d̃^q = {r['expected_per_cycle']:.6e} per cycle")
    for c, v in enumerate(r["per_cycle"], 1):
        print(f"cycle {c:2d}: worn volume {v:.6e}  ratio {v / r['expected_per_cycle']:.4f}")
    print("(ratio < 1: the nodes stick for a while after each reversal and wear nothing then)")
    picture = plot(r)
    out = shown(r["out_dir"])
    report(
        [
            f"{shown(picture)}: the wear depth over the punch face (plane coordinates)",
            f"ParaView: {out}/results.pvd, colour by wear_depth, view from below (-z); "
            "contact_status shows the stick (1) phases after each reversal",
            f"{out}/history.csv: wear_volume grows by the ratio above × 2 s γ F d̃^q a cycle",
        ]
    )
