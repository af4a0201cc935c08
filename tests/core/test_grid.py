"""Discretization: horizon sums, fictitious layers, mirror maps, families and crack masking.

References: brute-force integer loops, Eq. 27 of the seed (volume factor), model-notes sections 3-4
(sums, mirror signs), and an exact-arithmetic crack test (tests/reference.py, exact_bond_cut) with the
conventions documented in pd_implicit.core.grid.bond_cut.
"""
from __future__ import annotations

import itertools
import math
from fractions import Fraction

import numpy as np
import pytest

import reference as ref  # noqa: E402

from pd_implicit.core.grid import bond_cut, build_grid, horizon_offsets, volume_factor  # noqa: E402
from pd_implicit.scene import Crack, Discretization, Load, Material, Plate, Scene, Support  # noqa: E402

SS, CL = "simply_supported", "clamped"
DX = 0.125


def make_scene(nx=10, ny=9, dx=DX, m=3.015, cracks=(), supports=None, h=0.2):
    sup = tuple(Support(edge=e, kind=k) for e, k in (supports or {}).items())
    return Scene(plate=Plate(nx * dx, ny * dx, h), material=Material(E=1.0, nu=0.3),
                 discretization=Discretization(spacing=dx, horizon=m),
                 cracks=tuple(Crack(tuple(a), tuple(b)) for a, b in cracks), supports=sup,
                 loads=(Load("pressure", 1.0),))


# --------------------------------------------------------------- horizon and volume factor
def test_horizon_sums_match_model_notes():
    m = 3.015
    di, dj, rho = horizon_offsets(m)
    # brute force: integer offsets with 0 < |offset| < m + 1/2 (positive volume factor, Eq. 27)
    brute = {(i, j) for i in range(-5, 6) for j in range(-5, 6) if 0 < i * i + j * j < (m + 0.5) ** 2}
    assert set(zip(di.tolist(), dj.tolist())) == brute
    assert len(brute) == 36                                    # model notes section 3
    assert np.allclose(rho, np.hypot(di, dj), rtol=0, atol=1e-15)
    ups = volume_factor(rho, m, 1.0)
    # model notes section 3: sum upsilon = 0.967 pi m^2, sum upsilon xi = 1.018 * 2 pi m^3 / 3
    assert round(float(ups.sum() / (math.pi * m * m)), 3) == 0.967
    assert round(float((ups * rho).sum() / (2 * math.pi * m**3 / 3)), 3) == 1.018
    # hand count: 20 offsets with xi <= m - 1/2 (=2.515) get 1; (2,2)x4, (3,0)x4, (3,1)x8 are partial
    assert int((ups == 1.0).sum()) == 20
    expect = 20 + 4 * (3.515 - math.sqrt(8)) + 4 * (3.515 - 3.0) + 8 * (3.515 - math.sqrt(10))
    assert abs(ups.sum() - expect) < 1e-12


def test_volume_factor_eq27():
    # Eq. 27 with r = dx/2: 1 for xi <= delta - r, (delta + r - xi) / (2 r) between, 0 beyond delta + r
    delta, dx = 0.3, 0.1
    xi = np.array([0.1, 0.25, 0.27, 0.3, 0.33, 0.35, 0.4])
    expect = np.array([1.0, 1.0, 0.8, 0.5, 0.2, 0.0, 0.0])
    assert np.allclose(volume_factor(xi, delta, dx), expect, rtol=0, atol=1e-12)


def test_offset_tables_of_grid():
    g = build_grid(make_scene())
    di, dj, rho = horizon_offsets(g.delta / g.dx)
    assert np.allclose(g.off_xi, rho * g.dx)
    assert np.allclose(g.off_c, di / rho) and np.allclose(g.off_s, dj / rho)
    assert np.allclose(g.off_vol, g.h * g.dx**2 * ref.upsilon(rho * g.dx, g.delta, g.dx))
    # every bond's stored offset agrees with the points' index difference
    owner = np.repeat(np.arange(g.n_all), np.diff(g.fam_ptr))
    d = g.ij[g.fam_j] - g.ij[owner]
    assert np.array_equal(d[:, 0], di[g.fam_off]) and np.array_equal(d[:, 1], dj[g.fam_off])


# --------------------------------------------------------------- layers and mirror maps
SUPPORT_SETS = [
    {},
    {"bottom": SS, "top": SS},
    {"left": SS, "right": CL},
    {"left": SS, "bottom": SS, "right": SS, "top": SS},
    {"left": CL, "bottom": SS, "top": CL},
    {"right": SS, "top": SS},
]


def layer_width(m):
    # ghosts at distance t dx (t = 1, 2, ...) from the edge point need t < m + 1/2 to be in a family
    return max(t for t in range(1, 20) if t < m + 0.5)


@pytest.mark.parametrize("m", [3.015, 2.0, 2.5])
@pytest.mark.parametrize("supports", SUPPORT_SETS)
def test_layers_only_beyond_supported_edges(supports, m):
    nx, ny = 10, 9
    g = build_grid(make_scene(nx, ny, m=m, supports=supports))
    L = {e: (layer_width(m) if supports.get(e, "free") in (SS, CL) else 0)
         for e in ("left", "right", "bottom", "top")}
    expect = {(i, j) for i in range(-L["left"], nx + L["right"]) for j in range(-L["bottom"], ny + L["top"])}
    got = {tuple(v) for v in g.ij.tolist()}
    assert got == expect and len(got) == g.n_all          # no duplicates either
    # plate points first, row-major, cell-centred
    assert g.n_real == nx * ny
    jj, ii = np.divmod(np.arange(g.n_real), nx)
    assert np.array_equal(g.ij[: g.n_real], np.column_stack([ii, jj]))
    W, Ln = nx * DX, ny * DX
    assert np.allclose(g.x[:, 0], -W / 2 + (g.ij[:, 0] + 0.5) * DX)
    assert np.allclose(g.x[:, 1], -Ln / 2 + (g.ij[:, 1] + 0.5) * DX)
    ghost = g.x[g.n_real:]
    inside = (np.abs(ghost[:, 0]) < W / 2) & (np.abs(ghost[:, 1]) < Ln / 2)
    assert not inside.any()
    # nothing beyond a free edge
    for e, sel in (("left", ghost[:, 0] < -W / 2), ("right", ghost[:, 0] > W / 2),
                   ("bottom", ghost[:, 1] < -Ln / 2), ("top", ghost[:, 1] > Ln / 2)):
        assert sel.any() == (L[e] > 0), e


# expected mirror signs (u, v, w, theta_x, theta_y), model notes section 4:
# edge at y = const: w antisymmetric, theta_x = w_,y symmetric, theta_y = -w_,x antisymmetric;
# in plane a roller: normal component v antisymmetric, tangential u symmetric.  Edge at x = const:
# the rotations (and u, v) swap roles.
SIGN_Y = (1, -1, -1, 1, -1)
SIGN_X = (-1, 1, -1, -1, 1)


# symmetry plane (solution even about the edge): w even, theta_x = w_,y even / odd, theta_y = -w_,x
# odd / even, normal in-plane component odd, tangential even
SYM_Y = (1, -1, 1, -1, 1)
SYM_X = (-1, 1, 1, 1, -1)
SYM = "symmetry"


@pytest.mark.parametrize("supports,axes", [(s, ()) for s in SUPPORT_SETS[1:]]
                         + [({"right": SS, "top": SS}, ("x", "y")), ({"right": CL}, ("y",)),
                            ({"left": CL, "top": SS}, ("x",))])
def test_mirror_maps_and_signs(supports, axes):
    nx, ny = 10, 8
    if axes:
        g = ref.symmetric_grid(make_scene(nx, ny, supports=supports), axes)
        supports = dict(supports)
        if "x" in axes:
            supports["left"] = SYM
            nx //= 2
        if "y" in axes:
            supports["bottom"] = SYM
            ny //= 2
    else:
        g = build_grid(make_scene(nx, ny, supports=supports))
    assert g.n_real == nx * ny
    # edges of this grid (the whole plate, or the kept part), from its own cell-centred points
    x0, y0 = g.x[: g.n_real].min(axis=0) - DX / 2
    x1, y1 = g.x[: g.n_real].max(axis=0) + DX / 2
    assert np.isclose(x1 - x0, nx * DX) and np.isclose(y1 - y0, ny * DX)
    assert np.array_equal(g.rep[: g.n_real], np.arange(g.n_real))
    assert np.all(g.sign[: g.n_real] == 1.0)
    # a clamped edge is modelled either by a layer FIXED at zero (model notes section 4) or by an
    # antisymmetric mirror of all five components (u = v = w = theta = 0 on the edge line, linear in
    # the distance).  Which one is read off the grid; then every ghost must follow it consistently.
    # A ghost beyond one clamped edge (and any mirror edges) also takes, on w (component 2), the quadratic
    # through 0 on the edge and two plate points of its mirror line, at distances t and t + dx: its value at -t as
    # weights of the two plate values, from the 2 x 2 Vandermonde solve of f = a d + b d^2 below (independent of
    # pd_implicit.core.ghosts.clamped_weights' closed form -(2t + 1), 2t^2/(t + 1)).
    clamped_fixed = any(g.rep[p] == -1 for p in range(g.n_real, g.n_all))
    for p in range(g.n_real, g.n_all):
        x, y = g.x[p]
        mx, my = x, y
        sign = np.ones(5)
        fixed = False
        clamped = []
        for edge, out, axis in (("left", x < x0, 0), ("right", x > x1, 0),
                                ("bottom", y < y0, 1), ("top", y > y1, 1)):
            if not out:
                continue
            kind = supports[edge]
            if kind == CL and clamped_fixed:
                fixed = True
            # reflect about the edge line
            if edge == "left":
                mx = 2 * x0 - x
            elif edge == "right":
                mx = 2 * x1 - x
            elif edge == "bottom":
                my = 2 * y0 - y
            else:
                my = 2 * y1 - y
            if kind == SYM:
                sign *= SYM_X if axis == 0 else SYM_Y
            elif kind == CL:
                sign *= -1.0
                t = {"left": x0 - x, "right": x - x1, "bottom": y0 - y, "top": y - y1}[edge] / DX
                inward = {"left": (1, 0), "right": (-1, 0), "bottom": (0, 1), "top": (0, -1)}[edge]
                clamped.append((t, inward))
            else:
                sign *= SIGN_X if axis == 0 else SIGN_Y
        if fixed:
            assert g.rep[p] == -1 and np.all(g.sign[p] == 0.0), p
            continue
        r = g.rep[p]
        assert 0 <= r < g.n_real
        assert np.allclose(g.x[r], (mx, my), rtol=0, atol=1e-12), p
        sign2 = np.zeros(5)
        if len(clamped) == 1:
            (t, inward), = clamped
            other = -sign
            V = np.array([[t, t * t], [t + 1.0, (t + 1.0) ** 2]])       # f(t), f(t + 1) from (a, b)
            l1, l2 = np.array([-t, t * t]) @ np.linalg.inv(V)          # f(-t) = l1 f(t) + l2 f(t + 1)
            sign[2] = other[2] * l1
            sign2[2] = other[2] * l2
            r2 = g.rep2[p]
            assert 0 <= r2 < g.n_real, p
            assert np.allclose(g.x[r2], (mx + inward[0] * DX, my + inward[1] * DX), rtol=0, atol=1e-12), p
        else:
            assert g.rep2[p] == -1, p
        assert np.allclose(g.sign[p], sign, rtol=1e-14, atol=0), (p, g.sign[p], sign)
        assert np.allclose(g.sign2[p], sign2, rtol=1e-14, atol=0), (p, g.sign2[p], sign2)
    assert np.all(g.rep2[: g.n_real] == -1) and np.all(g.sign2[: g.n_real] == 0.0)
    # images: every plate point's list = itself first, then exactly the ghosts whose first entry it is, then those
    # whose second entry it is
    for r in range(g.n_real):
        im = g.img[g.img_ptr[r]:g.img_ptr[r + 1]]
        assert im[0] == r
        first = set(np.flatnonzero(g.rep == r).tolist()) - {r}
        second = set(np.flatnonzero(g.rep2 == r).tolist())
        assert set(im[1:1 + len(first)].tolist()) == first
        assert set(im[1 + len(first):].tolist()) == second


def test_mirror_reproduces_boundary_conditions():
    # a field that satisfies the simply supported conditions w = 0, w_,yy = 0 on y = -L/2 (w odd in
    # y' = y + L/2; theta_x = w_,y; theta_y = -w_,x) is continued exactly by the mirror map
    nx, ny = 10, 9
    g = build_grid(make_scene(nx, ny, supports={"bottom": SS, "left": SS}))
    W, Ln = nx * DX, ny * DX
    X, Y = g.x[:, 0] + W / 2, g.x[:, 1] + Ln / 2   # distances from the left / bottom edges
    w = np.sin(1.3 * X) * np.sin(0.9 * Y)
    # in plane: the normal component odd, the tangential one even about each edge
    field = np.column_stack([np.sin(0.8 * X) * np.cos(0.6 * Y), np.cos(0.8 * X) * np.sin(0.6 * Y),
                             w, 0.9 * np.sin(1.3 * X) * np.cos(0.9 * Y), -1.3 * np.cos(1.3 * X) * np.sin(0.9 * Y)])
    mapped = ref.expand(g, field[: g.n_real])
    assert np.allclose(mapped, field, rtol=0, atol=1e-12)
    # ... and a field violating w = 0 at the edge is not
    bad = field.copy()
    bad[:, 2] += 1.0
    assert not np.allclose(ref.expand(g, bad[: g.n_real]), bad, atol=1e-3)


# --------------------------------------------------------------- families and crack masking
def check_families(g):
    """Grid families == brute-force exact families; symmetric; n_broken consistent."""
    fam, broken, nofs = ref.exact_families(g, g.mask_cracks)
    for p in range(g.n_all):
        got = g.fam_j[g.fam_ptr[p]:g.fam_ptr[p + 1]].tolist()
        assert len(got) == len(set(got))
        assert set(got) == fam[p], (p, g.ij[p], sorted(set(got) ^ fam[p]))
        assert g.n_broken[p] == broken[p], p
    for p in range(g.n_all):
        for q in fam[p]:
            assert p in fam[q]
    return fam


def plate_point(i, j, nx=10, ny=9):
    return (-nx * DX / 2 + (i + 0.5) * DX, -ny * DX / 2 + (j + 0.5) * DX)


RNG = np.random.default_rng(20261213)


def random_crack(rng, box=0.5):
    c = rng.uniform(-box, box, 2)
    ang = rng.uniform(0, math.pi)
    half = rng.uniform(0.1, 0.35)
    d = half * np.array([math.cos(ang), math.sin(ang)])
    return (tuple(c - d), tuple(c + d))


CRACK_SETS = {
    "none": ([], {}),
    "random_1": ([random_crack(RNG)], {}),
    "random_2": ([random_crack(RNG)], {"left": SS, "top": CL}),
    "random_3": ([random_crack(RNG)], {"bottom": SS}),
    "several_random": ([random_crack(RNG) for _ in range(3)], {"right": SS}),
    "edge_crack_left": ([((-0.9, 0.02), (-0.1, 0.11))], {}),
    "edge_crack_into_layer": ([((0.1, -0.8), (0.3, -0.2))], {"bottom": SS, "right": SS}),
    "through_crack": ([((-0.9, -0.4), (0.9, 0.3))], {"left": SS, "right": SS}),
    # the row j = 4 of points (y = 0.0625 - 0.0625 = 0) lies exactly on the crack line
    "along_row": ([(plate_point(1, 4), plate_point(7, 4))], {}),
    "along_row_off_points": ([((-0.33, plate_point(0, 4)[1]), (0.21, plate_point(0, 4)[1]))], {}),
    "along_column": ([((plate_point(5, 0)[0], -0.9), (plate_point(5, 0)[0], 0.1))], {"bottom": SS}),
    "end_on_point": ([((-0.41, -0.27), plate_point(5, 5))], {}),
    "ends_on_points_diag": ([(plate_point(2, 1), plate_point(6, 5))], {}),
    "end_on_bond_midpoint": ([((-0.37, 0.29), tuple(np.add(plate_point(4, 3), plate_point(5, 3)) / 2))], {}),
    "end_on_diag_midpoint": ([((0.3, 0.4), tuple(np.add(plate_point(3, 3), plate_point(4, 4)) / 2))], {}),
    "crossing_cracks": ([((-0.3, -0.3), (0.3, 0.3)), ((-0.3, 0.3), (0.3, -0.3))], {}),
}


@pytest.mark.parametrize("name", list(CRACK_SETS))
def test_families_match_exact_brute_force(name):
    cracks, supports = CRACK_SETS[name]
    g = build_grid(make_scene(10, 9, cracks=cracks, supports=supports))
    check_families(g)
    if cracks:
        assert g.n_broken.sum() > 0
    else:
        assert g.n_broken.sum() == 0


def test_crack_along_row_semantics():
    # conventions of bond_cut: points ON the crack line count as its left (positive) side.  The crack
    # runs in +x along row j = 4 from i = 1 to i = 7, so the row sticks to the upper face:
    g = build_grid(make_scene(10, 9, cracks=CRACK_SETS["along_row"][0]))
    ij = {tuple(v): k for k, v in enumerate(g.ij.tolist())}
    for i in range(1, 8):
        p = ij[(i, 4)]
        nbr = {tuple(g.ij[q]) for q in g.fam_j[g.fam_ptr[p]:g.fam_ptr[p + 1]]}
        assert not any(jq < 4 for _, jq in nbr)                        # bonds downwards all cut
        assert all(((i + di, 4 + dj) in nbr) for di, dj in [(1, 0), (-1, 0), (0, 1), (1, 1), (-1, 1)])
    # bonds along the crack line stay; a bond from (4, 3) to (4, 5) crosses the crack: cut
    p = ij[(4, 3)]
    nbr = {tuple(g.ij[q]) for q in g.fam_j[g.fam_ptr[p]:g.fam_ptr[p + 1]]}
    assert (4, 5) not in nbr and (4, 4) not in nbr and (3, 3) in nbr
    # beyond the crack's end (i = 9 > 7) nothing is cut
    p = ij[(9, 4)]
    assert g.n_broken[p] == 0


def test_crack_end_conventions():
    # closed segment: the bond through the crack's end point is cut; beyond the end it is intact
    cr = np.array([[0.0, 0.0, 1.0, 0.0]])
    tol = 1e-12
    assert bond_cut(1.0, -0.5, 1.0, 0.5, cr, tol)            # through the end (1, 0)
    assert bond_cut(0.0, -0.5, 0.0, 0.5, cr, tol)            # through the start
    assert not bond_cut(1.01, -0.5, 1.01, 0.5, cr, tol)
    assert bond_cut(0.5, -0.5, 0.5, 0.5, cr, tol)
    assert not bond_cut(0.2, 0.0, 0.8, 0.0, cr, tol)          # along the crack line
    assert not bond_cut(0.5, 0.0, 0.5, 0.5, cr, tol)          # on-line point to the left side
    assert bond_cut(0.5, 0.0, 0.5, -0.5, cr, tol)             # on-line point to the right side
    assert not bond_cut(1.5, 0.0, 1.5, -0.5, cr, tol)         # on the line but beyond the end


def test_bond_cut_exhaustive_integer_lattice():
    # every bond between points of a 5x5 integer lattice against many integer-ended cracks: all
    # degenerate configurations (collinear, ends on points, crossings at ends) occur; floats are
    # exact here, so the numba test must agree with the exact one everywhere, in both bond directions
    pts = [(i, j) for i in range(5) for j in range(5)]
    bonds = list(itertools.combinations(pts, 2))
    rng = np.random.default_rng(5)
    ends = rng.integers(-1, 6, size=(120, 4))
    ends = ends[(ends[:, 0] != ends[:, 2]) | (ends[:, 1] != ends[:, 3])]
    n_cut = 0
    for e in ends:
        cr = e.astype(float)[None, :]
        C = [((int(e[0]), int(e[1])), (int(e[2]), int(e[3])))]
        for p, q in bonds:
            exact = ref.exact_bond_cut(p, q, C)
            assert bond_cut(p[0], p[1], q[0], q[1], cr, 1e-12) == exact, (e, p, q)
            assert bond_cut(q[0], q[1], p[0], p[1], cr, 1e-12) == exact, (e, q, p)
            n_cut += exact
    assert 0 < n_cut < len(bonds) * len(ends)


def test_exact_reference_is_exact():
    # the exact reference distinguishes what a float test would blur: a point 1e-30 below the line
    a, b = (Fraction(0), Fraction(0)), (Fraction(1), Fraction(0))
    p = (Fraction(1, 2), Fraction(-1, 10**30))
    assert ref.exact_bond_cut(p, (Fraction(1, 2), Fraction(1)), [(a, b)])
    assert not ref.exact_bond_cut((Fraction(1, 2), Fraction(0)), (Fraction(1, 2), Fraction(1)), [(a, b)])


def test_edge_crack_at_mirrored_edge_independent_of_protrusion():
    # A simply supported edge is modelled by mirroring the plate into the fictitious layer, so the
    # cracked plate seen by a plate point is the plate plus its mirror image: an edge crack
    # perpendicular to the edge continues into the layer as its own reflection.  The bonds of the
    # plate points must therefore not depend on how far the user lets the crack stick out beyond the
    # edge ("an end outside the plate makes an edge crack", shared/interface.md).
    # Expected: identical families for a protrusion of 0.01 and of 0.6 (> delta + dx/2 = 0.44).
    fams = []
    for ext in (0.01, 0.6):
        g = build_grid(make_scene(10, 8, cracks=[((-0.625 - ext, 0.0), (-0.2, 0.0))],
                                  supports={"left": SS, "right": SS}))
        fams.append([set(g.fam_j[g.fam_ptr[p]:g.fam_ptr[p + 1]].tolist()) for p in range(g.n_real)])
    differ = [p for p in range(len(fams[0])) if fams[0][p] != fams[1][p]]
    assert not differ, f"{len(differ)} plate points' families depend on the crack's protrusion"


NARROW = """
[plate]
width = 0.25
length = 1.0
thickness = 0.1
[material]
E = 1.0
nu = 0.3
[discretization]
spacing = 0.125
[[support]]
edge = "left"
kind = "simply_supported"
[[support]]
edge = "right"
kind = "simply_supported"
[[load]]
kind = "pressure"
value = 1.0
"""


def test_plate_narrower_than_layer_is_rejected_or_mapped():
    # a plate only 2 cells wide between two simply supported edges (layer width 3 at m = 3.015):
    # the interface contract wants invalid input reported as a SceneError (exit 2, one line), or
    # else a valid grid whose ghosts map to their mirror images (y unchanged, x mirrored, possibly
    # after repeated reflection).  An IndexError from build_grid is neither.
    from pd_implicit.scene import SceneError, load_scene_text
    try:
        scene = load_scene_text(NARROW)
    except SceneError:
        return
    g = build_grid(scene)
    ghosts = np.arange(g.n_real, g.n_all)
    r = g.rep[ghosts]
    assert np.all((r >= 0) & (r < g.n_real))
    assert np.allclose(g.x[r, 1], g.x[ghosts, 1])


def test_family_check_can_fail():
    # a family with one bond removed by hand is caught by the brute-force comparison
    g = build_grid(make_scene(10, 9))
    g.fam_j = g.fam_j.copy()
    p = 44
    b0 = g.fam_ptr[p]
    g.fam_j[b0] = g.fam_j[b0 + 1]    # duplicate a neighbour, lose another
    with pytest.raises(AssertionError):
        check_families(g)


def _clip_exact(seg, box):
    """Exact (Fraction) part of a segment inside a closed axis-aligned box: parameter interval of each
    axis intersected; None when empty."""
    x0, y0, x1, y1 = (Fraction(float(v)) for v in seg)
    lo, hi = Fraction(0), Fraction(1)
    for a0, a1, amin, amax in ((x0, x1, box[0], box[1]), (y0, y1, box[2], box[3])):
        amin, amax = Fraction(float(amin)), Fraction(float(amax))
        if a1 == a0:
            if not amin <= a0 <= amax:
                return None
            continue
        ta, tb = sorted(((amin - a0) / (a1 - a0), (amax - a0) / (a1 - a0)))
        lo, hi = max(lo, ta), min(hi, tb)
    if lo > hi:
        return None
    return tuple(float(v) for v in (x0 + lo * (x1 - x0), y0 + lo * (y1 - y0), x0 + hi * (x1 - x0), y0 + hi * (y1 - y0)))


@pytest.mark.skipif(not hasattr(build_grid(make_scene()), "mask_cracks"), reason="no mask_cracks")
@pytest.mark.parametrize("name", ["edge_crack_into_layer", "edge_crack_left", "through_crack", "random_2",
                                  "along_column"])
def test_mask_cracks_are_clipped_cracks_and_their_mirror_images(name):
    # the segments the families are tested against (check_families uses them) must be: every crack
    # clipped to the plate, plus its reflection about every edge that has a layer (a mirrored or
    # clamped-antisymmetric layer holds the mirror image of the cracked plate), plus the double
    # reflections into the corner blocks where two adjacent edges have layers
    cracks, supports = CRACK_SETS[name]
    g = build_grid(make_scene(10, 9, cracks=cracks, supports=supports))
    W, L = 10 * DX, 9 * DX
    box = (-W / 2, W / 2, -L / 2, L / 2)
    lay = {e: supports.get(e, "free") in (SS, CL) for e in ("left", "right", "bottom", "top")}
    fx = [lambda x: x] + ([lambda x: -W - x] if lay["left"] else []) + ([lambda x: W - x] if lay["right"] else [])
    fy = [lambda y: y] + ([lambda y: -L - y] if lay["bottom"] else []) + ([lambda y: L - y] if lay["top"] else [])
    expect = []
    for a, b in cracks:
        c = _clip_exact((a[0], a[1], b[0], b[1]), box)
        if c is None:
            continue
        expect += [(X(c[0]), Y(c[1]), X(c[2]), Y(c[3])) for X in fx for Y in fy]

    def key(s):  # unordered end points, rounded
        p, q = (round(s[0], 12), round(s[1], 12)), (round(s[2], 12), round(s[3], 12))
        return tuple(sorted((p, q)))

    got = sorted(key(s) for s in g.mask_cracks.tolist())
    assert got == sorted(key(s) for s in expect)
