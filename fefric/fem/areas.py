r"""Lumped nodal areas of a boundary: :math:`A_i = \int_\Gamma N_i\,dA`.

They turn nodal contact forces into pressures and tractions (node-to-surface contact).
For linear facets every vertex gets the facet measure divided by the number of
vertices; the areas sum to the measure of the boundary (its length in 2D). A three-node
edge of a quadratic element gives 1/6, 2/3, 1/6 of its length, a nine-node face the
products of those (1/36, 1/9, 4/9): positive, so every contact node carries force
(the ten-node tetrahedron's corners would get zero, :data:`fefric.fem.mesh.ELEMENTS`).
"""

import numpy as np
import skfem as fem

from fefric.fem.mesh import ELEMENTS, facet_nodes

__all__ = ["lumped_nodal_areas"]


@fem.LinearForm
def _one(v, w):
    return v


def lumped_nodal_areas(block_mesh, facets, nodes=None):
    r"""Lumped areas of ``nodes`` on the boundary made of ``facets``.

    Parameters
    ----------
    block_mesh : BlockMesh
    facets : array of int
        Facet indices (e.g. ``block_mesh.contact_facets``).
    nodes : array of int, optional
        Nodes to report (default: the sorted unique nodes of ``facets``).

    Returns
    -------
    ndarray
        :math:`\int N_i\,dA` over the facets, aligned with ``nodes``.

    Examples
    --------
    >>> from fefric.fem.mesh import box_mesh
    >>> bm = box_mesh([2.0, 1.0], [4, 1], "quad1")
    >>> lumped_nodal_areas(bm, bm.contact_facets, bm.contact_nodes).round(12).tolist()
    [0.25, 0.5, 0.5, 0.5, 0.25]
    """
    mesh = block_mesh.mesh
    facets = np.asarray(facets, dtype=np.int64)
    if nodes is None:
        nodes = facet_nodes(mesh, facets)
    if len(facets) == 0:
        return np.zeros(len(nodes))
    kind = ELEMENTS[block_mesh.element]
    # exact for N_i on straight facets (and close on curved quadratic ones)
    order = 2 if kind.degree == 1 else 5
    basis = fem.FacetBasis(mesh, kind.scalar(), facets=facets, intorder=order)
    return _one.assemble(basis)[np.asarray(nodes, dtype=np.int64)]
