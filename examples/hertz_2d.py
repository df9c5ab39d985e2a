"""Frictionless 2D Hertz: pressure profile of a cylinder on the plane vs the theory.

The lower half of a disc (R = 1, plane strain, E = 1, ν = 0.3) is pressed by a dead
load P per unit length on its flat top (x held). Hertz: E* = E/(1 − ν²),
p0 = √(P E*/(π R)), a = √(4 P R/(π E*)), p(x) = p0 √(1 − x²/a²). The half-width is
read from the profile where the line p² vs x² reaches zero. P gives a/R = 0.1.

Run ``python examples/hertz_2d.py [small|full]`` (``full`` adds a finer mesh); outputs
in results/examples/hertz_2d/SIZE/.
"""

from pathlib import Path

import meshio
import numpy as np

from fefric.io.output import step_file
from fefric.io.scene import scene_from_dict
from fefric.run import run_scene

ROOT = Path(__file__).resolve().parents[1]
#: the example's own folders, OUT / size (never a shipped scene's results/NAME/)
OUT = ROOT / "results" / "examples" / "hertz_2d"
E, NU, R, A = 1.0, 0.3, 1.0, 0.1
E_STAR = E / (1.0 - NU**2)
P = A**2 * np.pi * E_STAR / (4.0 * R)
P0 = np.sqrt(P * E_STAR / (np.pi * R))
SIZES = {
    "small": ("half_cylinder_2d.msh",),
    "full": ("half_cylinder_2d.msh", "half_cylinder_2d_fine.msh"),
}


def solve(mesh_name, out_dir):
    """The press on a mesh of meshes/ (made by meshes/make_meshes.py)."""
    mesh = str(ROOT / "meshes" / mesh_name)
    table = {"file": mesh, "contact": "contact", "loaded": "loaded"}
    return {"mesh": mesh_name, **_press(table, out_dir)}


def solve_generated(mesh, out_dir):
    """The press on the half disc that Gmsh makes of ``mesh`` (a ``[mesh]`` table with
    ``shape = "cylinder"``: the same body)."""
    return {"mesh": f"{mesh['shape']} {mesh.get('element', 'tri1')}", **_press(mesh, out_dir)}


def _press(mesh, out_dir):
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    scene = scene_from_dict(
        {
            "mesh": mesh,
            "material": {"E": E, "nu": NU},
            "plane": {"point": [0.0, 0.0], "normal": [0.0, 1.0]},
            "contact": {"method": "augmented", "penalty_normal": 100.0},
            "load": [{"steps": 4, "displacement": [0.0, "free"], "force": ["free", -P]}],
        }
    )
    summary = run_scene(scene, out_dir, overwrite=True)
    last = meshio.read(out_dir / step_file(scene.total_steps))
    x, p = last.points[:, 0], last.point_data["contact_pressure"]
    on = p > 0.0
    order = np.argsort(x[on])
    x, p = x[on][order], p[on][order]
    inner = p > 0.3 * p.max()
    slope, intercept = np.polyfit(x[inner] ** 2, p[inner] ** 2, 1)
    return {
        "x": x,
        "p": p,
        "p0": float(p.max()),
        "a": float(np.sqrt(-intercept / slope)),
        "p0_error": float(p.max() / P0 - 1.0),
        "a_error": float(np.sqrt(-intercept / slope) / A - 1.0),
        "n_contact": int(on.sum()),
        "newton_iterations": np.asarray(summary.newton_iterations),
    }


def main(size="small", out_dir=None):
    """Profiles and errors per mesh; Hertz's p0 and a."""
    out_dir = Path(out_dir or OUT / size)
    rows = [solve(name, out_dir / Path(name).stem) for name in SIZES[size]]
    return {"rows": rows, "p0": P0, "a": A, "P": P, "out_dir": out_dir}


if __name__ == "__main__":
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from _common import report, shown, size_from_argv

    r = main(size_from_argv("hertz_2d"))
    print(f"Hertz: P = {r['P']:.6g}, p0 = {r['p0']:.6g}, a = {r['a']:.6g}")
    print(f"{'mesh':>28} {'nodes in contact':>17} {'p0 error':>10} {'a error':>10} {'Newton':>7}")
    for row in r["rows"]:
        print(
            f"{row['mesh']:>28} {row['n_contact']:17d} {row['p0_error']:10.2e} "
            f"{row['a_error']:10.2e} {row['newton_iterations'].mean():7.2f}"
        )
    fig, ax = plt.subplots(figsize=(6, 4))
    xs = np.linspace(-r["a"], r["a"], 401)
    ax.plot(xs / r["a"], np.sqrt(1 - (xs / r["a"]) ** 2), "k-", label="Hertz")
    for row in r["rows"]:
        ax.plot(row["x"] / r["a"], row["p"] / r["p0"], "o", ms=3, label=row["mesh"])
    ax.set_xlabel("x / a")
    ax.set_ylabel("p / p0")
    ax.legend()
    fig.tight_layout()
    picture = r["out_dir"] / "pressure_profile.png"
    fig.savefig(picture, dpi=120)
    out = shown(r["out_dir"])
    report(
        [
            f"{shown(picture)}: p/p0 against x/a, FE (dots) on Hertz's half ellipse",
            f"ParaView: {out}/{Path(r['rows'][-1]['mesh']).stem}/results.pvd, colour by "
            "contact_pressure, or by "
            "von_mises for the stress under the contact",
            "p0 error and a error: relative errors of the peak pressure and of the "
            "half-width (from a fit of p² against x²) against Hertz",
        ]
    )
