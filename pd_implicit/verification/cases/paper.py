"""The seed's section-4 examples: 4.1 (central crack under pressure, Table 1, Figs. 7-8, and its convergence),
4.2 (edge crack under bending), 4.3 (double edge cracks under bending), 4.4 (inclined centre crack under bending:
F1 against h/a, its convergence, J against the angle)."""
from __future__ import annotations

import math

import numpy as np

from ... import gallery as scenes
from ..case import (INFINITE_PLATE, NO_REFERENCE, Case, Point, by_series, f1_pressure, fixed_spacing, ref_table,
                    reference_rows, tips_mean)


def _read_ref(name: str, key_col: str, val_col: str = "F1", filt=None) -> dict:
    out = {}
    for row in reference_rows(name):
        if filt and not filt(row):
            continue
        out[round(float(row[key_col]), 3)] = (float(row[val_col]), row["source"])
    return out


# ------------------------------------------------------------------ 4.1 central crack, pressure
def _pts_41(quick):
    if quick:
        return [Point("W/2h=2", c, dict(crack_ratio=c, thickness=0.5)) for c in (0.3, 0.5)]
    return [Point(f"W/2h={r}", c, dict(crack_ratio=c, thickness=2.0 / (2 * r)))
            for r in (2, 6, 10) for c in (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9)]


def _ref_41(p):
    if p.series != "W/2h=2":
        return None
    return _read_ref("table1_sosa_eischen.csv", "two_a_over_W").get(round(p.x, 3))


def _pts_41c(quick):
    dxs = (0.05, 0.025) if quick else (0.05, 0.025, 0.0125, 0.00625)
    return [Point(f"2a/W={c}", dx, dict(crack_ratio=c, thickness=0.5)) for c in ((0.3,) if quick else (0.3, 0.5))
            for dx in dxs]


def _ref_41c(p):
    return _read_ref("table1_sosa_eischen.csv", "two_a_over_W").get(round(p.params["crack_ratio"], 3))


def _checks_convergence(section: str, limit: float, why: str, fig: str = ""):
    """Checks of a convergence case: per series, the finest spacing's error below the coarsest's, and (full
    run) at most ``limit``."""
    def chk(rows, quick):
        out = []
        for s, rs in by_series(rows).items():
            e = {r["x"]: abs(r["rel_err"]) for r in rs}
            out.append((f"{section} convergence {s}: error at dx = {min(e):g} below the error at dx = {max(e):g}{fig}",
                        e[min(e)] < e[max(e)]))
            if not quick:
                out.append((f"{section} convergence {s}: error at dx = {min(e):g} is {e[min(e)]:.2%} <= {limit:.1%}"
                            f"{why}", e[min(e)] <= limit))
        return out
    return chk


_checks_41c = _checks_convergence("4.1", 0.015, " (the paper: < 1% at 0.00625; validation 4.1 measured 0.2-1.2% over "
                                               "2a/W = 0.1 ... 0.7)", " (Fig. 7)")


def _checks_rising(label, x_lo, x_hi):
    def chk(rows, quick):
        out = []
        for s, rs in by_series(rows).items():
            xs = {round(r["x"], 3): r["value"] for r in rs}
            if x_lo in xs and x_hi in xs:
                out.append((f"{label} {s}: F1({x_hi}) > F1({x_lo}) (paper: F1 rises for long cracks)",
                            xs[x_hi] > xs[x_lo]))
        return out
    return chk


# ------------------------------------------------------------------ 4.2 edge crack, bending
def _pts_42(quick):
    if quick:
        return [Point("W/h=2", c, dict(crack_ratio=c, thickness=0.5)) for c in (0.3, 0.5, 0.8)]
    return [Point(f"W/h={r}", c, dict(crack_ratio=c, thickness=1.0 / r))
            for r in (2, 10) for c in (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9)]


def _f1_edge(p, recs, scene):
    tips = recs[0]["tips"]
    return tips_mean(tips, "K1") / (1.0 * math.sqrt(p.x * scene.plate.width))


def _checks_42(rows, quick):
    out = []
    for s, rs in by_series(rows).items():
        xs = {round(r["x"], 3): r["value"] for r in rs}
        lo = [v for x, v in xs.items() if x <= 0.5]
        hi = [v for x, v in xs.items() if x >= 0.8]
        if len(lo) >= 2:
            spread = (max(lo) - min(lo)) / np.mean(lo)
            out.append((f"4.2 {s}: F1 roughly constant for a/W <= 0.5 (spread {spread:.1%} <= 15%)", spread <= 0.15))
        if lo and hi:
            out.append((f"4.2 {s}: F1 at a/W >= 0.8 above every F1 at a/W <= 0.5 (paper: rises beyond 0.6)",
                        min(hi) > max(lo)))
    return out


# ------------------------------------------------------------------ 4.3 double edge cracks, bending
def _pts_43(quick):
    if quick:
        return [Point("W/2h=2", c, dict(ligament_ratio=c, thickness=0.5)) for c in (0.2, 0.5)]
    return [Point(f"W/2h={r}", c, dict(ligament_ratio=c, thickness=2.0 / (2 * r)))
            for r in (2, 10) for c in (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9)]


def _f1_dedge(p, recs, scene):
    tips = recs[0]["tips"]
    a = scene.plate.width / 2 * (1 - p.x)  # edge-crack length a = W/2 - c
    return tips_mean(tips, "K1") / (1.0 * math.sqrt(a))


def _checks_43(rows, quick):
    """The paper's statement is about the tips approaching (small c).  A first version demanded F1 to fall
    over the whole range 2c/W = 0.1 ... 0.9; the full run at dx = 0.008 failed it because F1 rises again at
    2c/W >= 0.8, where the edge cracks are short (a <= 0.2 mm) and F1 = K1 / (M sqrt(a)) heads for its
    short-edge-crack value (4.2 shows the same at a/W = 0.1).  The check is therefore limited to
    2c/W <= 0.5, where the paper's statement applies, plus "greatly": F1 at the smallest c at least 1.3
    times the smallest F1 of the series (measured 2.3 times at dx = 0.008)."""
    out = []
    for s, rs in by_series(rows).items():
        near = [r["value"] for r in rs if r["x"] <= 0.5 + 1e-9]
        out.append((f"4.3 {s}: F1 falls as 2c/W grows over 2c/W <= 0.5 (paper: F1 greatly increases with smaller c)",
                    len(near) >= 2 and all(b < a for a, b in zip(near, near[1:]))))
        v = [r["value"] for r in rs]
        out.append((f"4.3 {s}: F1 at the smallest c >= 1.3 x the series minimum ({v[0] / min(v):.2f} x)",
                    v[0] >= 1.3 * min(v)))
    return out


# ------------------------------------------------------------------ 4.4 inclined centre crack, bending
_HA = (0.05,) + tuple(round(0.1 * k, 1) for k in range(1, 10)) + tuple(float(k) for k in range(1, 11))
#: the computed reference of section 4.4's finite plate (verification/references, method in the file's header;
#: the infinite plate's is case.INFINITE_PLATE)
FINITE_PLATE = "reissner_finite_plate_fe.csv"
FE_SOURCE = ("computed for this project (not published): Mindlin FE (MITC4) of the same 10 x 10 plate, hard simple "
             "support top/bottom, free sides (validation/mindlin_fe.py at 74c3786; NGSolve recomputation: "
             "validation/reissner_finite_plate.py --one)")


def _pts_44f(quick):
    if quick:
        return [Point("nu=0.3", ha, dict(thickness=ha * 0.5, angle_deg=0.0, nu=0.3)) for ha in (0.5, 2.0)]
    return ([Point("nu=0.3", ha, dict(thickness=ha * 0.5, angle_deg=0.0, nu=0.3)) for ha in _HA]
            + [Point("nu=0", ha, dict(thickness=ha * 0.5, angle_deg=0.0, nu=0.0)) for ha in (0.1, 0.5, 1.0, 2.0, 4.0)])


def _ref_44(p):
    val = ref_table(FINITE_PLATE, p.params["nu"]).get(round(p.params["thickness"] / 0.5, 4))
    return (val, FE_SOURCE) if val is not None else None


def _f1_moment_halfcrack(p, recs, scene):
    tips = recs[0]["tips"]
    return tips_mean(tips, "K1") / (1.0 * math.sqrt(0.5))


def _checks_44f(rows, quick):
    out = []
    for s, rs in by_series(rows).items():
        v = [r["value"] for r in rs]
        out.append((f"4.4 {s}: F1 grows with h/a at phi = 0 (Fig. 14: thick-plate values above thin-plate ones)",
                    all(b > a for a, b in zip(v, v[1:]))))
    if not quick:
        errs = [abs(r["rel_err"]) for r in rows if r["rel_err"] == r["rel_err"]]
        out.append((f"4.4-F1 (dx = 0.04): max |rel err| {max(errs):.2%} <= 3% against the FE of the same plate", max(errs) <= 0.03))
        # the infinite Reissner plate (the seed's "Sih [35]" curve) lies above the finite plate at nu = 0.3
        # (the supports stop the anticlastic curvature, M_yy(0,0) = 0.977 M) and below it at nu = 0 (the crack's
        # interaction with the free edges): the ordering the FE of both plates gives at h/a = 0.1 ... 4. A plate
        # thinner than the spacing is the model's plate of thickness dx (the capped shear stiffness: K1 does not
        # change with h below h = dx, docs/model.md), so it is compared at h/a = max(h, dx) / a (the table
        # interpolated linearly in h/a)
        inf = {nu: sorted(ref_table(INFINITE_PLATE, nu).items()) for nu in (0.3, 0.0)}
        for s, nu, sign in (("nu=0.3", 0.3, -1), ("nu=0", 0.0, +1)):
            rs = [r for r in rows if r["series"] == s and r["x"] <= 4]
            if rs:
                hx, fx = zip(*inf[nu])
                ref = [float(np.interp(max(r["x"], r["spacing"] / 0.5), hx, fx)) for r in rs]
                ok = all(sign * (r["value"] - f) > -0.005 * r["value"] for r, f in zip(rs, ref))
                out.append((f"4.4 {s}: PD F1 {'below' if sign < 0 else 'above'} the infinite Reissner plate (to 0.5 %) "
                            "for h/a <= 4 (at max(h, dx) / a), as the finite plate's FE is", ok))
    return out


def _pts_44c(quick):
    if quick:
        return [Point("nu=0.3 h/a=1", dx, dict(thickness=0.5, angle_deg=0.0, nu=0.3)) for dx in (0.1, 0.05)]
    return [Point(f"nu={nu:g} h/a={ha:g}", dx, dict(thickness=0.5 * ha, angle_deg=0.0, nu=nu))
            for nu in (0.3, 0.0) for ha in (0.5, 1.0) for dx in (0.08, 0.04, 0.02)]


_checks_44c = _checks_convergence("4.4", 0.01, " against the FE of the same plate (measured 0.5 % at h/a = 1)")


def _pts_44j(quick):
    angles = (0.0, 45.0) if quick else (0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0)
    return [Point(f"nu={nu:g}", ang, dict(thickness=1.0, angle_deg=ang, nu=nu))
            for nu in ((0.3,) if quick else (0.0, 0.3)) for ang in angles]


def _j_total(p, recs, scene):
    return tips_mean(recs[0]["tips"], "J")


def _checks_44j(rows, quick):
    out = []
    for s, rs in by_series(rows).items():
        v = [r["value"] for r in rs]
        out.append((f"4.4 {s}: J falls from phi = 0 to the largest angle run (Fig. 15 trend)",
                    v[-1] < v[0]))
        out.append((f"4.4 {s}: J non-increasing with the angle (5% slack for domain noise)",
                    all(b <= a * 1.05 for a, b in zip(v, v[1:]))))
        xs = {round(r["x"], 3): r["value"] for r in rs}
        if s == "nu=0" and 90.0 in xs and 0.0 in xs:
            # closed form: with nu = 0 the uncracked field of a moment on the top/bottom edges (M_yy only)
            # already leaves a crack along y traction-free, so J(90) = 0; band 1% of J(0) for the
            # discretisation/domain error (measured 0.3% at dx = 0.04)
            out.append((f"4.4 nu=0: J(90 deg) / J(0) = {xs[90.0] / xs[0.0]:.2%} <= 1% (exact value 0)",
                        abs(xs[90.0]) <= 0.01 * xs[0.0]))
    return out


CASES = [
    Case("4.1", "4.1", "Central crack under uniform pressure (Table 1, Figs. 7-8)", scenes.central_crack, _pts_41,
         fixed_spacing(0.025, 0.00625), "F1", f1_pressure, "2a/W", reference=_ref_41,
         checks=_checks_rising("4.1", 0.5, 0.9), band=0.05,
         band_reason="measured 1-3% off Sosa & Eischen at dx = 0.025 (validation/results/table1_0.025.csv), "
                     "falling below 1% at dx = 0.00625; 5% leaves room for the coarse spacing only",
         figure_style="Fig. 8", notes="Reference: Sosa & Eischen 1986 via the seed's Table 1, W/2h = 2 only, "
                                      "2a/W <= 0.7. W/2h = 6, 10 and 2a/W = 0.8, 0.9: " + NO_REFERENCE + "."),
    Case("4.1-conv", "4.1", "Central crack under pressure, convergence of K1 with the spacing (Fig. 7)",
         scenes.central_crack, _pts_41c, lambda quick, p: p.x, "F1", f1_pressure, "spacing dx (mm)",
         reference=_ref_41c, checks=_checks_41c, figure_style="Fig. 7",
         notes="W/2h = 2; reference Sosa & Eischen 1986 via the seed's Table 1. --spacing does not apply."),
    Case("4.2", "4.2", "Edge crack under bending (Fig. 10)", scenes.edge_crack_bending, _pts_42,
         fixed_spacing(0.04, 0.008), "F1", _f1_edge, "a/W", checks=_checks_42, figure_style="Fig. 10",
         notes="DBEM [15] and RKPM [21] curves of Fig. 10: " + NO_REFERENCE +
               " (the paper: F1 about constant for a/W < 0.6, rising sharply beyond)."),
    Case("4.3", "4.3", "Symmetric double edge cracks under bending (Fig. 12)", scenes.double_edge_crack_bending,
         _pts_43, fixed_spacing(0.05, 0.008), "F1", _f1_dedge, "2c/W", checks=_checks_43, figure_style="Fig. 12",
         notes="Sosa & Eischen [12] and DBEM [15] curves of Fig. 12: " + NO_REFERENCE +
               " (the paper: F1 greatly increases with smaller c). 2c = distance between the tips, "
               "a = W/2 - c the edge-crack length in F1 = K1 / (M sqrt(a))."),
    Case("4.4-F1", "4.4", "Inclined centre crack under bending, F1 against h/a at phi = 0 (Fig. 14)",
         scenes.inclined_crack_bending, _pts_44f, fixed_spacing(0.1, 0.04), "F1", _f1_moment_halfcrack, "h/a",
         reference=_ref_44, checks=_checks_44f, figure_style="Fig. 14", band=0.06,
         band_reason="measured above the FE of the same plate by +0.8 ... +2.6 % at dx = 0.04 (the largest at h/a = 0.1; "
                     "the full run also checks 3 %) and +2.9 ... +5.2 % at the quick 0.1 (+4.7 % with the trapezoid shear "
                     "strain, before 2026-12-25; docs/model.md); first-order convergence to it (h/a = 1: +1.4 % at 0.04, "
                     "+0.5 % at 0.02; +0.1 % at 0.01 with the trapezoid strain)",
         notes="Reference: the same finite plate by an independent Mindlin FE, computed for this project (h/a = 0.1, 0.5, "
               "1, 2, 4; verification/references/reissner_finite_plate_fe.csv). The seed's Sih [35] curve is the "
               "infinite Reissner plate (reissner_through_crack_bending.csv, computed): the 10 x 10 plate differs "
               "from it by -1.6 % (nu = 0.3) and +0.75 % (nu = 0) at h/a = 1 (docs/validation.md)."),
    Case("4.4-conv", "4.4", "Inclined centre crack under bending, convergence of F1 with the spacing (h/a = 0.5, 1)",
         scenes.inclined_crack_bending, _pts_44c, lambda quick, p: p.x, "F1", _f1_moment_halfcrack,
         "spacing dx (mm)", reference=_ref_44, checks=_checks_44c, figure_style="Fig. 14",
         notes="Reference: the FE of the same finite plate (computed). --spacing does not apply."),
    Case("4.4-J", "4.4", "Inclined centre crack under bending, J against the crack angle at h/a = 2 (Fig. 15)",
         scenes.inclined_crack_bending, _pts_44j, fixed_spacing(0.1, 0.04), "J", _j_total, "crack angle phi (deg)",
         checks=_checks_44j, figure_style="Fig. 15", domains=((2, 4), (3, 5), (4, 6), (4, 8), (4, 10)),
         notes="Reference J from K1, K2, K3 of Refs. [17], [35] (Fig. 15): " + NO_REFERENCE + "."),
]
