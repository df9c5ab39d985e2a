"""The macroscopic friction map of a 3D block over sliding directions, against the rule.

Two sweeps (``fefric.sweep`` on a local Dask cluster) of the block of
examples/sweeps/friction_map.toml and drift_map.toml, with the anisotropic,
non-associated law c1 = 0.4, c2 = 0.2, p = 0.5 (elliptic limit and potential, eqn 42):

- **map**: the top driven in 36 directions β (``load.1.direction``) at θ = 0.5. The force
  that drives the sliding, T = −(Ft1, Ft2), gives t_n = T·e_β/N, t_t = T·e_β⊥/N and
  δ = α − β (eqns 29–31), plotted over :func:`fefric.laws.point_rule` — the paper's
  fundamental diagrams (Fig. 7);
- **drift**: the top driven along x with y free, for 36 orientations θ: the friction
  force can only point along x (α = 0), and the block slides (drifts) at β(α), eqn (29).
  In the law's axes these are points (β, δ) of the same diagram, at prescribed α.

The edge effect is quantified from the last step's contact fields: the friction force
acts at the contact face, the drive at the top, and their moment moves the centre of
pressure toward the leading edge (its shift along β), with the peak pressure at the
edges; the edge nodes' share of the normal force against their share of the area; how
far each node's force ratio is from the rule at the edge and inside; and the run-in,
the slide after which the macroscopic t_n stays within 1e-3 of the rule. In steady
sliding every node slides along β and obeys the rule, and the rule is homogeneous in
the pressure, so the macroscopic ratios equal the point rule although the pressure is
far from uniform: the edges change where the force is carried, not its ratios.

Run ``python examples/friction_map_3d.py [small|full]``; outputs in
results/examples/friction_map_3d/SIZE/ (the two sweeps' folders and friction_map.png).
"""

import math
import shutil
from pathlib import Path

import meshio
import numpy as np

import fefric
from fefric.io.output import step_file
from fefric.laws import law_from_table, point_rule
from fefric.sweeps import local_client
from fefric.validate import read_toml

ROOT = Path(__file__).resolve().parents[1]
SWEEPS = ROOT / "examples" / "sweeps"
#: the example's own folders, OUT / size (never a shipped scene's results/NAME/)
OUT = ROOT / "results" / "examples" / "friction_map_3d"
#: per size: (mesh cells, number of values) of the map and the drift sweeps
SIZES = {
    "small": {"map": ([4, 4, 2], 8), "drift": ([4, 4, 2], 6)},
    "full": {"map": ([8, 8, 4], 36), "drift": ([8, 8, 2], 36)},
}
RUN_IN_TOLERANCE = 1e-3


FILES = {"map": "friction_map.toml", "drift": "drift_map.toml"}


def sweep_table(name, cells, num):
    """The sweep file of ``name`` ("map", "drift") in examples/sweeps/, at a size."""
    table = read_toml(SWEEPS / FILES[name])
    table["scene"]["mesh"]["cells"] = cells
    for values in _ranges(table["parameters"]):
        values["num"] = num
    return table


def _ranges(table):
    for value in table.values():
        if isinstance(value, dict):
            yield from ([value] if "num" in value else _ranges(value))


def _run(table, out_dir, client):
    shutil.rmtree(out_dir, ignore_errors=True)  # a fresh sweep each time
    return fefric.sweep(table["scene"], table["parameters"], client=client, out=out_dir)


def _wrap(angle):
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi


def _contact_nodes(folder, step):
    """Bottom-face nodes of a written step: points, T per area (T = −traction), p."""
    mesh = meshio.read(Path(folder) / step_file(step))
    bottom = np.isclose(mesh.points[:, 2], 0.0)
    traction = mesh.point_data["contact_traction"][bottom]
    return mesh.points[bottom], -traction[:, :2], traction[:, 2]


def _area_weights(points):
    """Lumped areas of the face's nodes on a structured grid (trapezoid rule)."""
    weights = np.ones(len(points))
    for axis in (0, 1):
        x = np.unique(np.round(points[:, axis], 12))
        w = np.zeros(len(x))
        h = np.diff(x)
        w[:-1] += h / 2
        w[1:] += h / 2
        weights *= w[np.searchsorted(x, np.round(points[:, axis], 12))]
    return weights


def _is_edge(points):
    lo, hi = points[:, :2].min(0), points[:, :2].max(0)
    return np.any(np.isclose(points[:, :2], lo) | np.isclose(points[:, :2], hi), axis=1)


def _edge_effect(row, beta, rule):
    """Edge nodes' share of the normal force against their share of the area, peak
    pressure over the mean, and each slipping node's |t_n − rule| at the edge / inside."""
    points, T, p = _contact_nodes(row["folder"], int(row["steps"]))
    w, edge = _area_weights(points), _is_edge(points)
    touching = p > 0
    e_beta = np.array([math.cos(beta), math.sin(beta)])
    t_n = np.where(touching, T @ e_beta / np.where(touching, p, 1.0), np.nan)
    deviation = np.abs(t_n - rule)
    centre = 0.5 * (points[:, :2].min(0) + points[:, :2].max(0))
    pressure_centre = (p * w) @ points[:, :2] / (p * w).sum()
    return {
        "pressure_centre_shift": float((pressure_centre - centre) @ e_beta),
        "edge_force_share": float((p * w)[edge].sum() / (p * w).sum()),
        "edge_area_share": float(w[edge].sum() / w.sum()),
        "peak_over_mean_pressure": float(p.max() / ((p * w).sum() / w.sum())),
        "open_nodes": int(np.count_nonzero(~touching)),
        "node_tn_error_edge": float(np.nanmax(deviation[edge])),
        "node_tn_error_inside": float(np.nanmax(deviation[~edge])),
    }


def _run_in(folder, beta, rule_tn, slide):
    """Slide distance after which the macroscopic t_n stays within RUN_IN_TOLERANCE."""
    h = np.genfromtxt(Path(folder) / "history.csv", delimiter=",", names=True)
    T = -np.stack([h["Ft1"], h["Ft2"]], axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        t_n = T @ np.array([math.cos(beta), math.sin(beta)]) / h["Fn"]
    distance = slide * np.clip(h["time"] - 1.0, 0.0, None)  # segment 2: t from 1 to 2
    outside = ~(np.abs(t_n - rule_tn) < RUN_IN_TOLERANCE)
    last_out = np.flatnonzero(outside).max() if outside.any() else -1
    if last_out + 1 >= len(distance):
        return math.inf, distance, t_n
    return float(distance[last_out + 1]), distance, t_n


def _drift_angle(folder, steps):
    """Direction of the mean displacement increment of the bottom in the last step."""
    a = meshio.read(Path(folder) / step_file(steps - 1))
    b = meshio.read(Path(folder) / step_file(steps))
    bottom = np.isclose(a.points[:, 2], 0.0)
    du = (b.point_data["displacement"][bottom] - a.point_data["displacement"][bottom]).mean(0)
    return float(np.arctan2(du[1], du[0]))


def friction_map(rows, table):
    """FE (t_n, t_t, δ)(β) of the map sweep against the rule, and the edge effect."""
    law = law_from_table(table["scene"]["friction"])
    beta = np.array([row["load.1.direction"] for row in rows])
    T = -np.array([[row["Ft1"], row["Ft2"]] for row in rows])
    N = np.array([row["Fn"] for row in rows])
    e_beta = np.stack([np.cos(beta), np.sin(beta)], axis=1)
    e_perp = np.stack([-np.sin(beta), np.cos(beta)], axis=1)
    rule = point_rule(law, beta)
    slide = math.hypot(*table["scene"]["load"][1]["displacement"][:2])
    run_in = [
        _run_in(row["folder"], b, tn, slide)
        for row, b, tn in zip(rows, beta, rule.t_n, strict=True)
    ]
    return {
        "beta": beta,
        "t_n": np.einsum("ij,ij->i", T, e_beta) / N,
        "t_t": np.einsum("ij,ij->i", T, e_perp) / N,
        "delta": _wrap(np.arctan2(T[:, 1], T[:, 0]) - beta),
        "force": T / N[:, None],
        "rule": rule,
        "edge": [_edge_effect(row, b, tn) for row, b, tn in zip(rows, beta, rule.t_n, strict=True)],
        "run_in": np.array([r[0] for r in run_in]),
        "run_in_curves": [(r[1], r[2] - tn) for r, tn in zip(run_in, rule.t_n, strict=True)],
        "newton_mean": np.array([row["newton_mean"] for row in rows]),
        "law": law,
    }


def drift_map(rows, table, theta_map):
    """FE drift angles over θ against the rule's β(α = 0), and the same points in the
    axes of the map's law (θ = ``theta_map``): (β, δ) with δ = −drift."""
    friction = table["scene"]["friction"]
    theta = np.array([row["friction.theta"] for row in rows])
    steps = [int(row["steps"]) for row in rows]
    drift_fe = np.array(
        [_drift_angle(row["folder"], n) for row, n in zip(rows, steps, strict=True)]
    )
    drift_rule = np.array(
        [float(law_from_table({**friction, "theta": t}).slip_direction(0.0)) for t in theta]
    )
    return {
        "theta": theta,
        "drift_fe": drift_fe,
        "drift_rule": drift_rule,
        "beta_in_map_axes": _wrap(drift_fe - theta + theta_map),
        "delta": -drift_fe,
    }


def main(size="small", out_dir=None, client=None):
    """Run both sweeps; return the FE map, the drift and the errors against the rule."""
    out_dir = Path(out_dir or OUT / size)
    tables = {name: sweep_table(name, *SIZES[size][name]) for name in ("map", "drift")}
    with local_client() if client is None else _given(client) as c:
        rows = {name: _run(t, out_dir / f"{name}_sweep", c) for name, t in tables.items()}
    for name, rs in rows.items():
        failed = [r for r in rs if r["status"] != "ok"]
        if failed:
            raise RuntimeError(f"{name} sweep: {failed[0]['variant']}: {failed[0]['message']}")
    fmap = friction_map(rows["map"], tables["map"])
    drift = drift_map(rows["drift"], tables["drift"], tables["map"]["scene"]["friction"]["theta"])
    rule = fmap["rule"]
    edge = fmap["edge"]
    errors = {
        "t_n": float(np.max(np.abs(fmap["t_n"] - rule.t_n))),
        "t_t": float(np.max(np.abs(fmap["t_t"] - rule.t_t))),
        "delta": float(np.max(np.abs(_wrap(fmap["delta"] - rule.delta)))),
        "drift": float(np.max(np.abs(_wrap(drift["drift_fe"] - drift["drift_rule"])))),
    }
    summary = {
        "pressure_centre_shift": min(e["pressure_centre_shift"] for e in edge),
        "edge_force_share": max(e["edge_force_share"] for e in edge),
        "edge_area_share": edge[0]["edge_area_share"],
        "peak_over_mean_pressure": max(e["peak_over_mean_pressure"] for e in edge),
        "node_tn_error_edge": max(e["node_tn_error_edge"] for e in edge),
        "node_tn_error_inside": max(e["node_tn_error_inside"] for e in edge),
        "open_nodes": max(e["open_nodes"] for e in edge),
        "run_in": float(np.max(fmap["run_in"])),
    }
    return {"map": fmap, "drift": drift, "errors": errors, "edge": summary, "out_dir": out_dir}


class _given:
    """A caller's client as a context manager that leaves it open."""

    def __init__(self, client):
        self.client = client

    def __enter__(self):
        return self.client

    def __exit__(self, *exc):
        return False


def plot(r):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fmap, drift, law = r["map"], r["drift"], r["map"]["law"]
    beta = np.linspace(0.0, 2 * np.pi, 721)
    rule = point_rule(law, beta)
    deg = np.degrees  # the pictures in degrees, as every fefric picture
    fig, axes = plt.subplots(2, 2, figsize=(11, 9))
    ax = axes[0, 0]
    ax.plot(deg(beta), rule.t_n, "k-", label="rule $t_n$")
    ax.plot(deg(beta), rule.t_t, "k--", label="rule $t_t$")
    ax.plot(deg(fmap["beta"]), fmap["t_n"], "o", label="FE $t_n$")
    ax.plot(deg(fmap["beta"]), fmap["t_t"], "s", label="FE $t_t$")
    ax.set_xlabel("sliding direction β [°]")
    ax.set_ylabel("force / N")
    ax.set_title(
        f"(a) macroscopic ratios; max error {r['errors']['t_n']:.1e} ($t_n$), "
        f"{r['errors']['t_t']:.1e} ($t_t$)",
        fontsize=9,
    )
    ax.legend(fontsize=8)
    ax = axes[0, 1]
    ax.plot(deg(beta), deg(rule.delta), "k-", label="rule δ(β), eqn (29)")
    ax.plot(deg(fmap["beta"]), deg(fmap["delta"]), "o", label="FE, β prescribed")
    ax.plot(
        deg(np.mod(drift["beta_in_map_axes"], 2 * np.pi)),
        deg(drift["delta"]),
        "^",
        label="FE drift, α prescribed",
    )
    ax.set_xlabel("β [°]")
    ax.set_ylabel("δ = α − β [°]")
    ax.set_title(
        f"(b) force deviation and drift; max drift error {r['errors']['drift']:.1e} rad",
        fontsize=9,
    )
    ax.legend(fontsize=8)
    ax = axes[1, 0]
    t = law.traction(beta)
    ax.plot(t[:, 0], t[:, 1], "k-", label="limit curve T/N (rule)")
    ax.plot(fmap["force"][:, 0], fmap["force"][:, 1], "o", label="FE T/N")
    ax.set_aspect("equal")
    ax.set_xlabel("$T_x/N$")
    ax.set_ylabel("$T_y/N$")
    ax.set_title("(c) the force per unit N on the limit curve", fontsize=9)
    ax.legend(fontsize=8)
    ax = axes[1, 1]
    # β and β + 180° run in alike (the law is π-periodic): the half turn, at most 6
    half = np.flatnonzero(fmap["beta"] < np.pi - 1e-9)
    for k in half[:: max(1, len(half) // 6)]:
        distance, error = fmap["run_in_curves"][k]
        b = np.degrees(fmap["beta"][k])
        ax.semilogy(distance, np.abs(error) + 1e-16, label=f"β = {b:.0f}° (and {b + 180:.0f}°)")
    ax.axhline(RUN_IN_TOLERANCE, color="k", ls=":", label=f"run-in: {RUN_IN_TOLERANCE:g}")
    ax.legend(fontsize=8, ncol=2)
    e = r["edge"]
    ax.set_xlabel("slide distance")
    ax.set_ylabel("|FE $t_n$ − rule|")
    ax.set_title(
        f"(d) run-in {e['run_in']:.3f}; edge nodes carry {e['edge_force_share']:.0%} of N on "
        f"{e['edge_area_share']:.0%} of the area",
        fontsize=9,
    )
    fig.tight_layout()
    fig.savefig(r["out_dir"] / "friction_map.png", dpi=120)


if __name__ == "__main__":
    from _common import report, shown, size_from_argv

    results = main(size_from_argv("friction_map_3d"))
    err, e = results["errors"], results["edge"]
    print(f"{len(results['map']['beta'])} directions β, {len(results['drift']['theta'])} drifts")
    print(
        f"max |FE − rule|: t_n {err['t_n']:.2e}, t_t {err['t_t']:.2e}, δ {err['delta']:.2e} rad, "
        f"drift {err['drift']:.2e} rad"
    )
    print(
        f"edge effect: the centre of pressure is at least {e['pressure_centre_shift']:.3f} "
        "toward the leading edge; the edge nodes carry up to "
        f"{e['edge_force_share']:.1%} of the normal force "
        f"on {e['edge_area_share']:.1%} of the area (peak pressure "
        f"{e['peak_over_mean_pressure']:.2f}× the mean, {e['open_nodes']} nodes open); "
        "per node |t_n − rule| up to "
        f"{e['node_tn_error_edge']:.1e} at the edge, {e['node_tn_error_inside']:.1e} inside; "
        f"run-in to {RUN_IN_TOLERANCE:g}: a slide of {e['run_in']:.3f}"
    )
    plot(results)
    out = shown(results["out_dir"])
    report(
        [
            f"{out}/friction_map.png: (a) t_n, t_t against β, FE dots on the rule's curves; "
            "(b) δ = α − β, the driven map (dots) and the drift (triangles, α prescribed) on "
            "the rule; (c) the force per unit N on the limit curve; (d) the run-in",
            f"{out}/map_sweep/summary.csv and drift_sweep/summary.csv: one row per run "
            "(forces, ratios, Newton)",
            f"ParaView: {out}/map_sweep/v000/results.pvd, colour by contact_pressure: higher "
            "toward the leading edge (the friction moment), the same ratio T/p at every node",
        ]
    )
