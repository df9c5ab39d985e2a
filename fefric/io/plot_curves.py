"""The matplotlib curves of ``fefric plot`` in 2D: the contact pressure p, the tangential
traction q (the t1 component of the plane's traction on the block), with friction the
contact status (open, stick, slip) and with wear the wear depth along the contact face,
against the reference coordinate along t1.
"""

import numpy as np

__all__ = ["contact_curves", "curves_figure", "loaded_extent"]

#: the fields that mark where the face carries or has carried load
_LOAD_FIELDS = ("contact_pressure", "contact_traction", "slip", "wear_depth")


def contact_curves(face, t1):
    """The contact fields of a written step's contact face (``contact_face/``), sorted
    along t1.

    Returns a dict of arrays: ``s`` (reference coordinate along t1), ``p``
    (contact_pressure), ``q`` (contact_traction · t1) and, where written, ``status``
    (contact_status) and ``wear`` (wear_depth); ``loaded`` marks the points where a
    contact field is not zero.
    """
    data = face.point_data
    s = np.asarray(face.points) @ t1
    order = np.argsort(s, kind="stable")
    n = face.n_points
    loaded = np.zeros(n, dtype=bool)
    for name in _LOAD_FIELDS:
        if name in data:
            loaded |= np.any(np.asarray(data[name]).reshape(n, -1) != 0.0, axis=1)
    curves = {"s": s[order], "loaded": loaded[order]}
    curves["p"] = np.asarray(data["contact_pressure"])[order]
    traction = np.asarray(data["contact_traction"]).reshape(n, -1)[order]
    curves["q"] = traction[:, :3] @ t1[: traction.shape[1]]
    if "slip" in data:  # with friction: open, stick, slip (without: open or closed only)
        curves["status"] = np.asarray(data["contact_status"])[order]
    if "wear_depth" in data:
        curves["wear"] = np.asarray(data["wear_depth"])[order]
    return curves


def loaded_extent(curves, margin_nodes=2):
    """The range of s shown: where the face carries (or carried) load, widened by
    ``margin_nodes`` node spacings on each side; all of s if nothing is loaded.

    >>> s = np.arange(-5, 6) * 0.25
    >>> loaded_extent({"s": s, "loaded": np.abs(s) < 0.3})
    (-0.75, 0.75)
    """
    s, loaded = curves["s"], curves["loaded"]
    if not loaded.any():
        return float(s[0]), float(s[-1])
    first, last = np.flatnonzero(loaded)[[0, -1]]
    low, high = max(first - margin_nodes, 0), min(last + margin_nodes, len(s) - 1)
    return float(s[low]), float(s[high])


_PANELS = (
    ("p", "contact pressure p\n[units of E]"),
    ("q", "tangential traction\nq = t·t1 [units of E]"),
    ("status", "contact status"),
    ("wear", "wear depth\n[length]"),
)


def curves_figure(curves, title=""):
    """The matplotlib figure of p(s), q(s), the status and wear(s), one panel each, s
    shared and limited to :func:`loaded_extent`."""
    from matplotlib.figure import Figure

    panels = [(key, label) for key, label in _PANELS if key in curves]
    fig = Figure(figsize=(7, 1.2 + 1.7 * len(panels)), layout="constrained")
    axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (key, label) in zip(axes, panels, strict=True):
        if key == "status":
            ax.step(curves["s"], curves[key], where="mid", color="k", lw=1)
            ax.scatter(curves["s"], curves[key], c=curves[key], s=12, vmin=0, vmax=2)
            ax.set_yticks([0, 1, 2], ["open", "stick", "slip"])
            ax.set_ylim(-0.4, 2.4)
        else:
            ax.plot(curves["s"], curves[key], "o-", ms=3, lw=1)
            ax.axhline(0.0, color="0.6", lw=0.5)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(True, lw=0.3)
    axes[-1].set_xlim(*loaded_extent(curves))
    axes[-1].set_xlabel("position along t1 on the contact face [length]")
    if title:
        fig.suptitle(title, fontsize=10)
    return fig
