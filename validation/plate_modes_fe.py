"""The plate's mixed-mode factors K1, K2, K3 against independent finite elements (issue 14).

The suite's plate-modes-fe scene (an inclined centre crack, h/a = 2, W = 40 a, nu = 0) against the infinite plate's
F1 cos^2 b, F2 sin b cos b, F3 sin b cos b (computed references): per centring choice (``plate_shift`` "none", "1",
"1+2", and mode 2 on the mode-1 tip) the raw interaction integrals, the reported factors (scaled to the EDI's J) and
Eq. (41) over J, means over both tips and the default domains. Setup and figures: docs/fracture.md, "Against
independent finite elements (issue 14, 2026-12-17)".

    python3 validation/plate_modes_fe.py [--spacings 0.04 0.02] [--angles 15 45 75] [--out ...] [--k3-field completed]
"""
from __future__ import annotations

import argparse
import math
import os

import numpy as np

from pd_implicit.core.constants import effective_shear_correction
from pd_implicit.pipeline import run
from pd_implicit.post import auxiliary as aux
from pd_implicit.post import fracture as fr
from pd_implicit.post.interaction import _bending_term
from pd_implicit.scene import load_scene_text
from pd_implicit.study import machine_line, timed, write_csv
from pd_implicit.verification.cases.mixed import _ref_pmfe, _scene_pmfe
from pd_implicit.verification.case import Point

HERE = os.path.dirname(os.path.abspath(__file__))
H, A, W, NU = 1.0, 0.5, 20.0, 0.0       # the plate-modes-fe case's scene (_scene_pmfe)


def reference(b_deg: float) -> dict[str, float]:
    """The infinite plate's K / (M sqrt(a)) at h/a = 2, nu = 0 for a crack at ``b_deg`` (the suite's reference)."""
    return {k: _ref_pmfe(Point(k, b_deg, {}))[0] for k in ("K1", "K2", "K3")}


def _mode2_on_mode1_tip(res, tip) -> list[float]:
    """Raw K2 per domain with the mode-2 bending field centred on the mode-1 tip found (a measured alternative)."""
    g, kin, mat = res.grid, res.kinematics, res.scene.material
    dx, pts = g.dx, g.points
    Kinv = fr.shape_inverse(g)[0]
    finite = np.all(np.isfinite(kin.grad.reshape(g.n_real, -1)), axis=1)
    x, e1 = np.array(tip.tip), np.array(tip.direction)
    crack = next(c for t, d, c in fr._tips_with_cracks(g.cracks, res.scene.plate.width, res.scene.plate.length)
                 if np.allclose(t, x) and np.allclose(d, e1))
    R = fr._frame(e1)
    out = []
    for (r_in, r_out), d1 in zip(tip.domains, tip.tip_shift_1):
        w = fr.tip_weights(g, x, e1, crack, r_in, r_out, Kinv=Kinv, mask=finite)
        I = _bending_term(kin, pts, dx * dx, x + d1 * dx * e1, R, w, aux.bending, 2, mat.E, mat.nu, g.h)
        out.append(mat.E * g.h**3 * I / (24.0 * math.pi))
    return out


def measure(dx: float, b_deg: float, k3_field: str = fr.DEFAULT_K3_FIELD) -> list[dict]:
    res, solve_s, _ = timed(run, load_scene_text(_scene_pmfe(spacing=dx, domains=None, angle_deg=b_deg)))
    norm = math.sqrt(A)          # M = 1
    ref = reference(b_deg)
    ks = effective_shear_correction(res.scene)
    rows = []
    for choice in ("none", "1", "1+2", "2 on 1's tip"):
        tips = fr.fracture_parameters(res, plate_shift="1" if choice == "2 on 1's tip" else choice, k3_field=k3_field)
        raw = {k: [] for k in ("K1", "K2", "K3")}
        ratio, scaled = [], {k: [] for k in ("K1", "K2", "K3")}
        for t in tips:
            r = {k: np.array(getattr(t, k)) / np.array(t.plate_scale) for k in ("K1", "K2", "K3")}
            if choice == "2 on 1's tip":
                r["K2"] = np.array(_mode2_on_mode1_tip(res, t))
            for k in raw:
                raw[k].extend(r[k])
            for i, jp in enumerate(t.J_plate):
                e = fr.plate_energy(r["K1"][i], r["K2"][i], r["K3"][i], E=res.scene.material.E, nu=NU, h=H, k_s=ks)
                ratio.append(e / jp)
                c = math.sqrt(jp / e)
                for k in scaled:
                    scaled[k].append(c * r[k][i])
        row = {"spacing": dx, "angle_deg": b_deg, "centring": choice, "dofs": res.dofs, "solve_s": round(solve_s, 1),
               "eq41_over_J_min": min(ratio), "eq41_over_J_max": max(ratio)}
        for k in ("K1", "K2", "K3"):
            row[f"{k}_raw"] = float(np.mean(raw[k])) / norm
            row[f"{k}_scaled"] = float(np.mean(scaled[k])) / norm
            row[f"{k}_ref"] = ref[k]
            row[f"{k}_raw_err"] = row[f"{k}_raw"] / ref[k] - 1.0 if ref[k] else float("nan")
            row[f"{k}_scaled_err"] = row[f"{k}_scaled"] / ref[k] - 1.0 if ref[k] else float("nan")
        row["K1_tip_spread"] = float(np.ptp([np.mean(np.array(t.K1) / np.array(t.plate_scale)) for t in tips])) / norm
        row["K3_tip_spread"] = float(np.ptp([np.mean(np.array(t.K3) / np.array(t.plate_scale)) for t in tips])) / norm
        rows.append(row)
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spacings", type=float, nargs="+", default=[0.04, 0.02])
    ap.add_argument("--angles", type=float, nargs="+", default=[15.0, 45.0, 75.0])
    ap.add_argument("--out", default=os.path.join(HERE, "results", "plate_modes_fe.csv"))
    ap.add_argument("--k3-field", choices=fr.K3_FIELDS, default=fr.DEFAULT_K3_FIELD, help="the mode-3 auxiliary field")
    args = ap.parse_args(argv)
    print(f"# {machine_line()}; W = {W:g}, h/a = {H / A:g}, nu = {NU:g}; errors against the infinite plate "
          "(computed references)")
    rows = []
    for dx in args.spacings:
        for b in args.angles:
            for row in measure(dx, b, args.k3_field):
                rows.append(row)
                print(f"dx {dx:g} b {b:4.0f} {row['centring']:13s} Eq41/J {row['eq41_over_J_min']:.4f}-"
                      f"{row['eq41_over_J_max']:.4f} | raw K1 {row['K1_raw']:.4f} ({row['K1_raw_err']:+.2%}) "
                      f"K2 {row['K2_raw']:.4f} ({row['K2_raw_err']:+.2%}) K3 {row['K3_raw']:.4f} "
                      f"({row['K3_raw_err']:+.1%}) | reported K1 {row['K1_scaled_err']:+.2%} K2 "
                      f"{row['K2_scaled_err']:+.2%} | refs {row['K1_ref']:.4f} {row['K2_ref']:.4f} {row['K3_ref']:.4f}"
                      f" | tips differ K3 {row['K3_tip_spread']:.4f} | {row['dofs']} DOFs {row['solve_s']} s",
                      flush=True)
    print(f"wrote {write_csv(args.out, rows, fmt='.6g')}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
