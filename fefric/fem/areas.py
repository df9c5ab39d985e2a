r"""Lumped nodal areas of a boundary: :math:`A_i = \int_\Gamma N_i\,dA`.

They turn nodal contact forces into pressures and tractions (node-to-surface contact).
For linear facets every vertex gets the facet measure divided by the number of
vertices; the areas sum to the measure of the boundary (its length in 2D).
"""

import numpy as np
import skfem as fem

from fefric.fem.mesh import ELEMENTS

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
        nodes = np.unique(mesh.facets[:, facets])
    if len(facets) == 0:
        return np.zeros(len(nodes))
    basis = fem.FacetBasis(mesh, ELEMENTS[block_mesh.element].scalar(), facets=facets, intorder=2)
    return _one.assemble(basis)[np.asarray(nodes, dtype=np.int64)]
