"""pd_implicit.linalg.multigrid: each kernel against a naive reference, the V-cycle's symmetry and positivity,
and the convergence factor over refinements."""
from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp

import pd_implicit.linalg.bsr as bsr
import pd_implicit.linalg.multigrid as mg
from pd_implicit.core.correction import surface_factors
from pd_implicit.core.grid import build_grid
from pd_implicit.core.force import MatrixFreeOperator
from pd_implicit.core.loads import load_vector
from pd_implicit.core.modes import near_nullspace
from pd_implicit.core.constants import PDConstants
from pd_implicit.core.stiffness import assemble
from pd_implicit.scene import load_scene_text
from pd_implicit.gallery import central_crack  # the seed's central crack under pressure (2 x 2 mm)


def plate(n=16, h_over_dx=8.0):
    dx = 2.0 / n
    sc = load_scene_text(central_crack(spacing=dx, thickness=h_over_dx * dx))
    g = build_grid(sc)
    fac, mu, _ = surface_factors(g)
    c = PDConstants.of(1e6, 0.3, h_over_dx * dx, g.delta)
    K = assemble(g, c, fac, mu, "out_of_plane").tocsr()
    Kp = assemble(g, c, fac, mu, "out_of_plane", dilatation=False).tocsr()
    op = MatrixFreeOperator(g, c, fac, mu, "out_of_plane")
    return g, K, Kp, op, load_vector(sc, g, "out_of_plane"), near_nullspace(g, "out_of_plane")


@pytest.fixture(scope="module")
def p16():
    return plate()


def naive_block_diag_inv(A, bs):
    A = A.toarray()
    return np.array([np.linalg.inv(A[i:i + bs, i:i + bs]) for i in range(0, A.shape[0], bs)])


def test_block_diagonal_inverse_matches_dense(p16):
    g, K, Kp, op, f, B = p16
    ref = naive_block_diag_inv(K, 3)
    got = mg._block_diag_inv(K.indptr, K.indices, K.data, 3)
    assert np.abs(got - ref).max() <= 1e-12 * np.abs(ref).max()
    Kb = mg.to_bsr(Kp, 3)
    got, found = mg._bsr_diag_inv(Kb.indptr, Kb.indices, Kb.data)
    assert found.all() and np.abs(got - naive_block_diag_inv(Kp, 3)).max() <= 1e-12 * np.abs(got).max()
    assert np.array_equal(mg.block_diag_inv(K, 3), mg._block_diag_inv(K.indptr, K.indices, K.data, 3))
    with pytest.raises(ValueError, match="whole blocks"):
        mg.block_diag_inv(K[:-1, :-1], 3)
    x = np.random.default_rng(0).standard_normal(K.shape[0])
    out = np.empty_like(x)
    mg._block_apply(ref, x, out)
    assert np.allclose(out, sla.block_diag(*ref) @ x, rtol=1e-13, atol=0)


def test_bsr_conversion_and_product(p16):
    g, K, Kp, op, f, B = p16
    # the bond-only operator has the assembler's dense 3 x 3 block layout (the fast path); K does not
    # (its w rows carry no dilatation coupling), so it takes SciPy's tobsr
    assert bsr._csr_has_dense_blocks(Kp.indptr, Kp.indices, 3)
    assert not bsr._csr_has_dense_blocks(K.indptr, K.indices, 3)
    for A in (Kp, K):
        Ab = mg.to_bsr(A, 3)
        assert Ab.format == "bsr" and Ab.blocksize == (3, 3) and abs(Ab - A).max() == 0.0
    Kb = mg.to_bsr(Kp, 3)
    x = np.random.default_rng(1).standard_normal(Kp.shape[0])
    out = np.empty_like(x)
    mg._bsr_matvec(Kb.indptr, Kb.indices, Kb.data, x, out)
    assert np.allclose(out, Kp @ x, rtol=1e-13, atol=1e-13 * np.abs(Kp @ x).max())


def test_in_place_bsr_conversion(p16):
    """The bond-only operator goes to BSR without a copy of its values (issue 17's memory): the same matrix as
    SciPy's conversion, its values in the CSR's own buffer; its diagonal-block inverses read from the BSR equal
    the CSR's; K (not dense-blocked) falls back to the copying conversion."""
    g, K, Kp, op, f, B = p16
    A = Kp.copy()
    buf = A.data.__array_interface__["data"][0]
    Ab = bsr.to_bsr_inplace(A, 3)
    assert Ab.format == "bsr" and Ab.blocksize == (3, 3) and abs(Ab - Kp).max() == 0.0
    assert Ab.data.__array_interface__["data"][0] == buf and Ab.indices.dtype == np.int32
    assert np.array_equal(mg.block_diag_inv(Ab, 3), mg.block_diag_inv(Kp, 3))
    Kb = bsr.to_bsr_inplace(K.copy(), 3)
    assert abs(Kb - K).max() == 0.0


def test_smoothed_prolongator_matches_the_sparse_formula(p16):
    # reference: P = T - (omega / rho) D^-1 A T with SciPy products on the same aggregates, T from PyAMG
    from pyamg.aggregation.tentative import fit_candidates

    g, K, Kp, op, f, B = p16
    Ab = mg.to_bsr(Kp, 3)
    P, Bc, agg = mg.prolongator(Ab, B, 3)
    npt = agg.shape[0]
    assert np.all(agg >= 0)                   # a connected PD plate: every point aggregated
    AggOp = sp.csr_matrix((np.ones(npt), agg, np.arange(npt + 1)), shape=(npt, agg.max() + 1))
    T, Bc_ref = fit_candidates(AggOp, B)
    assert np.allclose(Bc, Bc_ref)
    Dinv = sla.block_diag(*naive_block_diag_inv(Kp, 3))
    rho = mg.lanczos_max_eig(lambda x, out: np.copyto(out, Kp @ x), naive_block_diag_inv(Kp, 3), Kp.shape[0],
                             steps=mg.RHO_STEPS)
    ref = (T - (mg.PROLONGATION_OMEGA / rho) * sp.csr_matrix(Dinv) @ Kp @ T).toarray()
    assert P.blocksize == (3, B.shape[1])
    assert np.abs(P.toarray() - ref).max() <= 1e-12 * np.abs(ref).max()


def test_restriction_without_the_transpose_is_scipys_bit_for_bit(p16):
    """The V-cycle restricts with P's own arrays (no R = P^T kept: it was as large as P). Reference: SciPy's
    ``P.T.tobsr() @ x``, which the kernel reproduces in its summation order, so the bits agree."""
    g, K, Kp, op, f, B = p16
    P, _Bc, _agg = mg.prolongator(mg.to_bsr(Kp, 3), B, 3)
    x = np.random.default_rng(3).standard_normal(P.shape[0])
    out = np.full(P.shape[1], np.nan)         # the kernel must overwrite, not accumulate into, out
    mg._bsr_rmatvec(P.indptr, P.indices, P.data, x, out)
    assert np.array_equal(out, P.T.tobsr() @ x)
    assert np.allclose(out, P.toarray().T @ x, rtol=1e-12, atol=1e-12 * np.abs(out).max())


@pytest.mark.parametrize("nchunks", [1, 2, 3, 16])
def test_restriction_on_threads_is_the_serial_one_bit_for_bit(p16, nchunks):
    """The V-cycle's threaded restriction (linalg/bsr.py: a task per range of coarse columns, scanning the fine rows
    that hold them) adds the same products in the same order as the serial scatter; reference: the serial kernel
    (itself SciPy's ``P.T.tobsr() @ x`` bit for bit, above), for any number of ranges."""
    from pd_implicit.linalg import bsr

    g, K, Kp, op, f, B = p16
    P, _Bc, _agg = mg.prolongator(mg.to_bsr(Kp, 3), B, 3)
    x = np.random.default_rng(5).standard_normal(P.shape[0])
    ref = np.empty(P.shape[1])
    mg._bsr_rmatvec(P.indptr, P.indices, P.data, x, ref)
    lo, hi = bsr.transpose_row_ranges(P.indptr, P.indices, P.shape[1] // P.blocksize[1], nchunks)
    assert (hi - lo).sum() >= P.indptr.shape[0] - 1          # every row holding a block is read by some range
    out = np.full(P.shape[1], np.nan)
    bsr._rmatvec_ranges(P.indptr, P.indices, P.data, x, out, lo, hi)
    assert np.array_equal(out, ref)


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("threads", [False, True])
def test_galerkin_product_is_scipys(p16, dtype, threads, monkeypatch):
    """``P^T Kp P`` by the one-pass kernel (linalg/galerkin.py; Kp in float64 or float32, serial or on threads)
    equals SciPy's product of the same matrices (Kp's values taken to float64) to rounding, with the same block
    pattern, sorted; reference: SciPy's ``P^T (Kp P)`` and the dense ``P^T Kp P``."""
    import pd_implicit.linalg.parallel as par

    monkeypatch.setattr(par, "PARALLEL_MIN_POINTS", 0 if threads else 10**12)
    g, K, Kp, op, f, B = p16
    Ab = mg.to_bsr(Kp, 3).astype(dtype)
    P, _Bc, _agg = mg.prolongator(Ab, B, 3)
    A64 = Ab.astype(np.float64)
    whole = (P.T.tobsr() @ (A64 @ P)).tobsr(blocksize=(B.shape[1],) * 2)
    got = mg.galerkin(Ab, P)
    assert got.format == "bsr" and got.blocksize == whole.blocksize and got.shape == whole.shape
    assert got.dtype == np.float64 and got.has_sorted_indices
    b = whole.copy()
    b.sort_indices()          # (SciPy's products leave the blocks of a row in no particular order)
    assert np.array_equal(got.indptr, b.indptr) and np.array_equal(got.indices, b.indices)
    assert np.all(np.diff(got.indices.astype(np.int64))[np.diff(np.repeat(np.arange(got.indptr.size - 1),
                                                                          np.diff(got.indptr))) == 0] > 0)
    assert abs(got - whole).max() <= 1e-14 * abs(whole).max()
    dense = P.toarray().T @ A64.toarray() @ P.toarray()
    assert np.abs(got.toarray() - dense).max() <= 1e-12 * np.abs(dense).max()


def test_tentative_prolongator_is_pyamgs_bit_for_bit():
    # reference: PyAMG's fit_candidates (whose C++ kernel _tentative calls without T's BSR copies), on a random
    # aggregation with points in no aggregate and candidates given by a callable
    from pyamg.aggregation.tentative import fit_candidates

    rng = np.random.default_rng(1)
    npt, bs, nc, nagg = 500, 3, 6, 60
    agg = rng.integers(0, nagg, npt)
    agg[::37] = -1
    rows = np.flatnonzero(agg >= 0)
    AggOp = sp.csr_matrix((np.ones(rows.size), (rows, agg[rows])), shape=(npt, nagg))
    B = rng.standard_normal((npt * bs, nc))
    T, Bc = fit_candidates(AggOp, B)
    T = T.tobsr(blocksize=(bs, nc))
    ref = np.zeros((npt, bs, nc))
    ref[np.repeat(np.arange(npt), np.diff(T.indptr))] = T.data
    Tblk, Bc2 = mg._tentative(AggOp, lambda: B, bs)
    assert np.array_equal(Tblk, ref) and np.array_equal(Bc2, Bc)
    with pytest.raises(ValueError, match="does not fit"):
        mg._tentative(AggOp, B[:-1], bs)


def test_float32_operator_gives_the_float64_prolongator_rounded(p16):
    """Issue 30: on a float32 operator P is stored in float32, rounded once from the float64 computation; reference:
    the prolongator of the same (rounded) values held in float64, whose products are the same (a float32 value times
    a float64 one is formed in float64 either way).  The V-cycle with it stays symmetric positive definite (P and P^T
    applied from the same values, float64 sums) and its in-place matvec is bit for bit the allocating one."""
    g, K, Kp, op, f, B = p16
    A32 = mg.to_bsr(Kp, 3).astype(np.float32)
    P32, Bc32, _ = mg.prolongator(A32, B, 3)
    P64, Bc64, _ = mg.prolongator(A32.astype(np.float64), B, 3)
    assert P32.dtype == np.float32 and P64.dtype == np.float64
    assert np.array_equal(P32.indptr, P64.indptr) and np.array_equal(P32.indices, P64.indices)
    assert np.array_equal(P32.data, P64.data.astype(np.float32)) and np.array_equal(Bc32, Bc64)
    M = mg.build(K, A32, B, 3)
    assert M.P.dtype == np.float32
    Md = np.column_stack([M.matvec(e) for e in np.eye(K.shape[0])])
    assert np.abs(Md - Md.T).max() <= 1e-12 * np.abs(Md).max()
    assert np.linalg.eigvalsh(0.5 * (Md + Md.T)).min() > 0
    x = np.random.default_rng(5).standard_normal(K.shape[0])
    out = np.full_like(x, np.nan)
    assert M.matvec(x, out=out) is out and np.array_equal(out, M.matvec(x))
    e = np.random.default_rng(6).standard_normal(P32.shape[1])
    got = np.empty(P32.shape[0])
    mg._bsr_matvec(P32.indptr, P32.indices, P32.data, e, got)      # the V-cycle's P e (SciPy's order)
    assert np.array_equal(got, P32.astype(np.float64) @ e)


def test_prolongator_kernels_skip_unaggregated_points(p16):
    # points with agg < 0 contribute no column and get a zero tentative row; reference: the same
    # formula with SciPy products (T's rows of those points zero)
    g, K, Kp, op, f, B = p16
    Ab = mg.to_bsr(Kp, 3)
    npt = Ab.shape[0] // 3
    agg = (np.arange(npt) // 7).astype(np.int64)
    agg[::5] = -1
    nagg = agg.max() + 1
    rng = np.random.default_rng(4)
    Tblk = rng.standard_normal((npt, 3, 2))
    Tblk[agg < 0] = 0.0
    Dinv = naive_block_diag_inv(Kp, 3)
    cnt = mg._prolongator_count(Ab.indptr, Ab.indices, agg)
    pptr = np.concatenate(([0], np.cumsum(cnt)))
    pcol = np.empty(pptr[-1], dtype=np.int64)
    pdat = np.empty((pptr[-1], 3, 2))
    mg._prolongator_fill(Ab.indptr, Ab.indices, Ab.data, agg, Tblk, Dinv, 0.7, pptr, pcol, pdat)
    P = sp.bsr_matrix((pdat, pcol, pptr), shape=(3 * npt, 2 * nagg)).toarray()
    T = np.zeros((3 * npt, 2 * nagg))
    for i in np.flatnonzero(agg >= 0):
        T[3 * i:3 * i + 3, 2 * agg[i]:2 * agg[i] + 2] = Tblk[i]
    ref = T - 0.7 * sla.block_diag(*Dinv) @ (Kp.toarray() @ T)
    assert np.abs(P - ref).max() <= 1e-12 * np.abs(ref).max()


def test_lanczos_estimate_is_a_close_lower_bound(p16):
    # the exact largest eigenvalue of D^-1 K from the dense generalized problem K x = lambda D x
    g, K, Kp, op, f, B = p16
    Dinv = naive_block_diag_inv(K, 3)
    D = sla.block_diag(*[np.linalg.inv(b) for b in Dinv])
    exact = sla.eigh(K.toarray(), D, eigvals_only=True)[-1]
    est = mg.lanczos_max_eig(mg.as_apply(K), Dinv, K.shape[0])
    # Lanczos converges to the extreme eigenvalue from below; with 10 steps it is within the
    # Chebyshev safety factor (1.1) of it (measured 1.4625 against 1.4828, 1.4 % low)
    assert est <= exact * (1 + 1e-10) and est >= exact / mg.CHEBYSHEV_SAFETY


def test_vcycle_matrix_is_symmetric_positive_definite(p16):
    # the whole preconditioner as a dense matrix (768 DOFs): symmetric to rounding, all eigenvalues > 0
    g, K, Kp, op, f, B = p16
    M = mg.build(K, Kp, B, 3)
    Md = np.column_stack([M.matvec(e) for e in np.eye(K.shape[0])])
    assert np.abs(Md - Md.T).max() <= 1e-12 * np.abs(Md).max()
    assert np.linalg.eigvalsh(0.5 * (Md + Md.T)).min() > 0


@pytest.mark.parametrize("degree, pyamg_levels", [(1, False), (2, False), (1, True), (2, True)])
def test_vcycle_is_symmetric_positive_definite(p16, degree, pyamg_levels, monkeypatch):
    # pyamg_levels: the coarse operator goes to PyAMG's hierarchy (Gauss-Seidel levels, as on the
    # production grids) instead of being factorized
    g, K, Kp, op, f, B = p16 if not pyamg_levels else plate(40)
    if pyamg_levels:
        monkeypatch.setattr(mg, "COARSE_DIRECT_MAX_DOFS", 50)
    M = mg.build(K, Kp, B, 3, degree=degree, coarse_kwargs={"max_coarse": 10} if pyamg_levels else None)
    if pyamg_levels:
        assert len(M.coarse_levels) >= 2      # PyAMG built at least one level below the coarse operator
    rng = np.random.default_rng(2)
    x, y = rng.standard_normal((2, K.shape[0]))
    Mx, My = M.matvec(x), M.matvec(y)
    # y.M x = x.M y to rounding (a nonsymmetric cycle would differ at O(1)), and x.M x > 0
    assert abs(y @ Mx - x @ My) <= 1e-10 * np.sqrt((x @ Mx) * (y @ My))
    assert x @ Mx > 0 and y @ My > 0
    # linear: M(2x + y) = 2Mx + My
    assert np.allclose(M.matvec(2 * x + y), 2 * Mx + My, rtol=1e-10, atol=1e-10 * np.abs(Mx).max())


def test_matrix_free_and_assembled_fine_levels_agree(p16):
    g, K, Kp, op, f, B = p16
    Dinv = mg._block_diag_inv(K.indptr, K.indices, K.data, 3)
    Ma = mg.build(K, Kp, B, 3)
    Mm = mg.build(op, Kp, B, 3, Dinv=Dinv)
    r = np.random.default_rng(3).standard_normal(K.shape[0])
    # same operator, same Lanczos start vector: the cycles agree to rounding
    assert np.allclose(Mm.matvec(r), Ma.matvec(r), rtol=1e-9, atol=1e-9 * np.abs(Ma.matvec(r)).max())
    with pytest.raises(ValueError, match="Dinv"):
        mg.build(op, Kp, B, 3)


def test_pcg_solves_and_reports_the_recurrence_residual(p16):
    g, K, Kp, op, f, B = p16
    M = mg.build(K, Kp, B, 3)
    x, hist = mg.pcg(mg.as_apply(K), f, M, 1e-10, 200)
    ref = sp.linalg.spsolve(K.tocsc(), f)
    assert hist[0] == 1.0 and hist[-1] <= 1e-10
    # K SPD with cond(K) = 253 here (numpy.linalg.cond): a 1e-10 residual bounds the relative error by 2.5e-8
    assert np.linalg.norm(x - ref) / np.linalg.norm(ref) < 5e-8
    assert np.linalg.norm(f - K @ x) / np.linalg.norm(f) < 1e-9
    # a warm start at the answer stops at once
    x2, hist2 = mg.pcg(mg.as_apply(K), f, M, 1e-8, 200, x0=ref)
    assert len(hist2) == 1 and np.array_equal(x2, ref)


def test_convergence_factor_does_not_grow_with_refinement():
    # multigrid's defining property, asserted PyAMG-style from the residual histories: the mean
    # convergence factor of CG + pd-sa on the thick plate (h/dx = 8) over three refinements.
    # Measured: 0.242 / 0.249 / 0.279 at 20^2 / 40^2 / 80^2 (14 / 14 / 15 iterations); unpreconditioned CG
    # on the same systems: 0.78 / 0.93 / 0.98 (73 / 240 / 800 iterations), the growth multigrid removes.
    factors = []
    for n in (20, 40, 80):
        g, K, Kp, op, f, B = plate(n)
        Dinv = mg._block_diag_inv(K.indptr, K.indices, K.data, 3)
        M = mg.build(op, Kp, B, 3, Dinv=Dinv)
        x, hist = mg.pcg(mg.as_apply(op), f, M, 1e-8, 200)
        assert hist[-1] <= 1e-8
        factors.append((hist[-1] / hist[0]) ** (1.0 / (len(hist) - 1)))
    assert max(factors) < 0.4, factors
    assert factors[-1] <= factors[0] + 0.05, factors
