"""Load vectors of the DOF blocks (forces and moments per plate point, conjugate to the DOFs).

Sign conventions (documented in the README):

* ``pressure`` p: force ``p dx^2`` in +z on every plate point.
* ``edge_moment`` M on an edge (moment per unit length): moment ``M dx`` on each point of the edge
  row, oriented so that a positive M bends the plate the way a positive pressure does
  (top: ``-M dx`` on theta_x, bottom: ``+M dx`` on theta_x, right: ``+M dx`` on theta_y,
  left: ``-M dx`` on theta_y).
* ``edge_traction`` s on an edge (normal stress): force ``s h dx`` on each point of the edge row
  along the outward normal.
"""
from __future__ import annotations

import numpy as np

from ..scene import Scene
from .grid import Grid, block_size


def edge_points(grid: Grid, edge: str) -> np.ndarray:
    ij = grid.ij[: grid.n_real]
    if edge == "left":
        return np.flatnonzero(ij[:, 0] == 0)
    if edge == "right":
        return np.flatnonzero(ij[:, 0] == grid.nx - 1)
    if edge == "bottom":
        return np.flatnonzero(ij[:, 1] == 0)
    if edge == "top":
        return np.flatnonzero(ij[:, 1] == grid.ny - 1)
    raise KeyError(edge)


_MOMENT = {"top": (1, -1.0), "bottom": (1, +1.0), "right": (2, +1.0), "left": (2, -1.0)}
_TRACTION = {"top": (1, +1.0), "bottom": (1, -1.0), "right": (0, +1.0), "left": (0, -1.0)}


def load_vector(scene: Scene, grid: Grid, block: str) -> np.ndarray:
    """Right-hand side of one block, point-major (``point * nc + component``)."""
    nc = block_size(block)
    f = np.zeros((grid.n_real, nc))
    dx, h = grid.dx, grid.h
    kinds = grid.edge_kinds or {}
    for ld in scene.loads:
        if ld.edge is not None and kinds.get(ld.edge) == "symmetry":
            continue  # a reduced grid: this edge is a mirror plane, its load acts on the mirrored edge
        if block == "out_of_plane" and ld.kind == "pressure":
            f[:, 0] += ld.value * dx * dx
        elif block == "out_of_plane" and ld.kind == "edge_moment":
            comp, sgn = _MOMENT[ld.edge]
            f[edge_points(grid, ld.edge), comp] += sgn * ld.value * dx
        elif block == "in_plane" and ld.kind == "edge_traction":
            comp, sgn = _TRACTION[ld.edge]
            f[edge_points(grid, ld.edge), comp] += sgn * ld.value * h * dx
    return f.ravel()
