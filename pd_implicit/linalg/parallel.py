"""When the Numba kernels run on threads.

Each parallel kernel is a thin ``prange`` loop over chunks of rows that calls a serial range helper
(``_..._rows(lo, hi, ...)`` or ``_..._chunk``).  Below :data:`PARALLEL_MIN_POINTS` plate points (or with one
Numba thread) the Python wrapper calls the helper itself over all rows: the parallel kernel is then never
compiled, and that is most of a small run's cold start (a parallel kernel costs 0.5-1.5 s to compile on top of
its helper: Numba's parfor passes, the gufunc, and its helper's code linked in once more).  The hot internal
force keeps its loops inside the kernel and has a :func:`serial_twin` instead.  Both paths compute every row
the same way: the results are bit for bit the same (``tests/test_parallel.py``).
"""
from __future__ import annotations

import types

import numba as nb

#: plate points from which the kernels run on threads (the demo's quarter plate has 1,600 points and stays serial,
#: which keeps its cold start free of the parallel kernels' compiles; the 160 x 160 growth benchmark's quarter has
#: 6,400, the seed's 76,800-DOF plate 25,600).  Threads pay from far fewer points (the matrix-free K u on 2 cores,
#: idle: 0.63 -> 0.51 ms at 1,600 points, 2.5 -> 1.9 ms at 6,400); 10,000 until 2026-12-25
PARALLEL_MIN_POINTS = 4_000


def use_threads(n_points: int) -> bool:
    """Run the kernels of a problem with ``n_points`` points on Numba's threads?"""
    return n_points >= PARALLEL_MIN_POINTS and nb.get_num_threads() > 1


def n_chunks(n_rows: int) -> int:
    """Chunks of rows for a parallel loop: 8 per thread (load balance), at most one per row."""
    return max(1, min(int(n_rows), 8 * nb.get_num_threads()))


def serial_twin(kernel, name: str):
    """``kernel`` (a ``parallel=True`` dispatcher) compiled without threads (``prange`` runs as ``range``), from
    the same source: for a hot kernel whose per-point code must stay inside its ``prange`` loops (as a range
    helper called per chunk, the internal force ran 20-25 % slower).  ``name`` is the twin's qualified name,
    which keeps its cache entries apart (Numba keys them on the name and the bytecode, not on the options)."""
    f = kernel.py_func
    g = types.FunctionType(f.__code__, f.__globals__, name, f.__defaults__, f.__closure__)
    g.__qualname__ = name
    g.__module__ = f.__module__
    g.__doc__ = f.__doc__
    return nb.njit(cache=True)(g)
