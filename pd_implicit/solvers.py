"""Linear solvers behind one small interface: ``solve(K, f, method, rtol, ...) -> SolveResult``.

Backends
    ``direct``  SciPy SuperLU (COLAMD ordering; measured faster here than the symmetric orderings);
    ``amg``     CG on K, preconditioned by one V-cycle of PyAMG smoothed aggregation built on a
                cheaper operator ``P`` (the bond-only operator without the dilatation terms: a one-horizon
                stencil with half the nonzeros, spectrally close to K), with the block's rigid modes as
                near-nullspace;
    ``adr``     adaptive dynamic relaxation (:mod:`pd_implicit.adr`);
    ``auto``    direct for small systems, AMG above (falling back to direct when AMG stalls).

Every result carries the *true* relative residual ``||f - K u|| / ||f||``; a solve that misses
``rtol`` is returned with ``converged=False`` (the CLI exits with status 3), never as if it were fine.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

#: above this many DOFs ``auto`` prefers AMG to SuperLU
AUTO_DIRECT_MAX_DOFS = 3_000


class SolverError(RuntimeError):
    """A solve that cannot produce an answer (singular system, out of memory)."""


@dataclass
class SolveResult:
    u: np.ndarray
    method: str
    converged: bool
    iterations: int
    relative_residual: float
    seconds: float = 0.0
    residual_history: list = field(default_factory=list)
    notes: list = field(default_factory=list)

    def summary(self) -> dict:
        return {"method": self.method, "converged": bool(self.converged), "iterations": int(self.iterations),
                "relative_residual": float(self.relative_residual)}


def relative_residual(K, u, f) -> float:
    nf = np.linalg.norm(f)
    r = np.linalg.norm(f - K @ u)
    return float(r / nf) if nf > 0 else float(r)


def available_memory_bytes() -> int:
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:  # pragma: no cover - not Linux
        pass
    return 1 << 62


def estimate_direct_bytes(K) -> float:
    """Rough memory of a SuperLU factorization of K (values and indices of L + U).

    Empirical, from this package's out-of-plane operators with COLAMD ordering: nnz(L + U) ~ 1620 n
    at n = 10,800 DOFs, growing like n^1.5 for these 2-D grids (a banded-like fill)."""
    n = K.shape[0]
    nnz_lu = 1620.0 * n * max(1.0, n / 10_800.0) ** 0.5
    return 12.0 * nnz_lu + 16.0 * K.nnz


def solve_direct(K, f, rtol: float, *, check_memory: bool = True) -> SolveResult:
    t0 = time.perf_counter()
    if check_memory:
        need, have = estimate_direct_bytes(K), available_memory_bytes()
        if need > 0.7 * have:
            raise SolverError(f"a direct factorization of {K.shape[0]:,} DOFs would need about {need / 2**30:.1f} GiB "
                              f"(available {have / 2**30:.1f} GiB); use --solver amg or a coarser spacing")
    try:
        lu = spla.splu(sp.csc_matrix(K), permc_spec="COLAMD")
        u = lu.solve(f)
    except RuntimeError as exc:  # SuperLU: "Factor is exactly singular"
        raise SolverError(f"the stiffness matrix is singular ({exc})") from None
    except MemoryError:
        raise SolverError(f"out of memory in the direct factorization of {K.shape[0]:,} DOFs; "
                          "use --solver amg or a coarser spacing") from None
    if not np.all(np.isfinite(u)):
        raise SolverError("the stiffness matrix is singular (the direct solve produced non-finite values)")
    rr = relative_residual(K, u, f)
    its = 1
    if rr > rtol:  # one step of iterative refinement with the same factors
        u = u + lu.solve(f - K @ u)
        rr = relative_residual(K, u, f)
        its = 2
    return SolveResult(u=u, method="direct", converged=rr <= rtol, iterations=its,
                       relative_residual=rr, seconds=time.perf_counter() - t0)


def amg_hierarchy(A, B, *, blocksize: int = 1):
    import pyamg

    if blocksize > 1 and A.shape[0] % blocksize == 0:
        A = sp.bsr_matrix(A, blocksize=(blocksize, blocksize))
    return pyamg.smoothed_aggregation_solver(
        A, B=B, symmetry="hermitian", strength="symmetric",
        smooth=("energy", {"krylov": "cg", "maxiter": 2}),
        presmoother=("block_gauss_seidel", {"sweep": "symmetric"}),
        postsmoother=("block_gauss_seidel", {"sweep": "symmetric"}),
        max_coarse=500, coarse_solver="splu")


def solve_amg(K, f, rtol: float, B=None, maxiter: int | None = None, blocksize: int = 1,
              precond_operator=None) -> SolveResult:
    """CG on K preconditioned by an SA V-cycle built on ``precond_operator`` (default K itself)."""
    import pyamg

    t0 = time.perf_counter()
    ml = amg_hierarchy(K if precond_operator is None else precond_operator, B, blocksize=blocksize)
    M = ml.aspreconditioner(cycle="V")
    res: list = []
    maxiter = maxiter or 1000
    u, _info = pyamg.krylov.cg(K, f, M=M, tol=rtol, criteria="rr", maxiter=maxiter, residuals=res)
    rr = relative_residual(K, u, f)
    # CG's recurrence residual can drift below rtol while the true one is still above it: solve for a
    # correction (K du = f - K u), at most twice.  (Restarting pyamg's cg with x0 = u was measured to
    # diverge here, to 1e62.)  The best iterate by true residual is kept.
    nf = np.linalg.norm(f) or 1.0
    for _ in range(2):
        if rr <= rtol or len(res) - 1 >= maxiter or not np.all(np.isfinite(u)):
            break
        r = f - K @ u
        more: list = []
        du, _info = pyamg.krylov.cg(K, r, M=M, tol=min(0.5, 0.5 * rtol * nf / np.linalg.norm(r)), criteria="rr",
                                    maxiter=maxiter - (len(res) - 1), residuals=more)
        cand = u + du
        rc = relative_residual(K, cand, f)
        res.extend(more[1:])   # the correction's residual r - K du is the whole system's residual
        if not (np.all(np.isfinite(cand)) and rc < rr):
            break
        u, rr = cand, rc
    conv = bool(np.all(np.isfinite(u))) and rr <= rtol * 1.0001
    return SolveResult(u=u, method="amg", converged=conv, iterations=max(len(res) - 1, 0),
                       relative_residual=rr, seconds=time.perf_counter() - t0,
                       residual_history=[float(r / nf) for r in res])


def solve(K, f, method: str = "auto", rtol: float = 1e-8, *, B=None, maxiter: int | None = None,
          blocksize: int = 1, precond_operator=None, adr_options: dict | None = None,
          thin: bool = False) -> SolveResult:
    """Solve ``K u = f`` with the named method (see module docstring).

    ``auto``: direct up to :data:`AUTO_DIRECT_MAX_DOFS`; direct also for a ``thin`` block (h/dx < 1,
    where AMG needs many more iterations and diverges below h/dx ~ 0.2, docs/stability.md) when the
    factorization fits in memory; otherwise AMG, falling back to direct when AMG misses rtol and the
    factorization fits."""
    if method == "direct":
        return solve_direct(K, f, rtol)
    if method == "amg":
        return solve_amg(K, f, rtol, B=B, maxiter=maxiter, blocksize=blocksize,
                         precond_operator=precond_operator)
    if method == "adr":
        from .adr import solve_adr

        return solve_adr(K, f, rtol, maxiter=maxiter, **(adr_options or {}))
    if method == "auto":
        if K.shape[0] <= AUTO_DIRECT_MAX_DOFS:
            return solve_direct(K, f, rtol)
        if thin and estimate_direct_bytes(K) <= 0.7 * available_memory_bytes():
            r = solve_direct(K, f, rtol)
            r.notes.append("auto: thin plate (h/dx < 1): direct solver chosen")
            return r
        r = solve_amg(K, f, rtol, B=B, maxiter=maxiter, blocksize=blocksize,
                      precond_operator=precond_operator)
        if not r.converged:
            stall = (f"amg stalled at relative residual {r.relative_residual:.2e} after "
                     f"{r.iterations} iterations")
            try:
                r2 = solve_direct(K, f, rtol)
            except SolverError as exc:
                r.notes.append(f"{stall}; no direct fallback: {exc}")
                return r
            r2.notes.append(f"{stall}; fell back to direct")
            return r2
        return r
    raise ValueError(f"unknown solver method {method!r}")
