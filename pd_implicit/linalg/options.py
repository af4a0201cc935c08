"""Names and options of the linear solvers, and the protocol of the systems they solve (no numerics)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Protocol

import numpy as np

#: solution methods (``auto`` chooses between direct and AMG, :func:`pd_implicit.linalg.solve.choose_method`)
METHODS = ("auto", "direct", "amg", "adr")
#: direct backends (``auto``: PARDISO when installed, else SuperLU)
DIRECT_BACKENDS = ("auto", "pardiso", "superlu")
#: AMG engines (``auto`` = ``pd-sa``)
AMG_ENGINES = ("auto", "pd-sa", "pyamg-sa")


@dataclass(frozen=True)
class SolveOptions:
    """How to solve (the method is passed beside it).

    ``rtol``: relative residual ``||f - K u|| / ||f||`` to reach; ``max_iterations``: iteration cap of CG
    (default 1000) or ADR (default ``max(200000, 4 x DOFs)``); ``direct_backend``, ``amg_engine``: names
    above; ``adr_snapshots``: relative residuals at which ADR keeps a copy of its state; ``adr_progress``:
    ADR's progress bar (None: when stderr is a terminal); ``adr_time_limit``: wall seconds after which ADR
    stops (benchmarks only); ``cg_progress``: the pd-sa CG's progress line after a few seconds (None: when
    stderr is a terminal); ``amg_cache``: see the field."""

    rtol: float = 1e-8
    max_iterations: int | None = None
    direct_backend: str = "auto"
    amg_engine: str = "auto"
    adr_snapshots: tuple = ()
    adr_progress: bool | None = None
    adr_time_limit: float | None = None
    cg_progress: bool | None = None
    #: a dict that keeps the pd-sa hierarchy of a solve (``amg.hierarchy_key``) for the next solve of a system of
    #: the same size, which reuses it (crack growth: the next step's K differs near the crack only); None: none
    amg_cache: Any = None

    def __post_init__(self):
        if not 0.0 < self.rtol < 1.0:
            raise ValueError(f"rtol must lie in (0, 1), got {self.rtol!r}")
        if self.direct_backend not in DIRECT_BACKENDS:
            raise ValueError(f"direct backend must be one of {DIRECT_BACKENDS}, got {self.direct_backend!r}")
        if self.amg_engine not in AMG_ENGINES:
            raise ValueError(f"unknown AMG engine {self.amg_engine!r} (one of {', '.join(AMG_ENGINES)})")


class LinearSystem(Protocol):
    """What :func:`pd_implicit.linalg.solve.solve` reads from a system (``pd_implicit.core.system.BlockSystem``
    is one).  DOFs are point-major in nodal blocks of ``blocksize``.

    ``K``, ``f``: the matrix (sparse, symmetric) and load; ``near_nullspace``: columns spanning the
    low-energy modes (AMG's candidates), or None; ``nullspace``: exact zero-energy modes (columns, K R = 0)
    of a system that is only semi-definite, or None; ``pins``: DOFs whose pinning removes ``nullspace``
    (needed with it); ``bond_only()``: the matrix AMG builds its hierarchy on (spectrally close to K,
    sparser); ``operator()``: a matrix-free ``K u`` (``matvec(x, out=None)``), or None; ``thin``: the
    system is ill-conditioned for AMG (``auto`` prefers a direct solver for it at large sizes);
    ``h_over_dx``: a conditioning hint for PyAMG's smoothing choice (None: unknown)."""

    K: Any
    f: np.ndarray
    blocksize: int
    near_nullspace: np.ndarray | None
    nullspace: np.ndarray | None
    pins: np.ndarray | None
    thin: bool
    h_over_dx: float | None
    bond_only: Callable[[], Any]
    operator: Callable[[], Any]


@dataclass
class MatrixSystem:
    """A :class:`LinearSystem` from plain matrices: ``bond_only`` and ``operator`` may be given as the
    object itself or as a callable returning it (built only when a method needs it); without them the
    solvers use K."""

    K: Any
    f: np.ndarray
    blocksize: int = 1
    near_nullspace: np.ndarray | None = None
    nullspace: np.ndarray | None = None
    pins: np.ndarray | None = None
    thin: bool = False
    h_over_dx: float | None = None
    bond_only_matrix: Any = None
    matrix_free: Any = None

    def bond_only(self):
        m = self.bond_only_matrix
        m = m() if callable(m) and not hasattr(m, "shape") else m
        return self.K if m is None else m

    def operator(self):
        op = self.matrix_free
        return op() if callable(op) and not hasattr(op, "matvec") else op
