"""The result of a solve, and the residual measures every method reports by."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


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
    adr_info: dict | None = None    # an ADR solve's mass, damping, error estimate and snapshots (linalg.adr)

    def summary(self) -> dict:
        out = {"method": self.method, "converged": bool(self.converged), "iterations": int(self.iterations),
               "relative_residual": float(self.relative_residual)}
        if self.backend:
            out["backend"] = self.backend
        return out


def relative_residual(K, u, f) -> float:
    """``||f - K u|| / ||f||`` (the absolute residual when f = 0)."""
    from .multigrid import norm2

    nf = norm2(f)
    r = norm2(f - K @ u)
    return float(r / nf) if nf > 0 else float(r)


def rounding_floor(K, u, f) -> float:
    """The smallest relative residual that double precision can certify for ``u``:
    ``4 eps || |K| |u| || / ||f||`` (the rounding error of evaluating ``f - K u`` itself).  Thin plates
    (h/dx < 1) reach 1e-8 here: measured 2.9e-9 / 4.5e-8 / 2.3e-7 for 80 x 80 at h/dx = 0.5, 160 x 160 at
    0.5 and 80 x 80 at 0.05 (the direct residuals ended at 1.2e-9, 1.9e-8, 9.2e-8).  ``K``: a sparse matrix,
    or an operator with ``abs_matvec`` (``|K| x`` without K: :class:`pd_implicit.core.force.MatrixFreeOperator`,
    pinned or reduced)."""
    nf = np.linalg.norm(f) or 1.0
    return float(np.linalg.norm(rounding_error(K, u)) / nf)


def rounding_error(K, u) -> np.ndarray:
    """Per row, the rounding error :func:`rounding_floor` allows in a computed ``f - K u``:
    ``4 eps (|K| |u|)_i`` (``K`` as there)."""
    au = np.abs(u)
    Kau = K.abs_matvec(au) if hasattr(K, "abs_matvec") else abs(K) @ au
    return 4.0 * np.finfo(float).eps * np.asarray(Kau)


def matrix_of(K):
    """``K`` itself, or what it returns when it is a getter (a callable without a shape): the deferred
    assembly of :class:`pd_implicit.core.system.BlockSystem`."""
    return K() if callable(K) and not hasattr(K, "shape") else K


def accept_at_floor(res: SolveResult, K, f, rtol: float) -> SolveResult:
    """A residual cannot be certified below its own rounding error: a result that misses rtol but lies
    under :func:`rounding_floor` is accepted there, with a note naming both.  ``K`` may be a getter (called
    only when rtol was missed), or a matrix-free operator with ``abs_matvec`` (then no K is assembled)."""
    if res.relative_residual > rtol:
        floor = rounding_floor(K if hasattr(K, "abs_matvec") else matrix_of(K), res.u, f)
        if res.relative_residual <= floor:
            res.converged, res.tolerance = True, floor
            res.notes.append(f"rtol {rtol:.1e} is below this system's rounding floor {floor:.1e} "
                             "(4 eps |K||u| / |f|, thin plates are ill-conditioned): accepted at the floor")
    return res
