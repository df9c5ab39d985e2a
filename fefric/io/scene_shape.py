"""The keys of a generated body in the ``[mesh]`` table (``shape = "sphere"``, ...).

Every length is checked against the others here (a height above the diameter, an edge
radius larger than the pin's, a size larger than the body), before Gmsh runs; the
body itself is :class:`fefric.fem.shapes.Shape`.
"""

from fefric.errors import InputError
from fefric.fem.shapes import SHAPES, Shape
from fefric.validate import MAGNITUDE, choice, number, scale

__all__ = ["SHAPE_KEYS", "shape_spec", "shape_to_dict"]

SHAPE_KEYS = (
    "shape",
    "radius",
    "height",
    "length",
    "edge_radius",
    "size",
    "size_far",
    "fine_radius",
    "grading",
)

#: Defaults in units of the radius (``grading`` is a slope): a size of R/20 within R/4 of
#: the first contact, growing by 0.15 per unit distance (the graded half disc of
#: ``meshes/make_meshes.py``) up to R/4.
_DEFAULTS = {"size": 0.05, "size_far": 0.25, "fine_radius": 0.25}
_DEFAULT_GRADING = 0.15


def _only(t, key, kind, allowed):
    if key in t and kind not in allowed:
        shapes = " or ".join(repr(a) for a in allowed)
        raise InputError(f"mesh.{key}", t[key], f"only with mesh.shape = {shapes}")


def _lengths(t, kind):
    """(radius, height, length, edge_radius), each checked against the others."""
    _only(t, "length", kind, ("cylinder",))
    _only(t, "edge_radius", kind, ("pin",))
    radius = scale(t.get("radius", 1.0), "mesh.radius")
    height = scale(t.get("height", radius), "mesh.height")
    if kind != "pin" and height >= 2.0 * radius:
        raise InputError(
            "mesh.height", t["height"], f"must be below the diameter 2 * radius = {2 * radius:g}"
        )
    length = scale(t["length"], "mesh.length") if "length" in t else None
    edge = 0.0
    if kind == "pin":
        edge = number(t.get("edge_radius", 0.2 * radius), "mesh.edge_radius", low=0.0)
        if edge >= min(radius, height):
            raise InputError(
                "mesh.edge_radius",
                edge,
                f"must be below the pin's radius and height (min {min(radius, height):g})",
            )
    return radius, height, length, edge


def _sizes(t, radius, smallest):
    """(size, size_far, fine_radius, grading)."""
    values = {}
    for key, default in _DEFAULTS.items():
        values[key] = scale(t.get(key, default * radius), f"mesh.{key}")
    size, far = values["size"], values["size_far"]
    for key, value in (("size", size), ("size_far", far)):
        if value > smallest:
            raise InputError(
                f"mesh.{key}", value, f"must be at most the body's smallest dimension, {smallest:g}"
            )
    if size > far:
        raise InputError("mesh.size", size, f"must be at most mesh.size_far = {far:g}")
    fine = number(values["fine_radius"], "mesh.fine_radius", low=size, high=MAGNITUDE)
    grading = number(t.get("grading", _DEFAULT_GRADING), "mesh.grading", 0.0, 1.0, True)
    return size, far, fine, grading


def shape_spec(t, element_of):
    """The :class:`Shape` of a ``[mesh]`` table with ``shape``; ``element_of(value, dim,
    what)`` checks the element name."""
    kind = choice(t["shape"], "mesh.shape", SHAPES)
    radius, height, length, edge = _lengths(t, kind)
    dim = 2 if kind == "cylinder" and length is None else 3
    element = element_of(t.get("element", "tri1" if dim == 2 else "tet1"), dim, kind)
    smallest = min(radius, height, length or radius)
    size, far, fine, grading = _sizes(t, radius, smallest)
    return Shape(kind, dim, element, radius, height, size, far, fine, grading, length, edge)


def shape_to_dict(shape):
    """The ``[mesh]`` table of a :class:`Shape`, every key filled in."""
    d = {"shape": shape.kind, "element": shape.element, "radius": shape.radius}
    d["height"] = shape.height
    if shape.length is not None:
        d["length"] = shape.length
    if shape.kind == "pin":
        d["edge_radius"] = shape.edge_radius
    d.update(size=shape.size, size_far=shape.size_far, fine_radius=shape.fine_radius)
    d["grading"] = shape.grading
    return d
