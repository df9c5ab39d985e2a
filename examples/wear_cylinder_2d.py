"""A cylinder sliding back and forth under a dead load wears flat (plane strain).

The half disc of meshes/half_cylinder_2d.msh (R = 1, E = 1, ν = 0.3) is pressed onto the
plane by a total force F and slid back and forth with an Archard law (q = 1). At first
the pressure is Hertz's, p(x) = p0 √(1 − x²/a²) with a² = 4 F R (1 − ν²)/(π E) and
p0 = 2F/(π a). The wear is largest where p is, so it flattens the cylinder: the contact
widens, the centre pressure falls, and the pressure tends to uniform — slowly, because
the flat widens as the square root of the worn depth. Cycle jumping (``accelerate``)
makes each computed cycle stand for several.

What a single snapshot shows besides: while the cylinder slides, friction at its bottom
and the held top tilt the pressure towards the leading edge (the front in the sliding
direction). There the contact reaches past the worn flat onto the unworn curve, whose
kink with the flat is resolved by one node, and the pressure of that edge node is a
spike that jumps each time the contact front advances by a node. The peak pressure of
a snapshot is that spike, which is why it does not fall monotonically. The profiles
here are therefore the mean of the snapshots at the ends of the forward and the
backward stroke (the tilt changes sign with the sliding direction), and the pressure
measured is the centre pressure p(0), which falls every cycle.

Why p(0) at the end of the press (cycle 0) is above Hertz's p0 (+5.5 %), although the
same press without friction gives Hertz's pressure on this mesh (its peak within 0.1 %,
printed as "frictionless press"): the friction during the press. An elastic body
(ν < ½) pressed onto a rigid plane has its surface drawn inward, towards the centre of
the contact (the (1 − 2ν) term of the half-plane's tangential displacement under a
normal pressure). Friction holds it back: the plane's traction on the block points
outward (q > 0 where x > 0; a stick zone in the middle, slip at the edges), and that
shear, through the same (1 − 2ν) coupling, pulls the surface down near the centre,
raising the central pressure — Hertz's contact with friction (Spence 1975). The effect
vanishes for ν = ½ (no coupling) and grows as ν falls (here +24 % at ν = 0). Hertz's
p0 is the frictionless reference; the wear then lowers p(0) from the pressed value.

Run ``python examples/wear_cylinder_2d.py [small|full]``; the run and the picture of
p(x) and of the wear profile at several cycles go to results/examples/wear_cylinder_2d/SIZE/.
"""

from pathlib import Path

import numpy as np

from fefric.io.output import read_series
from fefric.io.scene import scene_from_dict
from fefric.run import run_scene

ROOT = Path(__file__).resolve().parents[1]
MESH = ROOT / "meshes" / "half_cylinder_2d.msh"
#: the example's own folders, OUT / size (never a shipped scene's results/NAME/)
OUT = ROOT / "results" / "examples" / "wear_cylinder_2d"
FORCE, NU, STROKE = 0.01, 0.3, 0.05
SIZES = {
    "small": {"steps": 4, "cycles": 12, "accelerate": 2.0, "gamma": 0.5},
    "full": {"steps": 10, "cycles": 40, "accelerate": 2.0, "gamma": 0.5},
}


def hertz(x, force=FORCE, radius=1.0, E=1.0, nu=NU):
    """Plane-strain Hertz pressure of a cylinder on a rigid plane."""
    a = np.sqrt(4 * force * radius * (1 - nu**2) / (np.pi * E))
    p0 = 2 * force / (np.pi * a)
    return np.where(np.abs(x) < a, p0 * np.sqrt(np.clip(1 - (x / a) ** 2, 0, None)), 0.0), a, p0


def scene(size="small", mesh_file=MESH):
    s = SIZES[size]
    hold = {"force": ["free", -FORCE]}
    return {
        "mesh": {"file": str(mesh_file), "contact": "contact", "loaded": "loaded"},
        "material": {"E": 1.0, "nu": NU},
        "contact": {"penalty_normal": 100.0, "penalty_tangential": 100.0},
        "friction": {"limit": "elliptic", "c1": 0.3, "c2": 0.2},
        "wear": {"gamma": s["gamma"], "q": 1.0},
        "load": [
            {"steps": 3, "displacement": [0.0, "free"], **hold},
            {"steps": s["steps"], "displacement": [STROKE, "free"], **hold},
            {"steps": s["steps"], "displacement": [0.0, "free"], **hold},
        ],
        "cycles": {"count": s["cycles"], "first": 2, "accelerate": s["accelerate"]},
    }


def pressed(size, out_dir, friction=True):
    """The press alone (the first load segment), with or without the friction:
    (x, p, q) along the arc at its end, sorted by x."""
    d = scene(size, MESH)
    d["load"] = d["load"][:1]
    del d["cycles"]
    if not friction:
        del d["friction"], d["wear"]
    run_scene(scene_from_dict(d), out_dir, overwrite=True)
    last = read_series(out_dir)[-1][1]
    order = _contact_nodes(last.points)
    q = last.point_data["contact_traction"][order, 0]
    return last.points[order, 0], last.point_data["contact_pressure"][order], q


def _contact_nodes(points):
    """The nodes of the arc (radius 1 about (0, 1)) near the bottom, sorted by x."""
    on_arc = np.abs(np.hypot(points[:, 0], points[:, 1] - 1.0) - 1.0) < 1e-9
    near = np.flatnonzero(on_arc & (points[:, 1] < 0.05))
    return near[np.argsort(points[near, 0])]


def main(size="small", out_dir=None):
    """p(x) and the wear profile at the end of the press and after every cycle."""
    out_dir = Path(out_dir or OUT / size)
    sc = scene_from_dict(scene(size, MESH))
    run_scene(sc, out_dir, overwrite=True)
    meshes = [m for _, m in read_series(out_dir)]
    order = _contact_nodes(meshes[0].points)  # the contact surface
    x = meshes[0].points[order, 0]
    s = SIZES[size]
    press, per_cycle = 2, 2 * s["steps"]  # index of the last press step; steps per cycle
    pressure = [meshes[press].point_data["contact_pressure"][order]]
    wear = [meshes[press].point_data["wear_depth"][order]]
    computed = round(s["cycles"] / s["accelerate"])  # cycles computed, each standing for k
    for k in range(computed):
        forward = meshes[press + s["steps"] + k * per_cycle]
        backward = meshes[press + (k + 1) * per_cycle]
        both = [m.point_data["contact_pressure"][order] for m in (forward, backward)]
        pressure.append(0.5 * (both[0] + both[1]))
        wear.append(backward.point_data["wear_depth"][order])
    pressure, wear = np.array(pressure), np.array(wear)
    _, a, p0 = hertz(x)
    width = np.array([np.ptp(x[p > 0]) for p in pressure])
    centre = np.argmin(np.abs(x))
    return {
        "x": x,
        "pressure": pressure,  # (1 + cycles, n_points): the press, then each cycle
        "wear": wear,
        "cycles": np.arange(computed + 1) * s["accelerate"],
        "hertz_a": a,
        "hertz_p0": p0,
        "centre_pressure": pressure[:, centre],
        "contact_width": width,
        "frictionless_press": pressed(size, out_dir / "frictionless_press", friction=False)[1],
        "out_dir": out_dir,
    }


def plot(r):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 4), layout="constrained")
    ax1, ax2 = fig.subplots(1, 2)
    ax1.plot(r["x"], hertz(r["x"])[0], "k--", label="Hertz")
    picks = np.unique(np.linspace(0, len(r["cycles"]) - 1, 5).astype(int))
    for i in picks:
        label = f"cycle {r['cycles'][i]:.0f}"
        ax1.plot(r["x"], r["pressure"][i], label=label)
        ax2.plot(r["x"], 1e3 * r["wear"][i], label=label)
    ax1.set(xlim=(-0.4, 0.4), xlabel="x (R = 1)", ylabel="contact pressure p (E = 1)")
    ax1.set_title("p(x), mean of the two stroke directions", fontsize=10)
    ax2.set(xlim=(-0.4, 0.4), xlabel="x (R = 1)", ylabel="wear depth (10⁻³ R)")
    ax2.set_title("worn profile", fontsize=10)
    ax1.legend(fontsize=8)
    ax2.legend(fontsize=8)
    path = Path(r["out_dir"]) / "pressure_and_wear.png"
    fig.savefig(path, dpi=110)
    return path


if __name__ == "__main__":
    from _common import report, shown, size_from_argv

    r = main(size_from_argv("wear_cylinder_2d"))
    print(f"Hertz a = {r['hertz_a']:.4f}, p0 = {r['hertz_p0']:.4f}")
    p0, pressed = r["hertz_p0"], r["centre_pressure"][0]
    frictionless = r["frictionless_press"]
    print(
        f"the press: p(0) = {pressed:.4f} ({pressed / p0 - 1:+.1%} of Hertz's p0) with "
        f"friction; frictionless press: peak {frictionless.max():.4f} "
        f"({frictionless.max() / p0 - 1:+.1%}): the friction during the press raises p(0) "
        "(the module's docstring says why)"
    )
    print("cycle  p(0)    contact width (between the outer nodes in contact)")
    for c, pc, w in zip(r["cycles"], r["centre_pressure"], r["contact_width"], strict=True):
        print(f"{c:5.0f}  {pc:.4f}  {w:.4f}")
    picture = plot(r)
    out = shown(r["out_dir"])
    report(
        [
            f"{shown(picture)}: p(x) from Hertz towards uniform; the worn profile",
            f"ParaView: {out}/results.pvd, colour by contact_pressure and step through a "
            "cycle: the pressure tilts towards the leading edge in each stroke",
            "the contact width grows in steps of one element (0.01) as nodes come into contact",
        ]
    )
