"""A small argsort for Numba kernels: ``np.argsort`` inside a kernel compiles Numba's generic quicksort (eight
helper functions, ~1 s of a cold start, for the assembler's rows and the prolongator's); this one is a single small
function.  (In ``linalg`` so that both ``core`` and ``linalg`` may use it.)

Keys are distinct in every use (point or aggregate indices), so the order is the unique sorted one, the same as
``np.argsort``'s.  Numba caches a kernel keyed on its own source file: after editing this file, clear the kernel
cache of the callers (``__pycache__`` or ``NUMBA_CACHE_DIR``).
"""
from __future__ import annotations

import numba as nb


@nb.njit(cache=True)
def argsort_distinct(keys, n, order):
    """Fill ``order[:n]`` with the indices that sort ``keys[:n]`` (distinct keys) in increasing order: Shell sort
    (Ciura's gaps), in place, no allocation; rows here hold tens to a few hundred entries."""
    for i in range(n):
        order[i] = i
    for gap in (701, 301, 132, 57, 23, 10, 4, 1):
        if gap >= n:
            continue
        for i in range(gap, n):
            t = order[i]
            kt = keys[t]
            j = i
            while j >= gap and keys[order[j - gap]] > kt:
                order[j] = order[j - gap]
                j -= gap
            order[j] = t
