"""Operators as the solvers accept them: a sparse matrix, or an object with ``matvec(x[, out])``."""
from __future__ import annotations

import inspect

import numpy as np
import scipy.sparse as sp


def accepts_out(op) -> bool:
    """Does ``op.matvec`` take an ``out`` argument (then products can reuse a buffer)?"""
    mv = getattr(op, "matvec", None)
    if mv is None:
        return False
    try:
        return "out" in inspect.signature(mv).parameters
    except (TypeError, ValueError):  # pragma: no cover - builtins without a signature
        return False


def as_apply(op):
    """``apply(x, out) -> out`` for a sparse matrix, an object with ``matvec(x, out=...)`` or ``matvec(x)``,
    or anything with ``@``."""
    if sp.issparse(op):
        return lambda x, out: np.copyto(out, op @ x) or out
    if accepts_out(op):
        mv = op.matvec
        return lambda x, out: mv(x, out=out)
    mv = getattr(op, "matvec", None)
    if mv is not None:
        return lambda x, out: np.copyto(out, mv(x)) or out
    return lambda x, out: np.copyto(out, op @ x) or out


def abs_rowsum(K) -> np.ndarray:
    """``sum_j |K_ij|`` of a sparse matrix (Gerschgorin's bound; ADR's fictitious mass when a system has K and no
    matrix-free operator: :meth:`pd_implicit.core.force.MatrixFreeOperator.diag_abs_rowsum` gives the same
    bits without K)."""
    K = sp.csr_matrix(K)
    return np.asarray(abs(K).sum(axis=1)).ravel()
