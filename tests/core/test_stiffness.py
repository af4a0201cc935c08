"""The Numba Hessian assembly (pd_implicit.core.stiffness.assemble) against independent references.

Reference = tests/reference.py: pure NumPy, written from model-notes sections 1-4 and the operator's
docstring (dense linear maps theta = B u, s = S u, gamma = G u in the all-point space, the boundary map
P from rep/sign, K_ref = P^T K_all P; and a direct, elementwise energy function Pi(u)).
Grids are tiny (6x6 .. 8x10 points, nx != ny to catch x/y swaps).
"""
from __future__ import annotations

import inspect

import numpy as np
import pytest

import reference as ref  # noqa: E402
from conftest import MIXED_EDGES  # noqa: E402

from pd_implicit.core import correction  # noqa: E402
from pd_implicit.core.correction import surface_factors  # noqa: E402
from pd_implicit.core.grid import build_grid  # noqa: E402
from pd_implicit.core.constants import PDConstants  # noqa: E402
from pd_implicit.core.stiffness import assemble  # noqa: E402
from pd_implicit.scene import Crack, Discretization, Load, Material, Plate, Scene, Support  # noqa: E402

BLOCKS = ("in_plane", "out_of_plane")
SS, CL = "simply_supported", "clamped"


def make_scene(nx=8, ny=10, dx=0.125, h=0.2, nu=0.3, m=3.015, cracks=(), supports=None):
    """Scene built directly (no load validation: free plates are allowed here)."""
    sup = tuple(Support(edge=e, kind=k) for e, k in (supports or {}).items())
    return Scene(plate=Plate(nx * dx, ny * dx, h), material=Material(E=1.0, nu=nu),
                 discretization=Discretization(spacing=dx, horizon=m),
                 cracks=tuple(Crack(tuple(a), tuple(b)) for a, b in cracks), supports=sup,
                 loads=(Load("pressure", 1.0),))


# plate [-0.5, 0.5] x [-0.625, 0.625] with dx = 0.125 (8 x 10 points)
CASES = {
    "free": dict(),
    "free_interior_crack": dict(cracks=[((-0.2, 0.03), (0.2, 0.03))]),
    "free_inclined_crack": dict(cracks=[((-0.27, -0.31), (0.22, 0.19))]),
    "ss_all_edge_crack": dict(supports={"left": SS, "right": SS, "bottom": SS, "top": SS},
                              cracks=[((-0.7, 0.05), (0.1, 0.05))]),
    "mixed_inclined_crack": dict(supports={"left": SS, "right": CL, "top": SS},
                                 cracks=[((-0.3, 0.2), (0.25, -0.1))]),
    "clamped_edge_crack": dict(supports={"bottom": CL, "right": SS},
                               cracks=[((0.06, 0.8), (-0.11, 0.2))]),
    # two clamped edges meeting at a corner (odd copy there), a clamped and a simply supported one (the two maps
    # composed): the clamped ghosts' two entries (issue 28)
    "clamped_corners": dict(supports={"left": CL, "bottom": CL, "top": SS},
                            cracks=[((-0.2, -0.1), (0.3, 0.25))]),
    # 3 x 4 plate inside four mirrored layers of width 3: up to 9 images per plate point
    "narrow_all_ss": dict(nx=3, ny=4, supports={"left": SS, "right": SS, "bottom": SS, "top": SS},
                          cracks=[((-0.3, 0.01), (0.05, 0.02))]),
}
SCHEMES = ("point", "paper", "none")
if "moments" in getattr(correction, "SCHEMES", {}):   # the polynomial scheme, where available
    SCHEMES += ("moments",)


def factors(grid, scheme):
    if scheme == "none":
        return surface_factors(grid, enabled=False)[:2]
    return surface_factors(grid, scheme=scheme)[:2]


def rel_diff(K, Kr):
    K = K.toarray() if hasattr(K, "toarray") else K
    return np.abs(K - Kr).max() / np.abs(Kr).max()


def setup(case, scheme, nu=0.3):
    grid = build_grid(make_scene(nu=nu, **CASES[case]))
    consts = PDConstants.of(1.0, nu, grid.h, grid.delta)
    fac, mu = factors(grid, scheme)
    return grid, consts, fac, mu


# --------------------------------------------------------------- 1. reference assembly
# every case with the point and paper schemes; the others on the cases with cracks and all edge kinds
MATRIX = [(c, s) for s in ("point", "paper") for c in CASES] + \
         [(c, s) for s in SCHEMES[2:] for c in ("free", "ss_all_edge_crack", "mixed_inclined_crack",
                                                  "clamped_edge_crack", "clamped_corners")]


@pytest.mark.parametrize("case,scheme", MATRIX)
def test_assembly_matches_dense_reference(case, scheme):
    # expected: K_ref = P^T K_all P from the dense linear maps of tests/reference.py (independent code);
    # the two differ only by round-off (summation order), ~1e-15 relative measured, 1e-12 asserted.
    grid, consts, fac, mu = setup(case, scheme)
    if CASES[case].get("cracks"):
        assert grid.n_broken.sum() > 0
    for block in BLOCKS:
        K = assemble(grid, consts, fac, mu, block)
        Kr = ref.reference_stiffness(grid, consts, fac, mu, block)
        assert K.shape == Kr.shape == (grid.n_real * len(ref.BLOCKS[block]),) * 2
        assert rel_diff(K, Kr) < 1e-12, (case, scheme, block)


@pytest.mark.parametrize("case", ["free_inclined_crack", "clamped_edge_crack", "clamped_corners"])
@pytest.mark.parametrize("c2", [0.0, 0.05])
def test_shear_strain_weight_matches_reference(case, c2):
    # the trapezoid strain (c2 = 0, discretization.shear_strain = "trapezoid" and every plate below h = dx) and a
    # part-way weight (a plate between h = dx and 2 dx) against the same independent reference energy; the
    # second-order strain's full weight is the default of the tests above
    import dataclasses
    grid, consts, fac, mu = setup(case, "moments")
    consts = dataclasses.replace(consts, shear_second_difference=c2)
    K = assemble(grid, consts, fac, mu, "out_of_plane")
    Kr = ref.reference_stiffness(grid, consts, fac, mu, "out_of_plane")
    assert rel_diff(K, Kr) < 1e-12
    # ... and the weight is seen: the full 1/12 gives another matrix (the reference comparison can fail; measured
    # 2026-12-25: 1.2e-3 ... 4.2e-3 of max |K| over these cases and weights)
    full = ref.reference_stiffness(grid, dataclasses.replace(consts, shear_second_difference=1.0 / 12.0), fac, mu,
                                   "out_of_plane")
    assert rel_diff(K, full) > 1e-4


def test_second_difference_weight_closed_form():
    # core.constants.second_difference_weight: 0 up to h = sqrt(alpha) dx, 1/12 from 2 sqrt(alpha) dx on, linear in
    # h^2 between ((r - 1) / 3 of 1/12, r = h^2 / (alpha dx^2)); 1/12 at every h without the cap (alpha = 0)
    from pd_implicit.core.constants import second_difference_weight as w
    assert w(0.5, 1.0, 1.0) == 0.0 and w(1.0, 1.0, 1.0) == 0.0
    assert w(1.5, 1.0, 1.0) == pytest.approx((2.25 - 1.0) / 3.0 / 12.0, rel=1e-14)
    assert w(2.0, 1.0, 1.0) == w(7.0, 1.0, 1.0) == 1.0 / 12.0
    assert w(0.5, 1.0, 0.25) == 0.0 and w(1.0, 1.0, 0.25) == 1.0 / 12.0     # sqrt(alpha) dx = 0.5
    assert w(1e-3, 1.0, 0.0) == 1.0 / 12.0


@pytest.mark.parametrize("case", ["free_inclined_crack", "ss_all_edge_crack", "mixed_inclined_crack"])
def test_assembly_matches_reference_nu0(case):
    # nu = 0: a_ip = -E h/4, a_b = -E h^3/48 (negative dilatation constants, model notes section 2)
    grid, consts, fac, mu = setup(case, "point", nu=0.0)
    assert consts.a_ip < 0 and consts.a_b < 0
    for block in BLOCKS:
        Kr = ref.reference_stiffness(grid, consts, fac, mu, block)
        assert rel_diff(assemble(grid, consts, fac, mu, block), Kr) < 1e-12


def test_assembly_matches_reference_with_symmetry_mirrors():
    # symmetry planes (symmetry-reduced grids) are just other rep/sign maps: same comparison
    grid = ref.symmetric_grid(make_scene(supports={"right": SS, "top": CL},
                                         cracks=[((-0.2, -0.2), (0.35, 0.12))]), ("x", "y"))
    assert grid.n_real == 4 * 5
    consts = PDConstants.of(1.0, 0.3, grid.h, grid.delta)
    for scheme in ("point", "paper"):
        fac, mu = factors(grid, scheme)
        for block in BLOCKS:
            Kr = ref.reference_stiffness(grid, consts, fac, mu, block)
            assert rel_diff(assemble(grid, consts, fac, mu, block), Kr) < 1e-12


@pytest.mark.parametrize("m", [2.0, 4.2])
def test_assembly_matches_reference_other_horizons(m):
    # other horizons (different layer widths, stencil radius 2 delta, slot counts)
    grid = build_grid(make_scene(nx=9, ny=10, m=m, supports={"left": SS, "bottom": SS, "top": CL},
                                 cracks=[((-0.2, -0.3), (0.3, 0.1))]))
    consts = PDConstants.of(1.0, 0.3, grid.h, grid.delta)
    fac, mu = factors(grid, "point")
    for block in BLOCKS:
        Kr = ref.reference_stiffness(grid, consts, fac, mu, block)
        assert rel_diff(assemble(grid, consts, fac, mu, block), Kr) < 1e-12


@pytest.mark.skipif("dilatation" not in inspect.signature(assemble).parameters,
                    reason="assemble(..., dilatation=False) not available in this version")
@pytest.mark.parametrize("case", ["free_inclined_crack", "mixed_inclined_crack"])
def test_bond_only_operator_matches_reference(case):
    # dilatation=False: the energy without the a theta^2 terms (reference with a = 0)
    grid, consts, fac, mu = setup(case, "point")
    for block in BLOCKS:
        Kr = ref.reference_stiffness(grid, consts, fac, mu, block, dilatation=False)
        K = assemble(grid, consts, fac, mu, block, dilatation=False)
        assert rel_diff(K, Kr) < 1e-12
        # ... and differs from the full K (out of plane the shear entries dominate max|K|: the
        # dilatation part is ~2e-4 of it here, measured)
        assert rel_diff(K, ref.reference_stiffness(grid, consts, fac, mu, block)) > 1e-5


def test_assembly_independent_of_chunking():
    # the parallel chunking is an implementation detail: one chunk and many chunks give the same K
    grid, consts, fac, mu = setup("mixed_inclined_crack", "point")
    for block in BLOCKS:
        K1 = assemble(grid, consts, fac, mu, block, nchunks=1).toarray()
        K7 = assemble(grid, consts, fac, mu, block, nchunks=7).toarray()
        assert np.array_equal(K1, K7)


def test_reference_comparison_can_fail():
    # the comparison above is sensitive: (a) one entry perturbed by 1e-9 of max|K| is detected;
    # (b) the same point factors averaged per bond (mu = 0.5 instead of 0) give a different K;
    # (c) a flipped mirror sign of theta_x in the ghost layers gives a different K.
    grid, consts, fac, mu = setup("mixed_inclined_crack", "point")
    block = "out_of_plane"
    K = assemble(grid, consts, fac, mu, block).toarray()
    Kr = ref.reference_stiffness(grid, consts, fac, mu, block)
    assert rel_diff(K, Kr) < 1e-12
    Kp = K.copy()
    i, j = 5, 17
    Kp[i, j] += 1e-9 * np.abs(K).max()
    Kp[j, i] = Kp[i, j]
    assert rel_diff(Kp, Kr) > 1e-10
    assert rel_diff(K, ref.reference_stiffness(grid, consts, fac, 0.5, block)) > 1e-6
    ghosts = np.arange(grid.n_all) >= grid.n_real
    assert (grid.rep[ghosts] >= 0).any()
    sign_saved = grid.sign.copy()
    try:
        grid.sign[ghosts, 3] *= -1.0
        Kbad = ref.reference_stiffness(grid, consts, fac, mu, block)
    finally:
        grid.sign[:] = sign_saved
    assert rel_diff(K, Kbad) > 1e-6


# --------------------------------------------------------------- 2. symmetry, rigid modes, definiteness
def rigid_modes(grid, block):
    """Rigid modes of an unsupported plate (model notes sections 1 and 6), point-major DOFs."""
    x, y = grid.points[:, 0], grid.points[:, 1]
    one, zero = np.ones_like(x), np.zeros_like(x)
    if block == "in_plane":
        modes = [(one, zero), (zero, one), (-y, x)]            # two translations, rotation
    else:
        modes = [(one, zero, zero), (y, one, zero), (x, zero, -one)]   # (w, theta_x, theta_y)
    return np.column_stack([np.column_stack(m).ravel() for m in modes])


@pytest.mark.parametrize("scheme", SCHEMES)
@pytest.mark.parametrize("case", ["free", "free_inclined_crack"])
def test_free_plate_rigid_modes_and_no_spurious_zero_modes(case, scheme):
    grid, consts, fac, mu = setup(case, scheme)
    for block in BLOCKS:
        K = assemble(grid, consts, fac, mu, block)
        Kd = K.toarray()
        # symmetric by construction (Hessian of a scalar energy): exact up to round-off
        assert np.abs(Kd - Kd.T).max() <= 1e-13 * np.abs(Kd).max()
        R = rigid_modes(grid, block)
        # K r = 0 for rigid motions (stretches and shear strains vanish identically: model notes sec. 1)
        res = np.abs(K @ R).max(axis=0) / (np.abs(Kd).max() * np.abs(R).max(axis=0))
        assert res.max() < 1e-12, (block, res)
        ev = np.linalg.eigvalsh(Kd)
        lam = ev / ev[-1]
        # exactly 3 zero eigenvalues: measured |lam_0..2| ~ 1e-16, lam_3 >= 4e-4 on these grids
        assert np.all(np.abs(lam[:3]) < 1e-11), lam[:5]
        assert lam[3] > 1e-5, lam[:5]
        # positive semi-definite although a_ip, a_b < 0 (nu < 1/3)
        assert lam[0] > -1e-11


@pytest.mark.parametrize("scheme", [s for s in ("point", "moments") if s in SCHEMES])
@pytest.mark.parametrize("nu", [-0.75, -0.6, 0.0, 0.49])
def test_semi_definite_over_admissible_poisson_ratios(nu, scheme):
    # the scene accepts nu in [-0.8, 0.5) (scene.NU_MIN); the continuum energy is positive semi-definite
    # there, so K of a free plate must be PSD with exactly the 3 rigid modes in its kernel.
    # Own measurement (8 x 9 free plate): fine down to nu = -0.75; with the point scheme the smallest
    # eigenvalue is negative from nu ~ -0.8 (in plane: -5.6e-4 lambda_max at -0.8, -8.5e-3 at -0.9),
    # the negative mode sits at the free-free corners, where the dilatation factors D are ~3.
    # The moments scheme: PSD down to nu = -0.85, negative at -0.9 (-5.9e-4 lambda_max in plane), which is
    # why pd_implicit/scene/parse.py rejects nu < -0.8 (test_scene.py); the default scheme at that bound is checked below.
    grid = build_grid(make_scene(nx=8, ny=9, nu=nu))
    consts = PDConstants.of(1.0, nu, grid.h, grid.delta)
    fac, mu = factors(grid, scheme)
    for block in BLOCKS:
        ev = np.linalg.eigvalsh(assemble(grid, consts, fac, mu, block).toarray())
        lam = ev / ev[-1]
        assert lam[0] > -1e-11 and lam[3] > 1e-6, (block, lam[:4])


@pytest.mark.parametrize("scheme", SCHEMES)
def test_positive_definite_with_supports(scheme):
    # out of plane: two opposite simply supported edges hold every rigid mode (w = a + b x + c y with
    # w = 0 on y = +-L/2 is zero); in plane: rollers on a y-edge and an x-edge (v = 0 and u = 0 there,
    # one of the mirror maps' normal components is antisymmetric, so no rigid motion survives).
    for supports, block in (({"bottom": SS, "top": SS}, "out_of_plane"),
                            ({"left": SS, "bottom": SS}, "in_plane"),
                            ({"left": SS, "bottom": SS}, "out_of_plane"),
                            ({"top": CL}, "out_of_plane"), ({"top": CL}, "in_plane")):
        grid = build_grid(make_scene(nx=6, ny=7, supports=supports))
        consts = PDConstants.of(1.0, 0.3, grid.h, grid.delta)
        fac, mu = factors(grid, scheme)
        Kd = assemble(grid, consts, fac, mu, block).toarray()
        assert np.abs(Kd - Kd.T).max() <= 1e-13 * np.abs(Kd).max()
        ev = np.linalg.eigvalsh(Kd)
        assert ev[0] > 1e-7 * ev[-1], (supports, block, ev[:3] / ev[-1])


def test_two_opposite_rollers_leave_in_plane_translation():
    # rollers on bottom and top only (v antisymmetric, u symmetric) do not hold u = const: exactly one
    # zero eigenvalue, eigenvector u = 1 (a necessary consequence of the mirror map; cannot be PD)
    grid = build_grid(make_scene(nx=6, ny=7, supports={"bottom": SS, "top": SS}))
    consts = PDConstants.of(1.0, 0.3, grid.h, grid.delta)
    fac, mu = factors(grid, "point")
    Kd = assemble(grid, consts, fac, mu, "in_plane").toarray()
    ev, vec = np.linalg.eigh(Kd)
    assert abs(ev[0]) < 1e-11 * ev[-1] and ev[1] > 1e-5 * ev[-1]
    t = np.zeros(Kd.shape[0])
    t[0::2] = 1.0
    assert abs(abs(vec[:, 0] @ t) / np.linalg.norm(t) - 1.0) < 1e-10


# --------------------------------------------------------------- mirror consistency
# mirror signs (u, v, w, theta_x, theta_y) about an edge x = const (model notes section 4):
MIRROR_X = {"symmetry": np.array([-1, 1, 1, 1, -1.0]),          # even solution: w, theta_x even
            "simply_supported": np.array([-1, 1, -1, -1, 1.0])}  # w odd, theta_x odd, theta_y even


# crack geometries of the full plate (symmetric about x = 0) and the crack given to the half plate
# (full-plate coordinates; it may stick out beyond x = 0 along its own line)
HALF_CRACKS = {
    "straight": ([((-0.3, 0.03), (0.3, 0.03))], [((-0.3, 0.03), (0.3, 0.03))]),
    # a V whose two legs are mirror images: the half plate sees one inclined leg that protrudes by
    # 0.1 in x beyond the mirrored edge; its mirror image (not its straight continuation) must count
    "inclined": ([((-0.3, -0.1), (0.0, 0.05)), ((0.0, 0.05), (0.3, -0.1))], [((-0.1, 0.1), (0.3, -0.1))]),
}


@pytest.mark.parametrize("geometry", list(HALF_CRACKS))
@pytest.mark.parametrize("kind", ["symmetry", "simply_supported"])
@pytest.mark.parametrize("scheme", SCHEMES)
def test_half_plate_with_mirror_matches_full_plate(scheme, kind, geometry):
    # Independent check of the mirror idea: a free 10 x 8 plate with a crack crossing x = 0, and the
    # right half (5 x 8) with its left edge mirrored.  For a full field that is the mirror extension
    # of a random half field, Pi_full = 2 Pi_half exactly (every plate point's family, factors and
    # displacements coincide with those of its mirror image).  The half's crack is the full crack
    # (shifted), so its part beyond the mirrored edge is the crack's own mirror image.
    nxh, ny, dx = 5, 8, 0.125
    W = 2 * nxh * dx
    full_cracks, half_cracks = HALF_CRACKS[geometry]
    full_scene = make_scene(nx=2 * nxh, ny=ny, cracks=full_cracks)
    full = build_grid(full_scene)
    if kind == "symmetry":
        half = ref.symmetric_grid(make_scene(nx=2 * nxh, ny=ny, cracks=half_cracks), ("x",))
    else:
        shifted = [((a[0] - W / 4, a[1]), (b[0] - W / 4, b[1])) for a, b in half_cracks]
        half = build_grid(make_scene(nx=nxh, ny=ny, cracks=shifted, supports={"left": SS}))
    assert half.n_real == nxh * ny
    # the half's plate points are the full plate's right half (relative positions)
    assert np.allclose(np.diff(half.x[: half.n_real], axis=0), np.diff(full.x[: full.n_real].reshape(ny, 2 * nxh, 2)[:, nxh:].reshape(-1, 2), axis=0))
    consts = PDConstants.of(1.0, 0.3, full.h, full.delta)
    ff, fm = factors(full, scheme)
    hf, hm = factors(half, scheme)
    uh = np.random.default_rng(11).standard_normal((half.n_real, 5))
    uf = np.zeros((full.n_real, 5))
    i, j = half.ij[: half.n_real, 0], half.ij[: half.n_real, 1]
    uf[j * 2 * nxh + nxh + i] = uh
    uf[j * 2 * nxh + nxh - 1 - i] = uh * MIRROR_X[kind]
    for block in BLOCKS:
        cols = list(ref.BLOCKS[block])
        a, b = uf[:, cols].ravel(), uh[:, cols].ravel()
        e_full = 0.5 * a @ (assemble(full, consts, ff, fm, block) @ a)
        e_half = 0.5 * b @ (assemble(half, consts, hf, hm, block) @ b)
        assert abs(e_full / (2 * e_half) - 1) < 1e-12, (block, e_full / (2 * e_half) - 1)


# --------------------------------------------------------------- 3. finite-difference Hessian
@pytest.mark.parametrize("case,scheme", [
    (dict(), "point"),
    (dict(supports={"left": SS, "top": CL, "bottom": SS}, cracks=[((-0.2, -0.04), (0.13, 0.17))]), "point"),
    (dict(supports={"right": SS, "bottom": CL}, cracks=[((-0.4, 0.1), (0.05, -0.12))]), "paper"),
])
def test_fd_hessian_of_direct_energy(case, scheme):
    # expected: the Hessian of the independently coded energy ref.energy (elementwise bond formulas,
    # boundary map applied by gather u_all[p] = sign[p] u[rep[p]]), by 4-point central differences.
    # Pi is quadratic, so the FD error is round-off only: ~1e-13 relative measured, 1e-9 asserted.
    grid = build_grid(make_scene(nx=5, ny=6, dx=0.125, **case))
    consts = PDConstants.of(1.0, 0.3, grid.h, grid.delta)
    fac, mu = factors(grid, scheme)
    rng = np.random.default_rng(7)
    for block in BLOCKS:
        K = assemble(grid, consts, fac, mu, block)
        n = K.shape[0]
        H = ref.fd_hessian(lambda U: ref.energy(grid, consts, fac, mu, block, U), n, h=1e-3, chunk=512)
        assert np.abs(K.toarray() - H).max() < 1e-9 * np.abs(H).max(), block
        # gradient at a random non-zero state: central difference of Pi along every DOF = K u0
        u0 = rng.standard_normal(n)
        hstep = 1e-4
        E = np.eye(n) * hstep
        grad = (ref.energy(grid, consts, fac, mu, block, u0[:, None] + E)
                - ref.energy(grid, consts, fac, mu, block, u0[:, None] - E)) / (2 * hstep)
        Ku = K @ u0
        assert np.abs(grad - Ku).max() < 1e-8 * np.abs(Ku).max()
        # Pi(u) = u^T K u / 2 exactly (no linear term, no missing factor 2)
        assert abs(ref.energy(grid, consts, fac, mu, block, u0) - 0.5 * u0 @ Ku) < 1e-12 * abs(u0 @ Ku)


def test_fd_check_can_fail():
    # a K with the shear term left out (C_s = 0) is not the Hessian of the full energy
    grid = build_grid(make_scene(nx=6, ny=6))
    consts = PDConstants.of(1.0, 0.3, grid.h, grid.delta)
    fac, mu = factors(grid, "point")
    noshear = PDConstants(consts.a_ip, consts.b_ip, consts.a_b, consts.b_b, consts.d, 0.0)
    K = assemble(grid, noshear, fac, mu, "out_of_plane")
    u0 = np.random.default_rng(3).standard_normal(K.shape[0])
    e_full = ref.energy(grid, consts, fac, mu, "out_of_plane", u0)
    assert abs(e_full - 0.5 * u0 @ (K @ u0)) > 1e-3 * abs(e_full)


def test_default_scheme_semi_definite_at_lowest_accepted_nu():
    # scene.NU_MIN = -0.8 is accepted: the default (moments) scheme must stay PSD with exactly the
    # 3 rigid modes in its kernel there (own measurement: PSD down to -0.85)
    from pd_implicit.scene import NU_MIN

    grid = build_grid(make_scene(nx=8, ny=9, nu=NU_MIN))
    consts = PDConstants.of(1.0, NU_MIN, grid.h, grid.delta)
    fac, mu, _ = surface_factors(grid)
    for block in BLOCKS:
        ev = np.linalg.eigvalsh(assemble(grid, consts, fac, mu, block).toarray())
        lam = ev / ev[-1]
        assert lam[0] > -1e-11 and lam[3] > 1e-6, (block, lam[:4])


# MIXED_EDGES at 50 x 40 points, the bottom edge supported on -0.2 <= x <= 0.3 only and the top edge free
MIXED_FINE = MIXED_EDGES.replace("spacing = 0.1\n", "spacing = 0.02\n").replace(
    'edge = "bottom"\nkind = "simply_supported"\n[[support]]\nedge = "top"\nkind = "simply_supported"\n',
    'edge = "bottom"\nkind = "simply_supported"\nfrom = -0.2\nto = 0.3\n')


@pytest.mark.parametrize("name", ["crack", "holes", "mixed"])
def test_bulk_rows_take_one_rows_count(name):
    # expected: the assembler's first pass run on every row (no shortcut), row by row; and the assembled K's nnz
    from pd_implicit.core.rows import _row_sizes_chunk
    from pd_implicit.core.stiffness import _max_slots, _row_nnz, bulk_rows, count_nonzeros
    from pd_implicit.core.system import discretize
    from pd_implicit.gallery import DEMOS
    from pd_implicit.scene import load_scene_text

    model = discretize(load_scene_text(MIXED_FINE if name == "mixed" else DEMOS[name]))
    g = model.grid
    bulk = bulk_rows(g)
    assert 0 < bulk.sum() < g.n_real
    is_real = np.zeros(g.n_all, dtype=np.bool_)
    is_real[: g.n_real] = True
    for op, nc in ((True, 3), (False, 2)):
        for dil, line in ((True, True), (True, False), (False, False)):
            if line and not op:
                continue
            got = _row_nnz(g, op, nc, is_real, dil, False, 1, line)
            full = np.zeros_like(got)
            _row_sizes_chunk(np.arange(g.n_real), 0, g.n_real, op, nc, g.n_real, g.rep, g.rep2, is_real, g.fam_ptr,
                             g.fam_j, g.fam_off, g.img_ptr, g.img, _max_slots(g), dil, line, full)
            assert np.array_equal(got, full), (op, dil, line)
    if name == "mixed":
        K = assemble(g, model.consts, model.factors, model.mu, "out_of_plane")
        assert K.nnz == count_nonzeros(g, "out_of_plane", second_order_shear=model.consts.second_order_shear)
