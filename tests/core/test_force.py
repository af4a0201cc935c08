"""The matrix-free internal force equals the assembled Hessian times u (same energy, same P), and its |K| x,
Gerschgorin row sums and rows are the assembled K's.

Expected values: the assembled K of ``pd_implicit.core.stiffness`` (itself checked against an independent
NumPy energy in test_operator.py).  Both are exact for this quadratic energy, so K u and the
matrix-free gradient agree to rounding: the brief asks for 1e-12 relative on random u.
"""
from __future__ import annotations

import numpy as np
import pytest

from pd_implicit.core.correction import surface_factors
from pd_implicit.core.grid import build_grid
from pd_implicit.core.force import MatrixFreeOperator, internal_force
from pd_implicit.linalg.constraints import ReducedOperator
from pd_implicit.linalg.operators import abs_rowsum
from pd_implicit.core.constants import PDConstants
from pd_implicit.core.stiffness import assemble
from pd_implicit.scene import load_scene_text
from pd_implicit.gallery import central_crack

from conftest import MIXED_EDGES as MIXED  # noqa: E402  (every kind of edge, two cracks)

FREE = """
[plate]
width = 0.6
length = 0.5
thickness = 0.2
[material]
E = 2.0e5
nu = 0.25
[discretization]
spacing = 0.1
[[load]]
kind = "edge_moment"
edge = "left"
value = 1.0
[[load]]
kind = "edge_moment"
edge = "right"
value = 1.0
"""


def _setup(text, scheme="point", enabled=True):
    scene = load_scene_text(text)
    grid = build_grid(scene)
    fac, mu, _ = surface_factors(grid, scheme=scheme, enabled=enabled)
    consts = PDConstants.of(scene.material.E, scene.material.nu, scene.plate.thickness, grid.delta)
    return grid, consts, fac, mu


@pytest.mark.parametrize("text", [MIXED, FREE], ids=["mixed_edges_cracks", "free_plate"])
@pytest.mark.parametrize("scheme", ["point", "paper", "moments", "none"])
@pytest.mark.parametrize("block", ["in_plane", "out_of_plane"])
def test_matrix_free_equals_K_times_u(text, scheme, block):
    grid, consts, fac, mu = _setup(text, scheme if scheme != "none" else "point", enabled=scheme != "none")
    K = assemble(grid, consts, fac, mu, block)
    op = MatrixFreeOperator(grid, consts, fac, mu, block)
    rng = np.random.default_rng(7)
    for _ in range(3):
        u = rng.standard_normal(K.shape[0])
        ref = K @ u
        got = op.matvec(u)
        assert np.linalg.norm(got - ref) <= 1e-12 * np.linalg.norm(ref)
    # 2-D input keeps its shape; the one-shot wrapper gives the same
    u2 = u.reshape(grid.n_real, -1)
    assert op.matvec(u2).shape == u2.shape
    np.testing.assert_array_equal(internal_force(grid, consts, fac, mu, block, u), op.matvec(u))


def test_mu_zero_asymmetry_matters():
    # With point factors (mu = 0) the factor of bond k-j differs between k's and j's energy near edges.
    # A kernel that used one end's factor for both would still be exact in the bulk; this checks the
    # test scene really has such bonds (so the equality above is a real test of the per-end bookkeeping).
    grid, consts, fac, mu = _setup(MIXED)
    assert mu == 0.0
    k = np.repeat(np.arange(grid.n_all), np.diff(grid.fam_ptr))[: grid.fam_ptr[grid.n_real]]
    j = grid.fam_j[: grid.fam_ptr[grid.n_real]]
    assert np.max(np.abs(fac[k, 2] - fac[j, 2])) > 1e-3


def test_reduced_operator_and_rowsum():
    grid, consts, fac, mu = _setup(FREE)
    K = assemble(grid, consts, fac, mu, "out_of_plane")
    op = MatrixFreeOperator(grid, consts, fac, mu, "out_of_plane")
    keep = np.setdiff1d(np.arange(K.shape[0]), [0, 7, 20])
    u = np.random.default_rng(1).standard_normal(keep.size)
    ref = K[keep][:, keep] @ u
    got = ReducedOperator(op, keep).matvec(u)
    assert np.linalg.norm(got - ref) <= 1e-12 * np.linalg.norm(ref)
    # Gerschgorin sums (no K assembled by the operator): equal to the |K| row sums computed densely
    dense = np.abs(K.toarray()).sum(axis=1)
    np.testing.assert_allclose(op.diag_abs_rowsum(), dense, rtol=1e-14)
    np.testing.assert_allclose(abs_rowsum(K), dense, rtol=1e-14)
    dense_r = np.abs(K[keep][:, keep].toarray()).sum(axis=1)
    np.testing.assert_allclose(ReducedOperator(op, keep).diag_abs_rowsum(), dense_r, rtol=1e-14)


# scenes for the matrix-free |K| (issue 17): every one solved as the pipeline builds it (BlockSystem), both
# blocks; (scene text, symmetry)
_HALF_TURN = """
[plate]
width = 2.0
length = 2.0
thickness = 0.2
[material]
E = 1000.0
nu = 0.3
[discretization]
spacing = 0.1
[[crack]]
start = [-0.5, -0.2]
end = [0.5, 0.2]
[[hole]]
shape = "circle"
center = [0.45, 0.35]
radius = 0.2
[[hole]]
shape = "circle"
center = [-0.45, -0.35]
radius = 0.2
[[support]]
edge = "left"
kind = "clamped"
from = -0.5
to = 0.8
[[support]]
edge = "right"
kind = "clamped"
from = -0.8
to = 0.5
[[support]]
kind = "point"
at = [0.3, -0.6]
[[support]]
kind = "point"
at = [-0.3, 0.6]
[[load]]
kind = "pressure"
value = 1.0
[[load]]
kind = "edge_traction"
edge = "top"
value = 5.0
[[load]]
kind = "edge_traction"
edge = "bottom"
value = 5.0
"""


def _abs_scenes():
    from pd_implicit.gallery import HOLES_SCENE, central_crack

    return {
        "mixed_edges_cracks": (MIXED, False),
        "free_plate": (FREE, False),
        # three holes, a crack from one, a patch load, partial and point supports (w pinned in K)
        "holes_point_supports": (HOLES_SCENE.replace("spacing = 0.0125", "spacing = 0.05"), False),
        "quarter_mirror_planes": (central_crack(spacing=0.1, thickness=0.5), True),
        # the half-turn: an inclined crack, two holes, partly clamped edges, point supports
        "half_turn": (_HALF_TURN, True),
    }


@pytest.mark.parametrize("name", list(_abs_scenes()))
@pytest.mark.parametrize("block", ["in_plane", "out_of_plane"])
def test_matrix_free_abs_row_sums_are_the_assembled_K_s(name, block):
    """ADR's Gerschgorin mass without K (issue 17).  Expected values: independent computation, the assembled K
    (SciPy: ``abs(K).sum(axis=1)``, ``abs(K) @ x``, ``K[keep][:, keep]``, ``K[rows]``).  Bit for bit, not just
    to rounding: the kernel sums the entries of each row per column exactly as the assembler does (two-bond
    paths through the dilatations and the ghost images summed before the abs), then adds the row in NumPy's
    pairwise order; ADR's adaptive damping amplifies a rounding change of the mass to a different step count
    (measured: 184 -> 197 steps for a 1e-15 change on a 10 x 10 plate), so the same bits keep its results."""
    from pd_implicit.core.system import block_system, discretize
    from pd_implicit.linalg.constraints import PinnedOperator, operator_rows, pinned_matrix

    text, symmetry = _abs_scenes()[name]
    model = discretize(load_scene_text(text), symmetry=symmetry)
    assert bool(model.symmetry) == symmetry
    s = block_system(model, block)
    op = s.operator()             # pinned at the point supports (out of plane) like s.K
    assert isinstance(op, PinnedOperator) == (s.fixed is not None)
    K = s.K
    n = K.shape[0]
    assert np.array_equal(op.diag_abs_rowsum(), np.asarray(abs(K).sum(axis=1)).ravel())
    assert np.array_equal(op.diag_abs_rowsum(), abs_rowsum(K))
    x = np.random.default_rng(3).random(n)
    assert np.array_equal(op.abs_matvec(x), abs(K) @ x)
    # the reduced system of a pinned free plate (DOFs removed) and its removed rows
    pins = np.array([1, n // 2, n - 2])
    keep = np.setdiff1d(np.arange(n), pins)
    red = ReducedOperator(op, keep)
    assert np.array_equal(red.diag_abs_rowsum(), abs_rowsum(K[keep][:, keep]))
    assert np.array_equal(red.abs_matvec(x[keep]), abs(K[keep][:, keep]) @ x[keep])
    rows, ref = operator_rows(op, pins, keep), K[pins][:, keep].tocsr()
    assert rows.shape == ref.shape and abs(rows - ref).max() <= 1e-13 * abs(ref).max()
    # pinned again at those DOFs (a pinned operator inside a pinned one) is the pinned matrix's
    assert np.array_equal(PinnedOperator(op, pins).diag_abs_rowsum(), abs_rowsum(pinned_matrix(K, pins)))
    if s.fixed is None:
        # the assembler's own rows, entries and pattern (the pinned rows of a free plate's reduced system)
        sel = np.array([0, n // 3, n - 1])
        got, want = op.rows(sel), K[sel].tocsr()
        assert np.array_equal(got.indptr, want.indptr) and np.array_equal(got.indices, want.indices)
        assert np.array_equal(got.data, want.data)
        assert np.array_equal(operator_rows(op, pins, keep).toarray(), K[pins][:, keep].toarray())


def test_pairwise_row_sum_is_numpys():
    # the order the row sums are added in: expected values from NumPy itself (np.add.reduceat, what SciPy's
    # abs(K).sum(axis=1) calls), for lengths across the 8-term, 128-term and halving branches
    from pd_implicit.core.rows import _pairwise

    rng = np.random.default_rng(5)
    stacks = (np.empty(64, np.int64), np.empty(64, np.int64), np.empty(64), np.empty(64, np.int64))
    for n in [1, 2, 7, 8, 9, 15, 16, 17, 127, 128, 129, 130, 255, 256, 257, 263, 1000, 1083, 5000]:
        a = rng.random(n) * 10.0 ** rng.uniform(-6, 6, n)
        assert a[0] + _pairwise(a, 1, n - 1, *stacks) == np.add.reduceat(a, [0])[0], n


def test_validation_errors():
    grid, consts, fac, mu = _setup(FREE)
    with pytest.raises(ValueError, match="block"):
        MatrixFreeOperator(grid, consts, fac, mu, "bending")
    with pytest.raises(ValueError, match="fac"):
        MatrixFreeOperator(grid, consts, fac[:-1], mu, "in_plane")
    op = MatrixFreeOperator(grid, consts, fac, mu, "in_plane")
    with pytest.raises(ValueError, match="entries"):
        op.matvec(np.zeros(5))


def test_pinned_matrix_and_operator_match_the_reduced_system():
    # pinning = deleting the DOFs (the reduced system K[keep][:, keep]) with the identity in their place:
    # the pinned system's solution restricted to keep is the reduced one's, and the pinned operator
    # equals the pinned matrix (independent computation: SciPy slicing and spsolve)
    import scipy.sparse.linalg as spla

    from pd_implicit.linalg.constraints import PinnedOperator, pinned_matrix

    sc = load_scene_text(central_crack(spacing=0.2, thickness=0.5))
    g = build_grid(sc)
    fac, mu, _ = surface_factors(g)
    c = PDConstants.of(1e6, 0.3, 0.5, g.delta)
    K = assemble(g, c, fac, mu, "out_of_plane").tocsr()
    pins = np.array([0, 5, 31])
    keep = np.setdiff1d(np.arange(K.shape[0]), pins)
    Kpin = pinned_matrix(K, pins)
    assert Kpin.nnz == K.nnz and abs(K - assemble(g, c, fac, mu, "out_of_plane")).max() == 0  # K untouched
    dense = Kpin.toarray()
    assert np.array_equal(dense[np.ix_(keep, keep)], K.toarray()[np.ix_(keep, keep)])
    assert np.array_equal(dense[pins], np.eye(K.shape[0])[pins]) and np.array_equal(dense[:, pins], np.eye(K.shape[0])[:, pins])
    f = np.random.default_rng(0).standard_normal(K.shape[0])
    f[pins] = 0.0
    u = spla.spsolve(Kpin.tocsc(), f)
    ur = spla.spsolve(K[keep][:, keep].tocsc(), f[keep])
    assert np.allclose(u[keep], ur, rtol=1e-10, atol=1e-12 * np.abs(ur).max()) and np.all(u[pins] == 0)
    op = PinnedOperator(MatrixFreeOperator(g, c, fac, mu, "out_of_plane"), pins)
    x = np.random.default_rng(1).standard_normal(K.shape[0])
    out = np.empty_like(x)
    assert np.allclose(op.matvec(x), Kpin @ x, rtol=1e-12, atol=1e-12 * np.abs(Kpin @ x).max())
    assert np.allclose(op.matvec(x, out=out), Kpin @ x, rtol=1e-12, atol=1e-12 * np.abs(Kpin @ x).max())
    y = x.copy()
    op.matvec(y, out=y)                      # in place (out aliases x): the same answer
    assert np.allclose(y, Kpin @ x, rtol=1e-12, atol=1e-12 * np.abs(Kpin @ x).max())
    # a pinned DOF without a stored diagonal entry is refused, not silently left singular
    Kbad = K.tolil()
    Kbad[5, 5] = 0.0
    Kbad = Kbad.tocsr()
    Kbad.eliminate_zeros()
    with pytest.raises(ValueError, match="diagonal"):
        pinned_matrix(Kbad, pins)
    pinned_matrix(Kbad, np.array([0, 31]))    # the other pins still have theirs


def _full_coefficients(grid, consts, fac, mu, block):
    """Every bond's coefficients, one row a bond (the table before :func:`coefficient_patterns`)."""
    from pd_implicit.core.energy import _bond_coefficients_rows
    from pd_implicit.core.stiffness import kernel_mu, shear_opposites

    a, b, d, cs = consts.block(block)
    coef = np.zeros((grid.fam_j.shape[0], 4))
    _bond_coefficients_rows(0, grid.n_all, block == "out_of_plane", grid.n_real, grid.fam_ptr, grid.fam_j,
                            grid.fam_off, grid.off_xi, grid.off_c, grid.off_s, grid.off_vol, fac, kernel_mu(fac, mu),
                            d, b, cs, grid.area, shear_opposites(grid, consts, block).size > 0, 0, coef)
    return coef


@pytest.mark.parametrize("text, shared",
                         [(MIXED, True), (FREE, False), (central_crack(spacing=0.1, thickness=0.5), True)], ids=["mixed_edges_cracks", "free_plate", "central_crack"])
def test_coefficient_patterns_hold_every_bonds_coefficients(text, shared):
    # expected: the per-bond rows themselves (bit for bit) and, for the row count, a naive dedupe by the rows' bytes
    from pd_implicit.core.internal_force import _pattern_table, coefficient_patterns

    grid, consts, fac, mu = _setup(text, "moments")
    coef = _full_coefficients(grid, consts, fac, mu, "out_of_plane")
    lens = np.diff(grid.fam_ptr)
    naive = {coef[grid.fam_ptr[k]:grid.fam_ptr[k + 1]].tobytes(): n for k, n in enumerate(lens)}
    asked = []

    def coef_of(lo, hi):
        asked.append((lo, hi))
        return coef[grid.fam_ptr[lo]:grid.fam_ptr[hi]]

    for chunk in (7, 64, grid.n_all):       # blocks of points merged into one table, or all at once
        asked.clear()
        cptr, table = coefficient_patterns(grid.fam_ptr, coef_of, chunk=chunk)
        assert asked[0][0] == 0 and asked[-1][1] == grid.n_all and max(hi - lo for lo, hi in asked) <= chunk
        rows = np.concatenate([cptr[k] + np.arange(n) for k, n in enumerate(lens)])
        assert np.array_equal(table[rows].view(np.uint64), coef.view(np.uint64))
        assert table.shape[0] == sum(naive.values())
    assert (table.shape[0] < coef.shape[0]) == shared      # the 6 x 5 free plate has no two points alike
    # every point told that point 0 is the first of its hash (all hashes colliding): the rows are still exact
    cp2 = np.zeros_like(cptr)
    t2 = _pattern_table(grid.fam_ptr, coef.view(np.uint64), np.zeros(grid.n_all, dtype=np.int64), coef, cp2)
    rows2 = np.concatenate([cp2[k] + np.arange(n) for k, n in enumerate(lens)])
    assert np.array_equal(t2[rows2].view(np.uint64), coef.view(np.uint64))


def test_matrix_free_product_is_unchanged_by_the_patterns():
    # expected: the same kernel reading every bond's own row (cptr = fam_ptr, the full table), bit for bit
    from pd_implicit.core.internal_force import _internal_force_serial

    grid, consts, fac, mu = _setup(MIXED, "moments")
    op = MatrixFreeOperator(grid, consts, fac, mu, "out_of_plane")
    coef = _full_coefficients(grid, consts, fac, mu, "out_of_plane")
    u = np.random.default_rng(3).standard_normal(op.shape[0])
    got = op.matvec(u)
    ref = np.empty((grid.n_real, 3))
    g = grid
    _internal_force_serial(True, u.reshape(g.n_real, 3), op._alpha, g.n_real, g.rep, op._sgn, g.rep2, op._sgn2,
                           g.fam_ptr, g.fam_j, g.fam_off, 1.0 / g.off_xi, g.off_c, g.off_s, coef,
                           np.ascontiguousarray(g.fam_ptr[:-1]), op._opp, op._c2, g.img_ptr, g.img,
                           np.zeros_like(op._ua), np.zeros_like(op._th), np.zeros_like(op._sig), op._col, op._has,
                           op._full, ref)
    assert np.array_equal(got, ref.ravel())


def test_smoother_is_the_trapezoid_strains_operator():
    # expected: the operator built with shear_second_difference = 0 (the trapezoid strain), bit for bit
    import dataclasses
    from pd_implicit.linalg.constraints import PinnedOperator, op_smoother

    grid, consts, fac, mu = _setup(MIXED, "moments")
    assert consts.second_order_shear
    op = MatrixFreeOperator(grid, consts, fac, mu, "out_of_plane")
    trap = MatrixFreeOperator(grid, dataclasses.replace(consts, shear_second_difference=0.0), fac, mu, "out_of_plane")
    u = np.random.default_rng(4).standard_normal(op.shape[0])
    sm = op.smoother()
    assert sm is op.smoother() and op_smoother(op) is sm and trap.smoother() is trap
    assert np.array_equal(sm.matvec(u), trap.matvec(u)) and not np.array_equal(op.matvec(u), trap.matvec(u))
    inp = MatrixFreeOperator(grid, consts, fac, mu, "in_plane")
    assert inp.smoother() is inp                 # no shear in plane
    pins = np.array([0, 5, 31])
    pop = PinnedOperator(op, pins)
    assert np.array_equal(pop.smoother().matvec(u), PinnedOperator(trap, pins).matvec(u))
    assert PinnedOperator(trap, pins).smoother().op is trap
    assert op._coef.nbytes < 8 * 4 * grid.fam_j.shape[0]      # fewer rows than bonds (patterns shared)
    assert op.memory_bytes >= op._coef.nbytes + op._sig.nbytes
