"""A 3D block slid at an angle to the orthotropy axes: friction force ∦ slip.

The default scene's block (elliptic limit c1 = 0.4, c2 = 0.2, axes at θ = 0.5 rad,
elliptic potential p = 0.5) is pressed onto the plane and its top driven in the
direction β = atan2(0.02, 0.05), slid far enough to reach steady sliding. The force
that drives the sliding, T = −(Ft1, Ft2) (ERRATA §4: the plane's friction force on the
block is −T), points at α ≠ β: the law is non-associated and anisotropic. Its steady
value is the rule of :func:`fefric.laws.point_rule` at β, eqns (29)–(31).

Run ``python examples/block_sliding_3d.py [small|full]``; outputs in
results/examples/block_sliding_3d/SIZE/.
"""

import copy
from pathlib import Path

import meshio
import numpy as np

from fefric.io.output import step_file
from fefric.io.scene import DEFAULT_SCENE, scene_from_dict
from fefric.laws import point_rule
from fefric.run import run_scene

#: the example's own folders, OUT / size (never a shipped scene's results/NAME/)
OUT = Path(__file__).resolve().parents[1] / "results" / "examples" / "block_sliding_3d"
SIZES = {"small": ([6, 6, 3], 5, 12), "full": ([12, 12, 6], 5, 40)}


def scene_dict(size="small"):
    """The default scene with the slide extended (same direction) to steady sliding."""
    cells, press_steps, slide_steps = SIZES[size]
    d = copy.deepcopy(DEFAULT_SCENE)
    d["mesh"]["cells"] = cells
    d["load"] = [
        {"steps": press_steps, "displacement": [0.0, 0.0, -0.01]},
        {"steps": slide_steps, "displacement": [0.1, 0.04, -0.01]},
    ]
    return d


def main(size="small", out_dir=None):
    """Run the scene; return the force and slip directions per step and the rule's."""
    out_dir = Path(out_dir or OUT / size)
    scene = scene_from_dict(scene_dict(size))
    summary = run_scene(scene, out_dir, overwrite=True)
    h = np.genfromtxt(out_dir / "history.csv", delimiter=",", names=True)
    steps = h["step"].astype(int)
    slip_dir = np.full(len(steps), np.nan)
    previous = None
    for i, n in enumerate(steps):
        mesh = meshio.read(out_dir / step_file(n))
        slip = mesh.point_data["slip"][:, :2].sum(axis=0)  # summed over contact nodes
        if previous is not None and np.hypot(*(slip - previous)) > 0.0:
            slip_dir[i] = np.arctan2(*(slip - previous)[::-1])
        previous = slip
    T = -np.stack([h["Ft1"], h["Ft2"]], axis=1)  # drives the sliding, T·v > 0
    beta = float(np.arctan2(0.04, 0.1))
    rule = point_rule(scene.law, beta)
    last = mesh
    return {
        "step": steps,
        "time": h["time"],
        "force_angle": np.arctan2(T[:, 1], T[:, 0]),
        "slip_angle": slip_dir,
        "t_n": T @ np.array([np.cos(beta), np.sin(beta)]) / h["Fn"],
        "t_t": T @ np.array([-np.sin(beta), np.cos(beta)]) / h["Fn"],
        "beta": beta,
        "rule_alpha": float(rule.alpha),
        "rule_t_n": float(rule.t_n),
        "rule_t_t": float(rule.t_t),
        "newton_iterations": np.asarray(summary.newton_iterations),
        "residual_history": summary.residual_histories[-1],  # last step's Newton
        "points": last.points,
        "contact_traction": last.point_data["contact_traction"],
        "contact_status": last.point_data["contact_status"],
        "out_dir": out_dir,
    }


def plot(r):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.5))
    deg = np.degrees
    # the slide (t > 1): during the press the tangential force is rounding (1e-18), and
    # its direction, as that of the nodes' summed slip, means nothing
    sliding = r["time"] > 1.0
    time = r["time"][sliding]
    ax1.plot(time, deg(r["force_angle"][sliding]), "o-", label="force direction α (FE)")
    ax1.plot(time, deg(r["slip_angle"][sliding]), "s-", label="slip direction (FE, nodes)")
    ax1.axhline(deg(r["rule_alpha"]), color="k", ls="--", label="α(β) of the rule")
    ax1.axhline(deg(r["beta"]), color="gray", ls=":", label="β (drive)")
    ax1.set_xlabel("time (the slide: t from 1 to 2)")
    ax1.set_ylabel("angle from x [°]")
    ax1.legend()
    ax1.set_title("the friction force is not parallel to the slip", fontsize=10)
    bottom = np.isclose(r["points"][:, 2], 0.0)
    x, y = r["points"][bottom, 0], r["points"][bottom, 1]
    t = -r["contact_traction"][bottom]  # T per area (the block feels −T)
    q = ax2.quiver(x, y, t[:, 0], t[:, 1], np.hypot(t[:, 0], t[:, 1]), cmap="viridis")
    fig.colorbar(q, ax=ax2, label="|T| per area [units of E]")
    ax2.quiver([0.5], [0.5], [np.cos(r["beta"])], [np.sin(r["beta"])], color="r", scale=5)
    ax2.set(xlim=(-0.1, 1.25), ylim=(-0.1, 1.15), xlabel="x [length]", ylabel="y [length]")
    ax2.set_aspect("equal")
    ax2.set_title("T per area over the contact face (red: the slip direction β)", fontsize=10)
    fig.tight_layout()
    path = r["out_dir"] / "force_vs_slip.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


if __name__ == "__main__":
    from _common import report, shown, size_from_argv

    results = main(size_from_argv("block_sliding_3d"))
    print(f"slip direction β = {results['beta']:.4f} rad")
    print(
        f"force direction α: FE {results['force_angle'][-1]:.6f}, rule {results['rule_alpha']:.6f}"
    )
    print(f"t_n: FE {results['t_n'][-1]:.6f}, rule {results['rule_t_n']:.6f}")
    print(f"t_t: FE {results['t_t'][-1]:.6f}, rule {results['rule_t_t']:.6f}")
    its = results["newton_iterations"]
    print(f"Newton iterations per step: mean {its.mean():.2f}, max {its.max()}")
    history = ", ".join(f"{r:.1e}" for r in results["residual_history"])
    print(f"residual history of the last step (quadratic convergence): {history}")
    picture = plot(results)
    out = shown(results["out_dir"])
    report(
        [
            f"{shown(picture)}: left, the force direction α settles at the rule's α(β) while "
            "the slip follows the drive β; right, the traction T over the contact face",
            f"ParaView: {out}/results.pvd, colour by contact_traction (magnitude, or X/Y) and "
            "contact_status (2 = slip), view from below (-z)",
            f"{out}/history.csv: Ft1, Ft2 (the plane's force on the block, plane basis) and "
            "Fn; T = -(Ft1, Ft2) is the force that drives the sliding (T·v > 0)",
        ]
    )
