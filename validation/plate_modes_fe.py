"""The plate's mixed-mode factors K1, K2, K3 against independent finite elements (issue 14).

An inclined centre crack (2a = 1, h/a = 2) in a large square plate (W = 20 = 40 a, simply supported top and bottom,
edge moment M, nu = 0 so that the supports cause no anticlastic moment) approximates the infinite plate under remote
bending M_yy = M. In the crack's frame the remote load is M_nn = M cos^2 b (mode 1) and M_nt = M sin b cos b (the
twisting modes 2 and 3), so with the infinite plate's factors (COMPUTED for this project, not published):

    K1 / (M sqrt(a)) = F1(h/a) cos^2 b          pd_implicit/verification/references/reissner_through_crack_bending.csv
    K2 / (M sqrt(a)) = F2(h/a) sin b cos b      pd_implicit/verification/references/reissner_twist_fe.csv
    K3 / (M sqrt(a)) = F3(h/a) sin b cos b      (the same file; F3 for a = 0.5, as here)

Both tips, the default domains (4-6 ... 4-10); per centring choice (``plate_shift`` "none", "1", "1+2", and mode 2 on
the mode-1 tip) the raw interaction integrals, the reported factors (scaled to the EDI's J) and Eq. (41) over J
(docs/fracture.md). The finite plate's own effect is not removed (mode 1 at W = 10: +0.75 %; at W = 20 expected a
few tenths).

    python3 validation/plate_modes_fe.py [--spacings 0.04 0.02] [--angles 15 45 75] [--out validation/results/plate_modes_fe.csv]
"""
from __future__ import annotations

import argparse
import csv
import math
import os
import platform
import time

import numpy as np

from pd_implicit.core.constants import effective_shear_correction
from pd_implicit.pipeline import run
from pd_implicit.post import auxiliary as aux
from pd_implicit.post import fracture as fr
from pd_implicit.post.interaction import _bending_term
from pd_implicit.scene import load_scene_text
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


def measure(dx: float, b_deg: float) -> list[dict]:
    t0 = time.perf_counter()
    res = run(load_scene_text(_scene_pmfe(spacing=dx, domains=None, angle_deg=b_deg)))
    solve_s = time.perf_counter() - t0
    norm = math.sqrt(A)          # M = 1
    ref = reference(b_deg)
    ks = effective_shear_correction(res.scene)
    rows = []
    for choice in ("none", "1", "1+2", "2 on 1's tip"):
        tips = fr.fracture_parameters(res, plate_shift="1" if choice == "2 on 1's tip" else choice)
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
    args = ap.parse_args(argv)
    print(f"# {platform.node()} {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
          f"W = {W:g}, h/a = {H / A:g}, nu = {NU:g}; errors against the infinite plate (computed references)")
    rows = []
    for dx in args.spacings:
        for b in args.angles:
            for row in measure(dx, b):
                rows.append(row)
                print(f"dx {dx:g} b {b:4.0f} {row['centring']:13s} Eq41/J {row['eq41_over_J_min']:.4f}-"
                      f"{row['eq41_over_J_max']:.4f} | raw K1 {row['K1_raw']:.4f} ({row['K1_raw_err']:+.2%}) "
                      f"K2 {row['K2_raw']:.4f} ({row['K2_raw_err']:+.2%}) K3 {row['K3_raw']:.4f} "
                      f"({row['K3_raw_err']:+.1%}) | reported K1 {row['K1_scaled_err']:+.2%} K2 "
                      f"{row['K2_scaled_err']:+.2%} | refs {row['K1_ref']:.4f} {row['K2_ref']:.4f} {row['K3_ref']:.4f}"
                      f" | tips differ K3 {row['K3_tip_spread']:.4f} | {row['dofs']} DOFs {row['solve_s']} s",
                      flush=True)
    with open(args.out, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        for row in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()})
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
