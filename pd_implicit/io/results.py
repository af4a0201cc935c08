"""Result files: RESULT.npz (writer and reader), SUMMARY.json, and the readable terminal summary.

RESULT.npz (``shared/interface.md``)
    ``points`` (N, 2), ``u`` (N, 5) with columns ``u, v, w, theta_x, theta_y``; also
    ``converged`` (bool), ``cracks`` (n, 4), ``spacing``, ``thickness`` and, when computed,
    ``residual_history_<block>``.
"""
from __future__ import annotations

import json
import math
import os
import zipfile

import numpy as np

from ..core.grid import HALF_TURN
from ..errors import InputError
from ..linalg.memory import peak_memory_mb

#: the fracture columns of a table of tips (``Result.fracture_table``; per tip in results.csv: tip0_K1_mean, ...)
TIP_KEYS = ("K1_mean", "K2_mean", "K3_mean", "K_I_mean", "K_II_mean", "J_mean")


def summary_dict(result: Result) -> dict:
    sols = result.blocks
    first = next(iter(sols.values())) if sols else None
    solver = {"method": None, "converged": True, "iterations": 0, "relative_residual": 0.0}
    if first is not None:
        big = max(sols.values(), key=lambda b: b.system.n).result
        solver = {
            # the method of the largest block (per-block methods are in solver.blocks)
            "method": big.method,
            "converged": bool(result.converged),
            "iterations": int(max(b.result.iterations for b in sols.values())),
            "relative_residual": float(max(b.result.relative_residual for b in sols.values())),
        }
        if big.backend:
            solver["backend"] = big.backend
        solver["blocks"] = {name: b.result.summary() for name, b in sols.items()}
    notes = list(result.notes)
    for b in sols.values():
        notes.extend(b.result.notes)
    out = {
        "points": _points(result),
        "dofs": result.dofs,
        "nnz": result.nnz,
        "blocks": list(sols.keys()),
        "solver": solver,
        "timings_s": {k: round(float(v), 6) for k, v in result.timings.items()},
        "peak_memory_mb": round(peak_memory_mb(), 1),
        "fracture": [t.to_json() for t in result.fracture],
        "holes": result.holes,
        "rigid_modes_removed": any(b.rigid_modes_removed for b in sols.values()),
        "symmetry": {"planes": [f"{a} = 0" for a in result.symmetry if a in ("x", "y")],
                     "half_turn": HALF_TURN in result.symmetry,
                     "reduction": {0: "none", 1: "half", 2: "quarter"}[len(result.symmetry)],
                     "points_solved": int((result.solve_grid or result.grid).n_real)},
        "surface_correction": result.correction_report,
        "notes": notes,
    }
    return json_safe(out)


def json_safe(obj):
    """JSON has no NaN: non-finite numbers become null (and are never produced for results)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, np.generic):
        return json_safe(obj.item())
    return obj


def _ensure_dir(path) -> None:
    d = os.path.dirname(os.path.abspath(path))
    os.makedirs(d, exist_ok=True)


def npz_arrays(result: Result) -> dict:
    """The arrays of RESULT.npz, as :func:`read_npz` returns them (what ``pd-implicit plot`` draws)."""
    from .mesh import FIELDS, point_fields

    out = dict(points=result.grid.points.copy(), u=result.u, converged=np.bool_(result.converged),
               cracks=result.grid.cracks, spacing=result.grid.dx, thickness=result.grid.h,
               hole_rims=_hole_rims(result))
    out.update({f"residual_history_{name}": np.asarray(b.result.residual_history, dtype=float)
                for name, b in result.blocks.items() if b.result.residual_history})
    out.update({k: np.asarray(v, dtype=float) for k, v in point_fields(result).items() if k in FIELDS[5:]})
    return {k: np.asarray(v) for k, v in out.items()}


def write_npz(result: Result, path) -> None:
    """RESULT.npz: ``points``, ``u`` (the interface), plus the resultant fields of :mod:`.mesh`
    (M_xx ... N_xy, strain energy densities, broken_bond_fraction), each (N,) at the PD points."""
    _ensure_dir(path)
    arrays = npz_arrays(result)
    with open(path, "wb") as fh:  # a file handle: numpy would append ".npz" to a bare path
        np.savez_compressed(fh, **arrays)


def as_table(rows: list[dict]):
    """Rows (dicts) as a pandas DataFrame when pandas is installed, else the list itself."""
    try:
        import pandas as pd
    except ImportError:
        return rows
    return pd.DataFrame(rows)


def tip_rows(result: Result) -> list[dict]:
    """One row per crack tip: its place and direction, the means over the domains (:data:`TIP_KEYS`), the
    kink angle and the spread of K1 and K_I over the domains ((max - min) / abs(mean), as the terminal table)."""
    rows = []
    for i, tip in enumerate(result.fracture):
        row = {"tip": i, "x": float(tip["tip"][0]), "y": float(tip["tip"][1]),
               "dir_x": float(tip["direction"][0]), "dir_y": float(tip["direction"][1])}
        row.update({k: float(tip[k]) for k in TIP_KEYS})
        row["kink_angle_deg"] = float(tip["kink_angle_deg"])
        for key in ("K1", "K_I"):
            m = tip[f"{key}_mean"]
            row[f"{key}_spread"] = float((max(tip[key]) - min(tip[key])) / abs(m)) if m else None   # no K: none
        rows.append(row)
    return rows


def _hole_rims(result) -> np.ndarray:
    from ..geometry import rim_segments

    p = result.scene.plate
    return rim_segments([h.region for h in result.scene.holes], (-p.width / 2, p.width / 2, -p.length / 2, p.length / 2))[0]


def write_json(summary: dict, path) -> None:
    _ensure_dir(path)
    with open(path, "w") as fh:
        json.dump(summary, fh, indent=2)
        fh.write("\n")


def format_summary(result: Result, summary: dict | None = None) -> str:
    s = summary or summary_dict(result)
    sv = s["solver"]
    t = s["timings_s"]
    lines = [
        f"points {s['points']:,}   DOFs {s['dofs']:,} ({', '.join(s['blocks'])})   nonzeros {s['nnz']:,}",
        f"solver {sv['method']}" + (f" ({sv['backend']})" if sv.get("backend") else "")
        + f": {'converged' if sv['converged'] else 'NOT CONVERGED'}, "
        f"{sv['iterations']} iterations, relative residual "
        + (f"{sv['relative_residual']:.2e}" if sv['relative_residual'] is not None else "n/a"),
        "time  " + "  ".join(f"{k} {v:.2f} s" for k, v in t.items()) + f"   peak memory {s['peak_memory_mb']:.0f} MB",
    ]
    for name, col in (("u", 0), ("v", 1), ("w", 2), ("theta_x", 3), ("theta_y", 4)):
        peak = largest(result, col)
        if peak is not None:
            value, (x, y) = peak
            lines.append(f"max |{name}| = {value:.6e} at ({x:.4g}, {y:.4g})")
    for note in s.get("notes", []):
        lines.append(f"note: {note}")
    if s.get("fracture"):
        lines.append(format_fracture(s["fracture"]))
    if s.get("holes"):
        lines.append(format_holes(s["holes"]))
    return "\n".join(lines)


def _points(result) -> int:
    n = getattr(result, "n_points", None)
    return int(n if n is not None else result.grid.n_real)


def largest(result, col: int):
    """``(max |u[:, col]|, (x, y))`` over the whole plate at its first point in the whole plate's order (what
    ``argmax`` of the whole field gives), None when the column is zero; under symmetry from the solved part
    without building the whole grid (its values are the solved ones with signs +-1)."""
    from ..post.reduced import is_reduced

    if not is_reduced(result):
        u = result.u
        if not np.any(u[:, col]):
            return None
        k = int(np.argmax(np.abs(u[:, col])))
        return float(abs(u[k, col])), tuple(result.grid.points[k])
    from ..core import symmetry as sym

    a = np.abs(result.solve_u[:, col])
    if not np.any(a):
        return None
    top = np.flatnonzero(a == a.max())
    whole = result._model.whole_points
    k = min(int(sym.image_points(whole, result.solve_grid, el)[top].min()) for el in sym.elements(result.symmetry))
    return float(a[top[0]]), tuple(whole.points[k])


def format_holes(holes: list) -> str:
    """Readable table of the ``holes`` block: per hole and loaded block the largest hoop resultant on the rim,
    its angle and the stress concentration factor (when the scene has a uniform far field)."""
    rows = ["hole rims (largest hoop resultant on the rim; angle at the hole's centre from +x; SCF = value / "
            "nominal far field):",
            f"{'hole':>4}  {'center':>18}  {'resultant':>9}  {'max':>12}  {'angle deg':>9}  {'SCF':>7}"]
    for i, h in enumerate(holes):
        c = f"({h['center'][0]:.4g}, {h['center'][1]:.4g})"
        for key, scf in (("N_tt", "scf_membrane"), ("M_tt", "scf_bending")):
            if f"{key}_max" not in h:
                continue
            v, a, k = h[f"{key}_max"], h[f"{key}_angle_deg"], h.get(scf)
            rows.append(f"{i:>4}  {c:>18}  {key:>9}  " + (f"{v:>12.5e}  {a:>9.1f}  " if v is not None else
                                                           f"{'n/a':>12}  {'':>9}  ")
                        + (f"{k:>7.4f}" if k is not None else f"{'-':>7}"))
        for note in h.get("notes", []):
            rows.append(f"      note: {note}")
    return "\n".join(rows)


def format_fracture(tips: list) -> str:
    """Readable table of the ``fracture`` block: one row per tip and domain, then the mean over domains,
    the spread of K ((max - min) / |mean|) as a domain-independence check, and the kink angle."""
    keys = ("K1", "K2", "K3", "K_I", "K_II")
    rows = ["fracture parameters (domain = r_in-r_out in spacings; K1, K2, K3 plate bending / twisting / "
            "transverse shear, K_I, K_II membrane, plane stress)",
            f"{'tip':>18} {'dir':>13} {'domain':>7} {'J':>12} {'J_plate':>12} {'J_membrane':>12} "
            + " ".join(f"{k:>12}" for k in keys)]
    for tip in tips:
        pos = f"({tip['tip'][0]:.4g}, {tip['tip'][1]:.4g})"
        dirn = f"({tip['direction'][0]:.2f}, {tip['direction'][1]:.2f})"
        for i, dom in enumerate(tip["domains"]):
            d = f"{dom[0]:g}-{dom[1]:g}"
            rows.append(f"{pos:>18} {dirn:>13} {d:>7} {tip['J'][i]:12.5e} {tip['J_plate'][i]:12.5e} "
                        f"{tip['J_membrane'][i]:12.5e} " + " ".join(f"{tip[k][i]:12.5e}" for k in keys))
        spread = []
        for key in ("K1", "K_I"):
            m = tip[f"{key}_mean"]
            spread.append(f"{key} {100 * (max(tip[key]) - min(tip[key])) / abs(m):.2f}%" if m else f"{key} -")
        rows.append(f"{pos:>18} {dirn:>13} {'mean':>7} {tip['J_mean']:12.5e} {'':>12} {'':>12} "
                    + " ".join(f"{tip[k + '_mean']:12.5e}" for k in keys)
                    + f"   spread {', '.join(spread)}; kink {tip['kink_angle_deg']:.1f} deg")
    return "\n".join(rows)


_ARG = "RESULT.npz"


def read_npz(path) -> dict:
    """Arrays of a RESULT.npz, checked: ``points`` (N, 2), ``u`` (N, 5), optional ``cracks`` (n, 4),
    ``hole_rims`` (m, 4: the holes' outlines inside the plate as segments), ``spacing``.  InputError naming RESULT.npz when the file is missing or not such a file."""
    try:
        with open(path, "rb") as fh:
            magic = fh.read(4)
    except OSError as exc:
        raise InputError(_ARG, f"cannot read {path}: {exc.strerror}") from None
    if magic != b"PK\x03\x04":
        raise InputError(_ARG, f"{path} is not an .npz archive (written by solve/demo --out)")
    try:
        z = np.load(path, allow_pickle=False)
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise InputError(_ARG, f"{path} is not a readable .npz archive ({exc})") from None
    try:
        data = {k: z[k] for k in z.files}
    except (ValueError, zipfile.BadZipFile, OSError, EOFError) as exc:
        raise InputError(_ARG, f"{path} is damaged or holds object arrays ({exc})") from None
    finally:
        z.close()
    for key in ("points", "u"):
        if key not in data:
            raise InputError(_ARG, f"{path} has no '{key}' array (not written by pd-implicit --out?)")
    pts, u = data["points"], data["u"]
    if pts.ndim != 2 or pts.shape[1] != 2 or pts.shape[0] == 0 or not np.issubdtype(pts.dtype, np.number):
        raise InputError(_ARG, f"'points' must be an (N, 2) numeric array, got shape {pts.shape}")
    if u.shape != (pts.shape[0], 5) or not np.issubdtype(u.dtype, np.number):
        raise InputError(_ARG, f"'u' must be an ({pts.shape[0]}, 5) numeric array, got shape {u.shape}")
    if not np.all(np.isfinite(pts)):
        raise InputError(_ARG, "'points' holds non-finite coordinates")
    cr = data.get("cracks", np.zeros((0, 4)))
    if cr.size and (cr.ndim != 2 or cr.shape[1] != 4):
        raise InputError(_ARG, f"'cracks' must be an (n, 4) array, got shape {cr.shape}")
    data["cracks"] = np.asarray(cr, dtype=float).reshape(-1, 4)
    rims = data.get("hole_rims", np.zeros((0, 4)))
    if rims.size and (rims.ndim != 2 or rims.shape[1] != 4 or not np.issubdtype(rims.dtype, np.number)):
        raise InputError(_ARG, f"'hole_rims' must be an (n, 4) numeric array, got shape {rims.shape}")
    data["hole_rims"] = np.asarray(rims, dtype=float).reshape(-1, 4)
    return data
