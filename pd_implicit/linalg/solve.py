"""One entry point, :func:`solve`, over the methods, and the ``auto`` policy :func:`choose_method`.

Methods
    ``direct``  :mod:`pd_implicit.linalg.direct` (PARDISO when installed, else SuperLU);
    ``amg``     CG preconditioned by smoothed aggregation, :mod:`pd_implicit.linalg.amg`;
    ``adr``     adaptive dynamic relaxation, :mod:`pd_implicit.linalg.adr`;
    ``auto``    :func:`choose_method`: direct for small systems, AMG above (falling back to direct when
                AMG stalls).

A system with a ``nullspace`` (an unsupported body under a self-equilibrated load) is solved with its
``pins`` held at zero, then the zero-energy modes are projected out (:mod:`pd_implicit.linalg.constraints`).

Matrix-free (issue 17): with a system whose ``operator()`` also gives ``|K| x``
(:class:`pd_implicit.core.force.MatrixFreeOperator`), ADR and the pd-sa multigrid never assemble K: the
products, residuals, ADR's mass, the pinned rows of a free plate and the rounding floor come from the
operator (and pd-sa's hierarchy from the bond-only operator); the direct backends and ``pyamg-sa`` assemble K.

Every result carries the *true* relative residual ``||f - K u|| / ||f||`` of the whole system; a solve that
misses ``rtol`` is returned with ``converged=False`` (the CLI exits with status 3), never as if it were fine.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import SolverError
from .adr import solve_adr
from .amg import solve_amg
from .constraints import (PinnedOperator, ReducedOperator, has_abs_matvec, operator_rows, pinned_matrix,
                          remove_modes)
from .direct import fits, resolve_direct_backend, solve_direct
from .options import METHODS, LinearSystem, MatrixSystem, SolveOptions  # noqa: F401  (re-exported)
from .result import SolveResult, relative_residual

__all__ = ["choose_method", "solve", "SolveOptions", "MatrixSystem", "SolveResult"]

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
#: h/dx = 0.5 (8.2 s against 6.3 s; docs/stability.md, docs/performance.md); 40,000 lies between.  Only for
#: PARDISO: with SciPy's SuperLU (the default install) the seed's plate at h = 0.005 mm, dx = 0.00625 mm
#: (quarter, 76,800 DOFs) ran for more than 10 minutes where pd-sa takes seconds (issue 16), so a thin block
#: never goes to SuperLU by size (None).
AUTO_THIN_DIRECT_MIN_DOFS = {"pardiso": 40_000, "superlu": None}
#: iterative methods solve a pinned system to rtol / PIN_RTOL_FACTOR: the pins carry a reaction of the
#: order of the pinned system's residual in its softest (rigid-like) modes, the ones an iterative method
#: resolves last (measured 6.4x rtol for ADR on a free plate); the whole system's residual is checked after.
PIN_RTOL_FACTOR = 20.0


def choose_method(system: LinearSystem, options: SolveOptions = SolveOptions()) -> tuple[str, str | None]:
    """The ``auto`` policy: ``("direct" | "amg", note or None)``, from the size of the system, whether it is
    ``thin``, the direct backend that is installed and whether its factorization fits in memory.

    Direct up to :data:`AUTO_DIRECT_MAX_DOFS` of the backend; direct also for a thin system (h/dx < 1, where
    AMG needs 3-20x more iterations than at h/dx = 8) above :data:`AUTO_THIN_DIRECT_MIN_DOFS` of the backend
    that is installed (PARDISO only); otherwise AMG.  A system that goes to AMG with every backend does not ask
    which one is installed (importing PyPardiso searches for MKL: 0.6-0.8 s CPU of a warm demo run where it is installed)."""
    shape = _Shape(system)
    n = shape.shape[0]
    if options.direct_backend == "auto" and n > max(AUTO_DIRECT_MAX_DOFS.values()) and not (
            system.thin and any(t is not None and n > t for t in AUTO_THIN_DIRECT_MIN_DOFS.values())):
        return "amg", None
    backend = resolve_direct_backend(options.direct_backend)
    ok = fits(shape, backend)
    if ok and n <= AUTO_DIRECT_MAX_DOFS[backend]:
        return "direct", None
    thin_min = AUTO_THIN_DIRECT_MIN_DOFS[backend]
    if ok and system.thin and thin_min is not None and n > thin_min:
        return "direct", (f"auto: thin plate (h/dx < 1) with more than {thin_min:,} DOFs: "
                          f"direct solver ({backend}) chosen")
    return "amg", None


class _Shape:
    """The size and stored entries of a system's K, read without assembling it when the system can count them
    (``n``, ``nnz``: :class:`pd_implicit.core.system.BlockSystem`)."""

    def __init__(self, system):
        if hasattr(system, "nnz") and hasattr(system, "n"):
            self.shape, self.nnz = (system.n, system.n), system.nnz
        else:
            self.shape, self.nnz = system.K.shape, system.K.nnz


def _matrix(system):
    """The assembled K of ``system`` (building it if it was deferred)."""
    K = system.K
    return K() if isinstance(K, _LazyPinned) else K


def _lazy_K(system):
    """K of ``system`` when it is first needed (a matrix-free pd-sa solve may never need it)."""
    return lambda: _matrix(system)


def solve(system: LinearSystem, method: str = "auto", options: SolveOptions | None = None) -> SolveResult:
    """Solve ``system.K u = system.f`` by ``method`` (module docstring) with ``options``."""
    options = options or SolveOptions()
    if method not in METHODS:
        raise ValueError(f"unknown solver method {method!r}")
    if not np.any(system.f):
        return SolveResult(u=np.zeros(system.f.shape[0]), method=method, converged=True, iterations=0,
                           relative_residual=0.0, notes=["the loads cancel: zero solution"])
    if system.nullspace is not None:
        return _solve_constrained(system, method, options)
    return _run(system, method, options)


def _run(system: LinearSystem, method: str, options: SolveOptions, *, rtol: float | None = None,
         adr_rows=None) -> SolveResult:
    """One method on one (definite) system."""
    rtol = options.rtol if rtol is None else rtol
    if method == "auto":
        method, note = choose_method(system, options)
        res = _run(system, method, options, rtol=rtol)
        if note:
            res.notes.append(note)
        if method == "amg" and not res.converged:
            res = _fall_back_to_direct(system, options, rtol, res)
        return res
    if method == "direct":
        return solve_direct(_matrix(system), system.f, rtol, backend=options.direct_backend)
    if method == "amg":
        return solve_amg(_lazy_K(system), system.f, rtol, B=_candidates(system), maxiter=options.max_iterations,
                         blocksize=system.blocksize, precond_operator=system.bond_only,
                         h_over_dx=system.h_over_dx, operator=system.operator, engine=options.amg_engine,
                         progress=options.cg_progress, release_precond=getattr(system, "done_with_bond_only", None),
                         cache=options.amg_cache)
    # ADR matrix-free when the operator also gives |K| x (its Gerschgorin mass): K is then never assembled
    op = system.operator()
    K = None if has_abs_matvec(op) else _matrix(system)
    return solve_adr(K, system.f, rtol, maxiter=options.max_iterations, operator=op,
                     snapshots=tuple(options.adr_snapshots), progress=options.adr_progress,
                     time_limit=options.adr_time_limit, constraint_rows=adr_rows)


def _fall_back_to_direct(system, options, rtol, res: SolveResult) -> SolveResult:
    stall = f"amg stalled at relative residual {res.relative_residual:.2e} after {res.iterations} iterations"
    try:
        r2 = solve_direct(_matrix(system), system.f, rtol, backend=options.direct_backend)
    except SolverError as exc:
        res.notes.append(f"{stall}; no direct fallback: {exc}")
        return res
    r2.notes.append(f"{stall}; fell back to direct")
    return r2


def _solve_constrained(system: LinearSystem, method: str, options: SolveOptions) -> SolveResult:
    """Pin ``system.pins``, solve, project ``system.nullspace`` out (module docstring).

    ADR integrates the reduced system (the pinned DOFs removed) and stops on the whole system's residual
    (the removed rows' residual included); the other methods solve the same system at full size with the
    pinned rows and columns set to the identity and a zero load there, which keeps the nodal blocks whole
    for the multigrid (pd-sa) and changes nothing for direct solves."""
    f, pins = system.f, np.asarray(system.pins)
    if pins.size != system.nullspace.shape[1]:
        raise ValueError(f"{pins.size} pins for {system.nullspace.shape[1]} zero-energy modes")
    n = f.shape[0]
    keep = np.setdiff1d(np.arange(n), pins)
    if method == "adr":
        B = system.near_nullspace
        op = system.operator()
        if has_abs_matvec(op):
            # matrix-free: the reduced operator's products and mass, the pinned rows from the operator
            Kk, rows = None, operator_rows(op, pins, keep)
        else:
            K = _matrix(system)
            Kk, rows = K[keep][:, keep].tocsr(), K[pins][:, keep].tocsr()
        reduced = MatrixSystem(Kk, f[keep], blocksize=1, near_nullspace=None if B is None else B[keep],
                               matrix_free=None if op is None else ReducedOperator(op, keep))
        res = _run(reduced, "adr", options, adr_rows=(rows, f[pins]))
        sol = res.u
        rtol_pin = options.rtol
    else:
        fp = f.copy()
        fp[pins] = 0.0
        rtol_pin = options.rtol if method == "direct" else options.rtol / PIN_RTOL_FACTOR
        pinned = _pinned_system(system, pins, fp)
        res = _run(pinned, method, options, rtol=rtol_pin)
        sol = res.u[keep]
    v = np.zeros(n)      # the pinned solution (zero at the pins)
    v[keep] = sol
    u = remove_modes(v, system.nullspace)   # K R = 0: the residual does not change
    Kop = _whole_operator(system)
    res.relative_residual = relative_residual(Kop, u, f)
    if method != "adr":
        u = _refine_pinned(system, pinned, method, options, pins, keep, u, res, rtol_pin)
    res.u = u
    # (1 + 1e-6): the ADR stop test and this check evaluate K u by different products (the reduced operator and
    # the pinned rows, against the whole operator after the projection; or CSR products)
    res.converged = bool(res.converged and res.relative_residual <= max(options.rtol, res.tolerance or 0.0) * (1 + 1e-6))
    res.notes.append("unsupported plate under a self-equilibrated load: rigid-body modes removed "
                     "(the solution is L2-orthogonal to them)")
    return res


#: at most this many correction solves when the pins' reaction leaves the whole system's residual above rtol
PIN_REFINEMENTS = 2


def _refine_pinned(system, pinned, method, options, pins, keep, u, res, rtol_pin):
    """Iterative refinement of a pinned solve: the pins carry the sum of the free rows' residual (for w = 1, of
    every w row), which on a large plate can exceed rtol although every free row met rtol / PIN_RTOL_FACTOR
    (measured: 2.9e-8 at rtol 1e-8 on a 119,052-DOF free quarter plate in bending). Each round solves the
    pinned system (``pinned``, its pinned matrices kept) for the residual and adds the correction."""
    f, Kop = system.f, _whole_operator(system)
    for k in range(PIN_REFINEMENTS):
        if res.relative_residual <= options.rtol:
            break
        r = f - Kop @ u
        r[pins] = 0.0
        c = _run(dataclasses.replace(pinned, f=r), method, options, rtol=rtol_pin)
        dv = np.zeros_like(u)
        dv[keep] = c.u[keep]
        u = remove_modes(u + dv, system.nullspace)
        res.relative_residual = relative_residual(Kop, u, f)
        res.iterations = (res.iterations or 0) + (c.iterations or 0)
        res.notes.append(f"pinned solve refined ({k + 1}): whole-system residual {res.relative_residual:.2e}")
    return u


def _pinned_system(system, pins, rhs) -> MatrixSystem:
    """The pinned system (pinned rows and columns the identity, ``rhs`` zero there); its K is assembled only
    when the method needs it (a matrix-free pd-sa solve does not), and its pinned bond-only matrix and
    operator once (copies of it with another right-hand side share them)."""
    kept = {}

    def once(name, build):
        def get():
            if name not in kept:
                kept[name] = build()
            return kept[name]
        return get

    return MatrixSystem(_LazyPinned(system, pins), rhs, blocksize=system.blocksize,
                        near_nullspace=system.near_nullspace, thin=system.thin, h_over_dx=system.h_over_dx,
                        bond_only_matrix=once("bond_only", lambda: _pinned_bond_only(system, pins)),
                        matrix_free=once("operator", lambda: _pinned_operator(system, pins)))


def _candidates(system):
    """The system's near-nullspace for :func:`solve_amg`: a getter when the system computes it on each call (a
    property, ``BlockSystem``'s: pd-sa then asks for it once, for the tentative prolongator, and holds it no longer;
    issue 30), else the stored value (an array or None)."""
    if isinstance(getattr(type(system), "near_nullspace", None), property):
        return lambda: system.near_nullspace
    return system.near_nullspace


def _pinned_bond_only(system, pins):
    """The pinned bond-only matrix in BSR (converted in place: one copy of the values, not two); the system's own
    is dropped once it is made when the system is solved once (``done_with_bond_only``: a free plate held both)."""
    from .constraints import pin_bsr_in_place
    from .bsr import to_bsr_inplace

    Ab = system.bond_only()
    diag = getattr(Ab, "diag_blocks", None)
    if getattr(Ab, "format", None) == "bsr" and diag is not None:     # pinned in BSR, with its float64 diagonal
        A, diag = Ab.copy(), diag.copy()
        pin_bsr_in_place(A, diag, pins)
        A.diag_blocks = diag
    else:
        A = to_bsr_inplace(pinned_matrix(Ab, pins), system.blocksize)
    del Ab
    release = getattr(system, "done_with_bond_only", None)
    if release is not None:
        release()
    return A


class _LazyPinned:
    """``pinned_matrix(system.K, pins)`` built on first use; callable (the getter solve_amg takes)."""

    def __init__(self, system, pins):
        self.system, self.pins, self._K = system, pins, None
        self.shape = (system.f.shape[0],) * 2

    def __call__(self):
        if self._K is None:
            self._K = pinned_matrix(self.system.K, self.pins)
        return self._K

    @property
    def nnz(self):
        return self.system.nnz if hasattr(self.system, "nnz") else self().nnz


def _whole_operator(system):
    """``K u`` of the whole (unpinned) system: matrix-free when the system has an operator and K was not
    assembled, else the matrix."""
    if getattr(system, "assembled", True):
        return system.K
    op = system.operator()
    return op if op is not None else system.K


def _pinned_operator(system, pins):
    op = system.operator()
    return None if op is None else PinnedOperator(op, pins)
