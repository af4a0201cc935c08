"""ParaView export through meshio: points with vertex cells, one point-data array per field."""
from __future__ import annotations

import numpy as np

from .discretization import COMPONENTS


def point_fields(result) -> dict:
    fields = {name: np.ascontiguousarray(result.u[:, i]) for i, name in enumerate(COMPONENTS)}
    g = result.grid
    fam = np.diff(g.fam_ptr)[: g.n_real].astype(float)
    brk = g.n_broken[: g.n_real].astype(float)
    fields["broken_bond_fraction"] = np.divide(brk, fam + brk, out=np.zeros_like(brk), where=(fam + brk) > 0)
    return fields


def write_mesh(result, path) -> None:
    import meshio

    pts = result.grid.points
    points = np.column_stack([pts, np.zeros(len(pts))])
    cells = [("vertex", np.arange(len(pts)).reshape(-1, 1))]
    meshio.write(str(path), meshio.Mesh(points, cells, point_data=point_fields(result)))
