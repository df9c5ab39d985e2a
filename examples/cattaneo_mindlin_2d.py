"""Cattaneo–Mindlin partial slip of a cylinder pressed and then sheared by dead loads.

The scene is ``examples/scenes/cattaneo_mindlin_2d.toml``: a plane-strain half cylinder
(R = 1, E = 1, ν = 0.45) on the rigid plane with Coulomb friction μ = 0.3, pressed by a
total force P (Hertz: half-width a = 0.1 R) in 20 steps, then sheared by a total force
Q = 0.8 μP in 20 steps. Theory (Johnson, Contact Mechanics, §7.1; the elastic mismatch
of a rigid plane and ν = 0.45, (1 − 2ν)/(2(1 − ν)) = 0.09, is neglected):

* after the press, Hertz: p(x) = p0 √(1 − x²/a²), p0 = √(P E*/(π R)), E* = E/(1 − ν²);
* after the shear, a central stick zone of half-width c = a √(1 − Q/(μP)) and the
  tangential traction q(x) = μ p0 [√(1 − x²/a²) − (c/a) √(1 − x²/c²)] (the second term
  inside the stick zone only), slip outside it with |q| = μ p.

``small`` runs the coarse mesh (meshes/half_cylinder_2d.msh), ``full`` the fine one the
scene file names. The run folder holds the series for ParaView: colour by
``contact_status`` (1 stick, 2 slip) and ``contact_traction``.

Run ``python examples/cattaneo_mindlin_2d.py [small|full]``; results in
results/examples/cattaneo_mindlin_2d/SIZE/.
"""

from pathlib import Path

import meshio
import numpy as np

from fefric.io.output import step_file
from fefric.io.scene import scene_from_dict
from fefric.run import run_scene
from fefric.validate import read_toml

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "examples" / "scenes" / "cattaneo_mindlin_2d.toml"
#: the example's own folders, OUT / size (never a shipped scene's results/NAME/)
OUT = ROOT / "results" / "examples" / "cattaneo_mindlin_2d"
MESHES = {"small": "half_cylinder_2d.msh", "full": "half_cylinder_2d_fine.msh"}
E, NU, R, MU = 1.0, 0.45, 1.0, 0.3
E_STAR = E / (1.0 - NU**2)


def scene_dict(size="small", penalty_tangential=None):
    """The scene file as a dict, on the mesh of ``size``."""
    d = read_toml(SCENE)
    d["mesh"]["file"] = str(ROOT / "meshes" / MESHES[size])
    if penalty_tangential is not None:
        d["contact"]["penalty_tangential"] = penalty_tangential
    return d


def theory(d):
    """P, Q, Hertz's a and p0, and the stick-zone half-width c of scene dict ``d``."""
    P = -d["load"][0]["force"][1]
    Q = d["load"][1]["force"][0]
    a = np.sqrt(4.0 * P * R / (np.pi * E_STAR))
    p0 = np.sqrt(P * E_STAR / (np.pi * R))
    return {"P": P, "Q": Q, "a": a, "p0": p0, "c": a * np.sqrt(1.0 - Q / (MU * P))}


def contact_profile(out_dir, step):
    """x, p, q (tangential traction along x), status of the loaded contact nodes."""
    mesh = meshio.read(out_dir / step_file(step))
    p = mesh.point_data["contact_pressure"]
    on = p > 0.0
    order = np.argsort(mesh.points[on, 0])
    traction = mesh.point_data["contact_traction"][on][order]
    return (
        mesh.points[on, 0][order],
        p[on][order],
        traction[:, 0],
        mesh.point_data["contact_status"][on][order],
    )


def half_width(x, p):
    """Hertz's a from the profile: where the line p² against x² reaches zero."""
    inner = p > 0.3 * p.max()
    slope, intercept = np.polyfit(x[inner] ** 2, p[inner] ** 2, 1)
    return float(np.sqrt(-intercept / slope))


def stick_half_width(x, status):
    """Half the width of the stick zone, each edge halfway between its last stick node
    and the next slip node, and the larger of the two node spacings there."""
    stick = np.flatnonzero(status == 1)
    first, last = stick.min(), stick.max()
    left = 0.5 * (x[first] + x[first - 1])
    right = 0.5 * (x[last] + x[last + 1])
    spacing = max(x[first] - x[first - 1], x[last + 1] - x[last])
    return float(0.5 * (right - left)), float(spacing)


def main(size="small", out_dir=None, penalty_tangential=None):
    """Run the scene; Hertz after the press and the stick zone after the shear."""
    out_dir = Path(out_dir or OUT / size)
    d = scene_dict(size, penalty_tangential)
    expected = theory(d)
    summary = run_scene(scene_from_dict(d), out_dir, overwrite=True)
    press_steps = d["load"][0]["steps"]
    x, p, _, _ = contact_profile(out_dir, press_steps)
    x_end, p_end, q_end, status = contact_profile(out_dir, summary.steps)
    c_fe, spacing = stick_half_width(x_end, status)
    return {
        **expected,
        "x": x_end,
        "p": p_end,
        "q": q_end,
        "status": status,
        "p0_fe": float(p.max()),
        "a_fe": half_width(x, p),
        "c_fe": c_fe,
        "spacing": spacing,
        "newton_iterations": np.asarray(summary.newton_iterations),
        "residual_histories": summary.residual_histories,
        "out_dir": out_dir,
    }


def plot(r):
    """tractions.png: p and |q| along the contact against Hertz and Cattaneo–Mindlin."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    a, c, p0 = r["a"], r["c"], r["p0"]
    xs = np.linspace(-a, a, 401)
    q_theory = MU * p0 * np.sqrt(1 - (xs / a) ** 2)
    inside = np.sqrt(np.clip(1 - (xs / c) ** 2, 0, 1))
    q_theory -= np.where(np.abs(xs) < c, MU * p0 * (c / a) * inside, 0)
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(xs / a, np.sqrt(1 - (xs / a) ** 2), "k-", label="Hertz p / p0")
    ax.plot(xs / a, q_theory / p0, "k--", label="Cattaneo–Mindlin |q| / p0")
    ax.plot(r["x"] / a, r["p"] / p0, "o", ms=3, label="FE p / p0")
    ax.plot(r["x"] / a, np.abs(r["q"]) / p0, "s", ms=3, label="FE |q| / p0")
    ax.axvspan(-c / a, c / a, color="0.9", label="stick zone (theory)")
    ax.set_xlabel("x / a")
    ax.set_ylabel("traction / p0")
    ax.legend(fontsize=8)
    fig.tight_layout()
    path = r["out_dir"] / "tractions.png"
    fig.savefig(path, dpi=120)
    return path


if __name__ == "__main__":
    from _common import report, shown, size_from_argv

    r = main(size_from_argv("cattaneo_mindlin_2d"))
    print(f"Hertz p0 = {r['p0']:.5g}, FE {r['p0_fe']:.5g}; a = {r['a']:.5g}, FE {r['a_fe']:.5g}")
    print(
        f"stick zone c = a √(1 − Q/μP) = {r['c']:.5g}; FE {r['c_fe']:.5g} "
        f"(node spacing there {r['spacing']:.3g})"
    )
    its = r["newton_iterations"]
    print(f"Newton iterations per step: max {its.max()}, mean {its.mean():.2f}")
    picture = plot(r)
    report(
        [
            f"{shown(picture)}: p and |q| along the contact face against Hertz and "
            "Cattaneo–Mindlin; the grey band is the theory's stick zone",
            f"{shown(r['out_dir'] / 'results.pvd')} in ParaView: colour by contact_status "
            "(1 stick, 2 slip) and step through the shear (steps 21–40)",
        ]
    )
