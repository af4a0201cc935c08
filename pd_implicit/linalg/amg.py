"""Algebraic multigrid: CG on K preconditioned by one smoothed-aggregation V-cycle whose hierarchy is built
on a cheaper operator (the bond-only operator without the dilatation terms: a one-horizon stencil with half
the nonzeros, spectrally close to K), with the near-nullspace of the system as candidates.

Engines: ``pd-sa`` (default, :mod:`pd_implicit.linalg.multigrid`): K u matrix-free for CG and the finest
level's Chebyshev smoothing, PyAMG below; ``pyamg-sa``: PyAMG's own V-cycle (block Gauss-Seidel on the
bond-only operator).
"""
from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp

from . import multigrid
from .constraints import has_abs_matvec, op_smoother
from .operators import as_apply
from .options import AMG_ENGINES
from .result import SolveResult, accept_at_floor, matrix_of, relative_residual

#: prolongation smoothing of the SA hierarchy below this h/dx: Jacobi (robust for thin plates), else energy
#: minimization (faster for thick ones).  Measured (docs/performance.md): on thin plates Jacobi (omega 4/3,
#: two sweeps) converges where energy smoothing stalls (80 x 80 quarter, h/dx = 0.2: 25 iterations against
#: > 300; 160 x 160, h/dx = 0.5: 16 against > 300) and halves the iterations at h/dx = 1 (9 against 17); on
#: thick plates it is slower (320 x 320, h/dx = 80: 16 iterations, 31.5 s against 12, 22.2 s).
JACOBI_SMOOTHING_BELOW = 2.0
PROLONGATION_SMOOTHING = {
    "energy": ("energy", {"krylov": "cg", "maxiter": 2}),
    "jacobi": ("jacobi", {"omega": 4.0 / 3.0, "degree": 2}),
}


def amg_smoothing_for(h_over_dx: float | None) -> str:
    """``jacobi`` for thin plates (h/dx < :data:`JACOBI_SMOOTHING_BELOW`) and when h/dx is unknown, else ``energy``."""
    return "energy" if h_over_dx is not None and h_over_dx >= JACOBI_SMOOTHING_BELOW else "jacobi"


def amg_hierarchy(A, B, *, blocksize: int = 1, smoothing: str = "jacobi"):
    import pyamg

    if A.dtype != np.float64:       # a float32 preconditioner operator: PyAMG's hierarchy and smoothers in float64
        A = A.astype(np.float64)
    if blocksize > 1 and A.shape[0] % blocksize == 0:
        A = sp.bsr_matrix(A, blocksize=(blocksize, blocksize))
    # PyAMG by default first "improves" every near-nullspace vector by 4 symmetric block Gauss-Seidel
    # sweeps.  Ours are exact (rigid modes) or already low-energy (Kirchhoff modes): on thick plates that
    # step was 1.2-2.5 s of a 2.8-3.5 s setup at 76,800 DOFs and bought 13 instead of 16 iterations, so it is
    # skipped there; on thin plates it is what makes the hierarchy converge (80 x 80 quarter, h/dx = 0.2:
    # 25 iterations with it, a stall without), so it stays (docs/performance.md).
    extra = {"improve_candidates": None} if smoothing == "energy" else {}
    return pyamg.smoothed_aggregation_solver(
        A, B=B, symmetry="hermitian", strength="symmetric", **extra,
        smooth=PROLONGATION_SMOOTHING[smoothing],
        presmoother=("block_gauss_seidel", {"sweep": "symmetric"}),
        postsmoother=("block_gauss_seidel", {"sweep": "symmetric"}),
        max_coarse=500, coarse_solver="splu")


#: a CG solve shows its progress line (iteration, relative residual) once it has run this many seconds
PROGRESS_AFTER_S = 3.0


class CGProgress:
    """One line on stderr, rewritten in place, ``cg: iteration k, relative residual r (t s)``, once the solve
    has taken :data:`PROGRESS_AFTER_S`; ``enabled`` None: only when stderr is a terminal (as ADR's bar)."""

    def __init__(self, enabled=None, stream=None, t0: float | None = None):
        import sys

        self.stream = stream or sys.stderr
        self.on = bool(self.stream.isatty()) if enabled is None else bool(enabled)
        self.t0 = time.perf_counter() if t0 is None else t0
        self.shown = False

    def __call__(self, k: int, res: float) -> None:
        if self.on and time.perf_counter() - self.t0 >= PROGRESS_AFTER_S:
            self.stream.write(f"\rcg: iteration {k}, relative residual {res:.2e} "
                              f"({time.perf_counter() - self.t0:.0f} s)")
            self.stream.flush()
            self.shown = True

    def close(self) -> None:
        if self.shown:
            self.stream.write("\n")
            self.stream.flush()


def hierarchy_key(n: int, blocksize: int) -> str:
    """The key of a system's pd-sa hierarchy in ``SolveOptions.amg_cache``."""
    return f"pd-sa:{n}:{blocksize}"


def _amg_engine(K, precond, B, blocksize: int, h_over_dx, operator, engine: str = "auto", progress=None,
                release_precond=None, cache=None, n_dofs: int | None = None):
    """The preconditioner and the CG that uses it: ``(name, cg, hierarchy bytes, fine operator)`` with
    ``cg(rhs, tol, maxiter) -> (x, absolute residual norms)``; ``K``, ``precond`` (the hierarchy's operator)
    and ``operator`` (matrix-free K, or None) are getters, called only when the engine needs them (pd-sa with
    an operator never calls ``K``).

    ``pd-sa`` (:mod:`pd_implicit.linalg.multigrid`, needs whole nodal blocks and B): Chebyshev smoothing with
    K itself (matrix-free when ``operator`` is given), a Jacobi-smoothed prolongator built on the bond-only
    operator, which is dropped (and ``release_precond()`` called, so that its owner drops it too) before the
    matrix-free operator is built: the two largest arrays of a solve are never held together.
    ``pyamg-sa``: PyAMG's hierarchy and V-cycle on the bond-only operator (:func:`amg_hierarchy`; thin plates:
    Jacobi degree 2 with candidate improvement, which they need, docs/stability.md).  ``B``: the candidates, or a
    callable returning them (asked for once, when the tentative prolongator is built, and not held after it);
    ``n_dofs``: the system's size."""
    import pyamg

    if engine not in AMG_ENGINES:
        raise ValueError(f"unknown AMG engine {engine!r} (one of {', '.join(AMG_ENGINES)})")
    if B is not None and not callable(B):
        B = (lambda B_: lambda: B_)(B)
    n = n_dofs
    if engine == "auto":
        # pd-sa at every thickness: faster than pyamg-sa from h/dx = 20 down to 0.05 on the seed's plate
        # (160 x 160), and convergent where PyAMG's V-cycle stalls there (h/dx <= 0.5; docs/stability.md)
        engine = "pd-sa"
    if engine == "pd-sa" and B is not None and blocksize > 1 and n % blocksize == 0:
        key = hierarchy_key(n, blocksize)
        lam = None
        if cache is not None and key in cache:
            # a previous solve's hierarchy, smoother diagonal and largest eigenvalue of D^-1 K (crack growth: cutting
            # bonds lowers K near the crack only; CG stays exact with any SPD preconditioner, docs/growth.md)
            Dinv, P, coarse, levels, lam = cache[key]
        else:
            Ap = precond()
            # the smoother's diagonal blocks: the bond-only operator's when K is applied matrix-free (within 3.6 %
            # of K's, the same CG iterations on the seed's plate, in plane, thin and inclined: docs/performance.md)
            # (in place when the owner is told it may drop Ap: one copy of the blocks; a kept Ap returns the same
            # inverses the next time, as its diag_inv)
            Dinv = multigrid.block_diag_inv(Ap, blocksize, overwrite=release_precond is not None)
            P, Ac, Bc = multigrid.fine_level(Ap, B, blocksize, Dpinv=Dinv)
            del Ap
            if release_precond is not None:     # the bond-only operator is not held while PyAMG builds the coarse levels
                release_precond()
            coarse, levels = multigrid.coarse_solver(Ac, Bc)
            del Ac, Bc

        if release_precond is not None:
            release_precond()
        fine = operator() if operator is not None else None
        if fine is None:                  # no matrix-free operator after all: K, and its own diagonal blocks
            fine = K()
            Dinv = multigrid.block_diag_inv(fine, blocksize)
            name = "pd-sa"
        else:
            name = "pd-sa (matrix-free)"
        # smoothed with op_smoother(fine): the trapezoid strain's operator when K has the second-order one (0.8x a
        # product, the same iterations: docs/performance.md); CG's products stay K's
        M = multigrid.vcycle(op_smoother(fine), Dinv, P, coarse, levels, lam_max=lam)
        if cache is not None and key not in cache:
            cache[key] = (Dinv, P, coarse, levels, M.hi / multigrid.CHEBYSHEV_SAFETY)
        apply_K = as_apply(fine)

        def cg(rhs, tol, maxiter):
            x, hist = multigrid.pcg(apply_K, rhs, M, tol, maxiter, callback=progress)
            nr = float(np.linalg.norm(rhs))
            return x, [h * nr for h in hist]

        return name, cg, M.memory_bytes(), fine
    ml = amg_hierarchy(precond(), None if B is None else B(), blocksize=blocksize,
                       smoothing=amg_smoothing_for(h_over_dx))
    M = ml.aspreconditioner(cycle="V")

    Km = K()

    def cg(rhs, tol, maxiter):
        res: list = []
        x, _info = pyamg.krylov.cg(Km, rhs, M=M, tol=tol, criteria="rr", maxiter=maxiter, residuals=res)
        return x, res

    nbytes = multigrid.matrix_bytes(getattr(lv, n, None) for lv in ml.levels for n in ("A", "P", "R"))
    return "pyamg-sa", cg, nbytes, Km


def solve_amg(K, f, rtol: float, B=None, maxiter: int | None = None, blocksize: int = 1,
              precond_operator=None, h_over_dx: float | None = None, operator=None,
              engine: str = "auto", progress: bool | None = None, release_precond=None, cache=None) -> SolveResult:
    """CG on K preconditioned by an SA V-cycle whose hierarchy is built on ``precond_operator`` (default
    K itself).  ``operator``: a matrix-free ``K u`` (or a callable returning one) used for CG's products
    and the finest level's smoothing instead of the CSR product (3-4x faster on the seed's plate).
    ``engine``: ``auto`` (= ``pd-sa``), ``pd-sa`` or ``pyamg-sa`` (see :func:`_amg_engine`);
    ``pd-sa`` falls back to ``pyamg-sa`` when B is missing or the DOFs are not whole nodal blocks of
    ``blocksize > 1`` (the pipeline's pinned free plates keep whole blocks, see
    :func:`pd_implicit.linalg.constraints.pinned_matrix`).  ``B``: the near-nullspace, or a callable returning it
    (pd-sa asks for it once and drops it after the tentative prolongator).  ``release_precond``: called by pd-sa
    once its hierarchy is built (the bond-only operator is not needed after that; the pipeline's systems drop it).
    ``cache``: a dict keeping the pd-sa hierarchy (:func:`hierarchy_key`): one found there for a system of the same
    size is used instead of building one (the bond-only operator is then never asked for)."""
    t0 = time.perf_counter()
    def get_K():
        return matrix_of(K)

    def getter(x):
        return x if x is None or (callable(x) and not hasattr(x, "matvec") and not sp.issparse(x)) else (lambda: x)

    precond = getter(precond_operator) or get_K
    bar = CGProgress(progress, t0=t0)
    engine, cg, nbytes, fine = _amg_engine(get_K, precond, B, blocksize, h_over_dx, getter(operator), engine,
                                           progress=bar, release_precond=release_precond, cache=cache,
                                           n_dofs=int(np.shape(f)[0]))
    # K u for the residuals: the matrix-free operator with pd-sa (K itself is then never assembled)
    Kop = fine if engine.startswith("pd-sa") else get_K()
    maxiter = maxiter or 1000
    u, res = cg(f, rtol, maxiter)
    rr = relative_residual(Kop, u, f)
    # CG's recurrence residual can drift below rtol while the true one is still above it: solve for a
    # correction (K du = f - K u), at most twice.  (Restarting pyamg's cg with x0 = u was measured to
    # diverge here, to 1e62.)  The best iterate by true residual is kept.
    nf = np.linalg.norm(f) or 1.0
    for _ in range(2):
        if rr <= rtol or len(res) - 1 >= maxiter or not np.all(np.isfinite(u)):
            break
        r = f - Kop @ u
        du, more = cg(r, min(0.5, 0.5 * rtol * nf / np.linalg.norm(r)), maxiter - (len(res) - 1))
        cand = u + du
        rc = relative_residual(Kop, cand, f)
        res = list(res) + list(more[1:])   # the correction's residual r - K du is the whole system's residual
        if not (np.all(np.isfinite(cand)) and rc < rr):
            break
        u, rr = cand, rc
    bar.close()
    finite = bool(np.all(np.isfinite(u)))
    conv = finite and rr <= rtol * 1.0001
    out = SolveResult(u=u, method="amg", converged=conv, iterations=max(len(res) - 1, 0),
                      relative_residual=rr, seconds=time.perf_counter() - t0,
                      residual_history=[float(r / nf) for r in res], tolerance=rtol, backend=engine,
                      precond_bytes=nbytes)
    # the rounding floor needs |K| |u|: matrix-free when the operator gives it (pd-sa), else K assembled, only
    # when the solve missed rtol
    return accept_at_floor(out, Kop if has_abs_matvec(Kop) else get_K, f, rtol) if finite else out


