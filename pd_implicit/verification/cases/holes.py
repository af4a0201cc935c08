"""Holes and free edges (issues 15, 28): Kirsch's hole in tension (the change of diameter, the rim's stress
concentration), the free-edge patch test, Bowie's cracks from a hole, the hole in a bent plate (M_yy near it,
the rim's moment concentration)."""
from __future__ import annotations

import functools
import math

import numpy as np

from ... import gallery as scenes
from ...post.fracture import energy_release_rate
from ..case import Case, Point, by_series, reference_rows
from ..closed_form import kirsch_u


# ------------------------------------------------------------------ Kirsch: a circular hole in tension (issue 15)
KIRSCH = ("Kirsch 1898, plane stress (e.g. Barber, Elasticity, ch. 8): u_r = s/(8 G r) ((k - 1) r^2 + 2 R^2 + "
          "2 cos 2t (r^2 + (k + 1) R^2 - R^4/r^2)), u_t = -s/(4 G r) sin 2t (r^2 + (k - 1) R^2 + R^4/r^2), "
          "k = (3 - nu)/(1 + nu), infinite plate, evaluated at the PD points")
KIRSCH_W = 40.0        # plate width / R: the displacement perturbation decays like R^2 / r (at W/R = 20 the
#                        x-diameter change is still 5 % off, at 40 0.5 %: measured, docs/validation.md)


def _kirsch(*, spacing, domains, **_):
    return scenes.kirsch_plate(spacing=spacing, width=KIRSCH_W, domains=domains)


def _pts_kirsch(quick):
    ratios = (5.0,) if quick else (5.0, 10.0, 20.0)
    return [Point(s, r, dict(axis=ax)) for s, ax in (("diameter along the load (y)", 1), ("diameter across (x)", 0))
            for r in ratios]


def _rim_pair(line, axis):
    """The two points of a row / column nearest to the hole's rim (R = 1) on either side."""
    c = line[:, axis]
    out = []
    for sgn in (1, -1):
        sel = np.flatnonzero(sgn * c > 1.0)
        out.append(sel[np.argmin(np.abs(c[sel]))])
    return out


def _kirsch_value(p, recs, scene):
    """The hole's change of diameter along the axis, (u(+) - u(-)) E / (s R), at the points nearest the rim."""
    ax = p.params["axis"]
    line = np.array(recs[0]["column" if ax == 1 else "row"])       # x, y, u, v, w
    kp, km = _rim_pair(line, ax)
    return float(line[kp, 2 + ax] - line[km, 2 + ax]) * 1000.0


def _ref_kirsch(p):
    ax, dx = p.params["axis"], 1.0 / p.x
    n = int(round(KIRSCH_W / dx))
    c = -KIRSCH_W / 2 + (np.arange(n) + 0.5) * dx
    off = float(c[np.argmin(np.abs(c))])             # the row / column nearest the axis (dx/2 off it)
    pos = c[np.abs(c) > 1.0]
    vals = []
    for sgn in (1, -1):
        t = float(pos[np.argmin(np.where(sgn * pos > 0, np.abs(pos), np.inf))])
        x, y = (t, off) if ax == 0 else (off, t)
        vals.append(kirsch_u(x, y)[ax])
    return (vals[0] - vals[1]) * 1000.0, KIRSCH


def _checks_error_falls(label: str):
    """Per series: the |rel err| at the finest spacing (the largest R/dx) below the coarsest's."""
    def chk(rows, quick):
        out = []
        for s, rs in by_series(rows).items():          # sorted by x = R/dx
            if len(rs) >= 2:
                errs = [abs(r["rel_err"]) for r in rs]
                out.append((f"{label} {s}: the error falls as R/dx grows ({', '.join(f'{e:.2%}' for e in errs)})",
                            errs[-1] < errs[0]))
        return out
    return chk


def _scf(key):
    """The hole's stress concentration factor ``key`` (``scf_membrane`` / ``scf_bending``) from the summary's
    ``holes`` entry (:mod:`pd_implicit.post.rim`: the hoop resultant on the rim itself over the nominal one)."""
    return lambda p, recs, scene: float(recs[0]["holes"][0][key])


def _ref_kirsch_scf(p):
    return 3.0, ("Kirsch 1898 (closed form, infinite plate): sigma_tt(R, 0) = 3 s; the 40 R x 40 R plate's own effect "
                 "is not removed (not measured here)")


def _checks_kirsch_rim(rows, quick):
    """Issue 28: the concentration within 2 % of Kirsch's 3 at R/dx = 20, and its error falling with the spacing
    (measured 2026-12-25: +2.56 / +1.78 / +1.25 % at R/dx = 5 / 10 / 20); quick (R/dx = 5 alone): within 3 %."""
    rs = sorted(rows, key=lambda r: r["x"])
    if quick:
        return [(f"kirsch-rim: SCF within 3 % of 3 at R/dx = {rs[0]['x']:g} ({rs[0]['rel_err']:+.2%})",
                 abs(rs[0]["rel_err"]) <= 0.03)]
    at20 = [r for r in rs if r["x"] == 20.0]
    errs = [abs(r["rel_err"]) for r in rs]
    out = [(f"kirsch-rim: the error falls as R/dx grows ({', '.join(f'{e:.2%}' for e in errs)})",
            all(b < a for a, b in zip(errs, errs[1:])))]
    if at20:
        out.append((f"kirsch-rim: SCF within 2 % of 3 at R/dx = 20 ({at20[0]['rel_err']:+.2%})",
                    abs(at20[0]["rel_err"]) <= 0.02))
    return out


def _pts_kirsch_rim(quick):
    return [Point("SCF", r, {}) for r in ((5.0,) if quick else (5.0, 10.0, 20.0))]


# ------------------------------------------------------------------ the free-edge patch test (issue 28)
def _free_edge(*, spacing, domains, load):
    return scenes.free_edge_strip(spacing=spacing, load=load, domains=domains)


def _pts_free_edge(quick):
    loads = (("sigma_yy / s (pulled)", "edge_traction"), ("M_yy / M (bent)", "edge_moment"))
    return [Point(name, q, dict(load=ld)) for name, ld in loads for q in ((40.0,) if quick else (20.0, 40.0, 80.0))]


def _checks_free_edge(rows, quick):
    """The free-edge profile makes the uniform field an exact equilibrium wherever it applies (from W/dx = 40;
    W/dx = 20 is too narrow for it, docs/model.md); what is left on the middle row is the loaded ends' own layer two
    widths away (measured 1.9e-5 at W/dx = 40): |err| <= 1e-4 there."""
    wide = [r for r in rows if r["x"] >= 40.0]
    if not wide:
        return []
    worst = max(abs(r["rel_err"]) for r in wide)
    return [(f"free-edge: |rel err| {worst:.1e} <= 1e-4 from W/dx = 40 (the patch test passes; the loaded ends' "
             "layer two widths away is what remains)", worst <= 1e-4)]


def _v_free_edge(p, recs, scene):
    """N_yy / (s h) or M_yy / M at the first point of the row next to the strip's middle (x = -W/2 + dx/2)."""
    row = sorted(zip((r[0] for r in recs[0]["row"]), recs[0]["row_resultants"]))
    m_xx, m_yy, n_xx, n_yy = row[0][1]
    return float(n_yy / scene.plate.thickness if p.params["load"] == "edge_traction" else m_yy)


def _ref_free_edge(p):
    return 1.0, ("closed form: the uniform stress (moment) along a strip with traction-free long sides, "
                 "plane stress (Kirchhoff and Mindlin alike: uniform curvature, no shear)")


# ------------------------------------------------------------------ Bowie: cracks from a circular hole (issue 15)
BOWIE_W = 20.0          # plate width / R (the computed reference's W/R = 20 rows)
BOWIE_S = (0.1, 0.2, 0.3, 0.5, 0.75, 1.0, 1.5, 2.0)     # s/R, the range


def _bowie(*, spacing, domains, crack_length, cracks):
    """Two solves: the crack(s) one spacing shorter and one longer than s (K from the central difference of the
    work, an energy release rate at s itself)."""
    return tuple(scenes.bowie_plate(spacing=spacing, crack_length=crack_length + d, width=BOWIE_W, cracks=cracks,
                                    domains=domains) for d in (-spacing, spacing))


def _pts_bowie(quick):
    if quick:
        return [Point("two cracks", s, dict(crack_length=s, cracks=2)) for s in (0.5, 1.0)]
    return ([Point("two cracks", s, dict(crack_length=s, cracks=2)) for s in BOWIE_S]
            + [Point("one crack", s, dict(crack_length=s, cracks=1)) for s in (0.5, 1.0, 2.0)])


def _sp_bowie(quick, p):
    """R/dx = 10 quick; 40 for s/R < 0.5 (s >= 4 spacings), 20 beyond (measured: +3.1 / +1.7 % at s/R = 0.1 / 0.2
    with R/dx = 20, +2.7 / +1.0 % with 40)."""
    return 0.1 if quick else (0.025 if p.x < 0.5 else 0.05)


def _f_bowie(p, recs, scene):
    """F = K_I / (s sqrt(pi s)) with K_I = sqrt(E G / h) (plane stress; f.u carries the thickness), G the
    model's energy release rate per tip from the two solves (each tip 2 dx apart: the central difference)."""
    dx = scene.discretization.spacing
    G = energy_release_rate(recs[0]["work"], recs[1]["work"], 2 * dx, tips=p.params["cracks"])
    return math.sqrt(scene.material.E * G / scene.plate.thickness) / math.sqrt(math.pi * p.x)


@functools.lru_cache(maxsize=None)
def _bowie_fe() -> dict:
    return {(r["case"], round(float(r["W_over_R"]), 6), round(float(r["s_over_R"]), 6)): float(r["F"])
            for r in reference_rows("bowie_fe.csv")}


def _ref_bowie(p):
    key = ("two" if p.params["cracks"] == 2 else "one", BOWIE_W, round(p.x, 6))
    return (_bowie_fe()[key], "computed: the same finite plate (W = 20 R, square, free sides) by an independent "
                              "plane-stress FE (T6, quarter-point tip, J by domain integral; validation/bowie_fe.py, "
                              "verification/references/bowie_fe.csv)")


# ------------------------------------------------------------------ bending of a plate with a hole (issue 15)
BEND_HOLE_W = 20.0       # plate width / R (the computed reference's W/R)
BEND_HOLE_X = 1.25       # M_yy is read at x = 1.25 R on the row of points next to the x axis (y = -dx/2)


def _bend_hole(*, spacing, domains, r_over_h):
    return scenes.bending_hole_plate(spacing=spacing, thickness=1.0 / r_over_h, width=BEND_HOLE_W, domains=domains)


def _pts_bend_hole(quick):
    if quick:
        return [Point("R/h=10", 10.0, dict(r_over_h=10.0))]
    return [Point(f"R/h={rh:g}", q, dict(r_over_h=rh)) for rh in (2.0, 10.0) for q in (10.0, 20.0, 40.0)]


def _m_bend_hole(p, recs, scene):
    """M_yy / M at x = 1.25 R (post.resultants: the nonlocal gradient of the rotations), linear between the two
    row points around it (one of them at R/dx = 10)."""
    row = sorted(zip((r[0] for r in recs[0]["row"]), (m[1] for m in recs[0]["row_resultants"])))
    xs, ms = np.array(row).T
    return float(np.interp(BEND_HOLE_X, xs, ms)) / 1.0          # M = 1 on the edges


@functools.lru_cache(maxsize=None)
def _bend_hole_profile() -> dict:
    out = {}
    for r in reference_rows("bending_hole_profile_fe.csv"):
        out.setdefault(round(float(r["R_over_h"]), 6), []).append((float(r["x_over_R"]), float(r["Myy_over_M"])))
    return {k: np.array(sorted(v)).T for k, v in out.items()}


def _ref_bend_hole(p):
    xs, ms = _bend_hole_profile()[round(p.params["r_over_h"], 6)]
    return (float(np.interp(BEND_HOLE_X, xs, ms)), "computed: M_yy(1.25 R, 0) of the same plate (W = 20 R) by an "
                                                    "independent Mindlin FE (MITC4, polar-graded; validation/bending_hole_fe.py)")

@functools.lru_cache(maxsize=None)
def _bend_hole_scf() -> dict:
    return {round(float(r["R_over_h"]), 6): float(r["SCF"]) for r in reference_rows("bending_hole_fe.csv")
            if round(float(r["W_over_R"]), 6) == BEND_HOLE_W}


def _checks_bend_hole_rim(rows, quick):
    """Issue 28's 3 % at R/dx = 20 (measured +1.2 % at R/h = 10, +2.8 % at R/h = 2). The error does not fall
    with the spacing (+4.5 / +5.5 % at R/dx = 40: the model's free-surface layer, docs/boundaries.md); the rows
    show it, no check claims convergence."""
    at20 = [r for r in rows if r["x"] == 20.0]
    if not at20:
        return []
    worst = max(abs(r["rel_err"]) for r in at20)
    return [(f"bending-hole-rim: |rel err| {worst:.2%} <= 3 % at R/dx = 20 (issue 28)", worst <= 0.03)]


def _ref_bend_hole_scf(p):
    return (_bend_hole_scf()[round(p.params["r_over_h"], 6)],
            "computed: M_tt(R, 0) / M of the same plate (W = 20 R) by an independent Mindlin FE (MITC4, polar-graded, "
            "tangential-strain recovery at the rim; validation/bending_hole_fe.py, references/bending_hole_fe.csv)")


CASES = [
    Case("kirsch", "holes", "Circular hole in a plate under tension (Kirsch): the hole's change of diameter E / (s R)",
         _kirsch, _pts_kirsch, lambda quick, p: 1.0 / p.x, "d", _kirsch_value, "R/dx", reference=_ref_kirsch,
         checks=_checks_error_falls("kirsch"), band=0.06,
         band_reason="measured +5.1 / +2.4 % along the load at R/dx = 5 / 10 (first order), within 0.5 % across; the "
                     "finite plate (W = 40 R) adds about 0.5 %", figure_style="(closed form)",
         notes="Free plate 40 R x 40 R, uniform stress s on top and bottom, R = 1; points strictly inside the hole "
               "removed, bonds through it cut. The hoop stress at the rim is in validation/kirsch.py (docs)."),
    Case("kirsch-rim", "holes", "Circular hole in a plate under tension (Kirsch): the stress concentration on the rim",
         _kirsch, _pts_kirsch_rim, lambda quick, p: 1.0 / p.x, "SCF", _scf("scf_membrane"), "R/dx",
         reference=_ref_kirsch_scf, checks=_checks_kirsch_rim, figure_style="(closed form)",
         notes="The same solves as kirsch. SCF = the largest hoop resultant N_tt on the rim itself over s h "
               "(SUMMARY.json holes, post/rim.py), from the traction-free series fitted to the displacements two "
               "horizons and more from the rim (post/rim_series.py; docs/boundaries.md). Measured 2026-12-25: +2.56 / "
               "+1.78 / +1.25 % at R/dx = 5 / 10 / 20 and +0.89 % at 40 (validation/kirsch.py; the rim samples of the "
               "first rows, which carry the model's free-surface layer, gave +5.0 / +6.9 / +4.0 / +6.7 %)."),
    Case("free-edge", "holes", "Free edge: the stress (moment) along a free strip on its first row of points",
         _free_edge, _pts_free_edge, lambda quick, p: 1.0 / p.x, "ratio", _v_free_edge, "W/dx",
         reference=_ref_free_edge, checks=_checks_free_edge, figure_style="(closed form)",
         notes="Free strip 1 x 4 (h = 0.1, E = 1000, nu = 0.3) pulled or bent uniformly on its short edges; the value "
               "at the first point of the middle row (dx/2 from the long free side). Before the free-edge profile "
               "(issue 28) 0.920 / 0.919 / 0.919 pulled and 0.931 / 0.922 / 0.920 bent at W/dx = 20 / 40 / 80: a layer "
               "that does not shrink; with it exact from W/dx = 40 (W/dx = 20 is too narrow for the profile and keeps "
               "the moments scheme; docs/model.md, docs/boundaries.md)."),
    Case("bowie", "holes", "Cracks from a circular hole in tension (Bowie's problem): K_I / (s sqrt(pi s))",
         _bowie, _pts_bowie, _sp_bowie, "F", _f_bowie, "s/R", reference=_ref_bowie, band=0.03,
         band_reason="the issue's band; measured +0.5 ... +2.7 % (the largest at s/R = 0.1, s = 4 spacings), "
                     "+1.2 / +1.7 % at the quick R/dx = 10",
         figure_style="(computed)",
         notes="Free square plate W = 20 R, uniform stress s on top and bottom, radial crack(s) of length s from the rim "
               "across the load; K_I from the model's energy release rate (two solves, s - dx and s + dx). The FE "
               "reference extrapolated to the infinite plate (W = 20, 40, 80 R) is within -0.9 ... +2.2 % of the "
               "two-crack fit F = 0.5 (3 - l)(1 + 1.243 (1 - l)^3), l = s/(R + s), commonly attributed to Tada, Paris "
               "& Irwin (source not at hand); at W = 20 R the finite plate raises F by 3 ... 15 % (docs/validation.md)."),
    Case("bending-hole", "holes", "Circular hole in a plate under bending: M_yy / M at x = 1.25 R, y = 0",
         _bend_hole, _pts_bend_hole, lambda quick, p: 1.0 / p.x, "M", _m_bend_hole, "R/dx", reference=_ref_bend_hole,
         checks=_checks_error_falls("bending-hole"), band=0.035,
         band_reason="measured +3.0 / +2.1 % at R/dx = 10 (R/h = 2 / 10), falling to +0.4 ... +0.6 % at R/dx = 40; "
                     "no band stated by the issue",
         figure_style="(computed)",
         notes="Free square plate W = 20 R bent by M on top and bottom (M_yy = M far away), R/h = 2 and 10; M_yy at the "
               "row of points next to the x axis (y = -dx/2) at x = 1.25 R (linear between points), against the FE's M_yy(1.25 R, 0). "
               "The concentration at the rim itself (FE: 1.952 at R/h = 2, 1.835 at R/h = 10; Kirchhoff's (5 + 3 nu)/"
               "(3 + nu) = 1.788 for a thin infinite plate) is the case bending-hole-rim."),
    Case("bending-hole-rim", "holes", "Circular hole in a plate under bending: the moment concentration on the rim",
         _bend_hole, _pts_bend_hole, lambda quick, p: 1.0 / p.x, "SCF", _scf("scf_bending"), "R/dx",
         reference=_ref_bend_hole_scf, checks=_checks_bend_hole_rim, figure_style="(computed)",
         notes="The same solves as bending-hole. SCF = the largest hoop moment M_tt on the rim itself over M "
               "(SUMMARY.json holes, post/rim.py). Not converged: +0.3 / +1.2 / +4.5 % at R/dx = 10 / 20 / 40 "
               "(R/h = 10), the model's free-surface layer (docs/boundaries.md)."),
]
