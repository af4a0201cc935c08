"""Adaptive dynamic relaxation (Kilic & Madenci 2010) on the same discrete model as the implicit solve.

The static problem ``K u = f`` is reached as the steady state of the damped fictitious dynamics
``Lam u'' + c Lam u' + K u = f`` integrated by explicit central differences (velocity Verlet, dt = 1):

* fictitious mass, diagonal, from Gerschgorin's bound: ``lam_ii = (1/4) dt^2 sum_j |K_ij|``, which
  keeps every eigenvalue of ``Lam^-1 K`` at or below 4 = (2/dt)^2, i.e. the scheme stable.  The row sums
  come from the operator when it has ``diag_abs_rowsum()`` (the pipeline's
  :class:`pd_implicit.core.force.MatrixFreeOperator`, pinned or reduced: each row of K built and summed
  one at a time, never stored; bit for bit ``abs(K).sum(axis=1)`` of the assembled K), else from K;
* residual force ``F^n = f - K u^n``, with ``K u`` from the matrix-free kernel
  (:class:`pd_implicit.core.force.MatrixFreeOperator`) when the pipeline gives one, or a matrix product;
* ``v^(1/2) = F^0 / (2 Lam)``, then ``v^(n+1/2) = ((2 - c^n) v^(n-1/2) + 2 F^n / Lam) / (2 + c^n)``,
  ``u^(n+1) = u^n + v^(n+1/2)``;
* adaptive damping ``c^n = 2 sqrt(u^T K_loc u / u^T u)`` with the diagonal "local stiffness"
  ``K_loc,ii = -(F_i^n - F_i^(n-1)) / (lam_ii v_i^(n-1/2))`` (0 where ``v_i = 0``; c = 0 when the
  quotient is not positive).  The two sums, and ``||F||^2`` for the stop test, come from one fused
  parallel reduction per step.

It stops when the relative residual ``||f - K u|| / ||f||`` reaches ``rtol`` (checked every step:
the residual is the force the step needs anyway), never after a fixed number of steps.  When the system
is a reduced one (pinned DOFs removed, :mod:`pd_implicit.linalg.constraints`), ``constraint_rows = (Kc,
fc)`` are the removed rows (a sparse matrix, from the operator without K in the pipeline): their residual ``fc - Kc u`` counts in the stop test and in the reported
residual, so that what ADR stops on is the whole system's residual.  The
iteration cap only guards against runs that would not finish: reaching it returns
``converged=False`` with a note that says how to raise it (``[solver] max_iterations``).

Accuracy.  A residual-based stop bounds the error only through the conditioning,
``||u - u*|| / ||u*|| <= cond(K) ||F|| / ||f||``.  In the mass-weighted norm the bound is exact and
sharper: ``||u - u*||_Lam <= ||Lam^-1/2 F|| / omega_min^2`` with ``omega_min^2`` the lowest eigenvalue of
``Lam^-1 K``, and it is attained when the slowest mode dominates the residual (late in an ADR run).  The
adaptive damping tracks exactly that mode (``c -> 2 omega_min``), so the result carries
``result.adr_info["error_estimate"] = ||Lam^-1/2 F|| / (omega_min^2 ||u||_Lam)`` with ``omega_min = c/2``
(c: the median of the positive dampings of the last 64 steps): the bound with an estimated
omega_min, so an estimate, not a guarantee; it is tight when the slowest mode dominates and
pessimistic when the residual still holds faster modes, and meaningless when the residual ends at the system's
rounding floor (thin plates on fine grids: 0.28 against 6.9e-8 at 19,200 DOFs, h/dx = 0.2), which is why
``pd-implicit crosscheck`` measures omega_min^2 instead (:mod:`pd_implicit.linalg.spectrum`).  The condition number of ``Lam^-1 K`` is
about ``4 / omega_min^2`` and grows like (L/dx)^4 (dx/h)^2 for thin plates, which is why ADR needs many more
steps on fine grids and thin plates (see docs/adr.md).
"""
from __future__ import annotations

import math
import sys
import time

import numba as nb
import numpy as np

from ..errors import SolverError
from .operators import abs_rowsum, as_apply
from .result import SolveResult

#: default iteration cap: generous but finite; ``[solver] max_iterations`` overrides it
DEFAULT_MAXITER = 200_000


def default_maxiter(n_dofs: int) -> int:
    """The default cap: ``max(200000, 4 * n_dofs)`` steps."""
    return max(DEFAULT_MAXITER, 4 * int(n_dofs))


@nb.njit(cache=True, parallel=True)
def _residual_and_reductions(f, Ku, F, Fold, u, v, lam):
    """F = f - K u; returns (||F||^2, u^T K_loc u, u^T u) in one parallel pass."""
    n = f.shape[0]
    ff = 0.0
    num = 0.0
    den = 0.0
    for i in nb.prange(n):
        Fi = f[i] - Ku[i]
        F[i] = Fi
        ff += Fi * Fi
        ui2 = u[i] * u[i]
        den += ui2
        if v[i] != 0.0:
            num += ui2 * (-(Fi - Fold[i]) / (lam[i] * v[i]))
    return ff, num, den


@nb.njit(cache=True, parallel=True)
def _update(u, v, F, lam, c, first):
    n = u.shape[0]
    if first:
        for i in nb.prange(n):
            v[i] = F[i] / (2.0 * lam[i])
            u[i] += v[i]
    else:
        a = (2.0 - c) / (2.0 + c)
        b = 2.0 / (2.0 + c)
        for i in nb.prange(n):
            v[i] = a * v[i] + b * F[i] / lam[i]
            u[i] += v[i]


class _Progress:
    """tqdm bar over decades of residual reduction, on stderr, only when stderr is a terminal."""

    def __init__(self, enabled, rtol, maxiter):
        self.bar = None
        if enabled is None:
            enabled = hasattr(sys.stderr, "isatty") and sys.stderr.isatty()
        if not enabled:
            return
        try:
            from tqdm import tqdm
        except ImportError:  # pragma: no cover
            return
        self.total = max(math.log10(1.0 / rtol), 1e-3)
        self.bar = tqdm(total=round(self.total, 2), file=sys.stderr, desc="adr", unit="decade",
                        bar_format="{desc} |{bar}| {n:.1f}/{total:g} decades [{elapsed}<{remaining}]",
                        leave=False)
        self.maxiter = maxiter

    def update(self, it, rr):
        if self.bar is None:
            return
        done = min(max(-math.log10(max(rr, 1e-300)), 0.0), self.total)
        self.bar.set_description_str(f"adr step {it:,} (cap {self.maxiter:,}) residual {rr:.2e}", refresh=False)
        self.bar.n = round(done, 2)
        self.bar.refresh()

    def close(self):
        if self.bar is not None:
            self.bar.close()


def solve_adr(K, f, rtol: float, maxiter: int | None = None, *, operator=None, mass=None,
              progress=None, snapshots=(), progress_every: int = 200,
              time_limit: float | None = None, constraint_rows=None) -> SolveResult:
    """Solve ``K u = f`` by ADR (module docstring).

    ``K``: the assembled matrix (used for the Gerschgorin mass, and for the products when no
    ``operator`` is given), or None when ``operator`` (anything with ``matvec`` and, without ``mass``,
    ``diag_abs_rowsum()``) is given: the pipeline's ADR passes None, K is never assembled.  ``mass``: the diagonal ``lam`` directly.  ``maxiter``: the cap
    (default :func:`default_maxiter`).  ``progress``: None = a bar when stderr is a terminal.
    ``snapshots``: relative residuals at which to keep a copy of u; they are returned in
    ``result.adr_info["snapshots"]`` as (threshold, iteration, seconds, u) tuples.
    ``time_limit``: wall-clock seconds after which to stop (benchmarks only; returns not converged).
    ``constraint_rows``: ``(Kc, fc)``, rows removed from the system whose residual still counts (module
    docstring).
    """
    t0 = time.perf_counter()
    f = np.ascontiguousarray(f, dtype=np.float64).ravel()
    n = f.shape[0]
    if not (isinstance(rtol, (int, float)) and 0.0 < rtol < 1.0):
        raise ValueError(f"rtol must be in (0, 1), got {rtol!r}")
    matvec = _product(K, operator, n)
    lam = _mass(K, operator, mass, n)
    cap = default_maxiter(n) if maxiter is None else int(maxiter)
    if cap < 1:
        raise ValueError(f"maxiter must be at least 1, got {maxiter!r}")
    stop = _StopTest(f, constraint_rows)
    u = np.zeros(n)
    info = {"mass": "Gerschgorin, (1/4) sum_j |K_ij|", "cap": cap, "damping": 0.0,
            "omega_min2": float("nan"), "error_estimate": float("nan"), "snapshots": []}
    if stop.nf == 0.0:
        return SolveResult(u=u, method="adr", converged=True, iterations=0, relative_residual=0.0,
                           seconds=time.perf_counter() - t0, residual_history=[0.0], adr_info=info)
    run = _relax(matvec, f, lam, u, stop, rtol, cap, sorted((float(s) for s in snapshots), reverse=True),
                 _Progress(progress, rtol, cap), progress_every, time_limit, t0, info)
    notes = _stop_notes(run, rtol, cap, maxiter, time_limit)
    _error_estimate(run, lam, u, info)
    return SolveResult(u=u, method="adr", converged=run["converged"], iterations=int(run["it"]),
                       relative_residual=float(run["rr"]), seconds=time.perf_counter() - t0,
                       residual_history=run["hist"], notes=notes, adr_info=info)


def _product(K, operator, n: int):
    """``matvec(x, out) -> K x`` from the operator when given, else from K."""
    if operator is None and K is None:
        raise ValueError("solve_adr needs K or an operator")
    src = operator if operator is not None else K
    if src.shape[0] != n:
        raise ValueError(f"{'operator' if operator is not None else 'K'} has {src.shape[0]} rows, f has {n}")
    return as_apply(src)


def _mass(K, operator, mass, n: int) -> np.ndarray:
    """The diagonal fictitious mass: given, or Gerschgorin's ``(1/4) sum_j |K_ij|`` (dt = 1)."""
    if mass is None:
        lam = 0.25 * (abs_rowsum(K) if K is not None else operator.diag_abs_rowsum())
    else:
        lam = np.ascontiguousarray(mass, dtype=np.float64).ravel()
    if lam.shape[0] != n:
        raise ValueError(f"mass has {lam.shape[0]} entries, f has {n}")
    if not np.all(np.isfinite(lam)) or np.any(lam <= 0.0):
        raise SolverError("ADR: some DOFs have no stiffness (zero Gerschgorin mass): the system is singular")
    return lam


class _StopTest:
    """The relative residual ADR stops on: ``||F|| / ||f||``, or with removed rows ``(Kc, fc)``
    ``sqrt(||F||^2 + ||fc - Kc u||^2) / sqrt(||f||^2 + ||fc||^2)`` (the whole system's)."""

    def __init__(self, f, constraint_rows):
        self.rows = None
        nf2 = float(f @ f)
        if constraint_rows is not None:
            Kc, fc = constraint_rows
            self.rows = (Kc, np.asarray(fc, dtype=np.float64))
            nf2 += float(self.rows[1] @ self.rows[1])
        self.nf = math.sqrt(nf2)

    def __call__(self, ff: float, u) -> float:
        if self.rows is not None:
            rc = self.rows[1] - self.rows[0] @ u
            ff += float(rc @ rc)
        return math.sqrt(ff) / self.nf


def _relax(matvec, f, lam, u, stop, rtol, cap, snaps, bar, progress_every, time_limit, t0, info) -> dict:
    """The velocity-Verlet loop with adaptive damping (module docstring); ``u`` is updated in place."""
    n = f.shape[0]
    v = np.zeros(n)
    F = np.zeros(n)
    Fold = np.zeros(n)
    Ku = np.zeros(n)
    hist = np.empty(min(cap + 1, 1 << 16))
    c = 0.0
    c_last = np.zeros(64)  # damping of the last 64 steps (c alone is noisy from step to step)
    rr = 1.0
    it = 0
    converged = timed_out = False
    try:
        for it in range(cap + 1):
            Ku = matvec(u, Ku)
            ff, num, den = _residual_and_reductions(f, Ku, F, Fold, u, v, lam)
            rr = stop(ff, u)
            if it >= hist.shape[0]:
                hist = np.concatenate([hist, np.empty(min(hist.shape[0], cap + 1 - hist.shape[0]))])
            hist[it] = rr
            while snaps and rr <= snaps[0]:
                info["snapshots"].append((snaps.pop(0), it, time.perf_counter() - t0, u.copy()))
            if not math.isfinite(rr):
                break
            if it % progress_every == 0:
                bar.update(it, rr)
            if rr <= rtol:
                converged = True
                break
            if it == cap:
                break
            if time_limit is not None and it % 50 == 0 and time.perf_counter() - t0 > time_limit:
                timed_out = True
                break
            if it > 0:
                c = 2.0 * math.sqrt(num / den) if (den > 0.0 and num > 0.0) else 0.0
                c_last[it % c_last.shape[0]] = c
            _update(u, v, F, lam, c, it == 0)
            F, Fold = Fold, F
    finally:
        bar.close()
    # F holds the residual of the returned u (the loop leaves before swapping when it stops)
    return {"it": it, "rr": rr, "converged": converged, "timed_out": timed_out, "F": F, "c_last": c_last,
            "hist": hist[: it + 1].tolist()}


def _stop_notes(run: dict, rtol, cap, maxiter, time_limit) -> list:
    it, rr = run["it"], run["rr"]
    if not math.isfinite(rr):
        run["converged"] = False
        return [f"ADR diverged at step {it} (non-finite residual)"]
    if run["timed_out"]:
        return [f"ADR stopped by the time limit of {time_limit:g} s after {it:,} steps with relative "
                f"residual {rr:.3e} > rtol {rtol:.1e}"]
    if not run["converged"]:
        src = "default cap max(200000, 4 x DOFs)" if maxiter is None else "[solver] max_iterations"
        return [f"ADR stopped at the iteration cap of {cap:,} steps ({src}; raise [solver] "
                f"max_iterations to allow more) with relative residual {rr:.3e} > rtol {rtol:.1e}"]
    return []


def _error_estimate(run: dict, lam, u, info: dict) -> None:
    """``info["error_estimate"]`` from the damping of the last steps (module docstring, "Accuracy")."""
    c_last = run["c_last"]
    pos = c_last[c_last > 0.0]
    c_pos = float(np.median(pos)) if pos.size else 0.0
    if c_pos > 0.0 and math.isfinite(run["rr"]):
        om2 = 0.25 * c_pos * c_pos
        sl = np.sqrt(lam)
        nu_ = float(np.linalg.norm(sl * u))
        info["damping"] = c_pos
        info["omega_min2"] = om2
        if nu_ > 0:
            info["error_estimate"] = float(np.linalg.norm(run["F"] / sl) / (om2 * nu_))
