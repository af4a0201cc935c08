"""The implicit-vs-ADR cross-check behind ``pd-implicit crosscheck``: solve a scene both ways and report
how far the two solutions differ, against the bound their residuals imply.

Both paths solve the same discrete system (the implicit one with the assembled K or matrix-free, ADR with the
matrix-free internal force of :mod:`pd_implicit.core.force`), each to the scene's ``[solver] rtol``.
Reported: the relative field differences (max and L2, per component u, v, w, theta_x, theta_y, relative
to the implicit field's max and L2 norm), the J/K differences per tip and domain, wall time and
iterations of each path and the speed ratio (ADR time / implicit time), ``omega_min^2`` with its method.

When do they "disagree by more than rtol implies"?  Both stop on a relative residual
``||f - K u|| / ||f|| <= rtol``; the error that leaves is set by the conditioning, not by rtol alone.
With the Gerschgorin mass ``Lam`` of ADR and ``omega_min^2`` the lowest eigenvalue of the pencil
``K x = omega^2 Lam x``, the error of any approximate solution with residual r obeys, exactly,
``||e||_Lam <= ||Lam^-1/2 r|| / omega_min^2``.  ``omega_min^2`` is *measured*
(:func:`pd_implicit.linalg.spectrum.lowest_eigenvalue`: LOBPCG preconditioned by the pd-sa V-cycle, or ARPACK
shift-invert on small systems), not taken from ADR's damping: at the end of a run on a thin plate the
residual sits near its rounding floor and the damping measures noise (seed's plate, dx = 0.0125, h/dx = 0.2:
1.7e-2 from the damping against 6.9e-8 measured; reported as ``omega_min2_adr_damping``).  A computed
residual carries a rounding error of up to ``a = 4 eps |K| |u|`` per row (the rounding floor of
:func:`pd_implicit.linalg.result.rounding_floor`, which thin plates raise to 1e-9 ... 1e-7), so the bound on
the difference of the two solutions is::

    bound = (||Lam^-1/2 r_adr|| + ||Lam^-1/2 r_impl|| + ||Lam^-1/2 a_adr|| + ||Lam^-1/2 a_impl||)
            / (omega_min^2 ||u_implicit||_Lam)

with ``omega_min^2`` the lower end ``theta - eta`` of the eigenvalue's enclosure.  Verdicts:

**disagree** (exit 1) when one of

1. a solution's residual in the *assembled* K exceeds ``max(rtol, its solver's accepted tolerance) +
   2 x its rounding floor`` (the residual the solver stopped on and this one are two evaluations, each
   uncertain by up to the floor; an excess beyond that means ADR's force, or the implicit operator, solved
   another system);
2. the Lam-weighted relative difference ``||u_adr - u_impl||_Lam / ||u_impl||_Lam`` (on an unsupported plate
   with the rigid modes projected out, Lam-orthogonally) exceeds ``SAFETY * bound`` (SAFETY = 2: the bound is
   exact, the factor leaves room for the rounding of the difference and of the eigenvalue);
3. K1, K2, K_I, K_II (linear in u, but local: sampled near a tip, where the relative error can exceed the
   global one) differ by more than ``FRACTURE_FACTOR * SAFETY * bound`` of the largest value of their pair
   (K1 and K2, K_I and K_II: :data:`FRACTURE_SCALES`), or J by more than twice that of its largest value (J is
   quadratic in u);

**cannot tell** (exit 4), with the reason, when none of those failed but the check cannot certify agreement:
``omega_min^2`` could not be measured (no bound), or the tolerance exceeds :data:`CANNOT_TELL_ABOVE`
(the residuals, at rtol or at the rounding floor, let the two solutions differ by more than 1 %: such a check
cannot see a disagreement of that size; tighten rtol if the floor allows);

**agree** (exit 0) otherwise.

For a thick plate at rtol = 1e-8 the bound is ~1e-8; for a thin plate on a fine grid omega_min^2 is smaller
(like (dx/L)^4 at h <= dx with the capped shear stiffness, for which Lam^-1 K does not depend on h below dx)
and the bound larger: the seed's quarter plate at dx = 0.0125, h/dx = 0.2 has omega_min^2 = 6.9e-8 and a
bound of ~2e-8 at rtol 1e-8 (docs/adr.md).
"""
from __future__ import annotations

import math

import numpy as np

from ..core.grid import COMPONENTS
from ..linalg.operators import abs_rowsum
from ..linalg.result import rounding_error
from ..linalg.spectrum import lowest_eigenvalue
from ..pipeline import run

SAFETY = 2.0
FRACTURE_FACTOR = 10.0
#: a tolerance (relative, Lam-weighted) above this cannot tell a disagreement of the size of a
#: discretization error from agreement: the verdict is "cannot tell"
CANNOT_TELL_ABOVE = 1e-2
VERDICTS = ("agree", "disagree", "cannot tell")


def _rel(d, ref, kind):
    nr = float(np.max(np.abs(ref))) if kind == "max" else float(np.linalg.norm(ref))
    nd = float(np.max(np.abs(d))) if kind == "max" else float(np.linalg.norm(d))
    if nr == 0.0:
        return 0.0 if nd == 0.0 else None
    return nd / nr


def field_differences(u_impl: np.ndarray, u_adr: np.ndarray) -> dict:
    """Per component: max|du| / max|u| and ||du|| / ||u|| (None when u is 0 but du is not)."""
    out = {}
    for c, name in enumerate(COMPONENTS):
        d = u_adr[:, c] - u_impl[:, c]
        out[name] = {"max": _rel(d, u_impl[:, c], "max"), "l2": _rel(d, u_impl[:, c], "l2")}
    return out


def _lam_project(d, lam, R):
    """``d`` minus its Lam-orthogonal projection on the columns of R (the rigid modes)."""
    return d - R @ np.linalg.solve(R.T @ (lam[:, None] * R), R.T @ (lam * d))


def block_check(K, f, u_impl, u_adr, eig: dict | None, *, rtol: float, tolerances=(None, None),
                nullspace=None) -> dict:
    """Residuals of both solutions in the assembled K, their limits and the Lam-weighted bound (module
    docstring).  ``eig``: :func:`pd_implicit.linalg.spectrum.lowest_eigenvalue`'s result (None or not
    converged: no bound); ``tolerances``: the tolerances the implicit and ADR solvers accepted (None: rtol)."""
    lam = 0.25 * abs_rowsum(K)
    sl = np.sqrt(lam)
    nf = float(np.linalg.norm(f)) or 1.0
    out = {}
    wsum = 0.0
    for key, u, tol in (("implicit", u_impl, tolerances[0]), ("adr", u_adr, tolerances[1])):
        r = f - K @ u
        a = rounding_error(K, u)
        floor = float(np.linalg.norm(a)) / nf
        out[f"residual_{key}"] = float(np.linalg.norm(r)) / nf
        out[f"rounding_floor_{key}"] = floor
        out[f"residual_limit_{key}"] = max(rtol, tol or 0.0) * (1 + 1e-6) + 2.0 * floor
        wsum += float(np.linalg.norm(r / sl)) + float(np.linalg.norm(a / sl))
    d = u_adr - u_impl
    if nullspace is not None:
        d = _lam_project(d, lam, nullspace)
    nu = float(np.linalg.norm(sl * u_impl))
    out["lam_weighted_difference"] = float(np.linalg.norm(sl * d)) / nu if nu > 0 else 0.0
    ok = eig is not None and eig.get("converged") and eig["lower"] > 0
    e = eig or {}
    out.update({f"omega_min2{suffix}": e.get(key) for suffix, key in (
        ("", "omega_min2"), ("_lower", "lower"), ("_method", "method"), ("_eta", "eta"),
        ("_iterations", "iterations"), ("_seconds", "seconds"), ("_note", "note"))})
    out["omega_min2_converged"] = bool(ok)
    out["bound"] = wsum / (eig["lower"] * nu) if ok and nu > 0 else (0.0 if ok else None)
    return out


#: the fracture parameters compared, and the kinds whose largest |value| is each one's scale: a stress intensity
#: relative to the tip's largest of its pair (K1 with K2, K_I with K_II: a mode near zero, e.g. K_I of a crack
#: along the tension, is measured against the intensity the tip has, not against its own noise), J alone
FRACTURE_SCALES = {"J": ("J",), "J_plate": ("J_plate",), "J_membrane": ("J_membrane",), "K1": ("K1", "K2"),
                   "K2": ("K1", "K2"), "K_I": ("K_I", "K_II"), "K_II": ("K_I", "K_II")}


def fracture_differences(fr_impl: list, fr_adr: list) -> list:
    """Per tip and domain: differences of J, J_plate, J_membrane, K1, K2, K_I, K_II relative to the largest |value|
    over all tips and domains of the implicit result of the kinds in :data:`FRACTURE_SCALES` (None if 0)."""
    def largest(k):
        return max((abs(v) for t in fr_impl for v in (t.get(k) or [])), default=0.0)

    scale = {k: max(largest(q) for q in kinds) for k, kinds in FRACTURE_SCALES.items()}
    out = []
    for ti, ta in zip(fr_impl, fr_adr):
        row = {"tip": list(ti["tip"]), "domains": [list(d) for d in ti["domains"]]}
        for k in FRACTURE_SCALES:
            a = np.asarray(ti.get(k) or [], dtype=float)
            b = np.asarray(ta.get(k) or [], dtype=float)
            row[k] = (np.abs(b - a) / scale[k]).tolist() if scale[k] > 0 else [None] * len(a)
            row[k + "_implicit"] = a.tolist()
            row[k + "_adr"] = b.tolist()
        out.append(row)
    return out


def _omega_min2(system) -> dict:
    """``omega_min^2`` of a block system's pencil (module docstring); a failure is reported, not raised."""
    try:
        return lowest_eigenvalue(system.K, B=system.near_nullspace, blocksize=system.blocksize,
                                 precond_operator=system.bond_only(), nullspace=system.nullspace, pins=system.pins)
    except (ArithmeticError, ValueError, RuntimeError, np.linalg.LinAlgError) as exc:   # ARPACK, LU, LOBPCG
        return {"omega_min2": None, "lower": None, "eta": None, "method": "none", "iterations": 0,
                "converged": False, "seconds": 0.0, "note": f"eigenvalue solve failed: {exc}"}


def compare(scene, implicit_method: str | None = None) -> dict:
    """Solve both ways and build the report dict: ``report["verdict"]`` is one of :data:`VERDICTS`
    (``report["agree"]`` is True for "agree" only), with the reasons in ``failures`` (disagree) and
    ``cannot_tell``."""
    m_impl = implicit_method or (scene.solver.method if scene.solver.method != "adr" else "auto")
    r_i = run(scene, method=m_impl)
    r_a = run(scene, method="adr")
    rtol = scene.solver.rtol
    rep = {"scene_rtol": rtol, "points": int(r_i.grid.n_real), "dofs": r_i.dofs, "blocks": list(r_i.blocks)}
    rep["fields"] = field_differences(r_i.u, r_a.u)
    blocks = {}
    for name, bi in r_i.blocks.items():
        ba = r_a.blocks[name]
        info = getattr(ba.result, "adr_info", {}) or {}
        b = block_check(bi.K, bi.f, bi.result.u, ba.result.u, _omega_min2(bi.system), rtol=rtol,
                        tolerances=(bi.result.tolerance, ba.result.tolerance), nullspace=bi.system.nullspace)
        om2_adr = info.get("omega_min2")
        b["omega_min2_adr_damping"] = om2_adr if om2_adr is not None and math.isfinite(om2_adr) else None
        b["adr_error_estimate"] = info.get("error_estimate")
        blocks[name] = b
    rep["blocks_check"] = blocks

    def _path(r, method):
        sols = r.blocks.values()
        return {"method": "+".join(sorted({b.result.method for b in sols})) or method,
                "converged": bool(r.converged),
                "iterations": int(max((b.result.iterations for b in sols), default=0)),
                "relative_residual": float(max((b.result.relative_residual for b in sols), default=0.0)),
                "solve_s": float(r.timings.get("solve", float("nan"))),
                "total_s": float(r.timings.get("total", float("nan")))}

    rep["implicit"] = _path(r_i, m_impl)
    rep["adr"] = _path(r_a, "adr")
    ti, ta = rep["implicit"]["solve_s"], rep["adr"]["solve_s"]
    rep["speed_ratio_solve"] = ta / ti if ti > 0 else None
    tti, tta = rep["implicit"]["total_s"], rep["adr"]["total_s"]
    rep["speed_ratio_total"] = tta / tti if tti > 0 else None
    rep["eigenvalue_s"] = float(sum(b["omega_min2_seconds"] or 0.0 for b in blocks.values()))
    rep["fracture"] = fracture_differences(r_i.fracture, r_a.fracture) if r_i.fracture and r_a.fracture else []
    rep["converged"] = bool(r_i.converged and r_a.converged)
    _verdict(rep, rtol)
    rep["notes"] = [n for b in r_a.blocks.values() for n in b.result.notes] + \
                   [n for b in r_i.blocks.values() for n in b.result.notes]
    return rep


def _verdict(rep: dict, rtol: float) -> None:
    """``verdict``, ``agree``, ``failures``, ``cannot_tell``, the tolerances (module docstring)."""
    fails, unsure = [], []
    field_tol = 0.0
    for name, b in rep["blocks_check"].items():
        for key, label in (("implicit", "implicit"), ("adr", "ADR")):
            res, lim = b[f"residual_{key}"], b[f"residual_limit_{key}"]
            if res > lim:
                fails.append(f"{name}: {label} residual {res:.2e} in the assembled K exceeds rtol {rtol:.1e} + "
                             f"2 x its rounding floor {b[f'rounding_floor_{key}']:.1e} = {lim:.2e}"
                             + (" (the matrix-free force solves another system)" if key == "adr" else ""))
        if b["bound"] is None:
            b["tolerance"] = None
            unsure.append(f"{name}: omega_min^2 was not measured ({b['omega_min2_note'] or 'eigenvalue solve did not converge'}): "
                          "no bound on the difference")
            continue
        tol = SAFETY * b["bound"]
        b["tolerance"] = tol
        field_tol = max(field_tol, tol)
        if b["lam_weighted_difference"] > tol:
            fails.append(f"{name}: solutions differ by {b['lam_weighted_difference']:.2e} (Lam-weighted), "
                         f"more than {tol:.2e} = {SAFETY:g} x the residual bound")
        elif tol > CANNOT_TELL_ABOVE:
            floor = max(b["rounding_floor_implicit"], b["rounding_floor_adr"])
            unsure.append(f"{name}: the residuals (rtol {rtol:.1e}, rounding floor {floor:.1e}) allow the solutions "
                          f"to differ by {tol:.2e} > {CANNOT_TELL_ABOVE:g} (omega_min^2 {b['omega_min2']:.2e}): "
                          + ("tighten [solver] rtol" if rtol > 10 * floor else "the rounding floor limits the check"))
    rep["field_tolerance"] = field_tol if field_tol > 0 else None
    rep["fracture_tolerance"] = None
    if field_tol > 0:
        kt = FRACTURE_FACTOR * field_tol
        rep["fracture_tolerance"] = {k: (2 * kt if k.startswith("J") else kt) for k in FRACTURE_SCALES}
        for row in rep["fracture"]:
            for k, tol in rep["fracture_tolerance"].items():
                worst = max((v for v in row[k] if v is not None), default=0.0)
                if worst > tol:
                    fails.append(f"tip ({row['tip'][0]:.4g}, {row['tip'][1]:.4g}): {k} differs by {worst:.2e} "
                                 f"> {tol:.2e}")
    rep["verdict"] = "disagree" if fails else ("cannot tell" if unsure else "agree")
    rep["agree"] = rep["verdict"] == "agree"
    rep["failures"] = fails
    rep["cannot_tell"] = unsure


def _f(x, fmt=".2e"):
    return "-" if x is None else format(x, fmt)


def format_report(rep: dict) -> str:
    L = [f"crosscheck: {rep['points']:,} points, {rep['dofs']:,} DOFs ({', '.join(rep['blocks'])}), "
         f"rtol {rep['scene_rtol']:.1e}"]
    for key in ("implicit", "adr"):
        p = rep[key]
        L.append(f"  {key:8s} {p['method']:>8s}: {'converged' if p['converged'] else 'NOT CONVERGED'}, "
                 f"{p['iterations']:,} iterations, residual {p['relative_residual']:.2e}, "
                 f"solve {p['solve_s']:.2f} s, total {p['total_s']:.2f} s")
    L.append(f"  speed ratio ADR / implicit: solve {_f(rep['speed_ratio_solve'], '.1f')}x, "
             f"total {_f(rep['speed_ratio_total'], '.1f')}x")
    L.append("  field differences relative to the implicit field  (max | L2)")
    for name, d in rep["fields"].items():
        L.append(f"    {name:8s} {_f(d['max'])} | {_f(d['l2'])}")
    for name, b in rep["blocks_check"].items():
        L.append(f"  {name}: residual in K implicit {b['residual_implicit']:.2e}, ADR {b['residual_adr']:.2e} "
                 f"(limits {b['residual_limit_implicit']:.2e}, {b['residual_limit_adr']:.2e}: rtol + 2 x rounding "
                 f"floor {b['rounding_floor_implicit']:.1e}, {b['rounding_floor_adr']:.1e})")
        L.append(f"    omega_min^2 {_f(b['omega_min2'])} ({b['omega_min2_method']}, {b['omega_min2_iterations']} "
                 f"iterations, {_f(b['omega_min2_seconds'], '.2f')} s; ADR's damping gave "
                 f"{_f(b['omega_min2_adr_damping'])}); Lam-weighted difference {b['lam_weighted_difference']:.2e} "
                 f"<= tolerance {_f(b['tolerance'])}? (bound {_f(b['bound'])})")
    if rep["fracture"]:
        L.append("  fracture differences (relative to the largest |value| of each kind)")
        for row in rep["fracture"]:
            for i, dom in enumerate(row["domains"]):
                L.append(f"    tip ({row['tip'][0]:.4g}, {row['tip'][1]:.4g}) {str(dom):>12s}  "
                         f"K1 {row['K1_implicit'][i]:.6e} vs {row['K1_adr'][i]:.6e} (diff {_f(row['K1'][i])})  "
                         f"J {_f(row['J'][i])}  K_I {_f(row['K_I'][i])}")
    for n in rep["notes"]:
        L.append(f"  note: {n}")
    if rep["verdict"] == "agree":
        L.append("  AGREE")
    elif rep["verdict"] == "disagree":
        L.append("  DISAGREE: " + "; ".join(rep["failures"]))
    else:
        L.append("  CANNOT TELL: " + "; ".join(rep["cannot_tell"]))
    return "\n".join(L)
