"""The implicit-vs-ADR cross-check behind ``pd-implicit crosscheck``: solve a scene both ways and report
how far the two solutions differ, against the bound their residuals imply.

Both paths solve the same discrete system (the implicit one with the assembled K, ADR with the
matrix-free internal force of :mod:`pd_implicit.core.force`), each to the scene's ``[solver] rtol``.
Reported: the relative field differences (max and L2, per component u, v, w, theta_x, theta_y, relative
to the implicit field's max and L2 norm), the J/K differences per tip and domain, wall time and
iterations of each path and the speed ratio (ADR time / implicit time).

When do they "disagree by more than rtol implies"?  Both stop on a relative residual
``||f - K u|| / ||f|| <= rtol``; the error that leaves is set by the conditioning, not by rtol alone.
With the Gerschgorin mass ``Lam`` of ADR and ``omega_min^2`` the lowest eigenvalue of ``Lam^-1 K``,
the error of any approximate solution with residual r obeys, exactly,
``||e||_Lam <= ||Lam^-1/2 r|| / omega_min^2``.  ADR's adaptive damping measures ``omega_min``
(``c -> 2 omega_min``), so the bound on the difference of the two solutions is::

    bound = (||Lam^-1/2 r_adr|| + ||Lam^-1/2 r_implicit||) / (omega_min^2 ||u_implicit||_Lam)

and the check passes when

1. each solution's residual in the *assembled* K is at most rtol (ADR's was measured with the
   matrix-free force; they agree to ~1e-15, so this catches a kernel that solves another system);
2. the Lam-weighted relative difference ``||u_adr - u_impl||_Lam / ||u_impl||_Lam`` is at most
   ``SAFETY * bound`` (SAFETY = 2 covers the damping's estimate of omega_min, which fluctuates);
3. K1 and K_I (linear in u, but local: sampled near a tip, where the relative error can exceed the
   global one) differ by at most ``FRACTURE_FACTOR * SAFETY * bound`` of the largest value of their kind,
   and J by twice that (J is quadratic in u).

For a thick plate at rtol = 1e-8 the bound is ~1e-8; for a thin plate on a fine grid it is orders of
magnitude larger (omega_min^2 falls like (dx/L)^4 (h/dx)^2): a loose rtol then honestly implies a loose
agreement, and the report says so instead of failing.
"""
from __future__ import annotations

import math

import numpy as np

from ..core.grid import COMPONENTS
from ..linalg.operators import abs_rowsum
from ..pipeline import run

SAFETY = 2.0
FRACTURE_FACTOR = 10.0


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


def block_check(K, f, u_impl, u_adr, omega_min2) -> dict:
    """Residuals of both solutions in the assembled K and the Lam-weighted bound (module docstring)."""
    lam = 0.25 * abs_rowsum(K)
    nf = float(np.linalg.norm(f)) or 1.0
    r_i = f - K @ u_impl
    r_a = f - K @ u_adr
    sl = np.sqrt(lam)
    nu = float(np.linalg.norm(sl * u_impl))
    diff = float(np.linalg.norm(sl * (u_adr - u_impl))) / nu if nu > 0 else 0.0
    if omega_min2 is not None and math.isfinite(omega_min2) and omega_min2 > 0 and nu > 0:
        bound = (float(np.linalg.norm(r_a / sl)) + float(np.linalg.norm(r_i / sl))) / (omega_min2 * nu)
    else:
        bound = None
    return {"residual_implicit": float(np.linalg.norm(r_i)) / nf, "residual_adr": float(np.linalg.norm(r_a)) / nf,
            "omega_min2": omega_min2, "lam_weighted_difference": diff, "bound": bound}


def fracture_differences(fr_impl: list, fr_adr: list) -> list:
    """Per tip and domain: relative differences of J, J_plate, J_membrane, K1, K_I (relative to the
    largest |value| of that quantity over all tips and domains of the implicit result; None if 0)."""
    keys = ("J", "J_plate", "J_membrane", "K1", "K_I")
    scale = {}
    for k in keys:
        vals = [abs(v) for t in fr_impl for v in t.get(k, [])]
        scale[k] = max(vals) if vals else 0.0
    out = []
    for ti, ta in zip(fr_impl, fr_adr):
        row = {"tip": list(ti["tip"]), "domains": [list(d) for d in ti["domains"]]}
        for k in keys:
            a, b = np.asarray(ti[k], dtype=float), np.asarray(ta[k], dtype=float)
            row[k] = (np.abs(b - a) / scale[k]).tolist() if scale[k] > 0 else [None] * len(a)
            row[k + "_implicit"] = a.tolist()
            row[k + "_adr"] = b.tolist()
        out.append(row)
    return out


def compare(scene, implicit_method: str | None = None) -> dict:
    """Solve both ways and build the report dict (``report["agree"]`` is the verdict)."""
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
        blocks[name] = block_check(bi.K, bi.f, bi.result.u, ba.result.u, info.get("omega_min2"))
        blocks[name]["adr_error_estimate"] = info.get("error_estimate")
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
    rep["fracture"] = fracture_differences(r_i.fracture, r_a.fracture) if r_i.fracture and r_a.fracture else []

    # ---- verdict
    fails = []
    field_tol = 0.0
    for name, b in blocks.items():
        lim = rtol * (1 + 1e-6) + 1e-13
        if b["residual_implicit"] > lim:
            fails.append(f"{name}: implicit residual {b['residual_implicit']:.2e} in K exceeds rtol {rtol:.1e}")
        if b["residual_adr"] > lim:
            fails.append(f"{name}: ADR residual {b['residual_adr']:.2e} in the assembled K exceeds rtol "
                         f"{rtol:.1e} (the matrix-free force solves another system)")
        bound = b["bound"] if b["bound"] is not None else 100.0 * rtol
        tol = SAFETY * bound
        b["tolerance"] = tol
        field_tol = max(field_tol, tol)
        if b["lam_weighted_difference"] > tol:
            fails.append(f"{name}: solutions differ by {b['lam_weighted_difference']:.2e} (Lam-weighted), "
                         f"more than {tol:.2e} = {SAFETY:g} x the residual bound")
    rep["field_tolerance"] = field_tol
    kt = FRACTURE_FACTOR * field_tol
    rep["fracture_tolerance"] = {"K1": kt, "K_I": kt, "J": 2 * kt, "J_plate": 2 * kt, "J_membrane": 2 * kt}
    for row in rep["fracture"]:
        for k, tol in rep["fracture_tolerance"].items():
            worst = max((v for v in row[k] if v is not None), default=0.0)
            if worst > tol:
                fails.append(f"tip ({row['tip'][0]:.4g}, {row['tip'][1]:.4g}): {k} differs by {worst:.2e} "
                             f"> {tol:.2e}")
    rep["converged"] = bool(r_i.converged and r_a.converged)
    rep["agree"] = not fails
    rep["failures"] = fails
    rep["notes"] = [n for b in r_a.blocks.values() for n in b.result.notes] + \
                   [n for b in r_i.blocks.values() for n in b.result.notes]
    return rep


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
        L.append(f"  {name}: residual in K implicit {b['residual_implicit']:.2e}, ADR {b['residual_adr']:.2e}; "
                 f"Lam-weighted difference {b['lam_weighted_difference']:.2e} <= tolerance "
                 f"{b['tolerance']:.2e}? (bound {_f(b['bound'])}, omega_min^2 {_f(b['omega_min2'])})")
    if rep["fracture"]:
        L.append("  fracture differences (relative to the largest |value| of each kind)")
        for row in rep["fracture"]:
            for i, dom in enumerate(row["domains"]):
                L.append(f"    tip ({row['tip'][0]:.4g}, {row['tip'][1]:.4g}) {str(dom):>12s}  "
                         f"K1 {row['K1_implicit'][i]:.6e} vs {row['K1_adr'][i]:.6e} (diff {_f(row['K1'][i])})  "
                         f"J {_f(row['J'][i])}  K_I {_f(row['K_I'][i])}")
    for n in rep["notes"]:
        L.append(f"  note: {n}")
    L.append("  AGREE" if rep["agree"] else "  DISAGREE: " + "; ".join(rep["failures"]))
    return "\n".join(L)
