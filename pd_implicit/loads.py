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

from .discretization import Grid
from .scene import Scene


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
    nc = 3 if block == "out_of_plane" else 2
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
