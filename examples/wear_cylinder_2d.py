"""A cylinder sliding back and forth under a dead load wears flat (plane strain).

The half disc of meshes/half_cylinder_2d.msh (R = 1, E = 1, ν = 0.3) is pressed onto the
plane by a total force F and slid back and forth with an Archard law (q = 1). At first
the pressure is Hertz's, p(x) = p0 √(1 − x²/a²) with a² = 4 F R (1 − ν²)/(π E) and
p0 = 2F/(π a); the wear is largest where p is, so it flattens the cylinder, the contact
widens and the pressure tends to uniform. Cycle jumping (``accelerate``) makes each
computed cycle stand for several.

Run ``python examples/wear_cylinder_2d.py`` for results/wear_cylinder_2d.png (p(x) at
several cycles).
"""

import tempfile
from pathlib import Path

import numpy as np

from fefric.io.output import read_series
from fefric.io.scene import scene_from_dict
from fefric.run import run_scene

MESH = Path(__file__).resolve().parents[1] / "meshes" / "half_cylinder_2d.msh"
FORCE, NU, STROKE = 0.01, 0.3, 0.05
SIZES = {
    "small": {"steps": 4, "cycles": 6, "accelerate": 2.0, "gamma": 0.5},
    "full": {"steps": 10, "cycles": 20, "accelerate": 2.0, "gamma": 0.5},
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


def main(size="small", out_dir=None):
    """p(x) at the end of the press and of every cycle; Hertz's a, p0."""
    shm = Path("/dev/shm")
    with tempfile.TemporaryDirectory(dir=shm if shm.is_dir() else None) as tmp:
        sc = scene_from_dict(scene(size, MESH))
        folder = Path(out_dir or Path(tmp) / "run")
        run_scene(sc, folder, write=True)
        meshes = [m for _, m in read_series(folder)]
    x = meshes[0].points[:, 0]
    # nodes of the arc (radius 1 about (0, 1)) near the bottom: the contact surface
    points = meshes[0].points
    on_arc = np.abs(np.hypot(points[:, 0], points[:, 1] - 1.0) - 1.0) < 1e-9
    near = np.flatnonzero(on_arc & (points[:, 1] < 0.05))
    order = near[np.argsort(x[near])]
    per_cycle = 2 * SIZES[size]["steps"]
    picks = [2] + list(range(2 + per_cycle, len(meshes), per_cycle))
    pressure = np.array([meshes[i].point_data["contact_pressure"][order] for i in picks])
    wear = np.array([meshes[i].point_data["wear_depth"][order] for i in picks])
    _, a, p0 = hertz(x[order])
    width = [float(np.ptp(x[order][p > 0])) for p in pressure]
    return {
        "x": x[order],
        "pressure": pressure,  # (n_picks, n_points)
        "wear": wear,
        "cycles": np.arange(len(picks)) * SIZES[size]["accelerate"],
        "hertz_a": a,
        "hertz_p0": p0,
        "max_pressure": pressure.max(axis=1),
        "contact_width": np.array(width),
    }


if __name__ == "__main__":
    from matplotlib.figure import Figure

    r = main("full")
    print(f"Hertz a = {r['hertz_a']:.4f}, p0 = {r['hertz_p0']:.4f}")
    for c, pm, w in zip(r["cycles"], r["max_pressure"], r["contact_width"], strict=True):
        print(f"cycle {c:5.0f}: max p {pm:.4f}  contact width {w:.4f}")
    fig = Figure(figsize=(6, 4), layout="constrained")
    ax = fig.subplots()
    ax.plot(r["x"], hertz(r["x"])[0], "k--", label="Hertz")
    for i in np.linspace(0, len(r["cycles"]) - 1, 5).astype(int):
        ax.plot(r["x"], r["pressure"][i], label=f"cycle {r['cycles'][i]:.0f}")
    ax.set(xlim=(-0.4, 0.4), xlabel="x", ylabel="p", title="cylinder wears flat")
    ax.legend()
    Path("results").mkdir(exist_ok=True)
    fig.savefig("results/wear_cylinder_2d.png", dpi=120)
