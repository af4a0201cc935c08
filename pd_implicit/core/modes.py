"""Rigid motion: the zero-energy modes of a block, the near-nullspace the multigrid is given, the DOFs whose
pinning removes the rigid modes of an unsupported plate, and the check that every piece the cracks leave is
held against them (:func:`check_held`, using the scene's rule :func:`pd_implicit.scene.holds`)."""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from ..scene import EDGES, Scene, SceneError, holds
from .grid import Grid, block_size


def rigid_modes(grid: Grid, block: str) -> np.ndarray:
    """Zero-energy modes of an unsupported block, as columns (n_dofs, 3).

    In plane: two translations and the rotation.  Out of plane: ``w = 1``;
    ``w = y, theta_x = 1``; ``w = x, theta_y = -1`` (model-notes section 6).
    """
    x, y = grid.points[:, 0], grid.points[:, 1]
    one, zero = np.ones_like(x), np.zeros_like(x)
    if block == "in_plane":
        modes = [np.column_stack([one, zero]), np.column_stack([zero, one]), np.column_stack([-y, x])]
    else:
        modes = [np.column_stack([one, zero, zero]), np.column_stack([y, one, zero]),
                 np.column_stack([x, zero, -one])]
    return np.column_stack([m.ravel() for m in modes])


def near_nullspace(grid: Grid, block: str) -> np.ndarray:
    """Near-nullspace candidates for smoothed aggregation (columns).

    In plane: the rigid modes.  Out of plane: the rigid modes plus the three quadratic Kirchhoff
    modes (shear-free fields ``theta = (w_,y, -w_,x)`` with w = x^2/2, xy, y^2/2), which are the
    low-energy modes of thin plates (measured: 12 instead of 21 CG iterations at h/dx = 2, 27-40
    instead of 70-92 at h/dx = 0.4).
    """
    R = rigid_modes(grid, block)
    if block != "out_of_plane":
        return R
    x, y = grid.points[:, 0], grid.points[:, 1]
    z = np.zeros_like(x)
    q = [np.column_stack([x * x / 2, z, -x]), np.column_stack([x * y, x, -y]), np.column_stack([y * y / 2, y, z])]
    return np.column_stack([R] + [m.ravel() for m in q])


def pin_dofs(grid: Grid, block: str) -> np.ndarray:
    """DOFs whose pinning removes the rigid modes of an unsupported block (then projected out): in plane
    u, v at the lower-left corner and v at the lower-right one; out of plane w at three corners."""
    nc = block_size(block)
    pts = grid.points
    a = int(np.argmin(pts[:, 0] + pts[:, 1]))          # lower-left corner
    b = int(np.argmax(pts[:, 0] - pts[:, 1]))          # lower-right corner
    c = int(np.argmax(-pts[:, 0] + pts[:, 1]))         # upper-left corner
    if block == "in_plane":
        return np.array([a * nc + 0, a * nc + 1, b * nc + 1])
    return np.array([a * nc, b * nc, c * nc])


#: bit of each edge in :func:`_ghost_edges`
_EDGE_BIT = {"left": 1, "right": 2, "bottom": 4, "top": 8}


def _ghost_edges(grid: Grid) -> np.ndarray:
    """Bitmask of the edges (left 1, right 2, bottom 4, top 8) each point lies beyond."""
    i, j = grid.ij[:, 0], grid.ij[:, 1]
    return ((i < 0) * 1 + (i >= grid.nx) * 2 + (j < 0) * 4 + (j >= grid.ny) * 8).astype(np.int64)


def pieces(grid: Grid) -> tuple[int, np.ndarray]:
    """Connected pieces of the plate through its intact bonds: ``(count, label per plate point)``."""
    n = grid.n_real
    p = np.repeat(np.arange(grid.n_all), np.diff(grid.fam_ptr))
    q = grid.fam_j.astype(np.int64)
    real = (p < n) & (q < n)
    A = sp.csr_matrix((np.ones(real.sum()), (p[real], q[real])), shape=(n, n))
    return connected_components(A, directed=False)


def check_held(scene: Scene, grid: Grid, blocks) -> None:
    """Every piece the cracks leave must be held against the rigid modes of each loaded block (an
    unsupported plate in one piece is allowed: its self-equilibrated load was checked by the scene, and
    its rigid modes are removed after the solve).  Raises :class:`SceneError` naming ``crack`` (a piece cut
    loose) or ``support``."""
    ncomp, label = pieces(grid)
    if scene.unsupported:
        if ncomp == 1:
            return
        sizes = np.bincount(label)
        small = int(np.argmin(sizes))
        c = grid.points[label == small].mean(axis=0)
        raise SceneError("crack", f"the cracks cut the unsupported plate into {ncomp} pieces "
                                  f"(one of {sizes[small]} points around ({c[0]:.4g}, {c[1]:.4g}))")
    # supports each piece touches, through bonds from its points into the fictitious layers
    n = grid.n_real
    p = np.repeat(np.arange(grid.n_all), np.diff(grid.fam_ptr))
    q = grid.fam_j.astype(np.int64)
    ghost = (p < n) & (q >= n)
    touch = np.zeros(ncomp, dtype=np.int64)
    np.bitwise_or.at(touch, label[p[ghost]], _ghost_edges(grid)[q[ghost]])
    for c in range(ncomp):
        kinds = {e: scene.support_kind(e) for e in EDGES
                 if int(touch[c]) & _EDGE_BIT[e] and scene.support_kind(e) != "free"}
        if all(holds(block, kinds) for block in blocks):
            continue
        pts = grid.points[label == c]
        cx, cy = pts.mean(axis=0)
        what = "the plate" if ncomp == 1 else f"a piece of {len(pts)} points around ({cx:.4g}, {cy:.4g})"
        ss = [e for e, k in kinds.items() if k == "simply_supported"]
        raise SceneError("crack" if ncomp > 1 else "support",
                         f"{what} is not held by any support against rigid motion "
                         f"(touches: {', '.join(ss) or 'no supported edge'})")
