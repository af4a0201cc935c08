"""Smoothed-aggregation multigrid whose finest level is applied matrix-free, and the CG that uses it.

Why not PyAMG alone: on the seed's plate (160 x 160, 76,800 out-of-plane DOFs) one ``K u`` streams 200 MB
of CSR matrix (25 ms, and no faster with a two-thread Numba product), while the matrix-free internal force
(:mod:`pd_implicit.core.force`, two Numba threads) takes 7-13 ms; PyAMG's V-cycle (symmetric block
Gauss-Seidel on the finest level, single-threaded) took 156 ms.  Here the finest level is smoothed with
a Chebyshev polynomial in ``D^-1 K`` (``D``: K's nodal ``nc x nc`` diagonal blocks), which needs only
products with K, so the finest level of one V-cycle costs ``2 * degree`` matrix-free products.
The coarse levels are PyAMG's (they are 5 % of the work).  The smoothing operator may be a cheaper one
spectrally close to K (:func:`pd_implicit.linalg.constraints.op_smoother`: a second-order-strain K is smoothed with
the trapezoid strain's, :meth:`pd_implicit.core.force.MatrixFreeOperator.smoother`); the V-cycle is then that
operator's, still symmetric positive definite, and CG's products stay K's.

Setup (:func:`build`), on the bond-only operator ``Kp`` (spectrally close to K, half its nonzeros):

1. aggregation: PyAMG's standard aggregation of the point graph of ``Kp`` (strength threshold 0: in a
   PD family every bond is strong);
2. tentative prolongator ``T`` from the near-nullspace ``B`` (PyAMG ``fit_candidates``);
3. prolongator ``P = T - (omega / rho) D_p^-1 Kp T`` (one Jacobi step, ``omega = 4/3``,
   ``rho ~ lambda_max(D_p^-1 Kp)`` from a few Lanczos steps) by a Numba kernel that exploits that ``T``
   has one block per point row;
4. Galerkin coarse operator ``P^T Kp P`` and PyAMG smoothed aggregation below it.

PyAMG's own Jacobi-smoothed setup spent 0.66 s of its 0.8-1.6 s in an Arnoldi estimate of ``rho``
(60 products) and converted Kp to BSR (0.15-0.3 s); both are avoided here.

The V-cycle is symmetric by construction (the same Chebyshev polynomial before and after, Galerkin coarse
operators, symmetric Gauss-Seidel below) and positive definite as long as the smoother contracts, i.e.
``lambda_max(D^-1 K) < hi + lo``: with degree 1 that holds if the Lanczos estimate is less than 21 % low
(10 steps were 1.4-1.7 % low, tests/linalg/test_multigrid.py); :func:`pcg` stops if ``r . M r <= 0`` all the
same, and the caller checks the true residual.

Kernels take arrays and fill arrays; :class:`VCycle` and :func:`pcg` orchestrate.
"""
from __future__ import annotations

import numba as nb
import numpy as np
import scipy.sparse as sp

from .sorting import argsort_distinct
from .parallel import n_chunks, use_threads
from .bsr import _csr, _rmatvec_ranges, to_bsr, transpose_row_ranges
from .operators import as_apply

#: Jacobi weight of the prolongation smoothing (``omega / rho(D^-1 A)``, PyAMG's default 4/3)
PROLONGATION_OMEGA = 4.0 / 3.0
#: Chebyshev smoothing interval ``[hi / RATIO, hi]`` of ``D^-1 K``, ``hi = SAFETY * lambda_max`` (estimated);
#: degree 1 is damped block Jacobi with weight ``2 / (hi + lo) = 1.65 / lambda_max``
CHEBYSHEV_RATIO = 10.0
CHEBYSHEV_SAFETY = 1.1
#: Lanczos steps of the ``lambda_max`` estimates (10 steps: within 2 % of a 30-step estimate on the
#: seed's plate, which the safety factor covers)
LANCZOS_STEPS = 10
#: a coarse operator up to this many DOFs is factorized (SuperLU); above, PyAMG builds the levels below it
COARSE_DIRECT_MAX_DOFS = 500
#: Lanczos steps of ``rho(D_p^-1 Kp)``, used for the prolongation weight only.  Measured on ``D^-1 K`` (whose
#: spectrum is close: 10 steps gave 1.455 for it and 1.463 for ``D_p^-1 Kp``): 6 steps were 7.6 % low on the
#: seed's plate (1.369 against 1.481), i.e. an effective omega of 1.44 instead of 4/3,
#: which converges the same (15 iterations for omega 4/3 ... 1.6 at 160 x 160, h/dx = 8; 15 / 26 / 94
#: iterations at h/dx = 8 / 2 / 0.5 with 6 steps against 15 / 26 / 91 with 10)
RHO_STEPS = 6


# ---------------------------------------------------------------------------------------------- kernels
@nb.njit(cache=True)
def _dot(a, b):
    """``a . b`` in one serial loop.  CG's dot products go through this instead of BLAS: OpenBLAS's ``ddot`` on its
    own threads, between two threaded Numba products, cost 2 ms a call on the shared 2-core machine (77 calls,
    0.15 s of a 0.64 s growth-step solve at 19,200 DOFs; with one BLAS thread the solve took 0.23 s,
    docs/performance.md "Crack growth"); a serial loop over 10^4-10^6 entries takes microseconds to a millisecond.
    (:func:`lanczos_max_eig` keeps NumPy's: its 30 products are set-up cost, and its estimate is kept bit for bit --
    LOBPCG on the free in-plane plate of tests/linalg/test_spectrum.py stops converging when it moves by 1 ulp.)"""
    s = 0.0
    for i in range(a.shape[0]):
        s += a[i] * b[i]
    return s


def norm2(a) -> float:
    """The 2-norm of a vector by :func:`_dot` (no BLAS threads; any other input: NumPy's)."""
    a = np.ravel(a)
    if a.dtype != np.float64:
        return float(np.linalg.norm(a))
    return float(np.sqrt(_dot(a, a)))

@nb.njit(cache=True, parallel=True)
def _block_diag_inv(indptr, indices, data, bs):
    """Inverses of the ``bs x bs`` diagonal blocks of a CSR matrix with sorted column indices
    (point-major DOFs)."""
    npt = (indptr.shape[0] - 1) // bs
    out = np.zeros((npt, bs, bs))
    for i in nb.prange(npt):
        blk = np.zeros((bs, bs))
        for a in range(bs):
            r = i * bs + a
            lo = indptr[r]
            k = lo + np.searchsorted(indices[lo:indptr[r + 1]], i * bs)
            while k < indptr[r + 1] and indices[k] < (i + 1) * bs:
                blk[a, indices[k] - i * bs] = data[k]
                k += 1
        inv = np.linalg.inv(blk)
        for a in range(bs):         # element by element: an array assignment compiles Numba's shape-error
            for c in range(bs):     # formatting (~1-2 s of a cold start)
                out[i, a, c] = inv[a, c]
    return out


@nb.njit(cache=True)
def _block_apply(Dinv, x, out):
    """``out = blockdiag(Dinv) x``.  Serial: ``bs^2`` products a point, memory-bound (two threads were no
    faster on 76,800 DOFs), and a parallel kernel costs ~0.3 s more to compile."""
    npt, bs, _ = Dinv.shape
    for i in range(npt):
        for a in range(bs):
            s = 0.0
            for c in range(bs):
                s += Dinv[i, a, c] * x[i * bs + c]
            out[i * bs + a] = s


@nb.njit(cache=True)
def _bsr_matvec_rows(lo, hi, bptr, bind, bdata, x, out):
    """Block rows ``lo <= i < hi`` of ``out = A x``, A in BSR arrays of ``bs x nc`` blocks (square, or the
    prolongator's), values float64 or float32, accumulated in float64 in SciPy's order (the serial range helper)."""
    bs = bdata.shape[1]
    nc = bdata.shape[2]
    for i in range(lo, hi):
        for a in range(bs):
            s = 0.0
            for k in range(bptr[i], bptr[i + 1]):
                j = bind[k] * nc
                for c in range(nc):
                    s += bdata[k, a, c] * x[j + c]
            out[i * bs + a] = s


@nb.njit(cache=True, parallel=True)
def _bsr_matvec_parallel(bptr, bind, bdata, x, out, nchunks):
    npt = bptr.shape[0] - 1
    chunk = (npt + nchunks - 1) // nchunks
    for ch in nb.prange(nchunks):
        _bsr_matvec_rows(np.int64(ch) * chunk, min(npt, (np.int64(ch) + 1) * chunk), bptr, bind, bdata, x, out)


def _bsr_matvec(bptr, bind, bdata, x, out):
    """``out = A x``, A in BSR arrays (``bs x nc`` blocks); on threads from
    :data:`pd_implicit.linalg.parallel.PARALLEL_MIN_POINTS` block rows."""
    npt = bptr.shape[0] - 1
    if use_threads(npt):
        _bsr_matvec_parallel(bptr, bind, bdata, x, out, n_chunks(npt))
    else:
        _bsr_matvec_rows(0, npt, bptr, bind, bdata, x, out)


@nb.njit(cache=True)
def _bsr_rmatvec(bptr, bind, bdata, x, out):
    """``out = A^T x``, A in BSR arrays, without A^T: a scatter over A's blocks in row order, each product
    added on its own, which is bit for bit SciPy's ``A.T.tobsr() @ x`` (its transpose keeps every block row's
    blocks in A's row order, and its BSR product adds entry by entry).  Serial: rows scatter into shared
    entries.  Saves the restriction ``R = P^T`` (as large as P) that the V-cycle held."""
    bs = bdata.shape[1]
    nc = bdata.shape[2]
    for q in range(out.shape[0]):
        out[q] = 0.0
    for i in range(bptr.shape[0] - 1):
        for k in range(bptr[i], bptr[i + 1]):
            j = bind[k] * nc
            for t in range(nc):
                s = out[j + t]
                for a in range(bs):
                    s += bdata[k, a, t] * x[i * bs + a]
                out[j + t] = s


@nb.njit(cache=True)
def _bsr_diag_inv(bptr, bind, bdata):
    """Inverses of the diagonal blocks of a BSR matrix, and a flag per block row: 1 if it was stored."""
    npt = bptr.shape[0] - 1
    bs = bdata.shape[1]
    out = np.zeros((npt, bs, bs))
    found = np.zeros(npt, dtype=np.int64)
    blk = np.empty((bs, bs))         # float64 whatever bdata's dtype (a float32 preconditioner operator)
    for i in range(npt):
        for k in range(bptr[i], bptr[i + 1]):
            if bind[k] == i:
                for a in range(bs):
                    for c in range(bs):
                        blk[a, c] = bdata[k, a, c]
                inv = np.linalg.inv(blk)
                for a in range(bs):     # element by element (see _block_diag_inv)
                    for c in range(bs):
                        out[i, a, c] = inv[a, c]
                found[i] = 1
    return out, found


@nb.njit(cache=True)
def _prolongator_count(bptr, bind, agg):
    """Number of distinct aggregates among each point's neighbours and itself (blocks of P's row)."""
    npt = bptr.shape[0] - 1
    cnt = np.zeros(npt, dtype=np.int64)
    for i in nb.prange(npt):
        seen = np.empty(bptr[i + 1] - bptr[i] + 1, dtype=np.int64)
        m = 0
        for k in range(bptr[i], bptr[i + 1] + 1):
            a = agg[bind[k]] if k < bptr[i + 1] else agg[i]
            if a < 0:
                continue
            new = True
            for q in range(m):
                if seen[q] == a:
                    new = False
                    break
            if new:
                seen[m] = a
                m += 1
        cnt[i] = m
    return cnt


@nb.njit(cache=True)
def _prolongator_rows(lo, hi, bptr, bind, bdata, agg, Tblk, Dinv, scale, pptr, pcol, pdat):
    """Rows ``lo <= i < hi`` of :func:`_prolongator_fill`: the serial range helper, so that the parallel
    kernel's loop only calls it (Numba's parallel compilation of the large loop body cost ~6 s of the cold
    start)."""
    for i in range(lo, hi):
        _prolongator_row(i, bptr, bind, bdata, agg, Tblk, Dinv, scale, pptr, pcol, pdat)


@nb.njit(cache=True, inline="always")
def _slot(cols, m, a):
    """The slot of column block ``a`` among ``cols[:m]`` (distinct), appended if absent: ``(slot, m)``."""
    for q in range(m):
        if cols[q] == a:
            return q, m
    cols[m] = a
    return m, m + 1


@nb.njit(cache=True, inline="always")
def _prolongator_row(i, bptr, bind, bdata, agg, Tblk, Dinv, scale, pptr, pcol, pdat):
    bs = bdata.shape[1]
    ncand = Tblk.shape[2]
    s0 = pptr[i]
    nslot = pptr[i + 1] - s0
    acc = np.zeros((nslot, bs, ncand))
    cols = np.empty(nslot, dtype=np.int64)
    m = 0
    for k in range(bptr[i], bptr[i + 1]):
        j = bind[k]
        a = agg[j]
        if a < 0:
            continue
        slot, m = _slot(cols, m, a)
        for r in range(bs):
            for t in range(ncand):
                s = 0.0
                for c in range(bs):
                    s += bdata[k, r, c] * Tblk[j, c, t]
                acc[slot, r, t] += s
    tmp = np.empty((bs, ncand))
    for q in range(m):
        for r in range(bs):
            for t in range(ncand):
                s = 0.0
                for c in range(bs):
                    s += Dinv[i, r, c] * acc[q, c, t]
                tmp[r, t] = -scale * s
        for r in range(bs):
            for t in range(ncand):
                acc[q, r, t] = tmp[r, t]
    ai = agg[i]
    if ai >= 0:
        slot, m = _slot(cols, m, ai)
        for r in range(bs):
            for t in range(ncand):
                acc[slot, r, t] += Tblk[i, r, t]
    order = np.empty(m, dtype=np.int64)
    argsort_distinct(cols, m, order)
    for q in range(m):
        pcol[s0 + q] = cols[order[q]]
        for r in range(bs):
            for t in range(ncand):
                pdat[s0 + q, r, t] = acc[order[q], r, t]


@nb.njit(cache=True, parallel=True)
def _prolongator_parallel(bptr, bind, bdata, agg, Tblk, Dinv, scale, pptr, pcol, pdat, nchunks):
    npt = bptr.shape[0] - 1
    chunk = (npt + nchunks - 1) // nchunks
    for ch in nb.prange(nchunks):
        _prolongator_rows(np.int64(ch) * chunk, min(npt, (np.int64(ch) + 1) * chunk), bptr, bind, bdata, agg, Tblk,
                          Dinv, scale, pptr, pcol, pdat)


def _prolongator_fill(bptr, bind, bdata, agg, Tblk, Dinv, scale, pptr, pcol, pdat):
    """``P = T - scale * D^-1 A T`` in BSR (bs x ncand), A in BSR; ``T`` has one block ``Tblk[i]`` per
    point row, in column block ``agg[i]`` (``agg < 0``: a zero row).  ``pptr`` from
    :func:`_prolongator_count`; fills ``pcol`` (sorted per row) and ``pdat``.  On threads from
    :data:`pd_implicit.linalg.parallel.PARALLEL_MIN_POINTS` rows."""
    npt = bptr.shape[0] - 1
    scale = float(scale)
    if use_threads(npt):
        _prolongator_parallel(bptr, bind, bdata, agg, Tblk, Dinv, scale, pptr, pcol, pdat, n_chunks(npt))
    else:
        _prolongator_rows(0, npt, bptr, bind, bdata, agg, Tblk, Dinv, scale, pptr, pcol, pdat)


# ---------------------------------------------------------------------------------------------- helpers
def lanczos_max_eig(apply_A, Dinv, n: int, steps: int = LANCZOS_STEPS, seed: int = 0) -> float:
    """Largest eigenvalue of ``D^-1 A`` (A SPD) from ``steps`` steps of block-Jacobi-preconditioned CG
    (its Lanczos tridiagonal matrix); a lower bound that converges from below."""
    rng = np.random.default_rng(seed)
    r = rng.standard_normal(n)
    z = np.empty(n)
    q = np.empty(n)
    _block_apply(Dinv, r, z)
    p = z.copy()
    rz = float(r @ z)
    alphas, betas = [], []
    for _ in range(steps):
        apply_A(p, q)
        pq = float(p @ q)
        if not (pq > 0.0):
            break
        a = rz / pq
        alphas.append(a)
        r -= a * q
        _block_apply(Dinv, r, z)
        rz2 = float(r @ z)
        if not (rz2 > 0.0):
            break
        betas.append(rz2 / rz)
        rz = rz2
        p *= betas[-1]
        p += z
    m = len(alphas)
    if m == 0:
        raise ValueError("the operator is not positive definite (p.Ap <= 0 in the eigenvalue estimate)")
    T = np.zeros((m, m))
    for i in range(m):
        T[i, i] = 1.0 / alphas[i] + (betas[i - 1] / alphas[i - 1] if i else 0.0)
        if i + 1 < m:
            T[i, i + 1] = T[i + 1, i] = np.sqrt(betas[i]) / alphas[i]
    return float(np.linalg.eigvalsh(T)[-1])


def matrix_bytes(mats) -> int:
    """Bytes of the data and index arrays of sparse matrices (``None`` and non-sparse entries skipped)."""
    return int(sum(M.data.nbytes + M.indices.nbytes + M.indptr.nbytes for M in mats if hasattr(M, "data")))


@nb.njit(cache=True)
def _blocks_inv_rows(lo, hi, blocks, out):
    """``out[i] = inv(blocks[i])`` for ``lo <= i < hi``, float64, one by one (the same LAPACK call as
    :func:`_bsr_diag_inv`, so the same bits)."""
    bs = blocks.shape[1]
    blk = np.empty((bs, bs))
    for i in range(lo, hi):
        for a in range(bs):
            for c in range(bs):
                blk[a, c] = blocks[i, a, c]
        inv = np.linalg.inv(blk)
        for a in range(bs):     # element by element (see _block_diag_inv)
            for c in range(bs):
                out[i, a, c] = inv[a, c]


@nb.njit(cache=True, parallel=True)
def _blocks_inv_parallel(blocks, out, nchunks):
    npt = blocks.shape[0]
    chunk = (npt + nchunks - 1) // nchunks
    for ch in nb.prange(nchunks):
        _blocks_inv_rows(np.int64(ch) * chunk, min(npt, (np.int64(ch) + 1) * chunk), blocks, out)


def _blocks_inv(blocks) -> np.ndarray:
    """Inverses of ``blocks`` (n, bs, bs); on threads from :data:`pd_implicit.linalg.parallel.PARALLEL_MIN_POINTS`
    blocks (a million 3 x 3 LAPACK inversions took 4.4 s serially)."""
    blocks = np.ascontiguousarray(blocks, dtype=np.float64)
    out = np.zeros(blocks.shape)
    _blocks_inv_into(blocks, out)
    return out


def _blocks_inv_into(blocks, out) -> None:
    """``out[i] = inv(blocks[i])``; ``out`` may be ``blocks`` (each block is copied before it is overwritten)."""
    if use_threads(blocks.shape[0]):
        _blocks_inv_parallel(blocks, out, n_chunks(blocks.shape[0]))
    else:
        _blocks_inv_rows(0, blocks.shape[0], blocks, out)


def block_diag_inv(K, bs: int, *, overwrite: bool = False) -> np.ndarray:
    """Inverses of the ``bs x bs`` nodal diagonal blocks of ``K`` (point-major DOFs), shape (n / bs, bs, bs).
    A BSR operator that carries its diagonal blocks in float64 (``K.diag_blocks``: the bond-only operator of
    :func:`pd_implicit.core.stiffness.assemble_bond_only_bsr`, whose values may be float32) is inverted from those:
    bit for bit the float64 operator's inverses.  ``overwrite``: invert them in place (the same bits) and keep the
    result on K as ``K.diag_inv`` instead of ``K.diag_blocks`` (issue 30: no second copy, 72 B a point, while the
    hierarchy is built); a K that carries ``diag_inv`` returns it (read it only)."""
    inv = getattr(K, "diag_inv", None)
    if inv is not None and inv.shape == (K.shape[0] // bs, bs, bs):
        return inv
    diag = getattr(K, "diag_blocks", None)
    if diag is not None and diag.shape == (K.shape[0] // bs, bs, bs):
        if overwrite and diag.dtype == np.float64 and diag.flags.c_contiguous:
            _blocks_inv_into(diag, diag)
            K.diag_inv, K.diag_blocks = diag, None
            return diag
        return _blocks_inv(diag)
    if sp.issparse(K) and K.format == "bsr" and K.blocksize == (bs, bs):
        got, found = _bsr_diag_inv(K.indptr, K.indices, K.data)     # no CSR copy of a BSR operator
        if found.all():
            return got
    K = _csr(K)
    if K.shape[0] % bs:
        raise ValueError(f"{K.shape[0]} DOFs are not whole blocks of {bs}")
    return _block_diag_inv(K.indptr, K.indices, K.data, bs)


def prolongator_dtype(dtype) -> type:
    """The values' dtype of the prolongator built on an operator of values ``dtype``: float32 for a float32 operator
    (issue 30: P is the largest array of the hierarchy, 0.49 KB a point in float64 at 300 x 300; it only
    preconditions), else float64."""
    return np.float32 if np.dtype(dtype) == np.float32 else np.float64


def _tentative(AggOp, B, bs: int):
    """The tentative prolongator as one block per point, ``Tblk`` (npt, bs, ncand; zero on a point in no aggregate),
    and the coarse candidates ``Bc``: PyAMG's ``fit_candidates`` (its C++ kernel, the same call, so the same bits)
    without the three BSR copies of T it makes after it (issue 30: with B they were the peak of a pd-sa setup, 4 x 144
    B a point beside the bond-only operator).  ``B`` may be a callable: the candidates are then built here and freed
    as soon as the kernel has read them."""
    from pyamg import amg_core

    Bv = np.ascontiguousarray(B() if callable(B) else B, dtype=np.float64)
    npt, ncoarse = AggOp.shape
    if Bv.ndim != 2 or Bv.shape[0] != npt * bs:
        raise ValueError(f"the candidates' shape {Bv.shape} does not fit {npt} points of {bs} DOFs")
    ncand = Bv.shape[1]
    R = np.empty((ncoarse, ncand, ncand))
    Qx = np.empty((AggOp.nnz, bs, ncand))
    csc = AggOp.tocsc()
    amg_core.fit_candidates(npt, ncoarse, bs, ncand, csc.indptr, csc.indices, Qx.ravel(), Bv.ravel(), R.ravel(),
                            1e-10)                     # PyAMG's default tol
    del Bv
    Tblk = np.zeros((npt, bs, ncand))
    Tblk[csc.indices] = Qx
    return Tblk, R.reshape(-1, ncand)


def prolongator(Ap, B, bs: int, Dpinv=None):
    """Aggregates, tentative and smoothed prolongators of the finest level (steps 1-3 of the module
    docstring).  ``Ap`` in BSR (bs x bs), float64 or float32 values (the products accumulate in float64);
    ``Dpinv`` its diagonal blocks' inverses (:func:`block_diag_inv`, computed when not given); ``B`` the candidates
    or a callable returning them (:func:`_tentative`).  Returns ``(P, Bc, agg)``: P in BSR (bs x ncand) and the
    coarse near-nullspace ``Bc``.  P's values are computed in float64 and stored in :func:`prolongator_dtype`
    (float32 on a float32 ``Ap``: rounded once at the store; the V-cycle applies P and P^T from those values with
    float64 sums, so it stays symmetric)."""
    from pyamg.aggregation.aggregate import standard_aggregation

    npt = Ap.shape[0] // bs
    bptr, bind, bdata = Ap.indptr, Ap.indices, Ap.data
    # the point graph: PyAMG's aggregation reads its pattern only (int8 ones: 1 byte a block, not 8), freed after
    C = sp.csr_matrix((np.ones(bind.shape[0], dtype=np.int8), bind, bptr), shape=(npt, npt))
    AggOp, _roots = standard_aggregation(C)
    del C
    AggOp = AggOp.tocsr()
    agg = np.full(npt, -1, dtype=np.int64)
    agg[np.repeat(np.arange(npt), np.diff(AggOp.indptr))] = AggOp.indices
    Tblk, Bc = _tentative(AggOp, B, bs)
    ncand = Bc.shape[1]
    if Dpinv is None and (getattr(Ap, "diag_blocks", None) is not None or getattr(Ap, "diag_inv", None) is not None):
        Dpinv = block_diag_inv(Ap, bs)
    elif Dpinv is None:
        Dpinv, found = _bsr_diag_inv(bptr, bind, bdata)
        if not found.all():
            raise ValueError(f"the preconditioner operator has no diagonal block at {npt - int(found.sum())} points")
    rho = lanczos_max_eig(lambda x, out: _bsr_matvec(bptr, bind, bdata, x, out), Dpinv, Ap.shape[0],
                          steps=RHO_STEPS)
    cnt = _prolongator_count(bptr, bind, agg)
    pptr = np.zeros(npt + 1, dtype=np.int64)
    np.cumsum(cnt, out=pptr[1:])
    pcol = np.empty(pptr[-1], dtype=np.int32 if pptr[-1] < np.iinfo(np.int32).max else np.int64)
    pdat = np.empty((pptr[-1], bs, ncand), dtype=prolongator_dtype(Ap.dtype))
    _prolongator_fill(bptr, bind, bdata, agg, Tblk, Dpinv, PROLONGATION_OMEGA / rho, pptr, pcol, pdat)
    if pcol.dtype == np.int32:
        pptr = pptr.astype(np.int32)        # what SciPy would convert it to (with a check of the contents)
    P = sp.bsr_matrix((pdat, pcol, pptr), shape=(Ap.shape[0], AggOp.shape[1] * ncand), copy=False)
    return P, Bc, agg


def galerkin(Ab, P):
    """The coarse operator ``P^T Ab P`` in BSR (``ncand x ncand`` blocks, float64, sorted block columns), Ab and P
    in BSR with the same block rows, Ab's values float64 or float32: one pass over the coarse rows on threads
    (:func:`pd_implicit.linalg.galerkin.galerkin_product`), with no intermediate ``Ab P`` of the plate.  Sorted
    block columns matter: PyAMG's aggregation of the coarse levels visits neighbours in stored order."""
    from .galerkin import galerkin_product

    return galerkin_product(Ab, P)


class VCycle:
    """One V-cycle: Chebyshev smoothing with the finest operator ``apply_A`` (degree ``degree`` before and
    after the coarse correction), Galerkin coarse correction through ``P``, PyAMG below.

    ``matvec(b)`` returns ``M^-1 b``; it is linear and symmetric positive definite.
    """

    def __init__(self, apply_A, Dinv, lam_max: float, P, coarse, degree: int = 1):
        self.apply_A = apply_A
        self.Dinv = Dinv
        self.P = P                        # the restriction is P^T, applied from P's arrays (_bsr_rmatvec)
        self.coarse = coarse              # callable: coarse residual -> coarse correction (SPD)
        self.degree = int(degree)
        self.hi = CHEBYSHEV_SAFETY * lam_max
        self.lo = self.hi / CHEBYSHEV_RATIO
        n = P.shape[0]
        self.shape = (n, n)
        # work vectors, kept (issue 30: a V-cycle allocated four fine vectors a call, alive with CG's five)
        self._z = np.empty(n)
        self._t = np.empty(n)
        self._d = np.empty(n)
        self._r = np.empty(n)
        self._e = np.empty(n)
        self._rc = np.empty(P.shape[1])
        # the restriction on threads for a large P, two ranges of coarse columns a thread (1.7 -> 1.0-1.2 ms at 76,800
        # DOFs, idle; 16 ranges read 2.2x the rows): per range, the fine rows holding its columns
        self._ranges = (transpose_row_ranges(P.indptr, P.indices, P.shape[1] // P.blocksize[1],
                                             2 * nb.get_num_threads()) if use_threads(P.indptr.shape[0] - 1) else None)
        self.coarse_levels: list = []     # set by build(): the coarse operators, for memory_bytes()

    def memory_bytes(self) -> int:
        """Bytes held by the hierarchy's matrices: P, the block-diagonal inverses and every coarse
        level's A, P, R (not the finest operator, which is matrix-free or the caller's, nor the coarsest
        LU factors and PyAMG's smoother work arrays)."""
        mats = [self.P] + [getattr(lv, name, None) for lv in self.coarse_levels
                                   for name in ("A", "P", "R")]
        return int(self.Dinv.nbytes) + matrix_bytes(mats)

    def _chebyshev(self, x, r, update_last: bool):
        """Chebyshev iteration on ``D^-1 A`` over [lo, hi] (Saad, Iterative Methods, Alg. 12.1):
        ``x += p(D^-1 A) D^-1 r``; keeps ``r = b - A x`` current (the last update only if asked)."""
        theta = 0.5 * (self.hi + self.lo)
        delta = 0.5 * (self.hi - self.lo)
        sigma = theta / delta
        rho = 1.0 / sigma
        _block_apply(self.Dinv, r, self._z)
        d = np.divide(self._z, theta, out=self._d)
        for k in range(self.degree):
            x += d
            last = k + 1 == self.degree
            if last and not update_last:
                break
            self.apply_A(d, self._t)
            r -= self._t
            if last:
                break
            rho_new = 1.0 / (2.0 * sigma - rho)
            _block_apply(self.Dinv, r, self._z)
            d *= rho_new * rho
            self._z *= 2.0 * rho_new / delta    # the same products as a temporary would hold; _z is recomputed first
            d += self._z
            rho = rho_new

    def matvec(self, b, out=None):
        """``M^-1 b``, into ``out`` when given (not aliasing ``b``)."""
        x = np.zeros(b.shape) if out is None else out
        if out is not None:
            x.fill(0.0)
        r = self._r
        np.copyto(r, b)
        self._chebyshev(x, r, update_last=True)
        P = self.P
        if self._ranges is None:
            _bsr_rmatvec(P.indptr, P.indices, P.data, r, self._rc)
        else:
            _rmatvec_ranges(P.indptr, P.indices, P.data, r, self._rc, *self._ranges)
        e = self._e                     # P e_c by the BSR kernel: SciPy's product would copy a float32 P to float64
        _bsr_matvec(P.indptr, P.indices, P.data, np.ascontiguousarray(self.coarse(self._rc), dtype=np.float64), e)
        x += e
        self.apply_A(e, self._t)
        r -= self._t
        self._chebyshev(x, r, update_last=False)
        return x

    __matmul__ = matvec


def fine_level(Ap, B, bs: int, *, Dpinv=None):
    """Steps 1-4 of the module docstring on the bond-only operator ``Ap`` up to the Galerkin product:
    ``(P, Ac, Bc)``, P in BSR (bs x ncand), ``Ac = P^T Ap P`` and the coarse near-nullspace.  Nothing returned
    refers to Ap: the caller may free it before the coarse levels are built (:func:`coarse_solver`).  ``Dpinv``:
    the inverses of Ap's diagonal blocks when the caller has them (:func:`block_diag_inv`)."""
    Ab = to_bsr(Ap, bs)
    P, Bc, _agg = prolongator(Ab, B, bs, Dpinv=Dpinv)
    Ac = galerkin(Ab, P)
    return P, Ac, Bc


def coarse_solver(Ac, Bc, *, coarse_kwargs: dict | None = None):
    """The coarse solve below the finest level: ``(coarse, levels)``, ``coarse`` a callable (residual ->
    correction, SPD: SuperLU up to :data:`COARSE_DIRECT_MAX_DOFS`, else one V-cycle of PyAMG's smoothed
    aggregation on ``Ac``) and ``levels`` the coarse operators (for :meth:`VCycle.memory_bytes`)."""
    import pyamg

    if Ac.shape[0] <= COARSE_DIRECT_MAX_DOFS:
        return sp.linalg.splu(Ac.tocsc()).solve, [type("Level", (), {"A": Ac})()]
    kw = dict(symmetry="hermitian", strength="symmetric", max_coarse=500, coarse_solver="splu",
              improve_candidates=None, smooth=("jacobi", {"omega": PROLONGATION_OMEGA, "degree": 1}),
              presmoother=("block_gauss_seidel", {"sweep": "symmetric"}),
              postsmoother=("block_gauss_seidel", {"sweep": "symmetric"}))
    kw.update(coarse_kwargs or {})
    ml = pyamg.smoothed_aggregation_solver(Ac, B=Bc, **kw)
    return ml.aspreconditioner(cycle="V").matvec, ml.levels


def coarse_hierarchy(Ap, B, bs: int, *, coarse_kwargs: dict | None = None, Dpinv=None):
    """:func:`fine_level` then :func:`coarse_solver`: ``(P, coarse, levels)``.  Nothing returned refers to Ap
    (issue 17: at 2000 x 2000 points it is 11 GB in float64); a caller that can free Ap before the coarse levels
    are built calls the two itself (:func:`pd_implicit.linalg.amg.solve_amg`)."""
    P, Ac, Bc = fine_level(Ap, B, bs, Dpinv=Dpinv)
    coarse, levels = coarse_solver(Ac, Bc, coarse_kwargs=coarse_kwargs)
    return P, coarse, levels


def vcycle(A_fine, Dinv, P, coarse, levels, *, degree: int = 1, lam_max: float | None = None) -> VCycle:
    """The V-cycle for ``A_fine`` (matrix or matrix-free operator) over a :func:`coarse_hierarchy`;
    ``lam_max`` of ``D^-1 A_fine`` by Lanczos when not given."""
    apply_A = as_apply(A_fine)
    if lam_max is None:
        lam_max = lanczos_max_eig(apply_A, Dinv, P.shape[0])
    M = VCycle(apply_A, Dinv, lam_max, P, coarse, degree=degree)
    M.coarse_levels = levels
    return M


def build(A_fine, Ap, B, bs: int, *, Dinv=None, degree: int = 1, lam_max: float | None = None,
          coarse_kwargs: dict | None = None) -> VCycle:
    """The V-cycle for ``A_fine`` (matrix or matrix-free operator) with the hierarchy built on ``Ap``
    (:func:`coarse_hierarchy` then :func:`vcycle`).

    ``Dinv``: inverses of K's diagonal blocks (required when ``A_fine`` is matrix-free; from ``A_fine``
    when it is a matrix)."""
    if Dinv is None:
        if not sp.issparse(A_fine):
            raise ValueError("Dinv (K's diagonal blocks) is needed with a matrix-free operator")
        Dinv = block_diag_inv(A_fine, bs)
    P, coarse, levels = coarse_hierarchy(Ap, B, bs, coarse_kwargs=coarse_kwargs)
    return vcycle(A_fine, Dinv, P, coarse, levels, degree=degree, lam_max=lam_max)


def pcg(apply_A, b, M, rtol: float, maxiter: int, x0=None, callback=None):
    """Preconditioned CG on the recurrence residual; returns ``(x, history)`` with the relative
    recurrence residuals ``||r_k|| / ||b||`` (history[0] for x0). ``callback(k, residual)`` after each
    iteration (the progress line)."""
    nb_ = norm2(b) or 1.0
    x = np.zeros(b.shape) if x0 is None else np.array(x0, dtype=np.float64, copy=True)
    q = np.empty(b.shape)
    if x0 is None:
        r = np.array(b, dtype=np.float64, copy=True)
    else:
        apply_A(x, q)
        r = b - q
    hist = [norm2(r) / nb_]
    if hist[-1] <= rtol:
        return x, hist
    into = isinstance(M, VCycle)           # z preconditioned in place: no second z alive during the V-cycle
    z = M.matvec(r)
    p = z.copy()
    rz = _dot(r, z)
    for _ in range(maxiter):
        apply_A(p, q)
        pq = _dot(p, q)
        if not (pq > 0.0 and np.isfinite(pq)):
            break
        a = rz / pq
        q *= a                             # r -= a q and x += a p with q as the temporary (the same products)
        r -= q
        np.multiply(p, a, out=q)
        x += q
        hist.append(norm2(r) / nb_)
        if callback is not None:
            callback(len(hist) - 1, hist[-1])
        if hist[-1] <= rtol or not np.isfinite(hist[-1]):
            break
        z = M.matvec(r, out=z) if into else M.matvec(r)
        rz2 = _dot(r, z)
        if not (rz2 > 0.0 and np.isfinite(rz2)):
            break                          # an indefinite or broken preconditioner: stop, the caller checks
        p *= rz2 / rz
        p += z
        rz = rz2
    return x, hist
