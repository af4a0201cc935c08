"""Energy-method surface correction (seed Eqs. 23-26, model-notes section 3).

Three geometric sums decide whether a point's horizon sums match their continuum integrals under a
uniform test field in x1 (weight cos^2 etc.) and in x2 (weight sin^2 etc.):

==========  =======================  ====================  ==========================
factor      term                     sum over the family   continuum value (complete)
==========  =======================  ====================  ==========================
``D``       dilatation (ip and b)    c^2 V  /  s^2 V       h pi delta^2 / 2
``S``       bond energy (ip and b)   c^4 xi V / s^4 xi V   h pi delta^3 / 4
``T``       transverse shear         c^2 xi V / s^2 xi V   h pi delta^3 / 3
==========  =======================  ====================  ==========================

The in-plane and bending terms have the same test-field sums (a uniform curvature in x1 produces
bending stretches ``-kappa c^2``, a uniform strain ``eps c^2``), so they share ``D`` and ``S``; the
shear term has its own ``T``.  (Since the corrected dilatation equals the continuum one, the
energy factor of Eq. 24 reduces to matching the b-term alone.)

Two schemes combine the point factors into a bond factor by the ellipse rule (Eq. 26),
``G = ((n1/g1)^2 + (n2/g2)^2)^(-1/2)``:

``"point"``
    the energy of point k uses k's own factors, ``g = g_k``.  For each point the pair (g1, g2) of each
    kind is solved (2x2 Newton) so that the corrected sums of *both* test fields equal the continuum
    values exactly, at every plate point, edges, corners and crack faces included.  In an energy
    (Hessian) formulation nothing requires the factors of a bond to be symmetric: K stays symmetric
    because it is the Hessian of a sum of point energies.
``"paper"``
    the seed's scheme: one-shot point factors ``D_k = target / raw sum`` (Eqs. 23-24), averaged per
    bond (Eq. 25, ``g = (g_k + g_j)/2``).  Near edges its corrected sums still miss the continuum
    values by up to ~20% because of the averaging.  (Iterating the averaged rule to a fixed point
    does not work: the averaged map has a near-kernel and the iteration drifts to oscillating factors.)

The default is the ``"moments"`` scheme (polynomial bond factors, every moment exact; see
:func:`_moment_factors` and docs/model.md).  Ghost points carry the factor of a complete horizon
("paper": the factor of their mirror image, so that a symmetry reduction is the same problem).
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from .energy import _solve_point_factors, corrected_sums
from .grid import Grid

#: column layout of the factor array
FACTOR_COLUMNS = ("Dx", "Dy", "Sx", "Sy", "Tx", "Ty")


def targets(h: float, delta: float) -> np.ndarray:
    return np.array([h * math.pi * delta**2 / 2, h * math.pi * delta**3 / 4, h * math.pi * delta**3 / 3])


@nb.njit(cache=True)
def _weights(o_c, o_s, o_xi, o_vol):
    """(n_off, 6) weights: x and y test-field sums of the three factor kinds."""
    n = o_c.shape[0]
    w = np.empty((n, 6))
    for o in range(n):
        c2, s2 = o_c[o] ** 2, o_s[o] ** 2
        w[o, 0] = c2 * o_vol[o]
        w[o, 1] = s2 * o_vol[o]
        w[o, 2] = c2 * c2 * o_xi[o] * o_vol[o]
        w[o, 3] = s2 * s2 * o_xi[o] * o_vol[o]
        w[o, 4] = c2 * o_xi[o] * o_vol[o]
        w[o, 5] = s2 * o_xi[o] * o_vol[o]
    return w


#: column layout of the factor array of the "moments" scheme: polynomial coefficients per kind
MOMENT_COLUMNS = ("D_cc", "D_cs", "D_ss", "S_c4", "S_c3s", "S_c2s2", "S_cs3", "S_s4", "T_cc", "T_cs", "T_ss")


@nb.njit(cache=True)
def _moment_system(k, kind, fam_ptr, fam_off, o_c, o_s, o_xi, o_vol, T, A, t, m):
    """Gram matrix ``A`` and right-hand side ``t`` of the moment equations of point k and factor kind
    (0 D, 1 S, 2 T); returns the raw sum of the weights (0 when the point has no bond)."""
    nb_ = A.shape[0]
    A[:] = 0.0
    t[:] = 0.0
    raw = 0.0
    for b in range(fam_ptr[k], fam_ptr[k + 1]):
        o = fam_off[b]
        c, s = o_c[o], o_s[o]
        w = o_vol[o] if kind == 0 else o_xi[o] * o_vol[o]
        if kind == 1:
            m[0] = c ** 4
            m[1] = c ** 3 * s
            m[2] = c * c * s * s
            m[3] = c * s ** 3
            m[4] = s ** 4
            raw += w * (c * c * c * c + s * s * s * s)
        else:
            m[0] = c * c
            m[1] = c * s
            m[2] = s * s
            raw += w
        for i in range(nb_):
            for l in range(nb_):
                A[i, l] += w * m[i] * m[l]
    if kind == 1:
        t[0] = T
        t[2] = T / 3.0
        t[4] = T
    else:
        t[0] = T
        t[2] = T
    return raw


@nb.njit(cache=True)
def _positive_on_bonds(k, kind, coef, fam_ptr, fam_off, o_c, o_s) -> bool:
    """Is the polynomial factor positive on every bond of point k?"""
    for b in range(fam_ptr[k], fam_ptr[k + 1]):
        o = fam_off[b]
        c, s = o_c[o], o_s[o]
        if kind == 1:
            g = (coef[0] * c ** 4 + coef[1] * c ** 3 * s + coef[2] * c * c * s * s
                 + coef[3] * c * s ** 3 + coef[4] * s ** 4)
        else:
            g = coef[0] * c * c + coef[1] * c * s + coef[2] * s * s
        if g <= 0.0:
            return False
    return True


@nb.njit(cache=True)
def _axial_fallback(k, kind, fam_ptr, fam_off, o_c, o_s, o_xi, o_vol, T, raw, coef) -> int:
    """Fill ``coef`` with the axial form G = al c^2 + be s^2 (for S: al c^4 + (al+be) c^2 s^2 + be s^4), two
    coefficients matching the two axial moments, so the x1 and x2 test fields stay exact; it is positive
    for every direction when al, be > 0.  Where it is not, a direction-independent factor matching the
    sum of the two moments.  Returns 1 (axial) or 2 (isotropic)."""
    a11 = 0.0
    a12 = 0.0
    a21 = 0.0
    a22 = 0.0
    for b in range(fam_ptr[k], fam_ptr[k + 1]):
        o = fam_off[b]
        c, s = o_c[o], o_s[o]
        w = o_vol[o] if kind == 0 else o_xi[o] * o_vol[o]
        c2 = c * c
        s2 = s * s
        if kind == 1:
            a11 += w * c2 * c2 * c2
            a12 += w * c2 * c2 * s2
            a21 += w * c2 * s2 * s2
            a22 += w * s2 * s2 * s2
        else:
            a11 += w * c2 * c2
            a12 += w * c2 * s2
            a21 += w * c2 * s2
            a22 += w * s2 * s2
    det = a11 * a22 - a12 * a21
    al = -1.0
    be = -1.0
    if det > 1e-12 * max(a11 * a22, 1e-300):
        al = (a22 * T - a12 * T) / det
        be = (a11 * T - a21 * T) / det
    flag = 1
    if not (al > 0.0 and be > 0.0):
        flag = 2
        al = 2.0 * T / raw
        be = al
    if kind == 1:
        coef[0] = al
        coef[1] = 0.0
        coef[2] = al + be
        coef[3] = 0.0
        coef[4] = be
    else:
        coef[0] = al
        coef[1] = 0.0
        coef[2] = be
    return flag


@nb.njit(cache=True)
def _moment_systems(pts, fam_ptr, fam_off, o_c, o_s, o_xi, o_vol, tgt, A3, t3, A5, t5, raw):
    """The moment equations (:func:`_moment_system`) of the points ``pts``: kinds D and T in ``A3[q, 0 | 1]``,
    ``t3``, kind S in ``A5[q]``, ``t5``; the raw sums in ``raw[q, kind]``."""
    m = np.zeros(5)
    for q in range(pts.shape[0]):
        for kind in range(3):   # a loop variable, not constants: Numba would compile one helper per literal
            if kind == 1:
                A, t = A5[q], t5[q]
            else:
                A, t = A3[q, kind // 2], t3[q, kind // 2]
            raw[q, kind] = _moment_system(pts[q], kind, fam_ptr, fam_off, o_c, o_s, o_xi, o_vol, tgt[kind], A, t, m)


@nb.njit(cache=True)
def _moment_store(fac, pts, fam_ptr, fam_off, o_c, o_s, o_xi, o_vol, tgt, raw, coef3, ok3, coef5, ok5, fallback):
    """Check the solved coefficients of the points ``pts`` (positive on every bond), fall back where they are not
    (or were not solved, ``ok`` false), write them into ``fac`` and the flags into ``fallback``."""
    coef = np.zeros(5)
    for q in range(pts.shape[0]):
        k = pts[q]
        for kind in range(3):
            nb_ = 5 if kind == 1 else 3
            if kind == 1:
                ok = ok5[q]
                for i in range(5):
                    coef[i] = coef5[q, i]
            else:
                ok = ok3[q, kind // 2]
                for i in range(3):
                    coef[i] = coef3[q, kind // 2, i]
            if ok:
                ok = _positive_on_bonds(k, kind, coef, fam_ptr, fam_off, o_c, o_s)
            if not ok:
                fallback[k, kind] = 1
                if raw[q, kind] <= 0.0:
                    continue  # no bond: keep the bulk coefficients
                fallback[k, kind] = _axial_fallback(k, kind, fam_ptr, fam_off, o_c, o_s, o_xi, o_vol, tgt[kind],
                                                    raw[q, kind], coef)
            off = 0 if kind == 0 else (3 if kind == 1 else 8)
            for i in range(nb_):
                fac[k, off + i] = coef[i]


def _solve_gram(A, t, raw):
    """Coefficients of the stacked moment systems ``A c = t`` and whether each was solved: a point with no bond
    (``raw <= 0``) or an ill-conditioned Gram matrix (smallest eigenvalue <= 1e-10 of the largest diagonal
    entry, a scale-free check) is not.  NumPy's batched LAPACK (``syevd``, ``gesv``), the routines Numba's
    ``eigvalsh`` and ``solve`` call, outside Numba: compiling those two wrappers cost ~4 s of a cold start."""
    n = t.shape[-1]
    A, t = A.reshape(-1, n, n), t.reshape(-1, n)
    coef = np.zeros(t.shape)
    ok = raw.reshape(-1) > 0.0
    if ok.any():
        idx = np.flatnonzero(ok)
        Ao = A[idx]
        dmax = np.maximum(np.diagonal(Ao, axis1=-2, axis2=-1).max(axis=-1), 0.0)
        good = np.linalg.eigvalsh(Ao)[:, 0] > 1e-10 * dmax
        ok[idx[~good]] = False
        idx = idx[good]
        if idx.size:
            coef[idx] = np.linalg.solve(A[idx], t[idx][..., None])[..., 0]
    coef, ok = coef.reshape(raw.shape + (n,)), ok.reshape(raw.shape)
    return coef, ok


def _moment_factors(fac, n_real, fam_ptr, fam_off, o_c, o_s, o_xi, o_vol, tgt, skip_complete):
    """Per point: coefficients of G(n) so that every moment of the corrected sums is the continuum one.

    D: sum G m V = targets for m in (c^2, cs, s^2) -> (T_D, 0, T_D); T: same with xi V;
    S: sum G m xi V for the quartic monomials (c^4, c^3 s, c^2 s^2, c s^3, s^4) ->
    (T_S, 0, T_S/3, 0, T_S).  Falls back to a direction-independent factor where the system is
    ill-conditioned or the polynomial would turn negative on one of the point's bonds.  ``skip_complete``:
    leave the points whose family holds every offset of the horizon (the interior: 99.7 % of a 1000 x 1000
    plate) at the bulk coefficients ``fac`` already holds, which the solve gives them to round-off.
    Returns a flag per point and kind: 0 all moments exact, 1 axial fallback (the two axial test
    fields exact), 2 isotropic fallback.

    Three steps: the Gram matrices of the points to solve (Numba), their solves (NumPy, :func:`_solve_gram`),
    the positivity check and fallbacks (Numba).
    """
    fallback = np.zeros((n_real, 3), dtype=np.int64)
    sizes = np.diff(fam_ptr[: n_real + 1])
    pts = np.flatnonzero(sizes != o_c.shape[0]) if skip_complete else np.arange(n_real)
    pts = pts.astype(np.int64)
    m = pts.shape[0]
    if m == 0:
        return fallback
    A3, t3 = np.zeros((m, 2, 3, 3)), np.zeros((m, 2, 3))
    A5, t5 = np.zeros((m, 5, 5)), np.zeros((m, 5))
    raw = np.zeros((m, 3))
    _moment_systems(pts, fam_ptr, fam_off, o_c, o_s, o_xi, o_vol, tgt, A3, t3, A5, t5, raw)
    coef3, ok3 = _solve_gram(A3, t3, raw[:, [0, 2]])
    coef5, ok5 = _solve_gram(A5, t5, raw[:, 1])
    _moment_store(fac, pts, fam_ptr, fam_off, o_c, o_s, o_xi, o_vol, tgt, raw, coef3, ok3, coef5, ok5, fallback)
    return fallback


#: bond-averaging weight mu of each scheme
SCHEMES = {"moments": 0.0, "point": 0.0, "paper": 0.5}


def bulk_moment_coefficients(grid: Grid) -> np.ndarray:
    """Coefficients of the moments scheme for a complete horizon (used for ghost points)."""
    n_off = grid.off_c.shape[0]
    fac = np.zeros((1, 11))
    _moment_factors(fac, 1, np.array([0, n_off], dtype=np.int64), np.arange(n_off, dtype=np.int16),
                    grid.off_c, grid.off_s, grid.off_xi, grid.off_vol, targets(grid.h, grid.delta), False)
    return fac[0]


def surface_factors(grid: Grid, *, enabled: bool = True, scheme: str = "moments", skip: bool = True):
    """Point factors, their bond-averaging weight mu, and a small report dict.

    ``scheme="moments"`` (default) returns (n_all, 11) polynomial coefficients, ``"point"`` and
    ``"paper"`` (n_all, 6) ellipse factors in the order of :data:`FACTOR_COLUMNS`.
    ``enabled=False`` gives factors of one (no correction at all).  ``skip=False`` solves the moment system
    of the interior points too (the reference the tests compare with).
    """
    if scheme not in SCHEMES:
        raise ValueError(f"unknown surface-correction scheme {scheme!r}")
    if not enabled:
        return np.ones((grid.n_all, 6)), 0.0, {"enabled": False}
    mu = SCHEMES[scheme]
    tgt = targets(grid.h, grid.delta)
    if scheme == "moments":
        fac = np.empty((grid.n_all, 11))
        fac[:] = bulk_moment_coefficients(grid)
        fb = _moment_factors(fac, grid.n_real, grid.fam_ptr, grid.fam_off, grid.off_c, grid.off_s,
                             grid.off_xi, grid.off_vol, tgt, skip)
        return fac, mu, {"enabled": True, "scheme": scheme,
                         "axial_fallback_points": {k: int(v) for k, v in zip("DST", (fb == 1).sum(axis=0))},
                         "isotropic_fallback_points": {k: int(v) for k, v in zip("DST", (fb == 2).sum(axis=0))}}
    fac = np.ones((grid.n_all, 6))
    w = _weights(grid.off_c, grid.off_s, grid.off_xi, grid.off_vol)
    bulk = np.repeat(tgt, 2) / w.sum(axis=0)
    fac[:] = bulk
    if scheme == "point":
        worst = _solve_point_factors(fac, grid.n_real, grid.fam_ptr, grid.fam_off, grid.off_c, grid.off_s,
                                     w, tgt, 50, 1e-13)
        fallback = int(np.sum(~np.isfinite(worst)))
        finite = worst[np.isfinite(worst)]
        mismatch = float(finite.max()) if finite.size else 0.0
    else:
        raw = corrected_sums(np.ones_like(fac), 0.0, grid.n_real, grid.fam_ptr, grid.fam_j, grid.fam_off,
                             grid.off_c, grid.off_s, w)
        ok = raw > 0
        fac[: grid.n_real][ok] = (np.repeat(tgt, 2)[None, :] * np.ones_like(raw))[ok] / raw[ok]
        mismatch = float("nan")
        # mirrored ghosts carry their image's factors (so a symmetry reduction is the same problem)
        g = np.arange(grid.n_real, grid.n_all)
        g = g[grid.rep[g] >= 0]
        fac[g] = fac[grid.rep[g]]
    report = {"enabled": True, "scheme": scheme, "max_mismatch": mismatch}
    if scheme == "point":
        report["fallback_points"] = fallback
    return fac, mu, report
