"""The matplotlib curves of ``fefric plot`` in 2D: the contact pressure p, the tangential
traction q (the t1 component of the plane's traction on the block) and, with wear, the
wear depth along the contact face, against the reference coordinate along t1.
"""

import numpy as np

__all__ = ["contact_curves", "curves_figure"]

#: what marks a node of the contact face in a written step
_CONTACT_FIELDS = ("contact_pressure", "contact_traction", "slip", "wear_depth")


def contact_curves(mesh, t1):
    """The contact fields along the contact face of a written step, sorted along t1.

    The nodes of the face are those that carry a contact field (pressure, traction,
    slip or wear ≠ 0). Returns a dict of arrays: ``s`` (reference coordinate along t1),
    ``p`` (contact_pressure), ``q`` (contact_traction · t1) and, where written,
    ``wear`` (wear_depth); empty if no node carries a contact field.
    """
    data = mesh.point_data
    on = np.zeros(mesh.n_points, dtype=bool)
    for name in _CONTACT_FIELDS:
        if name in data:
            values = np.asarray(data[name]).reshape(mesh.n_points, -1)
            on |= np.any(values != 0.0, axis=1)
    if not on.any():
        return {}
    s = np.asarray(mesh.points)[on] @ t1
    order = np.argsort(s, kind="stable")
    curves = {"s": s[order]}
    if "contact_pressure" in data:
        curves["p"] = np.asarray(data["contact_pressure"])[on][order]
    if "contact_traction" in data:
        traction = np.asarray(data["contact_traction"]).reshape(mesh.n_points, -1)[on][order]
        curves["q"] = traction[:, :3] @ t1[: traction.shape[1]]
    if "wear_depth" in data:
        curves["wear"] = np.asarray(data["wear_depth"])[on][order]
    return curves


def curves_figure(curves, title=""):
    """The matplotlib figure of p(s), q(s) and wear(s), one panel each, s shared."""
    from matplotlib.figure import Figure

    panels = [
        ("p", "contact pressure p [units of E]"),
        ("q", "tangential traction q = t·t1 [units of E]"),
        ("wear", "wear depth [length]"),
    ]
    panels = [(key, label) for key, label in panels if key in curves]
    fig = Figure(figsize=(7, 2.0 + 1.6 * len(panels)), layout="constrained")
    axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (key, label) in zip(axes, panels, strict=True):
        ax.plot(curves["s"], curves[key], "o-", ms=3, lw=1)
        ax.set_ylabel(label, fontsize=8)
        ax.axhline(0.0, color="0.6", lw=0.5)
        ax.grid(True, lw=0.3)
    axes[-1].set_xlabel("position along t1 on the contact face [length]")
    if title:
        fig.suptitle(title, fontsize=10)
    return fig
