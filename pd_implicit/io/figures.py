"""Pictures of results: a field of RESULT.npz as filled contours on the plate with the cracks drawn
(``pd-implicit plot``).

The contours are drawn on the triangulated grid of the PD points (two triangles per grid square);
triangles with an edge a crack cuts (the PD bond test) are left out, so the crack shows as a gap with
the segment drawn in black, and nothing is smeared across it.  Values are the ones at the PD points;
matplotlib interpolates linearly inside each triangle only to draw the contours.
"""
from __future__ import annotations

import os

import numpy as np

from ..core.grid import COMPONENTS
from ..errors import InputError

_ARG = "RESULT.npz"

#: field -> (description, unit in terms of the scene's length L and force F)
FIELD_INFO = {
    "u": ("in-plane displacement along x", "L"),
    "v": ("in-plane displacement along y", "L"),
    "w": ("deflection", "L"),
    "theta_x": ("rotation, w,y in the thin limit", "rad"),
    "theta_y": ("rotation, -w,x in the thin limit", "rad"),
    "M_xx": ("bending moment per unit length", "F L / L"),
    "M_yy": ("bending moment per unit length", "F L / L"),
    "M_xy": ("twisting moment per unit length", "F L / L"),
    "Q_x": ("transverse shear force per unit length", "F / L"),
    "Q_y": ("transverse shear force per unit length", "F / L"),
    "N_xx": ("in-plane force per unit length", "F / L"),
    "N_yy": ("in-plane force per unit length", "F / L"),
    "N_xy": ("in-plane shear force per unit length", "F / L"),
    "strain_energy_density": ("strain energy per unit area", "F L / L^2"),
    "strain_energy_density_plate": ("bending + shear strain energy per unit area", "F L / L^2"),
    "strain_energy_density_membrane": ("membrane strain energy per unit area", "F L / L^2"),
    "W": ("strain energy per unit area", "F L / L^2"),
    "W_plate": ("bending + shear strain energy per unit area", "F L / L^2"),
    "W_membrane": ("membrane strain energy per unit area", "F L / L^2"),
    "broken_bond_fraction": ("fraction of the family's bonds cut by cracks", "-"),
}

def available_fields(data: dict) -> list[str]:
    n = data["points"].shape[0]
    names = list(COMPONENTS)
    for k, a in data.items():
        if k in ("points", "u") or k in names:
            continue
        if a.shape == (n,) and (np.issubdtype(a.dtype, np.number) or a.dtype == bool):
            names.append(k)
    return names


def field_values(data: dict, name: str) -> np.ndarray:
    if name in COMPONENTS:
        return np.asarray(data["u"][:, COMPONENTS.index(name)], dtype=float)
    return np.asarray(data[name], dtype=float)


def grid_layout(points: np.ndarray, spacing=None):
    """(i, j, dx) integer grid indices of points on a regular grid; InputError if they are not."""
    x, y = points[:, 0], points[:, 1]
    if spacing is None or not np.isfinite(float(spacing)) or float(spacing) <= 0:
        d = np.diff(np.unique(np.round(np.concatenate([x, y]), 12)))
        d = d[d > 0]
        if d.size == 0:
            raise InputError(_ARG, "cannot tell the grid spacing (one point, and no 'spacing')")
        spacing = float(d.min())
    dx = float(spacing)
    fi = (x - x.min()) / dx
    fj = (y - y.min()) / dx
    i, j = np.rint(fi).astype(np.int64), np.rint(fj).astype(np.int64)
    if np.abs(fi - i).max() > 1e-6 or np.abs(fj - j).max() > 1e-6:
        raise InputError(_ARG, "'points' do not lie on a regular grid of the given spacing")
    nx = int(i.max()) + 1
    if len(np.unique(j * nx + i)) != len(points):
        raise InputError(_ARG, "'points' hold the same grid point twice")
    return i, j, dx          # cells without a point (holes) are left out of the triangles


def triangles(points: np.ndarray, i, j, cracks: np.ndarray, tol: float):
    """(triangles (m, 3), mask (m,)) on the grid; mask = an edge is cut by a crack.

    Each grid square (a, b, c, d) = (i, j), (i+1, j), (i+1, j+1), (i, j+1) is split along a-c.
    """
    from .mesh import cut_mask

    nx, ny = int(i.max()) + 1, int(j.max()) + 1
    idx = -np.ones((ny, nx), dtype=np.int64)
    idx[j, i] = np.arange(len(points))
    if nx < 2 or ny < 2:
        return np.zeros((0, 3), dtype=np.int64), np.zeros(0, dtype=bool)
    a = idx[:-1, :-1].ravel()
    b = idx[:-1, 1:].ravel()
    c = idx[1:, 1:].ravel()
    d = idx[1:, :-1].ravel()
    whole = (a >= 0) & (b >= 0) & (c >= 0) & (d >= 0)      # a corner in a hole: the square is left out
    a, b, c, d = a[whole], b[whole], c[whole], d[whole]
    tri = np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    mask = np.zeros(len(tri), dtype=bool)
    for s, t in ((0, 1), (1, 2), (2, 0)):
        mask |= cut_mask(points[tri[:, s]], points[tri[:, t]], cracks, tol)
    return tri, mask


# ------------------------------------------------------------------ drawing
def pyplot():
    """``matplotlib.pyplot`` on the Agg backend (pictures written to files, no display): every figure the
    package and the ``validation/`` studies write."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save(fig, path: str, dpi: int = 120) -> str:
    """Lay ``fig`` out tightly, write it to ``path`` (its folder made) and close it: the suite's and the studies'
    figures."""
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=dpi)
    pyplot().close(fig)
    return path


def render(data: dict, name: str, output, *, levels: int = 20, dpi: int = 150, source: str = "") -> None:
    """Draw ``name`` (:func:`figure`) into the picture file ``output`` (its format from the extension),
    off screen."""
    plt = pyplot()
    fig = figure(data, name, levels=levels, source=source)
    try:
        d = os.path.dirname(os.path.abspath(str(output)))
        os.makedirs(d, exist_ok=True)
        fig.savefig(str(output), dpi=dpi)
    except OSError as exc:
        raise InputError("--output", f"cannot write {output}: {exc.strerror or exc}") from None
    except ValueError as exc:  # unknown picture format
        raise InputError("--output", str(exc).splitlines()[0]) from None
    finally:
        plt.close(fig)


def figure(data: dict, name: str, *, levels: int = 20, source: str = ""):
    """A matplotlib figure of the field ``name`` of RESULT.npz's arrays ``data``: filled contours on the
    plate, the cracks and the holes' rims drawn, a labelled colour bar (the current backend; not closed)."""
    import matplotlib.pyplot as plt
    from matplotlib.tri import Triangulation
    from matplotlib.ticker import MaxNLocator

    from ..core.grid import crack_tolerance
    from .mesh import clip_segments

    pts = np.asarray(data["points"], dtype=float)
    vals = field_values(data, name)
    i, j, dx = grid_layout(pts, data.get("spacing"))
    xmin, xmax = pts[:, 0].min() - dx / 2, pts[:, 0].max() + dx / 2
    ymin, ymax = pts[:, 1].min() - dx / 2, pts[:, 1].max() + dx / 2
    cracks = data["cracks"]
    tri, mask = triangles(pts, i, j, cracks, crack_tolerance(xmax - xmin, ymax - ymin))
    finite = np.isfinite(vals)
    if len(tri):
        mask |= ~finite[tri].all(axis=1)
    desc, unit = FIELD_INFO.get(name, ("", "?"))

    fig, ax = plt.subplots(figsize=(7.0, 6.0), constrained_layout=True)
    good = vals[finite]
    if good.size == 0:
        raise InputError("--field", f"'{name}' holds no finite value")
    vmin, vmax = float(good.min()), float(good.max())
    constant = not vmax > vmin
    both = vmin < 0 < vmax and min(-vmin, vmax) > 0.01 * max(-vmin, vmax)
    if constant:
        pad = abs(vmin) * 1e-3 if vmin else 1.0
        lv = np.array([vmin - pad, vmin + pad])
        cmap = "viridis"
    elif both:
        m = max(-vmin, vmax)
        lv = MaxNLocator(levels, symmetric=True).tick_values(-m, m)
        cmap = "RdBu_r"
    else:
        lv = MaxNLocator(levels).tick_values(vmin, vmax)
        cmap = "viridis"
    if len(tri) and not mask.all():
        T = Triangulation(pts[:, 0], pts[:, 1], tri, mask=mask)
        cs = ax.tricontourf(T, np.where(finite, vals, 0.0), levels=lv, cmap=cmap, extend="neither")
        if not constant:
            ax.tricontour(T, np.where(finite, vals, 0.0), levels=lv, colors="k", linewidths=0.25, alpha=0.5)
    else:  # a plate one point wide: points only
        cs = ax.scatter(pts[finite, 0], pts[finite, 1], c=good, cmap=cmap, vmin=lv[0], vmax=lv[-1], s=12)
    ax.plot([xmin, xmax, xmax, xmin, xmin], [ymin, ymin, ymax, ymax, ymin], color="0.4", lw=0.8)
    for x0, y0, x1, y1 in np.asarray(data.get("hole_rims", np.zeros((0, 4))), dtype=float).reshape(-1, 4):
        ax.plot([x0, x1], [y0, y1], color="0.3", lw=1.0)                   # the holes' rims
    seg, _ = clip_segments(cracks, xmin, xmax, ymin, ymax)
    for x0, y0, x1, y1 in seg:
        ax.plot([x0, x1], [y0, y1], color="k", lw=2.0, solid_capstyle="butt")
    cb = fig.colorbar(cs, ax=ax, shrink=0.9)
    cb.set_label(f"{name}" + (f": {desc}" if desc else "") + f"  [{unit}]")
    if constant:
        cb.set_ticks([vmin])
    k = int(np.argmax(np.where(finite, np.abs(vals), -1.0)))
    title = f"{name}" + (f" ({desc})" if desc else "")
    sub = (f"constant {vmin:.4g}" if constant else
           f"min {vmin:.4g}, max {vmax:.4g}; max |{name}| at ({pts[k, 0]:.3g}, {pts[k, 1]:.3g})")
    ax.set_title(f"{title}\n{sub}", fontsize=10)
    ax.set_xlabel("x  [L]")
    ax.set_ylabel("y  [L]")
    ax.set_aspect("equal")
    ax.set_xlim(xmin - 0.02 * (xmax - xmin), xmax + 0.02 * (xmax - xmin))
    ax.set_ylim(ymin - 0.02 * (ymax - ymin), ymax + 0.02 * (ymax - ymin))
    note = (f"{len(pts):,} PD points, spacing {dx:g}" + (f"; black lines: {len(seg)} crack(s)" if len(seg) else "")
            + "; L, F = length, force of the scene's units (e.g. mm, N)")
    if source:
        note = f"{source}: {note}"
    fig.supxlabel(note, fontsize=7, color="0.35", x=0.01, ha="left")  # constrained layout makes room
    return fig


