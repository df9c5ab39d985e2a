"""Frictionless 3D Hertz: a sphere pressed on the plane, against the closed form.

A spherical cap (``mesh.shape = "sphere"``, R = 1, cut at H = R/2; E = 1, ν = 0.45) is
pressed by a dead load P on its flat top (x, y held) that gives a = 0.1 R. Hertz
(Johnson, Contact Mechanics, §4.2): E* = E/(1 − ν²), a³ = 3 P R / (4 E*),
p0 = 3 P / (2 π a²), p(r) = p0 √(1 − r²/a²). The load goes up geometrically (P/1000,
P/125, ... P: the contact radius at most doubles per step), so that each step's contact
set is found in a few Newton iterations.

a and p0 are read from the nodal pressures as the line p² = p0² (1 − r²/a²) fitted
against r² over the nodes with p > 0.3 max p: on an unstructured surface mesh each
node's pressure (its force over its lumped area) scatters about the profile, so the
largest nodal pressure overshoots p0 (by about 10 % for linear tetrahedra at a/h = 10,
BENCHMARKS.md) while the fitted profile is within 2 %.

``small`` runs linear tetrahedra at a/h = 5 (seconds); ``full`` adds a/h = 10 and
quadratic hexahedra (hex2), for the error against mesh size and run time (the
benchmark ``benchmarks/hertz_3d.py`` measures more). Run ``python examples/hertz_3d.py
[small|full]``; results in results/examples/hertz_3d/SIZE/.
"""

import time
from pathlib import Path

import meshio
import numpy as np

from fefric.io.output import step_file
from fefric.io.scene import scene_from_dict
from fefric.run import run_scene

ROOT = Path(__file__).resolve().parents[1]
#: the example's own folders, OUT / size (never a shipped scene's results/NAME/)
OUT = ROOT / "results" / "examples" / "hertz_3d"
E, NU, R, A = 1.0, 0.45, 1.0, 0.1
E_STAR = E / (1.0 - NU**2)
P = 4.0 * E_STAR * A**3 / (3.0 * R)
P0 = 3.0 * P / (2.0 * np.pi * A**2)
#: fractions of P at the end of the press's steps (contact radius ∝ P^(1/3))
RAMP = (1e-3, 4e-3, 0.016, 0.05, 0.12, 0.25, 0.45, 0.7, 1.0)
#: (element, a/h) of each size
SIZES = {
    "small": (("tet1", 5),),
    "full": (("tet1", 5), ("tet1", 10), ("hex2", 2.5), ("hex2", 5)),
}


def scene_dict(element="tet1", a_over_h=5.0, fine=1.5, penalty=100.0):
    """The press of a sphere by P; elements of size a / ``a_over_h`` within ``fine`` a
    of the first contact (the contact boundary)."""
    return {
        "mesh": {
            "shape": "sphere",
            "radius": R,
            "height": 0.5 * R,
            "size": A / a_over_h,
            "size_far": 0.25 * R,
            "fine_radius": fine * A,
            "grading": 0.3,
            "element": element,
        },
        "material": {"E": E, "nu": NU},
        "contact": {"penalty_normal": penalty},
        "load": [
            {"steps": 1, "displacement": [0.0, 0.0, "free"], "force": ["free", "free", -P * f]}
            for f in RAMP
        ],
    }


def profile(out_dir, step):
    """r and p of the contact nodes that carry pressure at ``step``, sorted by r."""
    mesh = meshio.read(Path(out_dir) / step_file(step))
    p = mesh.point_data["contact_pressure"]
    on = p > 0.0
    r = np.hypot(mesh.points[on, 0], mesh.points[on, 1])
    order = np.argsort(r)
    return r[order], p[on][order]


def hertz_fit(r, p):
    """(a, p0) of the line p² = p0² (1 − r²/a²) fitted over the nodes with p > 0.3 max p."""
    inner = p > 0.3 * p.max()
    slope, intercept = np.polyfit(r[inner] ** 2, p[inner] ** 2, 1)
    return float(np.sqrt(-intercept / slope)), float(np.sqrt(intercept))


def solve(element, a_over_h, out_dir):
    """One press: its profile, the fitted a and p0, their errors, nodes, seconds."""
    d = scene_dict(element, a_over_h)
    start = time.perf_counter()
    scene = scene_from_dict(d)
    summary = run_scene(scene, out_dir, overwrite=True)
    seconds = time.perf_counter() - start
    r, p = profile(out_dir, summary.steps)
    a, p0 = hertz_fit(r, p)
    return {
        "element": element,
        "a_over_h": a_over_h,
        "r": r,
        "p": p,
        "a": a,
        "p0": p0,
        "a_error": a / A - 1.0,
        "p0_error": p0 / P0 - 1.0,
        "peak_error": float(p.max()) / P0 - 1.0,
        "nodes": len(meshio.read(Path(out_dir) / step_file(summary.steps)).points),
        "seconds": seconds,
        "newton_iterations": np.asarray(summary.newton_iterations),
    }


def main(size="small", out_dir=None):
    """The presses of ``size``; a row per mesh."""
    out_dir = Path(out_dir or OUT / size)
    rows = [
        solve(element, ratio, out_dir / f"{element}_a_h_{ratio:g}")
        for element, ratio in SIZES[size]
    ]
    return {"rows": rows, "out_dir": out_dir, "a": A, "p0": P0, "P": P}


def plot(result):
    """profile.png: p(r)/p0 at every contact node against Hertz, each mesh."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.2))
    rs = np.linspace(0.0, 1.0, 201)
    ax.plot(rs, np.sqrt(1.0 - rs**2), "k-", lw=2, label="Hertz √(1 − r²/a²)")
    for row, marker in zip(result["rows"], "osd^", strict=False):
        label = (
            f"{row['element']}, a/h = {row['a_over_h']:g}: a {100 * row['a_error']:+.1f} %, "
            f"p0 {100 * row['p0_error']:+.1f} % ({row['seconds']:.0f} s)"
        )
        ax.plot(row["r"] / A, row["p"] / P0, marker, ms=3, alpha=0.6, label=label)
    ax.set_xlim(0.0, 1.5)
    ax.set_xlabel("r / a  (a: Hertz's contact radius, 0.1 R)")
    ax.set_ylabel("contact pressure p / p0")
    ax.set_title("Sphere on a rigid plane: nodal pressures against Hertz")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    path = result["out_dir"] / "profile.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


if __name__ == "__main__":
    from _common import report, shown, size_from_argv

    result = main(size_from_argv("hertz_3d"))
    print(f"Hertz: a = {A:g}, p0 = {P0:.5g} (P = {P:.5g})")
    for row in result["rows"]:
        print(
            f"{row['element']} a/h = {row['a_over_h']:g}: a {row['a']:.5g} "
            f"({100 * row['a_error']:+.2f} %), p0 {row['p0']:.5g} ({100 * row['p0_error']:+.2f} "
            f"%), largest nodal p {100 * row['peak_error']:+.1f} %; {row['nodes']} nodes, "
            f"{row['seconds']:.1f} s, Newton max {row['newton_iterations'].max()}"
        )
    picture = plot(result)
    first = result["rows"][0]
    folder = result["out_dir"] / f"{first['element']}_a_h_{first['a_over_h']:g}"
    report(
        [
            f"{shown(picture)}: every contact node's pressure against Hertz's profile",
            f"{shown(folder / 'results.pvd')} in ParaView: colour by contact_pressure "
            "(or open contact_face/results.pvd, the contact face alone)",
        ]
    )
