"""Linear algebra that knows nothing of plates: solve ``K u = f`` for any symmetric positive (semi-)definite
system that offers the attributes of :class:`pd_implicit.linalg.options.LinearSystem`.

``options``      method and backend names, :class:`SolveOptions`, the system protocol
``result``       :class:`SolveResult`, residuals, the rounding floor
``memory``       available memory and the budget a factorization may take
``operators``    what counts as an operator (a sparse matrix, or an object with ``matvec``); row sums
``constraints``  pinned DOFs (matrix and operator forms), rigid-mode projection
``direct``       direct backends (PARDISO, SuperLU) and :func:`solve_direct`
``multigrid``    the pd-sa smoothed-aggregation V-cycle with a matrix-free finest level, and PCG
``amg``          AMG engines (pd-sa, pyamg-sa) and :func:`solve_amg`
``adr``          adaptive dynamic relaxation
``solve``        :func:`choose_method` (the ``auto`` policy) and :func:`solve`
``parallel``     when the package's Numba kernels run on threads (serially below ``PARALLEL_MIN_POINTS``)
``sorting``      a small argsort for Numba kernels
"""
