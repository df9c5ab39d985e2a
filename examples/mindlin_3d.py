"""Cattaneo–Mindlin and Mindlin–Deresiewicz: a sphere pressed, sheared and cycled.

The sphere of ``examples/hertz_3d.py`` (R = 1, E = 1, ν = 0.45, a = 0.1 R under the dead
load P; Coulomb μ = 0.3) is pressed, then sheared by a dead load Q on its top raised to
Q* = x μP, then cycled Q* → −Q* → Q* (y held, the normal load kept). Theory (Johnson,
Contact Mechanics, §7.2; an elastic sphere on a rigid flat, G = E/2(1 + ν)):

* Cattaneo–Mindlin: a central stick zone of radius c = a (1 − Q/μP)^(1/3);
* Mindlin–Deresiewicz: the energy dissipated per cycle,
  W = 9 μ² P² (2 − ν) / (10 G a) · [1 − (1 − x)^(5/3) − (5x/6)(1 + (1 − x)^(2/3))].

The FE's W is the frictional work of the cycle (history.csv's ``dissipated_energy``);
the area of the Q–δ loop (δ: the mean tangential displacement of the loaded face,
``delta1``) is the same number, since the elastic energy of the body (the bulk's
compliance, the stick penalty's) comes back over a closed cycle. In gross slip (the
top's displacement cycled by ±δ*, beyond the onset of sliding) the loop adds sliding at
±μP to the x = 1 loop: W = W(1) + 2 μP s, s the slip of the contact's centre per half
cycle. The stick penalty's share is shown by the same cycle at a ten times stiffer one.
``anisotropic_case`` shears the sphere at 45° to the axes of an elliptic law: the slip
turns away from the load, and the loop dissipates less than the isotropic one.

The closed forms are those of a half-space (a ≪ R) pressed without friction (Hertz's
pressure, no tangential traction before the shear). On this sphere (a/R = 0.1) the
linear tetrahedra dissipate 10 % more than W at a/h = 10, with either press (BENCHMARKS.md:
the 27-node hexahedra 0.4 % more; what the curvature adds is not settled). The
``check`` rows therefore run the closed form's own case: the same a, mesh size and
loads on a sphere of R = 8 (a/R = 0.0125), pressed with ``friction = false``.

``small``: a/h = 5, x = 0.5 and 0.8; ``full``: a/h = 10, x = 0.2, 0.5, 0.8 and gross
slip, the stiff penalty, and the check rows at a/h = 14, x = 0.5 and 0.8. Run ``python
examples/mindlin_3d.py [small|full]``; results in results/examples/mindlin_3d/SIZE/.
"""

from pathlib import Path

import meshio
import numpy as np
from hertz_3d import NU, RAMP, A, E, P, R, scene_dict

from fefric.io.history import read_history
from fefric.io.output import step_file
from fefric.io.scene import scene_from_dict
from fefric.run import run_scene

ROOT = Path(__file__).resolve().parents[1]
#: the example's own folders, OUT / size (never a shipped scene's results/NAME/)
OUT = ROOT / "results" / "examples" / "mindlin_3d"
MU = 0.3
G = E / (2.0 * (1.0 + NU))
#: (a/h, load steps per quarter cycle, the amplitudes x = Q*/μP; "gross": δ* cycled)
SIZES = {
    "small": (5.0, 8, (0.5, 0.8)),
    "full": (10.0, 8, (0.2, 0.5, 0.8, "gross")),
}
#: the closed form's own case (``full``): a/h, the sphere's radius (a/R = 0.0125) and x
CHECK = (14.0, 8.0, (0.5, 0.8))
GROSS_AMPLITUDE = 3.0  # δ* over the displacement at the onset of sliding (Mindlin)


def normal_load(radius=R):
    """Hertz's P that gives the contact radius a = A on a sphere of ``radius``."""
    return P * R / radius


def mindlin_deresiewicz(x, mu, load, shear_modulus, nu, a):
    """Mindlin–Deresiewicz's W of an elastic sphere on a rigid flat, 0 < x ≤ 1:
    9 μ² P² (2 − ν) / (10 G a) · [1 − (1 − x)^(5/3) − (5x/6)(1 + (1 − x)^(2/3))]."""
    scale = 9.0 * mu**2 * load**2 * (2.0 - nu) / (10.0 * shear_modulus * a)
    return scale * (1.0 - (1.0 - x) ** (5 / 3) - (5.0 * x / 6.0) * (1.0 + (1.0 - x) ** (2 / 3)))


def energy_per_cycle(x, radius=R):
    """:func:`mindlin_deresiewicz` of this sphere under :func:`normal_load`."""
    return mindlin_deresiewicz(x, MU, normal_load(radius), G, NU, A)


def onset_displacement(radius=R):
    """Mindlin's tangential displacement at the onset of sliding, 3 μP (2 − ν)/(16 G a)."""
    return 3.0 * MU * normal_load(radius) * (2.0 - NU) / (16.0 * G * A)


def cycle_scene(x, a_over_h, steps, penalty_tangential=100.0, press_friction=True, radius=R):
    """The press, the shear to Q* = x μP and one cycle (``x = "gross"``: the top's x
    displacement cycled by ±δ*) as a scene dict; ``press_friction`` False: the press is
    frictionless (``friction = false`` in its segments). A ``radius`` other than R keeps
    a = A (P of :func:`normal_load`), the mesh near the contact and the cap's shape."""
    d = scene_dict("tet1", a_over_h)
    d["friction"] = {"limit": "coulomb", "mu": MU}
    d["contact"]["penalty_tangential"] = penalty_tangential
    d["mesh"]["radius"], d["mesh"]["height"] = radius, d["mesh"]["height"] * radius / R
    d["mesh"]["size_far"] *= radius / R
    load = normal_load(radius)
    gross = x == "gross"
    for segment in d["load"]:  # the press: Q = 0 (or x held)
        segment["displacement"] = [0.0 if gross else "free", 0.0, "free"]
        segment["force"] = ["free" if gross else 0.0, "free", segment["force"][2] * R / radius]
        if not press_friction:
            segment["friction"] = False
    amplitude = GROSS_AMPLITUDE * onset_displacement(radius) if gross else x * MU * load
    for value, n in ((amplitude, steps), (-amplitude, 2 * steps), (amplitude, 2 * steps)):
        if gross:
            d["load"].append({"steps": n, "displacement": [value, 0.0, "free"],
                              "force": ["free", "free", -load]})  # fmt: skip
        else:
            d["load"].append({"steps": n, "displacement": ["free", 0.0, "free"],
                              "force": [value, "free", -load]})  # fmt: skip
    return d


#: the anisotropic case: an elliptic law (eqn 42, associated), sheared at 45° to its axes
ELLIPTIC = {"limit": "elliptic", "c1": 0.3, "c2": 0.15, "theta": 0.0}
LOAD_ANGLE = np.pi / 4


def elliptic_limit(alpha):
    """f(α) of :data:`ELLIPTIC` (eqn 42): the friction force per normal force along α."""
    c1, c2 = ELLIPTIC["c1"], ELLIPTIC["c2"]
    return (np.cos(alpha) ** 2 / c1**2 + np.sin(alpha) ** 2 / c2**2) ** -0.5


def anisotropic_scene(x, a_over_h, steps):
    """The press, then Q = x f(45°) P along 45° and a cycle along that line."""
    d = scene_dict("tet1", a_over_h)
    d["friction"] = dict(ELLIPTIC)
    for segment in d["load"]:
        segment["displacement"] = ["free", "free", "free"]
        segment["force"] = [0.0, 0.0, segment["force"][2]]
    q = x * elliptic_limit(LOAD_ANGLE) * P
    for sign, n in ((1.0, steps), (-1.0, 2 * steps), (1.0, 2 * steps)):
        qx, qy = sign * q * np.cos(LOAD_ANGLE), sign * q * np.sin(LOAD_ANGLE)
        d["load"].append({"steps": n, "displacement": ["free"] * 3, "force": [qx, qy, -P]})
    return d


def anisotropic_case(x, a_over_h, steps, out_dir):
    """The stick zone's extents along the law's axes at Q*, the mean slip direction of
    the slipping nodes (against the load's 45°) and W against the isotropic closed form
    with μ = f(45°)."""
    summary = run_scene(scene_from_dict(anisotropic_scene(x, a_over_h, steps)), out_dir)
    start = len(RAMP) + steps
    mesh = meshio.read(Path(out_dir) / step_file(start))
    status, points = mesh.point_data["contact_status"], mesh.points
    stick = status == 1
    slip = mesh.point_data["slip"][status == 2][:, :2].sum(axis=0)
    h = read_history(out_dir)
    W = h["dissipated_energy"][-1] - h["dissipated_energy"][start - 1]
    mu = elliptic_limit(LOAD_ANGLE)
    isotropic = energy_per_cycle(x) * (mu / MU) ** 2
    return {
        "stick_x": float(np.abs(points[stick, 0]).max()),
        "stick_y": float(np.abs(points[stick, 1]).max()),
        "slip_angle": float(np.arctan2(slip[1], slip[0])),
        "W": float(W),
        "W_isotropic": float(isotropic),
        "newton_max": int(np.max(summary.newton_iterations)),
    }


def stick_radius(out_dir, step):
    """The radius of the stick zone at ``step``: halfway between the outermost stick node
    and the nearest slip node beyond it."""
    mesh = meshio.read(Path(out_dir) / step_file(step))
    status = mesh.point_data["contact_status"]
    r = np.hypot(mesh.points[:, 0], mesh.points[:, 1])
    stick_edge = r[status == 1].max()
    beyond = r[(status == 2) & (r > stick_edge)].min()
    return 0.5 * (stick_edge + beyond)


def run_case(x, a_over_h, steps, out_dir, penalty_tangential=100.0, press_friction=True, radius=R):
    """One press, shear and cycle (:func:`cycle_scene`): c, W and the loop of the cycle."""
    d = cycle_scene(x, a_over_h, steps, penalty_tangential, press_friction, radius)
    summary = run_scene(scene_from_dict(d), out_dir, overwrite=True)
    h = read_history(out_dir)
    start = len(RAMP) + steps  # the step at Q* (or δ*), where the cycle starts
    cycle = slice(start - 1, summary.steps)
    W = h["dissipated_energy"][-1] - h["dissipated_energy"][start - 1]
    Q, delta = -h["Ft1"][cycle], h["delta1"][cycle]
    loop = float(np.sum(0.5 * (Q[1:] + Q[:-1]) * np.diff(delta)))
    row = {
        "x": x,
        "a_over_R": A / radius,
        "press_friction": press_friction,
        "penalty_tangential": penalty_tangential,
        "W": float(W),
        "loop_area": abs(loop),
        "Q": Q,
        "delta": delta,
        "newton_max": int(np.max(summary.newton_iterations)),
        "out_dir": out_dir,
    }
    if x == "gross":
        slip = _centre_slip(out_dir, start, start + 2 * steps)
        row["W_theory"] = energy_per_cycle(1.0, radius) + 2.0 * MU * normal_load(radius) * slip
    else:
        row["W_theory"] = energy_per_cycle(x, radius)
        row["c"] = stick_radius(out_dir, start)
        row["spacing"] = A / a_over_h  # the element size there (mesh.size)
        row["c_theory"] = A * (1.0 - x) ** (1 / 3)
    row["W_error"] = row["W"] / row["W_theory"] - 1.0
    return row


def _centre_slip(out_dir, first, last):
    """|Δ slip| of the contact node nearest the first contact point, between two steps."""
    a, b = (meshio.read(Path(out_dir) / step_file(k)) for k in (first, last))
    centre = np.argmin(np.linalg.norm(a.points, axis=1))
    return float(np.linalg.norm(b.point_data["slip"][centre] - a.point_data["slip"][centre]))


def main(size="small", out_dir=None, stiff=None):
    """Every amplitude of ``size`` (and, with ``stiff``, x = 0.5 at that stick penalty)."""
    out_dir = Path(out_dir or OUT / size)
    a_over_h, steps, amplitudes = SIZES[size]
    rows = [run_case(x, a_over_h, steps, out_dir / f"x_{x}") for x in amplitudes]
    if stiff is not None or size == "full":
        pt = 1000.0 if stiff is None else stiff
        rows.append(run_case(0.5, a_over_h, steps, out_dir / f"x_0.5_pt_{pt:g}", pt))
    if size == "full":
        rows += check_rows(out_dir)
    return {"rows": rows, "out_dir": out_dir, "a_over_h": a_over_h}


def check_rows(out_dir, check=CHECK, steps=8):
    """The closed form's own case (:data:`CHECK`): a frictionless press of the flatter
    sphere, then the shear and the cycle at each x."""
    a_over_h, radius, amplitudes = check
    folder = Path(out_dir) / "check"
    return [run_case(x, a_over_h, steps, folder / f"x_{x}", 100.0, False, radius)
            for x in amplitudes]  # fmt: skip


def plot(result):
    """loops.png: the Q–δ loops of the cycle, Q/μP against δ/δ_onset."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for row in result["rows"]:
        if row["penalty_tangential"] != 100.0 or not row["press_friction"]:
            continue
        name = "gross slip" if row["x"] == "gross" else f"x = Q*/μP = {row['x']}"
        label = f"{name}: W {100 * row['W_error']:+.1f} % of the closed form"
        ax.plot(row["delta"] / onset_displacement(), row["Q"] / (MU * P), "-", label=label)
    ax.axhline(0.0, color="0.6", lw=0.5)
    ax.axvline(0.0, color="0.6", lw=0.5)
    ax.set_xlabel("δ / δ_onset  (δ: mean tangential displacement of the loaded top)")
    ax.set_ylabel("Q / μP")
    ax.set_title(f"Fretting loops of a sphere on a rigid plane (a/h = {result['a_over_h']:g})")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    path = result["out_dir"] / "loops.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


if __name__ == "__main__":
    from _common import report, shown, size_from_argv

    result = main(size_from_argv("mindlin_3d"))
    print(f"R = {R:g}, a = {A:g}, μ = {MU:g}, P = {P:.5g}; δ_onset = {onset_displacement():.4g}")
    for row in result["rows"]:
        text = f"x = {row['x']}, stick penalty {row['penalty_tangential']:g} E/h"
        if not row["press_friction"]:
            text += f", a/R = {row['a_over_R']:g}, frictionless press (the check)"
        text += ": "
        if "c" in row:
            text += (
                f"c = {row['c']:.4f} (theory {row['c_theory']:.4f}, element size "
                f"{row['spacing']:.3f}); "
            )
        text += (
            f"W = {row['W']:.4e} (theory {row['W_theory']:.4e}, {100 * row['W_error']:+.1f} %), "
            f"loop area {row['loop_area']:.4e}; Newton max {row['newton_max']}"
        )
        print(text)
    picture = plot(result)
    report(
        [
            f"{shown(picture)}: the loops; their areas are the energies per cycle",
            f"{shown(result['rows'][0]['out_dir'] / 'results.pvd')} in ParaView: colour by "
            "contact_status (1 stick, 2 slip) and step through the cycle",
        ]
    )
