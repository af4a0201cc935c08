"""Linear solvers behind one small interface: ``solve(K, f, method, rtol, ...) -> SolveResult``.

Backends
    ``direct``  MKL PARDISO's Cholesky through PyPardiso when it is installed (the optional extra
                ``pd-implicit[fast]``), else SciPy's SuperLU (COLAMD ordering; measured faster here than its
                symmetric orderings).  Measured on the seed's plate (160 x 160, 76,800 DOFs): PARDISO 5.9 s,
                SuperLU 152 s (docs/performance.md);
    ``amg``     CG on K, preconditioned by one smoothed-aggregation V-cycle whose hierarchy is built on
                a cheaper operator (the bond-only operator without the dilatation terms: a one-horizon
                stencil with half the nonzeros, spectrally close to K), with the block's rigid and
                Kirchhoff modes as near-nullspace.  Engine ``pd-sa`` (default, :mod:`pd_implicit.multigrid`):
                K u matrix-free for CG and the finest level's Chebyshev smoothing, PyAMG below;
                ``pyamg-sa``: PyAMG's own V-cycle (block Gauss-Seidel on the bond-only operator);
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

#: above this many DOFs ``auto`` prefers AMG to the direct backend (measured crossovers, docs/performance.md)
#: PARDISO ties with AMG on thick plates up to 76,800 DOFs in bench_direct (1.03-1.12x) but loses on the
#: symmetry-reduced plates the pipeline solves (4,800-19,200 DOFs: 1.4-2.7x, docs/stability.md and the
#: speed-accuracy study; 76,800: 7.1 s against 4.3 s end to end), so thick plates go to AMG above 3,000
#: DOFs with either backend (with pd-sa AMG is faster still: 2.2-2.5x against PARDISO at 19,200-76,800).
AUTO_DIRECT_MAX_DOFS = {"superlu": 3_000, "pardiso": 3_000}
#: a thin block (h/dx < 1) goes to the direct solver above this many DOFs (when it fits in memory).  With
#: the pd-sa engine AMG was faster than PARDISO on every thin system measured up to 19,200 DOFs (4,800 DOFs,
#: h/dx = 0.5 ... 0.05: 1.7-5.3x; 19,200: h/dx = 0.5 whole plate 2.0x, quarter plates at 0.5 / 0.2 2.4x /
#: 1.3x) except the quarter plates at h/dx 0.1 and 0.05 (1.2x / 1.4x slower), and slower at 76,800 DOFs,
#: h/dx = 0.5 (8.2 s against 6.3 s; docs/stability.md, docs/performance.md); 40,000 lies between.
AUTO_THIN_DIRECT_MIN_DOFS = 40_000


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
    backend: str | None = None      # the direct backend (pardiso, superlu) or the AMG engine (pd-sa, pyamg-sa)
    tolerance: float | None = None  # the tolerance applied: rtol, or the rounding floor when that is higher
    factor_bytes: float | None = None  # a direct solve's factor memory (PARDISO's report; SuperLU's L + U)
    precond_bytes: float | None = None  # an AMG solve's hierarchy memory (its matrices, not the finest operator)

    def summary(self) -> dict:
        out = {"method": self.method, "converged": bool(self.converged), "iterations": int(self.iterations),
               "relative_residual": float(self.relative_residual)}
        if self.backend:
            out["backend"] = self.backend
        return out


def relative_residual(K, u, f) -> float:
    nf = np.linalg.norm(f)
    r = np.linalg.norm(f - K @ u)
    return float(r / nf) if nf > 0 else float(r)


def rounding_floor(K, u, f) -> float:
    """The smallest relative residual that double precision can certify for ``u``:
    ``4 eps || |K| |u| || / ||f||`` (the rounding error of evaluating ``f - K u`` itself).  Thin plates
    (h/dx < 1) reach 1e-8 here: measured 2.9e-9 / 4.5e-8 / 2.3e-7 for 80 x 80 at h/dx = 0.5, 160 x 160 at
    0.5 and 80 x 80 at 0.05 (the direct residuals ended at 1.2e-9, 1.9e-8, 9.2e-8)."""
    nf = np.linalg.norm(f) or 1.0
    return float(4.0 * np.finfo(float).eps * np.linalg.norm(abs(K) @ np.abs(u)) / nf)


def _accept_at_floor(res: SolveResult, K, f, rtol: float) -> SolveResult:
    """A residual cannot be certified below its own rounding error: a result that misses rtol but lies
    under :func:`rounding_floor` is accepted there, with a note naming both."""
    if res.relative_residual > rtol:
        floor = rounding_floor(K, res.u, f)
        if res.relative_residual <= floor:
            res.converged, res.tolerance = True, floor
            res.notes.append(f"rtol {rtol:.1e} is below this system's rounding floor {floor:.1e} "
                             "(4 eps |K||u| / |f|, thin plates are ill-conditioned): accepted at the floor")
    return res


def available_memory_bytes() -> int:
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:  # pragma: no cover - not Linux
        pass
    return 1 << 62


DIRECT_BACKENDS = ("auto", "pardiso", "superlu")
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


def _refuse(n: int, need: float, have: float, backend: str):
    raise SolverError(f"a direct ({backend}) factorization of {n:,} DOFs would need about {need / 2**30:.1f} GiB "
                      f"(available {have / 2**30:.1f} GiB); use --solver amg or a coarser spacing")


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
                _refuse(A.shape[0], self.bytes, max_bytes / 0.7, "pardiso")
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


def solve_direct(K, f, rtol: float, *, check_memory: bool = True, backend: str = "auto") -> SolveResult:
    """Factorize K (``backend``: ``pardiso`` when installed, else SciPy's ``superlu``) and solve, with up to
    :data:`MAX_REFINEMENT_STEPS` steps of iterative refinement while the solve misses rtol.  Refuses (SolverError) before it starts
    when the factorization would not fit in 70 % of the available memory."""
    t0 = time.perf_counter()
    name = resolve_direct_backend(backend)
    n = K.shape[0]
    have = available_memory_bytes()
    if check_memory:
        need = estimate_direct_bytes(K, name)
        if need > 0.7 * have:
            _refuse(n, need, have, name)
    try:
        fac = DIRECT_FACTORIZATIONS[name](K, 0.7 * have if check_memory else None)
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
    return _accept_at_floor(res, K, f, rtol)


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


#: AMG engines: ``pd-sa`` (:mod:`pd_implicit.multigrid`, matrix-free finest level) and ``pyamg-sa``
#: (PyAMG's V-cycle, :func:`amg_hierarchy`)
AMG_ENGINES = ("auto", "pd-sa", "pyamg-sa")


def _amg_engine(K, Ap, B, blocksize: int, h_over_dx, operator, engine: str = "auto"):
    """The preconditioner and the CG that uses it: ``(name, cg, hierarchy bytes)`` with
    ``cg(rhs, tol, maxiter) -> (x, absolute residual norms)``.

    ``pd-sa`` (:mod:`pd_implicit.multigrid`, needs whole nodal blocks and B): Chebyshev smoothing with
    K itself (matrix-free when ``operator`` is given; a callable is only called here), a Jacobi-smoothed
    prolongator built on ``Ap``.  ``pyamg-sa``: PyAMG's hierarchy and V-cycle on ``Ap``
    (:func:`amg_hierarchy`; thin plates: Jacobi degree 2 with candidate improvement, which they need,
    docs/stability.md)."""
    import pyamg

    from . import multigrid

    if engine not in AMG_ENGINES:
        raise ValueError(f"unknown AMG engine {engine!r} (one of {', '.join(AMG_ENGINES)})")
    whole_blocks = blocksize > 1 and K.shape[0] % blocksize == 0 and Ap.shape == K.shape
    if engine == "auto":
        # pd-sa at every thickness: faster than pyamg-sa from h/dx = 20 down to 0.05 on the seed's plate
        # (160 x 160), and convergent where PyAMG's V-cycle stalls there (h/dx <= 0.5; docs/stability.md)
        engine = "pd-sa"
    if engine == "pd-sa" and B is not None and whole_blocks:
        if callable(operator) and not hasattr(operator, "matvec"):
            operator = operator()
        fine = operator if operator is not None else K
        M = multigrid.build(fine, Ap, B, blocksize, Dinv=multigrid.block_diag_inv(K, blocksize))
        apply_K = multigrid.as_apply(fine)

        def cg(rhs, tol, maxiter):
            x, hist = multigrid.pcg(apply_K, rhs, M, tol, maxiter)
            nr = float(np.linalg.norm(rhs))
            return x, [h * nr for h in hist]

        return "pd-sa" + (" (matrix-free)" if operator is not None else ""), cg, M.memory_bytes()
    ml = amg_hierarchy(Ap, B, blocksize=blocksize, smoothing=amg_smoothing_for(h_over_dx))
    M = ml.aspreconditioner(cycle="V")

    def cg(rhs, tol, maxiter):
        res: list = []
        x, _info = pyamg.krylov.cg(K, rhs, M=M, tol=tol, criteria="rr", maxiter=maxiter, residuals=res)
        return x, res

    return "pyamg-sa", cg, multigrid.matrix_bytes(getattr(lv, n, None) for lv in ml.levels for n in ("A", "P", "R"))


def solve_amg(K, f, rtol: float, B=None, maxiter: int | None = None, blocksize: int = 1,
              precond_operator=None, h_over_dx: float | None = None, operator=None,
              engine: str = "auto") -> SolveResult:
    """CG on K preconditioned by an SA V-cycle whose hierarchy is built on ``precond_operator`` (default
    K itself).  ``operator``: a matrix-free ``K u`` (or a callable returning one) used for CG's products
    and the finest level's smoothing instead of the CSR product (3-4x faster on the seed's plate).
    ``engine``: ``auto`` (= ``pd-sa``), ``pd-sa`` or ``pyamg-sa`` (see :func:`_amg_engine`);
    ``pd-sa`` falls back to ``pyamg-sa`` when B is missing or the DOFs are not whole nodal blocks of
    ``blocksize > 1`` (the pipeline's pinned free plates keep whole blocks, see
    :func:`pd_implicit.forces.pinned_matrix`)."""
    t0 = time.perf_counter()
    if callable(precond_operator):
        precond_operator = precond_operator()
    Ap = K if precond_operator is None else precond_operator
    engine, cg, nbytes = _amg_engine(K, Ap, B, blocksize, h_over_dx, operator, engine)
    maxiter = maxiter or 1000
    u, res = cg(f, rtol, maxiter)
    rr = relative_residual(K, u, f)
    # CG's recurrence residual can drift below rtol while the true one is still above it: solve for a
    # correction (K du = f - K u), at most twice.  (Restarting pyamg's cg with x0 = u was measured to
    # diverge here, to 1e62.)  The best iterate by true residual is kept.
    nf = np.linalg.norm(f) or 1.0
    for _ in range(2):
        if rr <= rtol or len(res) - 1 >= maxiter or not np.all(np.isfinite(u)):
            break
        r = f - K @ u
        du, more = cg(r, min(0.5, 0.5 * rtol * nf / np.linalg.norm(r)), maxiter - (len(res) - 1))
        cand = u + du
        rc = relative_residual(K, cand, f)
        res = list(res) + list(more[1:])   # the correction's residual r - K du is the whole system's residual
        if not (np.all(np.isfinite(cand)) and rc < rr):
            break
        u, rr = cand, rc
    finite = bool(np.all(np.isfinite(u)))
    conv = finite and rr <= rtol * 1.0001
    out = SolveResult(u=u, method="amg", converged=conv, iterations=max(len(res) - 1, 0),
                      relative_residual=rr, seconds=time.perf_counter() - t0,
                      residual_history=[float(r / nf) for r in res], tolerance=rtol, backend=engine,
                      precond_bytes=nbytes)
    return _accept_at_floor(out, K, f, rtol) if finite else out


def solve(K, f, method: str = "auto", rtol: float = 1e-8, *, B=None, maxiter: int | None = None,
          blocksize: int = 1, precond_operator=None, adr_options: dict | None = None,
          thin: bool = False, direct_backend: str = "auto", h_over_dx: float | None = None,
          operator=None, engine: str = "auto") -> SolveResult:
    """Solve ``K u = f`` with the named method (see module docstring).

    ``precond_operator``: the matrix AMG builds its hierarchy on, or a callable returning it (so that it
    is only assembled when AMG runs); ``operator``: matrix-free ``K u`` for AMG's CG and finest level
    (or a callable returning it); ``engine``: ``auto``, ``pd-sa`` or ``pyamg-sa`` (:func:`solve_amg`).
    ``h_over_dx`` picks pyamg-sa's prolongation smoothing (:func:`amg_smoothing_for`).
    ``direct_backend``: ``auto`` (PARDISO when installed, else SuperLU), ``pardiso`` or ``superlu``.

    ``auto``: direct up to :data:`AUTO_DIRECT_MAX_DOFS` of the backend; direct also for a ``thin`` block
    (h/dx < 1, where AMG needs 3-20x more iterations than at h/dx = 8) above
    :data:`AUTO_THIN_DIRECT_MIN_DOFS`; both only when the factorization fits in memory; otherwise AMG,
    falling back to direct when AMG misses rtol and the factorization fits."""
    if method == "direct":
        return solve_direct(K, f, rtol, backend=direct_backend)
    if method == "amg":
        return solve_amg(K, f, rtol, B=B, maxiter=maxiter, blocksize=blocksize,
                         precond_operator=precond_operator, h_over_dx=h_over_dx, operator=operator,
                         engine=engine)
    if method == "adr":
        from .adr import solve_adr

        return solve_adr(K, f, rtol, maxiter=maxiter, **(adr_options or {}))
    if method == "auto":
        backend = resolve_direct_backend(direct_backend)
        fits = estimate_direct_bytes(K, backend) <= 0.7 * available_memory_bytes()
        if fits and K.shape[0] <= AUTO_DIRECT_MAX_DOFS[backend]:
            return solve_direct(K, f, rtol, backend=backend)
        if fits and thin and K.shape[0] > AUTO_THIN_DIRECT_MIN_DOFS:
            r = solve_direct(K, f, rtol, backend=backend)
            r.notes.append(f"auto: thin plate (h/dx < 1) with more than {AUTO_THIN_DIRECT_MIN_DOFS:,} DOFs: "
                           "direct solver chosen")
            return r
        r = solve_amg(K, f, rtol, B=B, maxiter=maxiter, blocksize=blocksize,
                      precond_operator=precond_operator, h_over_dx=h_over_dx, operator=operator,
                      engine=engine)
        if not r.converged:
            stall = (f"amg stalled at relative residual {r.relative_residual:.2e} after "
                     f"{r.iterations} iterations")
            try:
                r2 = solve_direct(K, f, rtol, backend=backend)
            except SolverError as exc:
                r.notes.append(f"{stall}; no direct fallback: {exc}")
                return r
            r2.notes.append(f"{stall}; fell back to direct")
            return r2
        return r
    raise ValueError(f"unknown solver method {method!r}")
