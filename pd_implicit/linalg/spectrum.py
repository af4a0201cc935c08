"""The lowest eigenvalue ``omega_min^2`` of the pencil ``K x = omega^2 Lam x`` (``Lam`` ADR's Gerschgorin mass,
``(1/4) sum_j |K_ij|``), which turns a residual into an error bound: for any approximate solution with
residual r, ``||e||_Lam <= ||Lam^-1/2 r|| / omega_min^2`` (:mod:`pd_implicit.verification.crosscheck`).

Two methods, both on the same pencil:

``lobpcg``  (default) LOBPCG (SciPy) with a block of :data:`LOBPCG_BLOCK` vectors, preconditioned by one pd-sa
            V-cycle of K (:func:`pd_implicit.linalg.multigrid.build`, the hierarchy the implicit solve uses, smoothed with K,
            built on the bond-only operator when given).  Measured on the seed's plate (quarter, h/dx = 0.2):
            4,800 DOFs 7 iterations, 0.28 s; 19,200 DOFs 6 iterations, 0.66 s, against 1.5 s and 25 s for
            ``eigsh`` (docs/adr.md, "omega_min^2").
``eigsh``   ARPACK (SciPy ``eigsh``) in shift-invert mode about 0 with a SuperLU factorization of K: no
            multigrid involved, used as the independent check (validation/crosscheck_thin.py, the tests) and as
            the fallback when LOBPCG misses its tolerance or the system has no nodal blocks / near-nullspace.

An unsupported system (``nullspace`` R, K R = 0) has the eigenvalue 0 R times; what the bound needs is the
lowest eigenvalue on the ``Lam``-orthogonal complement of R.  LOBPCG is then constrained to that complement
(``Y = R``) and preconditioned by the V-cycle of the pinned K; ``eigsh`` inverts K on the complement through a
factorization of the pinned K (a solution of the pinned system with zero load at the pins solves K y = b for
b orthogonal to R) followed by the Lam-orthogonal projection.

Accuracy.  For the returned Ritz pair (theta, x), ``eta = ||Lam^-1/2 (K x - theta Lam x)|| / ||Lam^1/2 x||``
is the residual of the symmetric form ``Lam^-1/2 K Lam^-1/2``: an eigenvalue lies in
``[theta - eta, theta + eta]`` and theta, a Rayleigh quotient, is never below the lowest one.  ``lower`` =
``theta - eta`` is what a bound may safely divide by (the lowest eigenvalue, unless a lower one was missed
altogether, which a random start makes improbable); ``converged`` means ``eta <= EIG_RTOL * theta``.
"""
from __future__ import annotations

import time
import warnings

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla

#: relative eigen-residual eta / theta at which an estimate counts as converged
EIG_RTOL = 1e-3
#: LOBPCG block size: 2 vectors (a second vector guards against a near-double lowest eigenvalue; in a probe on
#: the seed's plate 1 vector converged in 6-14 iterations and 3 in 10-22; with 2, one chunk of
#: :data:`LOBPCG_CHUNK` sufficed at 4,800 and 19,200 DOFs, h/dx = 20 and 0.2)
LOBPCG_BLOCK = 2
#: LOBPCG iterations per call and at most in all (calls resume from the last block)
LOBPCG_CHUNK = 10
LOBPCG_MAXITER = 200
#: ``auto`` uses eigsh up to this many DOFs (faster there: 1,200 DOFs 0.09 s against LOBPCG's 0.11 s; at 4,800
#: 1.3 s against 0.15 s), LOBPCG above
EIGSH_BELOW_DOFS = 3_000
#: ``auto`` falls back to eigsh (a SuperLU factorization of K) only up to this many DOFs
EIGSH_MAX_DOFS = 100_000
METHODS = ("auto", "lobpcg", "eigsh")


def _columns(apply):
    """A LinearOperator's matmat from a one-vector ``apply`` (the V-cycle takes 1-D arrays)."""
    def mm(X):
        X = np.asarray(X, dtype=np.float64)
        if X.ndim == 1:
            return apply(np.ascontiguousarray(X))
        return np.column_stack([apply(np.ascontiguousarray(X[:, j])) for j in range(X.shape[1])])
    return mm


def _pinned(K, pins):
    from .constraints import pinned_matrix

    return K if pins is None else pinned_matrix(K, pins)


def _eta(K, lam, x, theta) -> float:
    sl = np.sqrt(lam)
    return float(np.linalg.norm((K @ x - theta * lam * x) / sl) / np.linalg.norm(sl * x))


def _result(method, theta, eta, iterations, t0, note=None) -> dict:
    ok = bool(np.isfinite(theta) and theta > 0 and eta <= EIG_RTOL * theta)
    return {"omega_min2": float(theta), "lower": float(theta - eta), "eta": float(eta), "method": method,
            "iterations": int(iterations), "converged": ok, "seconds": time.perf_counter() - t0,
            "note": note}


def _lobpcg(K, lam, B, bs, precond_operator, nullspace, pins, seed) -> dict:
    from . import multigrid

    t0 = time.perf_counter()
    n = K.shape[0]
    Kp = _pinned(K, pins)
    Ap = Kp if precond_operator is None else _pinned(precond_operator, pins)
    M = multigrid.build(sp.csr_matrix(Kp), Ap, B, bs)
    Mop = sla.LinearOperator((n, n), matvec=_columns(M.matvec), matmat=_columns(M.matvec), dtype=np.float64)
    L = sp.diags(lam)
    X = np.random.default_rng(seed).standard_normal((n, LOBPCG_BLOCK))
    its, theta, eta = 0, np.nan, np.inf
    while its < LOBPCG_MAXITER:
        with warnings.catch_warnings():      # "exited at iteration ...": the chunks are meant to end so
            warnings.simplefilter("ignore", UserWarning)
            w, X, hist = sla.lobpcg(K, X, B=L, M=Mop, Y=nullspace, largest=False, tol=1e-30,
                                    maxiter=LOBPCG_CHUNK, retLambdaHistory=True)
        its += max(len(hist) - 1, 1)
        k = int(np.argmin(w))
        theta = float(w[k])
        eta = _eta(K, lam, X[:, k], theta)
        if eta <= EIG_RTOL * abs(theta):
            break
    return _result("lobpcg", theta, eta, its, t0)


def _eigsh(K, lam, nullspace, pins) -> dict:
    t0 = time.perf_counter()
    n = K.shape[0]
    L = sp.diags(lam)
    lu = sla.splu(sp.csc_matrix(_pinned(K, pins)))
    if nullspace is None:
        op = lu.solve
        v0 = np.ones(n)
    else:
        R = nullspace
        RtLR = R.T @ (lam[:, None] * R)

        def lam_project(y):       # onto the Lam-orthogonal complement of R
            return y - R @ np.linalg.solve(RtLR, R.T @ (lam * y))

        def op(b):
            b = b - R @ np.linalg.lstsq(R, b, rcond=None)[0]     # onto range(K) (L2-orthogonal to R)
            b[pins] = 0.0
            return lam_project(lu.solve(b))

        v0 = lam_project(np.ones(n))
    OPinv = sla.LinearOperator((n, n), matvec=op, dtype=np.float64)
    w, V = sla.eigsh(K, k=1, M=L, sigma=0.0, which="LM", OPinv=OPinv, v0=v0)
    theta = float(w[0])
    return _result("eigsh", theta, _eta(K, lam, V[:, 0], theta), 1, t0)


def lowest_eigenvalue(K, lam=None, *, B=None, blocksize: int = 1, precond_operator=None, nullspace=None,
                      pins=None, method: str = "auto", seed: int = 0) -> dict:
    """``omega_min^2`` of ``K x = omega^2 Lam x`` (module docstring) as a dict: ``omega_min2`` (theta),
    ``lower`` (theta - eta), ``eta``, ``method``, ``iterations``, ``converged``, ``seconds``, ``note``.

    ``K``: the assembled matrix; ``lam``: the diagonal mass (default Gerschgorin's); ``B``, ``blocksize``:
    the near-nullspace and the nodal block size for the multigrid; ``precond_operator``: the matrix its
    hierarchy is built on (the bond-only operator; default K); ``nullspace``, ``pins``: the rigid modes of an
    unsupported system and the DOFs pinned to remove them.  ``method``: ``auto`` (eigsh up to :data:`EIGSH_BELOW_DOFS`,
    above LOBPCG, then eigsh up to :data:`EIGSH_MAX_DOFS` if LOBPCG did not converge), ``lobpcg`` or ``eigsh``."""
    from .operators import abs_rowsum

    if method not in METHODS:
        raise ValueError(f"unknown eigenvalue method {method!r} (one of {', '.join(METHODS)})")
    K = sp.csr_matrix(K)
    n = K.shape[0]
    lam = 0.25 * abs_rowsum(K) if lam is None else np.asarray(lam, dtype=np.float64)
    if (nullspace is None) != (pins is None):
        raise ValueError("nullspace and pins go together")
    multigrid_ok = B is not None and blocksize > 1 and n % blocksize == 0
    if method == "eigsh" or (method == "auto" and (not multigrid_ok or n <= EIGSH_BELOW_DOFS)):
        if method == "auto" and n > EIGSH_MAX_DOFS:
            return _result("none", np.nan, np.inf, 0, time.perf_counter(),
                           note=f"no multigrid for this system and {n:,} DOFs > {EIGSH_MAX_DOFS:,} for eigsh")
        return _eigsh(K, lam, nullspace, pins)
    if not multigrid_ok:
        raise ValueError("lobpcg needs the near-nullspace B and whole nodal blocks of blocksize > 1")
    res = _lobpcg(K, lam, B, blocksize, precond_operator, nullspace, pins, seed)
    if res["converged"] or method == "lobpcg":
        return res
    why = (f"lobpcg: eta / theta {res['eta'] / abs(res['omega_min2']):.1e} > {EIG_RTOL:g} after "
           f"{res['iterations']} iterations")
    if n > EIGSH_MAX_DOFS:
        res["note"] = why
        return res
    out = _eigsh(K, lam, nullspace, pins)
    out["note"] = why + "; eigsh used"
    out["seconds"] += res["seconds"]
    return out
