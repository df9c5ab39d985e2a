"""Fretting wear of a sphere: an annular scar in partial slip, a central one in gross slip.

The sphere of ``examples/mindlin_3d.py`` (a = 0.1 R, Coulomb μ = 0.3) wears by Archard's
law (``[wear] gamma``, q = 1: the wear depth is γ times the dissipation per area) while
it is cycled:

* partial slip, Q cycled between ±Q* = ±0.8 μP: the centre sticks (Cattaneo–Mindlin,
  c = a (1 − 0.8)^(1/3) = 0.585 a) and never slips, so it never wears: the scar is an
  annulus c < r < a;
* gross slip, the top's displacement cycled by ±δ* (three times the displacement at the
  onset of sliding): every node of the contact slides, most where the pressure is
  highest, so the scar is central and flattens the sphere: the contact grows and the
  peak pressure falls (at the small size, 10 cycles: the contact area +7 %, the largest
  nodal pressure from 1.07 to 1.03 p0).

The cycles are ``[cycles]`` with cycle jumping (``accelerate``: each computed cycle's
wear counts that many times). Run ``python examples/fretting_3d.py [small|full]``;
results in results/examples/fretting_3d/SIZE/.
"""

from pathlib import Path

import meshio
import numpy as np
from hertz_3d import P0, RAMP, A, P
from mindlin_3d import MU, cycle_scene, onset_displacement

from fefric.io.history import read_history
from fefric.io.output import step_file
from fefric.io.scene import scene_from_dict
from fefric.run import run_scene

ROOT = Path(__file__).resolve().parents[1]
#: the example's own folders, OUT / size (never a shipped scene's results/NAME/)
OUT = ROOT / "results" / "examples" / "fretting_3d"
X_PARTIAL = 0.8
GAMMA = 0.04  # Archard's wear coefficient per unit dissipation (q = 1)
#: (a/h, steps per quarter cycle, computed cycles, accelerate)
SIZES = {"small": (5.0, 4, 2, 5.0), "full": (7.0, 6, 6, 5.0)}


def fretting_scene(kind, a_over_h, steps, cycles, accelerate):
    """The press, the shear (or displacement) to the amplitude, and ``cycles`` cycles of
    its two reversing segments, with wear."""
    d = cycle_scene(X_PARTIAL if kind == "partial" else "gross", a_over_h, steps)
    d["wear"] = {"gamma": GAMMA, "q": 1.0}
    d["cycles"] = {
        "count": cycles * accelerate,
        "first": len(d["load"]) - 1,
        "accelerate": accelerate,
    }
    return d


def contact_profile(out_dir, step):
    """r, wear depth, pressure and status of the contact face at ``step``."""
    mesh = meshio.read(Path(out_dir) / "contact_face" / step_file(step))
    r = np.hypot(mesh.points[:, 0], mesh.points[:, 1])
    order = np.argsort(r)
    data = mesh.point_data
    return {
        "r": r[order],
        "wear": data["wear_depth"][order],
        "pressure": data["contact_pressure"][order],
        "status": data["contact_status"][order],
    }


def run_case(kind, size, out_dir):
    a_over_h, steps, cycles, accelerate = SIZES[size]
    d = fretting_scene(kind, a_over_h, steps, cycles, accelerate)
    summary = run_scene(scene_from_dict(d), out_dir, overwrite=True)
    h = read_history(out_dir)
    end = contact_profile(out_dir, summary.steps)
    press = contact_profile(out_dir, len(RAMP))  # the end of the press
    return {
        "kind": kind,
        "profile": end,
        "press": press,
        "c_theory": A * (1.0 - X_PARTIAL) ** (1 / 3),
        "cycles": cycles * accelerate,
        "contact_area": h["contact_area"],
        "max_wear_depth": float(h["max_wear_depth"][-1]),
        "newton_max": int(np.max(summary.newton_iterations)),
        "out_dir": out_dir,
    }


def main(size="small", out_dir=None):
    out_dir = Path(out_dir or OUT / size)
    return {kind: run_case(kind, size, out_dir / kind) for kind in ("partial", "gross")}


def plot(result, out_dir):
    """scars.png: wear depth against r/a for both, and the gross slip's pressure."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_w, ax_p) = plt.subplots(1, 2, figsize=(11, 4.2))
    for kind, marker in (("partial", "o"), ("gross", "s")):
        row = result[kind]
        prof = row["profile"]
        label = f"{kind} slip, {row['cycles']:g} cycles"
        ax_w.plot(prof["r"] / A, prof["wear"] / A, marker, ms=3, label=label)
    c = result["partial"]["c_theory"] / A
    ax_w.axvspan(0.0, c, color="0.9", label=f"stick zone, Cattaneo–Mindlin (c = {c:.3f} a)")
    ax_w.set_xlim(0.0, 1.6)
    ax_w.set_xlabel("r / a")
    ax_w.set_ylabel("wear depth / a")
    ax_w.set_title("Fretting scars: annular in partial slip, central in gross slip")
    ax_w.legend(fontsize=8)
    gross = result["gross"]
    after = f"after {gross['cycles']:g} gross-slip cycles"
    for prof, label, marker in (
        (gross["press"], "after the press", "."),
        (gross["profile"], after, "s"),
    ):
        on = prof["pressure"] > 0
        ax_p.plot(prof["r"][on] / A, prof["pressure"][on] / P0, marker, ms=3, label=label)
    rs = np.linspace(0.0, 1.0, 101)
    ax_p.plot(rs, np.sqrt(1 - rs**2), "k-", label="Hertz")
    ax_p.set_xlim(0.0, 1.6)
    ax_p.set_xlabel("r / a")
    ax_p.set_ylabel("contact pressure p / p0 (Hertz)")
    ax_p.set_title("Gross slip flattens the sphere")
    ax_p.legend(fontsize=8)
    for ax in (ax_w, ax_p):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    path = Path(out_dir) / "scars.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


if __name__ == "__main__":
    from _common import report, shown, size_from_argv

    size = size_from_argv("fretting_3d")
    result = main(size)
    partial, gross = result["partial"], result["gross"]
    prof = partial["profile"]
    inside = prof["r"] < 0.9 * partial["c_theory"]
    print(
        f"partial slip (Q* = {X_PARTIAL} μP, μ = {MU}, P = {P:.4g}): wear inside 0.9 c = "
        f"{prof['wear'][inside].max():.3g}, largest {prof['wear'].max():.3g} at r = "
        f"{prof['r'][np.argmax(prof['wear'])] / A:.2f} a (c = {partial['c_theory'] / A:.3f} a)"
    )
    g = gross["profile"]
    print(
        f"gross slip (δ* = 3 δ_onset = {3 * onset_displacement():.3g}): largest wear "
        f"{g['wear'].max():.3g} at r = {g['r'][np.argmax(g['wear'])] / A:.2f} a; peak "
        f"pressure {g['pressure'].max() / P0:.3f} p0; contact area "
        f"{gross['contact_area'][len(RAMP) - 1]:.4g} → {gross['contact_area'][-1]:.4g}"
    )
    picture = plot(result, OUT / size)
    report(
        [
            f"{shown(picture)}: the scars' depth against r/a, and the gross-slip pressure",
            f"{shown(OUT / size / 'partial' / 'contact_face' / 'results.pvd')} in ParaView: colour "
            "by wear_depth (the annulus) and contact_status",
        ]
    )
