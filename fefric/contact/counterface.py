"""The counterface's wear depth: a field on the rigid plane in plane coordinates.

The counterface's share γ⁻ of eqn (33) removes material from the plane where the block
slides over it (a wear track under a moving block, or under a fixed block on a moving
plane). The depth lives on a sparse square grid of spacing ``spacing`` in the plane's
own coordinates (moving with the plane): a node's worn volume is deposited on the grid
points around it with bilinear weights (volume is conserved exactly), and the depth at
a point is the bilinear interpolation of the grid. Pure functions of arrays: the grid
is a pair (keys (m, k) int, depth (m,)).
"""

import numpy as np

__all__ = ["empty_grid", "deposit", "sample", "combine", "gap_offset"]


def empty_grid(k):
    """A grid without wear, for k = 1 (2D) or 2 (3D) plane coordinates."""
    return np.zeros((0, k), dtype=np.int64), np.zeros(0)


def _corners(positions, spacing):
    """Grid corners (n, 2^k, k) around each position and their bilinear weights."""
    x = np.asarray(positions, dtype=float) / spacing
    base = np.floor(x).astype(np.int64)
    frac = x - base
    k = x.shape[1]
    offsets = np.array(np.meshgrid(*([[0, 1]] * k), indexing="ij")).reshape(k, -1).T
    corners = base[:, None, :] + offsets[None, :, :]
    weights = np.prod(np.where(offsets[None] == 1, frac[:, None, :], 1.0 - frac[:, None, :]), -1)
    return corners, weights


def deposit(grid, positions, volumes, spacing):
    """The grid with ``volumes`` (n,) added at ``positions`` (n, k) as depth."""
    keys, depth = grid
    corners, weights = _corners(positions, spacing)
    k = corners.shape[-1]
    new_keys = corners.reshape(-1, k)
    new_depth = (weights * np.asarray(volumes, dtype=float)[:, None]).ravel() / spacing**k
    all_keys = np.concatenate([keys, new_keys])
    all_depth = np.concatenate([depth, new_depth])
    unique, inverse = np.unique(all_keys, axis=0, return_inverse=True)
    summed = np.zeros(len(unique))
    np.add.at(summed, inverse.ravel(), all_depth)
    return unique, summed


def sample(grid, positions, spacing):
    """Depth of the grid at ``positions`` (n, k), bilinear; zero off the grid."""
    keys, depth = grid
    positions = np.asarray(positions, dtype=float)
    if len(keys) == 0:
        return np.zeros(len(positions))
    corners, weights = _corners(positions, spacing)
    k = corners.shape[-1]
    lookup = {tuple(key): d for key, d in zip(keys.tolist(), depth.tolist(), strict=True)}
    values = np.array([lookup.get(tuple(c), 0.0) for c in corners.reshape(-1, k).tolist()])
    return np.sum(weights * values.reshape(weights.shape), axis=1)


def combine(grids, weights):
    """The grid Σ weights[i] · grids[i] on the union of their grid points (the counterface's
    wear at a cycle jump: increments of different tracks added and scaled)."""
    k = grids[0][0].shape[1]
    keys = np.concatenate([g[0] for g in grids]).reshape(-1, k)
    if len(keys) == 0:
        return empty_grid(k)
    values = np.concatenate(
        [w * np.asarray(g[1], float) for g, w in zip(grids, weights, strict=True)]
    )
    unique, inverse = np.unique(keys, axis=0, return_inverse=True)
    summed = np.zeros(len(unique))
    np.add.at(summed, inverse.ravel(), values)
    return unique, summed


def gap_offset(wear, grid, positions, spacing):
    """The contact nodes' gap offset: the block's wear depth ``wear`` (n,) plus the
    counterface's depth of ``grid`` under them at ``positions`` (n, k); ``grid`` None
    without counterface wear. Both bodies' wear opens the gap (eqn 33)."""
    return wear if grid is None else wear + sample(grid, positions, spacing)
