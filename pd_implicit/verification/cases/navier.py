"""Simply supported squares against Navier's double series with the Mindlin shear term (issue 16): thin plates
under pressure, a central patch pressure, a central point force."""
from __future__ import annotations

import math

import numpy as np

from ... import gallery as scenes
from ..case import Case, Point
from ..closed_form import navier_mindlin, navier_mindlin_local


# ------------------------------------------------------------------ thin plates (issue 16)
NAVIER = ("Navier's double series with the Mindlin shear term, simply supported square (Timoshenko & "
          "Woinowsky-Krieger sec. 28; Wang, Reddy & Lee 2000 ch. 6; pd_implicit.verification.closed_form)")


def _square(*, spacing, domains, thickness, points_a_side):
    return scenes.simply_supported_square(spacing=spacing, thickness=thickness, domains=domains)


def _pts_tn(quick):
    ns = (21,) if quick else (41, 101)
    whs = (100.0, 1000.0) if quick else (10.0, 100.0, 1000.0, 10000.0)
    return [Point(f"{n} points a side", wh, dict(thickness=1.0 / wh, points_a_side=n)) for n in ns for wh in whs]


def _d_plate(scene):
    m, h = scene.material, scene.plate.thickness
    return m.E * h**3 / (12 * (1 - m.nu**2))


def _d_unit(h: float) -> float:
    """D of the Navier cases' plate (E = 1, nu = 0.3; p = P = 1, W = 1)."""
    return h**3 / (12 * (1 - 0.3**2))


def _w_navier(p, recs, scene):
    """Centre deflection as the coefficient w D / (p W^4) (odd points a side: a point sits at the centre)."""
    return recs[0]["centre"][2] * _d_plate(scene) / scene.plate.width**4


def _ref_tn(p):
    h = p.params["thickness"]
    return float(navier_mindlin(0.0, 0.0, 1.0, 1.0, h, E=1.0, nu=0.3)[0]) * _d_unit(h), NAVIER


def _checks_tn(rows, quick):
    """The issue's two targets, where the run has them (41 points a side)."""
    out = []
    for wh, band in ((100.0, 0.01), (1000.0, 0.02)):
        r = [r for r in rows if r["series"] == "41 points a side" and r["x"] == wh]
        if r:
            out.append((f"thin-navier: W/h = {wh:g} on 41 points (h/dx = {41 / wh:g}): |w / Navier - 1| = "
                        f"{abs(r[0]['rel_err']):.2%} <= {band:.0%} (issue 16)", abs(r[0]["rel_err"]) <= band))
    return out


PATCH = 0.2          # side of the centred square patch of thin-navier-patch (W = 1)


def _square_patch(*, spacing, domains, thickness, points_a_side):
    t = scenes.simply_supported_square(spacing=spacing, thickness=thickness, domains=domains)
    return t.replace('kind = "pressure"\nvalue = 1.0\n', 'kind = "patch_pressure"\nvalue = 1.0\nregion = { shape = '
                     f'"rectangle", min = [{-PATCH / 2!r}, {-PATCH / 2!r}], max = [{PATCH / 2!r}, {PATCH / 2!r}] }}\n')


def _ref_tnp(p):
    h = p.params["thickness"]
    w = navier_mindlin_local(0.0, 0.0, 1.0, 1.0, h, E=1.0, nu=0.3, load="patch", patch=(PATCH, PATCH))[0]
    return float(w) * _d_unit(h), NAVIER_LOCAL


NAVIER_LOCAL = ("Navier's double series for a local load with the Mindlin shear term, simply supported square "
                "(Timoshenko & Woinowsky-Krieger sec. 30; pd_implicit.verification.closed_form.navier_mindlin_local, "
                "checked against Timoshenko's 0.01160 P a^2 / D for a central force)")


def _square_point(*, spacing, domains, thickness, points_a_side):
    t = scenes.simply_supported_square(spacing=spacing, thickness=thickness, domains=domains)
    return t.replace('kind = "pressure"\nvalue = 1.0\n', 'kind = "point_force"\nvalue = 1.0\nat = [0.0, 0.0]\n')


def _pts_np(quick):
    ns = (21,) if quick else (21, 41, 81)
    whs = (100.0,) if quick else (10.0, 100.0, 1000.0)
    return [Point(f"{n} points a side", wh, dict(thickness=1.0 / wh, points_a_side=n)) for n in ns for wh in whs]


def _w_quarter(p, recs, scene):
    """w D / (P W^2) at the row point nearest to (W/4, 0) (P = 1, W = 1)."""
    row = np.array(recs[0]["row"])          # x, y, u, v, w
    k = int(np.argmin(np.abs(row[:, 0] - 0.25)))
    return float(row[k, 4]) * _d_plate(scene)


def _ref_np(p):
    # the reference at the point the PD value is read at: the row point nearest to x = W/4 (odd n: y = 0)
    n = p.params["points_a_side"]
    xs = -0.5 + (np.arange(n) + 0.5) / n
    x = float(xs[np.argmin(np.abs(xs - 0.25))])
    h = p.params["thickness"]
    return (float(navier_mindlin_local(x, 0.0, 1.0, 1.0, h, E=1.0, nu=0.3, load="point", terms=801)[0]) * _d_unit(h),
            NAVIER_LOCAL)


def _checks_np(rows, quick):
    """The error at W/h = 100 falls as the grid is refined (a rate over the refinements)."""
    rs = sorted((r for r in rows if r["x"] == 100.0), key=lambda r: r["spacing"], reverse=True)
    if len(rs) < 2:
        return []
    errs = [abs(r["rel_err"]) for r in rs]
    rate = math.log(errs[0] / errs[-1]) / math.log(rs[0]["spacing"] / rs[-1]["spacing"]) if errs[-1] > 0 else float("inf")
    return [(f"navier-point W/h=100: |error| falls with refinement ({', '.join(f'{e:.2%}' for e in errs)}; observed "
             f"order {rate:.2f})", all(b < a for a, b in zip(errs, errs[1:])))]


CASES = [
    Case("thin-navier", "thin", "Simply supported square under pressure, thin plates: w D / (p W^4) at the centre",
         _square, _pts_tn, lambda quick, p: 1.0 / p.params["points_a_side"], "w", _w_navier, "W/h",
         reference=_ref_tn, checks=_checks_tn, band=0.01,
         band_reason="issue 16's 1 % (its 2 % for W/h = 1000 tightened: measured at most 0.42 % on 41 and 101 "
                     "points a side, 0.79 % on the quick run's 21)", figure_style="(closed form)",
         notes="E = 1, nu = 0.3, W = 1, whole plate (an odd number of points a side puts a point at the centre; "
               "the mirror planes then pass through points, which the symmetry reduction leaves alone); h/dx = points a side / (W/h), from 10 "
               "down to 0.004; the capped shear stiffness (docs/model.md)."),
    Case("thin-navier-patch", "thin", "Simply supported square under a central patch pressure (W/5 square): w D / (p W^4)",
         _square_patch, _pts_tn, lambda quick, p: 1.0 / p.params["points_a_side"], "w", _w_navier, "W/h",
         reference=_ref_tnp, band=0.02,
         band_reason="issue 16's 2 % for thin plates; measured at most 0.60 % on 41 and 101 points a side for "
                     "h < dx, 1.66 % at W/h = 10 on 41 (h/dx = 4.1: the second-order shear strain, 2026-12-25)",
         figure_style="(closed form)",
         notes="The patch edges (+-0.1) do not lie on cell boundaries: the cells' covered fractions carry the load "
               "(core/loads.py)."),
    Case("navier-point", "local loads", "Simply supported square, central point force: w D / (P W^2) at (W/4, 0)",
         _square_point, _pts_np, lambda quick, p: 1.0 / p.params["points_a_side"], "w", _w_quarter, "W/h",
         reference=_ref_np, checks=_checks_np, band=0.02,
         band_reason="measured at most 1.38 % on 21 points a side (W/h = 10), 0.36 % on 41, 0.11 % on 81",
         figure_style="(closed form)",
         notes="The force is spread over the four points around it (bilinear weights; core/loads.py); "
               "the Mindlin series is singular at the force, so w is compared a quarter span away."),
]
