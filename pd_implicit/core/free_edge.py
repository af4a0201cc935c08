"""Bond factors next to a straight traction-free plate edge that pass the patch test (issue 28, docs/boundaries.md).

The energy-method correction (:mod:`pd_implicit.core.correction`, the ``moments`` scheme) makes the energy of every
uniform strain right at every point, but not the forces: under the uniform stress ``sigma_tt`` along a free edge (the
exact solution of a strip pulled along its free sides) the first rows are not in equilibrium, and the discrete
solution carries a layer a few spacings wide whose amplitude does not fall with the spacing (first row:
``sigma_tt = 0.92 s``, ``sigma_nn = -0.27 s`` at every spacing).  The same layer is in the bending block, whose
rotations see the same bond factors.

Here the bond-energy factors ``G_S`` (the quartic in the bond direction, five coefficients a point) of the first
rows along a straight free edge are replaced by an *edge profile*: one set of coefficients per row (depth), the
least change (L1) of the moments scheme's that

* zeroes the residual ``K u - f`` of the uniform traction-free stress along the edge on every row within
  ``2 delta + dx`` of the edge (the rows the residual reaches), and
* keeps that stress's bond energy at every changed point (else the edge strip comes out uniformly soft),
* with every bond factor at least :data:`FLOOR` times the bulk factor along an axis (K stays positive semidefinite
  bond by bond in the bond terms).

The profile depends only on the horizon ``m = delta / dx`` and Poisson's ratio; it is computed once per pair on a
small strip (a linear program, HiGHS) and applied along every whole plate edge without supports or edge loads,
except within :func:`exclusion` of another edge, a hole or a crack (there the moments scheme stays: the half-plane
configuration the profile was built for does not hold).  The dilatation and shear factors are unchanged; K is still
the exact Hessian of a stated energy (only the factor values differ), so ADR and the direct solve agree as before.
A mirror plane of a symmetry reduction is no edge: the reduced grid gets the whole plate's factors, point by point.
"""
from __future__ import annotations

import functools
import json
import math
import os

import numpy as np

from ..geometry import segment_distance
from .grid import Grid, horizon_offsets

#: a bond factor of the profile is at least this fraction of the bulk factor along an axis
FLOOR = 0.2
#: the Poisson ratio is rounded to this many digits for the profile's cache
NU_DIGITS = 12
EDGES = ("left", "right", "bottom", "top")
_LOAD_ON_EDGE = ("edge_traction", "edge_moment", "edge_force", "edge_shear")


def rows(m: float) -> tuple[int, int]:
    """(rows whose residual is zeroed, rows whose factors change) for horizon m: the residual of a uniform field
    reaches 2 delta into the plate (the dilatation couples neighbours of neighbours), a factor one delta more."""
    return int(math.ceil(2 * m + 1)), int(math.ceil(3 * m + 1))


def exclusion(m: float) -> float:
    """Distance (in spacings) from another edge, a hole or a crack within which a point keeps the moments scheme."""
    r_eq, r_unk = rows(m)
    return r_unk + 2 * m + 2


def _phi(c, s):
    return np.array([c**4, c**3 * s, c**2 * s**2, c * s**3, s**4])


#: bump when the profile's construction changes (the disk cache is keyed on it)
PROFILE_VERSION = 1


def _cache_file(m: float, nu: float) -> str:
    """Where a computed profile is kept between runs: ``$PD_IMPLICIT_CACHE_DIR``, else ``$NUMBA_CACHE_DIR``, else
    ``~/.cache/pd_implicit``."""
    root = os.environ.get("PD_IMPLICIT_CACHE_DIR") or os.environ.get("NUMBA_CACHE_DIR") or \
        os.path.join(os.path.expanduser("~"), ".cache", "pd_implicit")
    return os.path.join(root, f"free_edge_v{PROFILE_VERSION}_m{m!r}_nu{nu!r}_floor{FLOOR!r}.json")


#: profiles shipped with the package (the demos' (m, nu)), as :func:`profile` writes them: a first run does not
#: assemble the full-stencil K of the strip, nor compile its kernels (issue 30: ~5 s of the demo's cold start);
#: ``tests/core/test_free_edge.py`` recomputes each one and compares bit for bit
SHIPPED_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "free_edge_profiles")


def _read(path: str):
    with open(path) as fh:
        d = json.load(fh)
    return (np.array(d["profile"]) if d["profile"] is not None else None), d["report"]


@functools.lru_cache(maxsize=32)
def profile(m: float, nu: float) -> tuple[np.ndarray, dict]:
    """The left edge's profile: G_S coefficients (rows(m)[1], 5) by depth (row 0 next to the edge; the deeper rows
    equal the bulk), and a report (the residual before and after, in units of the edge's point load).  Computed
    once per (m, nu) and kept on disk (:func:`_cache_file`; about 0.15-0.6 s to compute, most of it importing and
    running the LP solver), or shipped (:data:`SHIPPED_DIR`, read first); an unreadable or unwritable cache
    only costs the computation."""
    path = _cache_file(m, nu)
    for where in (os.path.join(SHIPPED_DIR, os.path.basename(path)), path):
        try:
            return _read(where)
        except (OSError, ValueError, KeyError):
            pass
    prof, report = _compute_profile(m, nu)
    try:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        tmp = f"{path}.{os.getpid()}.tmp"
        with open(tmp, "w") as fh:
            json.dump({"profile": None if prof is None else prof.tolist(), "report": report}, fh)
        os.replace(tmp, path)
    except OSError:
        pass
    return prof, report


def _compute_profile(m: float, nu: float) -> tuple[np.ndarray, dict]:
    """:func:`profile` without the caches: the linear program on a small strip (module docstring)."""
    from scipy.optimize import linprog

    from ..scene import load_scene_text
    from .constants import PDConstants
    from .correction import surface_factors
    from .grid import build_grid
    from .stiffness import assemble

    r_eq, r_unk = rows(m)
    reach = int(math.ceil(2 * m)) + 2
    ncol, nrow = 2 * (r_unk + reach), 2 * (r_eq + r_unk + reach)
    scene = load_scene_text(f"""
[plate]
width = {float(ncol)!r}
length = {float(nrow)!r}
thickness = 1.0
[material]
E = 1.0
nu = {float(nu)!r}
[discretization]
spacing = 1.0
horizon = {float(m)!r}
[[load]]
kind = "edge_traction"
edge = "top"
value = 1.0
[[load]]
kind = "edge_traction"
edge = "bottom"
value = 1.0
""")
    g = build_grid(scene)
    n = g.n_real
    x = g.x[:n]
    fac, mu, _ = surface_factors(g)
    consts = PDConstants.of_scene(scene)
    b_ip = consts.block("in_plane")[1]
    col = np.round(x[:, 0] + ncol / 2 - 0.5).astype(np.int64)        # depth from the left edge, in rows
    mid = np.flatnonzero(np.abs(x[:, 1] - 0.5) < 1e-9)
    by_col = {int(col[k]): int(k) for k in mid}
    eps = np.array([[-nu, 0.0], [0.0, 1.0]])                        # sigma_yy = E, sigma_xx = sigma_xy = 0
    K = assemble(g, consts, fac, mu, "in_plane")
    r0 = (K @ (x @ eps.T).ravel()).reshape(-1, 2)
    A_eq, b_eq = [], []
    for i in range(r_eq):                      # residual of the row-i point of the middle row (both components)
        j = by_col[i]
        lhs = np.zeros((2, 5 * r_unk))
        for t in range(g.fam_ptr[j], g.fam_ptr[j + 1]):
            k, o = int(g.fam_j[t]), int(g.fam_off[t])
            e = np.array([g.off_c[o], g.off_s[o]])
            coef = -2.0 * g.area * b_ip * g.off_vol[o] * (e @ eps @ e)
            for who in (j, k):
                if col[who] < r_unk:
                    lhs[:, 5 * col[who]:5 * col[who] + 5] += coef * np.outer(e, _phi(*e))
        A_eq.extend(lhs)
        b_eq.extend(-r0[j])
    for i in range(r_unk):                     # the stress's bond energy at each changed row: unchanged
        k = by_col[i]
        row = np.zeros(5 * r_unk)
        for t in range(g.fam_ptr[k], g.fam_ptr[k + 1]):
            o = int(g.fam_off[t])
            e = np.array([g.off_c[o], g.off_s[o]])
            row[5 * i:5 * i + 5] += (e @ eps @ e) ** 2 * g.off_xi[o] * g.off_vol[o] * _phi(*e)
        A_eq.append(row)
        b_eq.append(0.0)
    base = np.array([fac[by_col[i], 3:8] for i in range(r_unk)])
    bulk = float(_phi(1.0, 0.0) @ base[-1])
    di, dj, _ = horizon_offsets(m)
    dirs = np.column_stack([di, dj]) / np.hypot(di, dj)[:, None]
    A_ub, b_ub = [], []
    for i in range(r_unk):                     # every bond factor >= FLOOR * bulk
        for c, s in dirs:
            row = np.zeros(5 * r_unk)
            row[5 * i:5 * i + 5] = -_phi(c, s)
            A_ub.append(row)
            b_ub.append(_phi(c, s) @ base[i] - FLOOR * bulk)
    A_eq, A_ub = np.array(A_eq), np.array(A_ub)
    nv = 5 * r_unk
    sol = linprog(np.ones(2 * nv), A_ub=np.hstack([A_ub, -A_ub]), b_ub=np.array(b_ub),
                  A_eq=np.hstack([A_eq, -A_eq]), b_eq=np.array(b_eq), bounds=(0, None), method="highs")
    load = 1.0          # E h dx of the unit strip: the edge point load of sigma = E
    if sol.status != 0:
        return None, {"status": f"no profile: {sol.message}", "residual_before": float(np.abs(b_eq).max()) / load}
    dg = (sol.x[:nv] - sol.x[nv:]).reshape(r_unk, 5)
    prof = base + dg
    prof[np.abs(prof) < 1e-13] = 0.0
    after = float(np.abs(A_eq @ dg.ravel() - np.array(b_eq)).max())
    return prof, {"status": "ok", "residual_before": float(np.abs(r0[[by_col[i] for i in range(r_eq)]]).max()) / load,
                  "residual_after": after / load, "rows_changed": int(np.any(np.abs(dg) > 1e-12, axis=1).sum())}


def oriented(prof: np.ndarray, edge: str) -> np.ndarray:
    """The left edge's profile turned onto ``edge``: coefficients of c^4, c^3 s, c^2 s^2, c s^3, s^4.  Mirror
    x -> -x (right): c -> -c; the bottom edge is the left one turned by +90 degrees (G(c, s) = P(s, -c)); the top
    the bottom mirrored (s -> -s)."""
    a, b, c, d, e = prof.T
    return {"left": np.column_stack([a, b, c, d, e]), "right": np.column_stack([a, -b, c, -d, e]),
            "bottom": np.column_stack([e, -d, c, -b, a]), "top": np.column_stack([e, d, c, b, a])}[edge]


def free_edges(scene) -> list[str]:
    """The plate edges without any support and without edge loads (the traction-free ones)."""
    loaded = {ld.edge for ld in scene.loads if ld.kind in _LOAD_ON_EDGE}
    supported = {s.edge for s in scene.supports if s.edge}
    return [e for e in EDGES if e not in loaded and e not in supported]


def apply(scene, grid: Grid, fac: np.ndarray) -> tuple[np.ndarray, dict]:
    """``fac`` (the moments scheme's, (n_all, 11)) with the edge profile on the points next to each traction-free
    plate edge (module docstring), and a report for SUMMARY.json's ``surface_correction``."""
    edges = free_edges(scene)
    report = {"free_edge_profile": "patch test", "free_edges": edges, "free_edge_points": 0}
    if not edges or fac.shape[1] != 11:
        return fac, report
    m = grid.delta / grid.dx
    prof, info = profile(round(m, NU_DIGITS), round(scene.material.nu, NU_DIGITS))
    report["free_edge_profile_status"] = info["status"]
    if prof is None:
        return fac, report
    r_unk = prof.shape[0]
    dx = grid.dx
    x = grid.x[:grid.n_real]
    hw, hl = scene.plate.width / 2, scene.plate.length / 2
    depth = {"left": (x[:, 0] + hw) / dx - 0.5, "right": (hw - x[:, 0]) / dx - 0.5,
             "bottom": (x[:, 1] + hl) / dx - 0.5, "top": (hl - x[:, 1]) / dx - 0.5}
    far = exclusion(m) * dx
    clear = np.ones(grid.n_real, dtype=bool)
    for h in scene.holes:
        clear &= h.region.distance_to_outline(x[:, 0], x[:, 1]) >= far
    for c in scene.cracks:
        clear &= segment_distance(x[:, 0], x[:, 1], c.start, c.end) >= far
    out = fac.copy()
    for edge in edges:
        d = np.rint(depth[edge]).astype(np.int64)
        sel = (d >= 0) & (d < r_unk) & clear
        for other in EDGES:
            if other != edge:
                sel &= depth[other] * dx >= far
        k = np.flatnonzero(sel)
        out[k, 3:8] = oriented(prof, edge)[d[k]]
        report["free_edge_points"] += int(k.size)
    return out, report
