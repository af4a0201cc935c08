"""Direct solvers: MKL PARDISO's Cholesky through PyPardiso when it is installed (the optional extra
``pd-implicit[fast]``), else SciPy's SuperLU (COLAMD ordering; measured faster here than its symmetric
orderings).  Measured on the seed's plate (160 x 160, 76,800 DOFs): PARDISO 5.9 s, SuperLU 152 s
(docs/performance.md).  Every factorization is checked against the memory budget before it starts.
"""
from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..errors import SolverError
from .memory import MEMORY_FRACTION, memory_budget
from .options import DIRECT_BACKENDS
from .result import SolveResult, accept_at_floor, relative_residual

#: most steps of iterative refinement after a direct solve
MAX_REFINEMENT_STEPS = 4


def pardiso_available() -> bool:
    """Whether the optional PARDISO backend (PyPardiso + MKL, ``pip install "pd-implicit[fast]"``) loads."""
    try:
        import pypardiso  # noqa: F401
    except Exception:   # ImportError, or MKL's shared library failing to load (OSError)
        return False
    return True


def resolve_direct_backend(backend: str = "auto") -> str:
    """``auto`` -> ``pardiso`` when it is installed, else ``superlu``; an explicit name is checked."""
    if backend not in DIRECT_BACKENDS:
        raise ValueError(f"direct backend must be one of {DIRECT_BACKENDS}, got {backend!r}")
    if backend == "auto":
        return "pardiso" if pardiso_available() else "superlu"
    if backend == "pardiso" and not pardiso_available():
        raise SolverError('the PARDISO backend is not installed (pip install "pd-implicit[fast]")')
    return backend


def estimate_direct_bytes(K, backend: str = "superlu") -> float:
    """Rough memory of a direct factorization of K, before any analysis.

    Empirical, from this package's out-of-plane operators (2-D grids, 2-delta stencil):
    SuperLU with COLAMD keeps nnz(L + U) ~ 1620 n at n = 10,800 DOFs, growing like n^1.5 (a banded-like
    fill); PARDISO's Cholesky (nested dissection) took 217 MB / 1.06 GB / 5.31 GB at n = 19,200 / 76,800 /
    307,200 (its own report after the analysis phase), i.e. ~ 217 MB (n / 19,200)^1.15.  PARDISO's exact
    figure from the analysis is checked again before it factorizes."""
    n = K.shape[0]
    if backend == "pardiso":
        return 217e6 * (n / 19_200.0) ** 1.15 + 16.0 * K.nnz
    nnz_lu = 1620.0 * n * max(1.0, n / 10_800.0) ** 0.5
    return 12.0 * nnz_lu + 16.0 * K.nnz


def _refuse(n: int, need: float, budget: float, backend: str):
    raise SolverError(f"a direct ({backend}) factorization of {n:,} DOFs would need about {need / 2**30:.1f} GiB "
                      f"(available {budget / MEMORY_FRACTION / 2**30:.1f} GiB, of which a factorization may take "
                      f"{MEMORY_FRACTION:.0%}); use --solver amg or a coarser spacing")


class _SuperLU:
    name = "superlu"

    def __init__(self, K, max_bytes: float | None = None):   # the estimate was checked before
        try:
            self._lu = spla.splu(sp.csc_matrix(K), permc_spec="COLAMD")
        except RuntimeError as exc:  # SuperLU: "Factor is exactly singular"
            raise SolverError(f"the stiffness matrix is singular ({exc})") from None
        self.bytes = 12.0 * (self._lu.L.nnz + self._lu.U.nnz)   # values (8 B) + row indices (4 B)

    def solve(self, b):
        return self._lu.solve(b)

    def free(self):
        self._lu = None


class _Pardiso:
    """MKL PARDISO through PyPardiso, as a symmetric positive definite Cholesky (mtype 2, upper triangle):
    measured 2x faster and half the memory of its unsymmetric LU (mtype 11) on these operators.
    Phases: analysis (11), the memory check on PARDISO's own report, factorization (22), solves (33)."""
    name = "pardiso"

    def __init__(self, K, max_bytes: float | None):
        import pypardiso

        self._s = s = pypardiso.PyPardisoSolver(mtype=2)
        A = sp.triu(K, format="csr")
        A.sort_indices()
        if A.indptr.size and not np.all(np.diff(A.indptr)):
            raise SolverError("the stiffness matrix is singular (a DOF has no stiffness at all)")
        self._A = A
        s._check_A(A)
        zero = np.zeros((A.shape[0], 1), order="F")
        try:
            s.set_phase(11)
            s._call_pardiso(A, zero)
            kb = max(s.get_iparm(15), s.get_iparm(16) + s.get_iparm(17))
            self.bytes = 1024.0 * kb
            if max_bytes is not None and self.bytes > max_bytes:
                self.free()
                _refuse(A.shape[0], self.bytes, max_bytes, "pardiso")
            s.set_phase(22)
            s._call_pardiso(A, zero)
        except pypardiso.pardiso_wrapper.PyPardisoError as exc:
            self.free()
            code = getattr(exc, "value", None)
            if code == -4:   # zero pivot
                raise SolverError(f"the stiffness matrix is singular (PARDISO: {exc})") from None
            if code == -2:   # not enough memory
                raise SolverError(f"out of memory in the PARDISO factorization of {A.shape[0]:,} DOFs; "
                                  "use --solver amg or a coarser spacing") from None
            raise SolverError(f"PARDISO failed: {exc}") from None

    def solve(self, b):
        self._s.set_phase(33)
        return self._s._call_pardiso(self._A, np.asfortranarray(np.asarray(b, dtype=float)[:, None])).ravel()

    def free(self):
        try:
            self._s.free_memory(everything=True)
        except Exception:  # pragma: no cover - MKL already gone at interpreter exit
            pass


#: The direct backends: a class per name with ``__init__(K, max_bytes)`` (factorize, or raise SolverError
#: when the factorization would exceed ``max_bytes``), a ``bytes`` attribute (the factors' memory),
#: ``solve(b)`` and ``free()``; a new backend (a
#: distributed one, say) is one more class here, a name in DIRECT_BACKENDS and a branch in
#: :func:`estimate_direct_bytes` and :func:`resolve_direct_backend`.
DIRECT_FACTORIZATIONS = {"superlu": _SuperLU, "pardiso": _Pardiso}


def fits(K, backend: str) -> bool:
    """Would a factorization of K by ``backend`` (a resolved name) fit in the memory budget?"""
    return estimate_direct_bytes(K, backend) <= memory_budget()


def solve_direct(K, f, rtol: float, *, check_memory: bool = True, backend: str = "auto") -> SolveResult:
    """Factorize K (``backend``: ``pardiso`` when installed, else SciPy's ``superlu``) and solve, with up to
    :data:`MAX_REFINEMENT_STEPS` steps of iterative refinement while the solve misses rtol.  Refuses
    (SolverError) before it starts when the factorization would not fit in the memory budget
    (:func:`pd_implicit.linalg.memory.memory_budget`)."""
    t0 = time.perf_counter()
    name = resolve_direct_backend(backend)
    n = K.shape[0]
    budget = memory_budget()
    if check_memory:
        need = estimate_direct_bytes(K, name)
        if need > budget:
            _refuse(n, need, budget, name)
    try:
        fac = DIRECT_FACTORIZATIONS[name](K, budget if check_memory else None)
        u = fac.solve(f)
        if not np.all(np.isfinite(u)):
            raise SolverError("the stiffness matrix is singular (the direct solve produced non-finite values)")
        rr = relative_residual(K, u, f)
        its = 1
        # iterative refinement with the same factors while it helps: thin plates (h/dx < 1) have condition
        # numbers ~ (delta/h)^2 times a thick plate's, and one step was measured to miss 1e-8 by 2x at
        # 160 x 160, h/dx = 0.5 (validation/bench_direct.py)
        while rr > rtol and its <= MAX_REFINEMENT_STEPS:
            cand = u + fac.solve(f - K @ u)
            rc = relative_residual(K, cand, f)
            its += 1
            if not rc < rr:
                break
            progress = rc / rr
            u, rr = cand, rc
            if progress > 0.5:   # stagnating: more steps would not reach rtol
                break
        fac.free()
    except MemoryError:
        raise SolverError(f"out of memory in the direct factorization of {n:,} DOFs; "
                          "use --solver amg or a coarser spacing") from None
    # (u is finite here: the first solve was checked, and a refinement step is only kept when its
    # residual is smaller, which a non-finite one never is)
    res = SolveResult(u=u, method="direct", converged=rr <= rtol, iterations=its,
                      relative_residual=rr, seconds=time.perf_counter() - t0, backend=name, tolerance=rtol,
                      factor_bytes=fac.bytes)
    return accept_at_floor(res, K, f, rtol)


