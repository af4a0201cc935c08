"""The discrete energy of the OSPD flat shell and its exact Hessian, assembled directly in CSR.

Energy (model-notes section 2), summed over the plate's own points k (ghosts carry no energy,
they only lend their displacements ``u_all = P u_free`` to the families of plate points)::

    Pi = sum_k A [ a th_k^2 + sum_j b G_S s_kj^2 xi V_j + (C_s/4) sum_j G_T gamma_kj^2 xi V_j ] - f.u
    th_k = d sum_j G_D s_kj V_j

with ``A = dx^2`` and, per block,

* in plane (DOFs u, v):  ``s = e . (U_j - U_k) / xi``,  ``e = (c, s)``, no shear term;
* out of plane (DOFs w, theta_x, theta_y): ``s_b = e' . (Theta_j - Theta_k) / xi`` with
  ``e' = (0, s, -c)`` acting on ``(w, theta_x, theta_y)``, and the shear strain
  ``gamma = (w_j - w_k)/xi - (thbar_k + thbar_j)/2``, ``thbar = theta_x s - theta_y c``.

The DOFs of the assembled matrix are the plate points' components, point-major
(``dof = point * nc + component``).  Ghost contributions are folded in as ``P^T K P`` while
assembling, so the matrix returned is already the reduced one.

Kernels take arrays and fill arrays; :func:`assemble` is the public wrapper.
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np
import scipy.sparse as sp

from .correction import bond_factor
from .discretization import BLOCK_COMPONENTS, Grid


@nb.njit(cache=True, inline="always")
def _stretch_vec(op, c, s, out):
    if op:
        out[0] = 0.0
        out[1] = s
        out[2] = -c
    else:
        out[0] = c
        out[1] = s


@nb.njit(cache=True)
def _bself(op, nc, d, mu, n_all, is_real, fam_ptr, fam_j, fam_off, o_xi, o_c, o_s, o_vol, fac):
    """B_kk = -sum_j beta_kj for every plate point (zero for ghosts)."""
    out = np.zeros((n_all, nc))
    e = np.zeros(nc)
    for k in range(n_all):
        if not is_real[k]:
            continue
        for b in range(fam_ptr[k], fam_ptr[k + 1]):
            j = fam_j[b]
            o = fam_off[b]
            c, s = o_c[o], o_s[o]
            gd = bond_factor(fac, k, j, 0, mu, c, s)
            coef = d * gd * o_vol[o] / o_xi[o]
            _stretch_vec(op, c, s, e)
            for ci in range(nc):
                out[k, ci] -= coef * e[ci]
    return out


@nb.njit(cache=True, inline="always")
def _add_slot(pt, lev, slot, pts, levs, ns):
    sl = slot[pt]
    if sl < 0:
        slot[pt] = ns
        pts[ns] = pt
        levs[ns] = lev
        return ns + 1
    if lev < levs[sl]:
        levs[sl] = lev
    return ns


@nb.njit(cache=True)
def _collect(r, rep, is_real, fam_ptr, fam_j, img_ptr, img, slot, pts, levs, with_dil):
    """Column points of block row r with level 1 (bond neighbour or self) or 2 (via a dilatation)."""
    ns = 0
    ns = _add_slot(r, 1, slot, pts, levs, ns)
    for ii in range(img_ptr[r], img_ptr[r + 1]):
        p = img[ii]
        for b in range(fam_ptr[p], fam_ptr[p + 1]):
            q = fam_j[b]
            if not (is_real[p] or is_real[q]):
                continue
            rq = rep[q]
            if rq >= 0:
                ns = _add_slot(rq, 1, slot, pts, levs, ns)
        if not with_dil:
            continue
        # dilatations of plate points k2 whose family holds p (or k2 == p)
        for t in range(fam_ptr[p] - 1, fam_ptr[p + 1]):
            k2 = p if t < fam_ptr[p] else fam_j[t]
            if not is_real[k2]:
                continue
            ns = _add_slot(k2, 2, slot, pts, levs, ns)
            for b2 in range(fam_ptr[k2], fam_ptr[k2 + 1]):
                rq = rep[fam_j[b2]]
                if rq >= 0:
                    ns = _add_slot(rq, 2, slot, pts, levs, ns)
    return ns


@nb.njit(cache=True, inline="always")
def _structural(op, lev, ci, cj):
    # out of plane, couplings through a dilatation only (level 2) touch the rotations only
    return (not op) or lev == 1 or (ci > 0 and cj > 0)


@nb.njit(cache=True, parallel=True)
def _assemble_csr(op, a, b_, d, cs, area, n_real, rep, sgn, is_real, fam_ptr, fam_j, fam_off,
                  o_xi, o_c, o_s, o_vol, fac, mu, img_ptr, img, nchunks, maxs, with_dil):
    nc = 3 if op else 2
    n_all = rep.shape[0]
    bself = _bself(op, nc, d, mu, n_all, is_real, fam_ptr, fam_j, fam_off, o_xi, o_c, o_s, o_vol, fac)
    row_nnz = np.zeros(n_real * nc + 1, dtype=np.int64)
    chunk = (n_real + nchunks - 1) // nchunks
    # ---- pass 1: pattern size
    for ch in nb.prange(nchunks):
        slot = -np.ones(n_real, dtype=np.int64)
        pts = np.empty(maxs, dtype=np.int64)
        levs = np.empty(maxs, dtype=np.int64)
        for r in range(ch * chunk, min(n_real, (ch + 1) * chunk)):
            ns = _collect(r, rep, is_real, fam_ptr, fam_j, img_ptr, img, slot, pts, levs, with_dil)
            n1 = 0
            for t in range(ns):
                if levs[t] == 1:
                    n1 += 1
                slot[pts[t]] = -1
            n2 = ns - n1
            for ci in range(nc):
                if op:
                    row_nnz[r * nc + ci + 1] = 3 * n1 if ci == 0 else 3 * n1 + 2 * n2
                else:
                    row_nnz[r * nc + ci + 1] = nc * ns
    indptr = np.cumsum(row_nnz)
    nnz = indptr[-1]
    indices = np.empty(nnz, dtype=np.int32)
    data = np.empty(nnz, dtype=np.float64)
    alpha = 2.0 * area * a
    # ---- pass 2: values
    for ch in nb.prange(nchunks):
        slot = -np.ones(n_real, dtype=np.int64)
        pts = np.empty(maxs, dtype=np.int64)
        levs = np.empty(maxs, dtype=np.int64)
        vals = np.zeros((maxs, nc, nc))
        e = np.zeros(nc)
        ek = np.zeros(nc)
        gk = np.zeros(3)
        gj = np.zeros(3)
        bkp = np.zeros(nc)
        for r in range(ch * chunk, min(n_real, (ch + 1) * chunk)):
            ns = _collect(r, rep, is_real, fam_ptr, fam_j, img_ptr, img, slot, pts, levs, with_dil)
            for t in range(ns):
                for ci in range(nc):
                    for cj in range(nc):
                        vals[t, ci, cj] = 0.0
            for ii in range(img_ptr[r], img_ptr[r + 1]):
                p = img[ii]
                sp_ = sgn[p]
                # -- bond terms (bending / in-plane stretch and shear), energy of both ends
                for bb in range(fam_ptr[p], fam_ptr[p + 1]):
                    j = fam_j[bb]
                    if not (is_real[p] or is_real[j]):
                        continue
                    rj = rep[j]
                    o = fam_off[bb]
                    xi, c, s, V = o_xi[o], o_c[o], o_s[o], o_vol[o]
                    # the bond appears in the energy of each plate end, with that end's factors
                    gs = 0.0
                    gt = 0.0
                    if is_real[p]:
                        gs += bond_factor(fac, p, j, 2, mu, c, s)
                        gt += bond_factor(fac, p, j, 4, mu, c, s)
                    if is_real[j]:
                        gs += bond_factor(fac, j, p, 2, mu, c, s)
                        gt += bond_factor(fac, j, p, 4, mu, c, s)
                    kap = 2.0 * area * b_ * gs * V / xi
                    _stretch_vec(op, c, s, e)
                    tp = slot[r]
                    for ci in range(nc):
                        for cj in range(nc):
                            hv = kap * e[ci] * e[cj] * sp_[ci]
                            vals[tp, ci, cj] += hv * sp_[cj]
                            if rj >= 0:
                                vals[slot[rj], ci, cj] -= hv * sgn[j, cj]
                    if op:
                        sig = 0.5 * area * cs * gt * xi * V
                        gk[0] = -1.0 / xi
                        gk[1] = -0.5 * s
                        gk[2] = 0.5 * c
                        gj[0] = 1.0 / xi
                        gj[1] = -0.5 * s
                        gj[2] = 0.5 * c
                        for ci in range(3):
                            for cj in range(3):
                                hv = sig * gk[ci] * sp_[ci]
                                vals[tp, ci, cj] += hv * gk[cj] * sp_[cj]
                                if rj >= 0:
                                    vals[slot[rj], ci, cj] += hv * gj[cj] * sgn[j, cj]
                # -- dilatation terms of plate points k2 in {p} U fam(p)
                if not with_dil:
                    continue
                for t in range(fam_ptr[p] - 1, fam_ptr[p + 1]):
                    if t < fam_ptr[p]:
                        k2 = p
                    else:
                        k2 = fam_j[t]
                    if not is_real[k2]:
                        continue
                    if k2 == p:
                        for ci in range(nc):
                            bkp[ci] = bself[p, ci]
                    else:
                        # beta_{k2 p} = -beta_{p k2}: same G, V and xi, opposite direction
                        o = fam_off[t]
                        c, s = o_c[o], o_s[o]
                        gd = bond_factor(fac, k2, p, 0, mu, c, s)
                        coef = -d * gd * o_vol[o] / o_xi[o]
                        _stretch_vec(op, c, s, e)
                        for ci in range(nc):
                            bkp[ci] = coef * e[ci]
                    for ci in range(nc):
                        bkp[ci] *= alpha * sp_[ci]
                    # m = k2 itself
                    tk = slot[k2]
                    for ci in range(nc):
                        for cj in range(nc):
                            vals[tk, ci, cj] += bkp[ci] * bself[k2, cj]
                    for b2 in range(fam_ptr[k2], fam_ptr[k2 + 1]):
                        m = fam_j[b2]
                        rm = rep[m]
                        if rm < 0:
                            continue
                        o = fam_off[b2]
                        c, s = o_c[o], o_s[o]
                        gd = bond_factor(fac, k2, m, 0, mu, c, s)
                        coef = d * gd * o_vol[o] / o_xi[o]
                        _stretch_vec(op, c, s, ek)
                        tm = slot[rm]
                        for ci in range(nc):
                            for cj in range(nc):
                                vals[tm, ci, cj] += bkp[ci] * coef * ek[cj] * sgn[m, cj]
            # -- emit the row in sorted column order
            order = np.argsort(pts[:ns])
            for ci in range(nc):
                w = indptr[r * nc + ci]
                for q in range(ns):
                    t = order[q]
                    pt = pts[t]
                    for cj in range(nc):
                        if _structural(op, levs[t], ci, cj):
                            indices[w] = pt * nc + cj
                            data[w] = vals[t, ci, cj]
                            w += 1
            for t in range(ns):
                slot[pts[t]] = -1
    return indptr, indices, data


def _max_slots(grid: Grid) -> int:
    # column points of a row lie within two horizons (plus one cell of the ghost images)
    R = int(math.ceil(grid.delta / grid.dx + 0.5))
    return (4 * R + 3) ** 2


def block_signs(grid: Grid, block: str) -> np.ndarray:
    return np.ascontiguousarray(grid.sign[:, list(BLOCK_COMPONENTS[block])])


def assemble(grid: Grid, consts, fac: np.ndarray, mu: float, block: str, *,
             dilatation: bool = True, nchunks: int | None = None) -> sp.csr_matrix:
    """Stiffness of one DOF block (``"in_plane"`` or ``"out_of_plane"``) over the plate points.

    ``consts`` is a :class:`~pd_implicit.material.PDConstants`; ``fac``, ``mu`` the surface-correction
    factors and their bond-averaging weight (:func:`pd_implicit.correction.surface_factors`).
    ``dilatation=False`` leaves out the dilatation (a theta^2) terms: a bond-only operator with the
    one-horizon stencil (about half the nonzeros), spectrally close to K, used to build preconditioners.
    """
    a, b, d, cs = consts.block(block)
    op = block == "out_of_plane"
    nc = 3 if op else 2
    is_real = np.zeros(grid.n_all, dtype=np.bool_)
    is_real[: grid.n_real] = True
    if nchunks is None:
        nchunks = max(1, min(grid.n_real, 8 * nb.get_num_threads()))
    indptr, indices, data = _assemble_csr(
        op, a, b, d, cs, grid.area, grid.n_real, grid.rep, block_signs(grid, block), is_real,
        grid.fam_ptr, grid.fam_j, grid.fam_off, grid.off_xi, grid.off_c, grid.off_s, grid.off_vol,
        np.ascontiguousarray(fac), float(mu), grid.img_ptr, grid.img, int(nchunks), _max_slots(grid), bool(dilatation))
    n = grid.n_real * nc
    if indptr[-1] < np.iinfo(np.int32).max:
        indptr = indptr.astype(np.int32)
    K = sp.csr_matrix((data, indices, indptr), shape=(n, n))
    K.has_sorted_indices = True
    return K
