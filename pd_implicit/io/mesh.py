"""ParaView export through meshio (``--vtu PATH``, ``.vtu`` or ``.xdmf``); see docs/paraview.md.

What is written
    ``PATH`` -- the plate.  Its vertices are the plate's own PD points, in the order of
    ``RESULT.npz["points"]`` (``z = 0``), so every point-data value is the value *at that PD point*
    (nothing is interpolated).  Cells: a point-centred quad grid connecting neighbouring points
    ``(i, j), (i+1, j), (i+1, j+1), (i, j+1)``; quads with an edge or a diagonal that a crack cuts
    (:func:`pd_implicit.core.grid.bond_cut`, the test that masks the PD bonds) are left out, so a
    crack opens as a gap one spacing wide.  A point left in no quad (cut off on every side) gets a
    ``vertex`` cell so it stays visible: then the file holds mixed cells (``quad`` + ``vertex``).
    The surface spans the point centres, i.e. the plate minus half a spacing at each edge.

    ``<stem>_cracks<ext>`` (only when the scene has cracks) -- the crack segments as ``line`` cells,
    clipped to the plate, with cell data ``crack_id`` (index of the ``[[crack]]`` table) and no point
    data.  The cracks are a separate file, not extra vertices of the plate, so that no vertex of the
    plate file carries made-up values and ParaView's data ranges are the PD data's own.

    ``<stem>_holes<ext>`` (only when the scene has holes) -- the holes' rims inside the plate as ``line``
    cells (an ellipse as a 96-sided polygon), cell data ``hole_id``; the plate file leaves the holes out
    (no quad with a corner in a hole).  Point data: the hoop resultants on the rim itself, ``N_tt`` (in-plane
    block) and ``M_tt`` (out-of-plane block), as in SUMMARY.json's ``holes`` (:mod:`pd_implicit.post.rim`), and
    ``rim_valid`` (0 where no rim sample lies within two spacings: next to a crack, value 0 there).

    ``<stem>_history.xdmf`` (only when an ADR solve kept snapshots, ``adr_info["snapshots"]``) -- a
    time series of ``u, v, w, theta_x, theta_y`` on the plate mesh; time ``t = -log10(relative
    residual threshold)`` (t = 2 is the state when the residual first fell below 1e-2).  Its data
    are inline XML (no side file, no h5py).

    ``.xdmf`` files come with an HDF5 side file of the same stem (``<stem>.h5``): meshio needs h5py.
    meshio's own XDMF *reader* (5.3) cannot read a Mixed topology holding ``vertex`` cells (it skips
    the node count that the XDMF format, and meshio's writer, put after a Polyvertex); ParaView can.

Point data of the plate (:data:`FIELDS`, plain names)
    ``u, v, w, theta_x, theta_y`` (the solution), ``displacement`` = (u, v, w) for Warp By Vector,
    ``M_xx, M_yy, M_xy, Q_x, Q_y, N_xx, N_yy, N_xy`` and ``strain_energy_density`` (= W_plate +
    W_membrane), ``strain_energy_density_plate``, ``strain_energy_density_membrane`` from
    :func:`pd_implicit.post.resultants.resultant_fields` (NaN at a point whose shape tensor is singular),
    and ``broken_bond_fraction`` = broken / (intact + broken) bonds of the point's family (the family
    includes fictitious-layer neighbours; a family truncated by a free edge counts only what exists).
"""
from __future__ import annotations

import math
import os

import numpy as np

from ..core.grid import BLOCK_COMPONENTS, COMPONENTS, bond_cut, crack_tolerance
from ..core.symmetry import expand
from ..errors import InputError
from ..geometry import clip_params
from ..post.resultants import resultant_fields
from ..post.rim import rim_recovered_fields

#: file suffix -> meshio format name
MESH_FORMATS = {".vtu": "vtu", ".xdmf": "xdmf", ".xmf": "xdmf"}

#: resultants.resultant_fields name -> exported name (``W`` would sit next to ``w`` in ParaView's list)
RESULTANT_NAMES = {"M_xx": "M_xx", "M_yy": "M_yy", "M_xy": "M_xy", "Q_x": "Q_x", "Q_y": "Q_y",
                   "N_xx": "N_xx", "N_yy": "N_yy", "N_xy": "N_xy", "W": "strain_energy_density",
                   "W_plate": "strain_energy_density_plate", "W_membrane": "strain_energy_density_membrane"}

#: scalar point-data arrays of the plate file, in order (``displacement`` is the extra 3-vector)
FIELDS = COMPONENTS + tuple(RESULTANT_NAMES.values()) + ("broken_bond_fraction",)


# ------------------------------------------------------------------ geometry helpers


def cut_mask(p: np.ndarray, q: np.ndarray, cracks: np.ndarray, tol: float) -> np.ndarray:
    """``cut[k]`` = the segment ``p[k]-q[k]`` is cut by a crack, by the same test as the PD bonds.

    A bounding-box filter keeps the (compiled, scalar) :func:`bond_cut` calls to the few segments near
    a crack.
    """
    p = np.asarray(p, dtype=float).reshape(-1, 2)
    q = np.asarray(q, dtype=float).reshape(-1, 2)
    cracks = np.ascontiguousarray(cracks, dtype=float).reshape(-1, 4)
    cut = np.zeros(len(p), dtype=bool)
    if len(cracks) == 0 or len(p) == 0:
        return cut
    lo = np.minimum(p, q)
    hi = np.maximum(p, q)
    near = np.zeros(len(p), dtype=bool)
    for ax, ay, bx, by in cracks:
        near |= ((hi[:, 0] >= min(ax, bx)) & (lo[:, 0] <= max(ax, bx))
                 & (hi[:, 1] >= min(ay, by)) & (lo[:, 1] <= max(ay, by)))
    for k in np.flatnonzero(near):
        cut[k] = bond_cut(p[k, 0], p[k, 1], q[k, 0], q[k, 1], cracks, tol)
    return cut


def clip_segments(cracks: np.ndarray, xmin: float, xmax: float, ymin: float, ymax: float):
    """Clip segments (n, 4) to a rectangle (Liang-Barsky), dropping those that only touch it.
    Returns (segments (m, 4), index (m,))."""
    out, idx = [], []
    for k, (x0, y0, x1, y1) in enumerate(np.asarray(cracks, dtype=float).reshape(-1, 4)):
        t = clip_params(x0, y0, x1, y1, xmin, xmax, ymin, ymax)
        if t is not None and t[0] < t[1]:
            dx, dy = x1 - x0, y1 - y0
            out.append([x0 + t[0] * dx, y0 + t[0] * dy, x0 + t[1] * dx, y0 + t[1] * dy])
            idx.append(k)
    return np.array(out, dtype=float).reshape(-1, 4), np.array(idx, dtype=np.int64)


def plate_cells(grid, tol: float):
    """Cells of the plate surface: (quads (m, 4) int64, lonely points (k,) int64) -- module docstring."""
    nx, ny = grid.nx, grid.ny
    n = grid.n_real
    if nx < 2 or ny < 2:
        quads = np.zeros((0, 4), dtype=np.int64)
    else:
        i, j = np.meshgrid(np.arange(nx - 1), np.arange(ny - 1), indexing="xy")
        i, j = i.ravel(), j.ravel()
        quads = np.column_stack([grid.point_of_cell(i, j), grid.point_of_cell(i + 1, j),
                                 grid.point_of_cell(i + 1, j + 1), grid.point_of_cell(i, j + 1)]).astype(np.int64)
        quads = quads[(quads >= 0).all(axis=1)]           # a corner in a hole: the cell is left out
        x = grid.points
        if len(quads) and grid.holes:                     # a hole smaller than a cell, between four points
            mid = x[quads].mean(axis=1)
            inside = np.zeros(len(quads), dtype=bool)
            for reg in grid.holes:
                inside |= reg.contains(mid[:, 0], mid[:, 1])
            quads = quads[~inside]
        if len(grid.cracks) and len(quads):
            drop = np.zeros(len(quads), dtype=bool)
            for s, t in ((0, 1), (1, 2), (2, 3), (3, 0), (0, 2), (1, 3)):
                drop |= cut_mask(x[quads[:, s]], x[quads[:, t]], grid.cracks, tol)
            quads = quads[~drop]
    used = np.zeros(n, dtype=bool)
    used[quads.ravel()] = True
    return quads, np.flatnonzero(~used).astype(np.int64)


# ------------------------------------------------------------------ fields
def broken_bond_fraction(grid) -> np.ndarray:
    n = grid.n_real
    fam = np.diff(grid.fam_ptr)[:n].astype(float)
    brk = grid.n_broken[:n].astype(float)
    tot = fam + brk
    return np.divide(brk, tot, out=np.zeros_like(brk), where=tot > 0)


def point_fields(result) -> dict:
    """All point-data arrays of the plate file, (n_real,) each (``displacement`` (n_real, 3))."""
    u = np.asarray(result.u, dtype=float)
    fields = {name: np.ascontiguousarray(u[:, i]) for i, name in enumerate(COMPONENTS)}
    fields["displacement"] = np.ascontiguousarray(u[:, :3])
    res = resultant_fields(result)
    rim_recovered_fields(result, res)      # next to a circular hole with room: the traction-free series' N
    for src, dst in RESULTANT_NAMES.items():
        fields[dst] = np.ascontiguousarray(res[src], dtype=float)
    fields["broken_bond_fraction"] = broken_bond_fraction(result.grid)
    return fields


# ------------------------------------------------------------------ paths
def mesh_format(path) -> str:
    """meshio format of ``path`` from its suffix; InputError (``--vtu``) when unsupported."""
    ext = os.path.splitext(str(path))[1].lower()
    if ext not in MESH_FORMATS:
        raise InputError("--vtu", f"unsupported file type {ext or '(none)'!r} in {path}: use .vtu or .xdmf")
    return MESH_FORMATS[ext]


def check_mesh_path(path) -> str:
    """Validate ``path`` before a solve (suffix; h5py for .xdmf).  Returns the meshio format."""
    fmt = mesh_format(path)
    if fmt == "xdmf":
        try:
            import h5py  # noqa: F401
        except ImportError:
            raise InputError("--vtu", "writing .xdmf needs h5py (pip install h5py); or write .vtu") from None
    return fmt


def sibling(path, tag: str, ext: str | None = None) -> str:
    stem, e = os.path.splitext(str(path))
    return f"{stem}_{tag}{ext or e}"


# ------------------------------------------------------------------ writers
def _points3(xy: np.ndarray) -> np.ndarray:
    return np.column_stack([xy, np.zeros(len(xy))]).astype(float)


def plate_mesh(result):
    import meshio

    g = result.grid
    plate = result.scene.plate
    quads, lonely = plate_cells(g, crack_tolerance(plate.width, plate.length))
    cells = []
    if len(quads):
        cells.append(meshio.CellBlock("quad", quads))
    if len(lonely):
        cells.append(meshio.CellBlock("vertex", lonely.reshape(-1, 1)))
    return meshio.Mesh(_points3(g.points), cells, point_data=point_fields(result))


def crack_mesh(result):
    """Line cells of the crack segments clipped to the plate, or None without cracks."""
    import meshio

    p = result.scene.plate
    seg, idx = clip_segments(result.grid.cracks, -p.width / 2, p.width / 2, -p.length / 2, p.length / 2)
    if len(seg) == 0:
        return None
    pts = _points3(seg.reshape(-1, 2))
    lines = np.arange(len(pts), dtype=np.int64).reshape(-1, 2)
    return meshio.Mesh(pts, [meshio.CellBlock("line", lines)], cell_data={"crack_id": [idx]})


def hole_mesh(result):
    """Line cells of the holes' rims inside the plate (ellipses as 96-sided polygons), or None without holes."""
    import meshio

    from ..geometry import rim_segments

    p = result.scene.plate
    seg, idx = rim_segments([h.region for h in result.scene.holes], (-p.width / 2, p.width / 2, -p.length / 2, p.length / 2))
    if len(seg) == 0:
        return None
    pts = _points3(seg.reshape(-1, 2))
    lines = np.arange(len(pts), dtype=np.int64).reshape(-1, 2)
    return meshio.Mesh(pts, [meshio.CellBlock("line", lines)], cell_data={"hole_id": [idx]},
                       point_data=_rim_point_data(result, pts[:, :2], np.repeat(idx, 2)))


def _rim_point_data(result, xy, hole_of) -> dict:
    """``N_tt`` / ``M_tt`` (the hoop resultants on the rim, :mod:`pd_implicit.post.rim`) at the rim file's
    vertices, each the value of the nearest rim sample of its hole within two spacings, and ``rim_valid``
    (1 where such a sample exists; 0 with the value 0 where none does: next to a crack, or where no plate
    point lies next to the rim)."""
    from ..post.rim import rim_samples

    out = {}
    valid = np.zeros(len(xy))
    for block, key in (("in_plane", "N_tt"), ("out_of_plane", "M_tt")):
        if block not in result.blocks:
            continue
        vals = np.zeros(len(xy))
        for i in range(len(result.scene.holes)):
            sel = np.flatnonzero(hole_of == i)
            xb, yb, v, _ = rim_samples(result, i, block)
            ok = np.isfinite(v)
            if not sel.size or not ok.any():
                continue
            xb, yb, v = xb[ok], yb[ok], v[ok]
            d = np.hypot(xy[sel, 0, None] - xb[None, :], xy[sel, 1, None] - yb[None, :])
            near = d.argmin(axis=1)
            hit = d[np.arange(sel.size), near] <= 2.0 * result.grid.dx
            vals[sel[hit]] = v[near[hit]]
            valid[sel[hit]] = 1.0
        out[key] = vals
    if out:
        out["rim_valid"] = valid
    return out


def adr_frames(result) -> list:
    """[(t, u (n_real, 5))] from ADR snapshots kept in every solved block, t = -log10(threshold)."""
    per_block = {}
    for name, b in result.blocks.items():
        snaps = (getattr(b.result, "adr_info", None) or {}).get("snapshots") or []
        if not snaps:
            return []
        per_block[name] = {float(s[0]): s[3] for s in snaps}
    if not per_block:
        return []
    common = sorted(set.intersection(*(set(d) for d in per_block.values())), reverse=True)
    frames = []
    solved = getattr(result, "solve_grid", None) or result.grid
    n = solved.n_real
    for thr in common:
        u = np.zeros((n, 5))
        for name, d in per_block.items():
            comps = list(BLOCK_COMPONENTS[name])
            vec = np.asarray(d[thr], dtype=float)
            if vec.size != n * len(comps):
                return []  # snapshots of a reduced system (pinned DOFs): not mappable point by point
            u[:, comps] = vec.reshape(n, len(comps))
        if solved is not result.grid:   # a half/quarter model: mirror onto the whole plate
            u = expand(result.grid, solved, u)
        frames.append((-math.log10(thr) if thr > 0 else 0.0, u))
    return frames


def write_history(result, path, frames) -> str:
    """XDMF time series of the solution components on the plate mesh (module docstring)."""
    import meshio

    mesh = plate_mesh(result)
    # XML (data inline): meshio 5.3 puts the HDF5 side file of a time series in the *current directory*
    # (Path.stem + ".h5"), not next to the .xdmf; inline data also needs no h5py
    with meshio.xdmf.TimeSeriesWriter(str(path), data_format="XML") as w:
        w.write_points_cells(mesh.points, mesh.cells)
        for t, u in frames:
            w.write_data(float(t), point_data={c: np.ascontiguousarray(u[:, i]) for i, c in enumerate(COMPONENTS)})
    return str(path)


def write_mesh(result, path, *, history: bool = True) -> list[str]:
    """Write the plate (and the cracks, and the ADR history when there is one) for ParaView.

    Returns the paths written.  Invalid paths raise :class:`InputError` naming ``--vtu``.
    """
    import meshio

    fmt = check_mesh_path(path)
    path = str(path)
    written = []
    try:
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        meshio.write(path, plate_mesh(result), file_format=fmt)
        written.append(path)
        for name, mesh in (("cracks", crack_mesh(result)), ("holes", hole_mesh(result))):
            if mesh is not None:
                cpath = sibling(path, name)
                meshio.write(cpath, mesh, file_format=fmt)
                written.append(cpath)
        frames = adr_frames(result) if history else []
        if frames:
            written.append(write_history(result, sibling(path, "history", ".xdmf"), frames))
    except OSError as exc:
        raise InputError("--vtu", f"cannot write {path}: {exc.strerror or exc}") from None
    return written
