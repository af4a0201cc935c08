"""Validation suite behind ``pd-implicit validate``: the seed's section-4 examples and in-plane mode-I
cracks, each a :class:`Case` that builds scenes (:mod:`pd_implicit.gallery`), solves them one at a time
(one progress line per solve), writes ``<out>/<case>.csv`` and a figure, and checks stated bands.

Reference numbers come only from the package's ``verification/references/*.csv`` (each row names its
source; read through :mod:`importlib.resources`, so an installed package has them; their provenance is in
``validation/reference/README.md`` of the source tree) or from a closed-form handbook formula named in the
case; where no published number is at hand the case says so and checks the trend the paper describes
instead.
"""
from __future__ import annotations

import csv
import functools
import io
import math
import os
import time
from dataclasses import dataclass
from importlib import resources
from typing import Callable

import numpy as np

from .. import gallery as scenes
from ..pipeline import run
from ..post.fracture import edi_rule_domain, energy_release_rate
from ..post.resultants import resultant_fields
from ..scene import load_scene_text
from .closed_form import navier_mindlin, navier_mindlin_local
from .growth_cases import cases as growth_cases

#: the seed's domains (r_in = 4 dx, r_out = 6 ... 10 dx); F1 is their mean over the valid ones
PAPER_DOMAINS = ((4, 6), (4, 7), (4, 8), (4, 9), (4, 10))
NO_REFERENCE = "no published numbers at hand: trend only"


@dataclass
class Point:
    series: str          # e.g. "W/2h=2"
    x: float             # abscissa of the figure (2a/W, a/W, 2c/W, h/a, angle)
    params: dict         # keyword arguments of the scene builder (besides spacing, domains)


@dataclass
class Case:
    name: str
    section: str
    title: str
    builder: Callable[..., str | tuple]      # (spacing, domains, **params) -> scene text(s) of a point
    points: Callable[[bool], list]           # quick -> [Point]
    spacing: Callable[[bool, Point], float]  # quick, point -> spacing
    quantity: str                            # column name: F1, F_I, J
    value: Callable[[Point, list, object], float]   # point, its solves' records, the first scene -> value
    xlabel: str
    reference: Callable[[Point], tuple] | None = None  # point -> (value, source) or None
    checks: Callable[[list, bool], list] | None = None  # rows, quick -> [(text, passed)]
    band: float | None = None                # |rel err| allowed vs the reference, per mode
    band_reason: str = ""
    figure_style: str = ""
    notes: str = ""
    domains: tuple = PAPER_DOMAINS


# ------------------------------------------------------------------ helpers
def _valid_mean(tip: dict, key: str) -> float:
    vals = [v for v, ok in zip(tip[key], tip.get("domains_valid", [True] * len(tip[key]))) if ok]
    return float(np.mean(vals if vals else tip[key]))


def _tips_mean(tips, key):
    return float(np.mean([_valid_mean(t, key) for t in tips]))


def reference_rows(name: str) -> list[dict]:
    """Rows of a reference CSV shipped with the package (``verification/references/<name>``)."""
    text = resources.files(__package__).joinpath("references", name).read_text(encoding="utf-8")
    lines = [ln for ln in text.splitlines() if not ln.startswith("#")]      # a header of comments: the method
    return list(csv.DictReader(io.StringIO("\n".join(lines))))


def _read_ref(name: str, key_col: str, val_col: str = "F1", filt=None) -> dict:
    out = {}
    for row in reference_rows(name):
        if filt and not filt(row):
            continue
        out[round(float(row[key_col]), 3)] = (float(row[val_col]), row["source"])
    return out


def _by_series(rows):
    out = {}
    for r in rows:
        out.setdefault(r["series"], []).append(r)
    for v in out.values():
        v.sort(key=lambda r: r["x"])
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


def _f1_pressure(p, recs, scene):
    tips = recs[0]["tips"]
    a = p.params["crack_ratio"] * scene.plate.width / 2
    return _tips_mean(tips, "K1") / (1.0 * (scene.plate.width / 2) ** 2 * math.sqrt(a))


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
        for s, rs in _by_series(rows).items():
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
        for s, rs in _by_series(rows).items():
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
    return _tips_mean(tips, "K1") / (1.0 * math.sqrt(p.x * scene.plate.width))


def _checks_42(rows, quick):
    out = []
    for s, rs in _by_series(rows).items():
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
    return _tips_mean(tips, "K1") / (1.0 * math.sqrt(a))


def _checks_43(rows, quick):
    """The paper's statement is about the tips approaching (small c).  A first version demanded F1 to fall
    over the whole range 2c/W = 0.1 ... 0.9; the full run at dx = 0.008 failed it because F1 rises again at
    2c/W >= 0.8, where the edge cracks are short (a <= 0.2 mm) and F1 = K1 / (M sqrt(a)) heads for its
    short-edge-crack value (4.2 shows the same at a/W = 0.1).  The check is therefore limited to
    2c/W <= 0.5, where the paper's statement applies, plus "greatly": F1 at the smallest c at least 1.3
    times the smallest F1 of the series (measured 2.3 times at dx = 0.008)."""
    out = []
    for s, rs in _by_series(rows).items():
        near = [r["value"] for r in rs if r["x"] <= 0.5 + 1e-9]
        out.append((f"4.3 {s}: F1 falls as 2c/W grows over 2c/W <= 0.5 (paper: F1 greatly increases with smaller c)",
                    len(near) >= 2 and all(b < a for a, b in zip(near, near[1:]))))
        v = [r["value"] for r in rs]
        out.append((f"4.3 {s}: F1 at the smallest c >= 1.3 x the series minimum ({v[0] / min(v):.2f} x)",
                    v[0] >= 1.3 * min(v)))
    return out


# ------------------------------------------------------------------ 4.4 inclined centre crack, bending
_HA = (0.05,) + tuple(round(0.1 * k, 1) for k in range(1, 10)) + tuple(float(k) for k in range(1, 11))
#: the computed references of section 4.4 (verification/references, method in each file's header)
FINITE_PLATE = "reissner_finite_plate_fe.csv"
INFINITE_PLATE = "reissner_through_crack_bending.csv"
FE_SOURCE = ("computed for this project (not published): Mindlin FE (MITC4) of the same 10 x 10 plate, hard simple "
             "support top/bottom, free sides (validation/mindlin_fe.py)")


def _ref_table(name: str, nu: float) -> dict:
    col = f"F1_nu{nu:g}" if nu else "F1_nu0.0"
    return {round(float(r["h_over_a"]), 4): float(r[col]) for r in reference_rows(name)}


def _pts_44f(quick):
    if quick:
        return [Point("nu=0.3", ha, dict(thickness=ha * 0.5, angle_deg=0.0, nu=0.3)) for ha in (0.5, 2.0)]
    return ([Point("nu=0.3", ha, dict(thickness=ha * 0.5, angle_deg=0.0, nu=0.3)) for ha in _HA]
            + [Point("nu=0", ha, dict(thickness=ha * 0.5, angle_deg=0.0, nu=0.0)) for ha in (0.1, 0.5, 1.0, 2.0, 4.0)])


def _ref_44(p):
    val = _ref_table(FINITE_PLATE, p.params["nu"]).get(round(p.params["thickness"] / 0.5, 4))
    return (val, FE_SOURCE) if val is not None else None


def _f1_moment_halfcrack(p, recs, scene):
    tips = recs[0]["tips"]
    return _tips_mean(tips, "K1") / (1.0 * math.sqrt(0.5))


def _checks_44f(rows, quick):
    out = []
    for s, rs in _by_series(rows).items():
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
        inf = {nu: sorted(_ref_table(INFINITE_PLATE, nu).items()) for nu in (0.3, 0.0)}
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
    return _tips_mean(recs[0]["tips"], "J")


def _checks_44j(rows, quick):
    out = []
    for s, rs in _by_series(rows).items():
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


# ------------------------------------------------------------------ in-plane mode I (handbook)
TADA = "Tada, Paris & Irwin, The Stress Analysis of Cracks Handbook"


def _pts_tc(quick):
    cs = (0.3, 0.5) if quick else (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7)
    return [Point("L/W=2", c, dict(kind="centre", crack_ratio=c)) for c in cs]


def _ref_tc(p):
    return (1.0 / math.sqrt(math.cos(math.pi * p.x / 2)),
            f"{TADA}: Feddersen's secant correction K_I = s sqrt(pi a) sqrt(sec(pi a / W)) (infinitely long strip)")


def _fi_centre(p, recs, scene):
    tips = recs[0]["tips"]
    a = p.x * scene.plate.width / 2
    return _tips_mean(tips, "K_I") / (1.0 * math.sqrt(math.pi * a))


def _pts_te(quick):
    cs = (0.2, 0.4) if quick else (0.1, 0.2, 0.3, 0.4, 0.5, 0.6)
    return [Point("L/W=2", c, dict(kind="edge", crack_ratio=c)) for c in cs]


def _ref_te(p):
    r = p.x
    return (1.12 - 0.231 * r + 10.55 * r**2 - 21.72 * r**3 + 30.39 * r**4,
            f"{TADA}: single edge crack in tension, F = 1.12 - 0.231 r + 10.55 r^2 - 21.72 r^3 + 30.39 r^4, "
            "r = a/W <= 0.6, ends free to rotate")


def _fi_edge(p, recs, scene):
    tips = recs[0]["tips"]
    return _tips_mean(tips, "K_I") / (1.0 * math.sqrt(math.pi * p.x * scene.plate.width))


# ------------------------------------------------------------------ mixed mode (interaction integrals)
def _pts_ti(quick):
    angles = (45.0,) if quick else (15.0, 30.0, 45.0, 60.0, 75.0)
    return [Point(key, b, dict(angle_deg=b)) for key in ("K_I", "K_II") for b in angles]


def _ref_ti(p):
    b = math.radians(p.x)
    val = math.cos(b) ** 2 if p.series == "K_I" else math.sin(b) * math.cos(b)
    return (val, "closed form, infinite plate: K_I = s sqrt(pi a) cos^2 b, K_II = s sqrt(pi a) sin b cos b "
                 "(Tada, Paris & Irwin, The Stress Analysis of Cracks Handbook, the load resolved on the crack)")


def _f_mixed(p, recs, scene):
    tips = recs[0]["tips"]
    return _tips_mean(tips, p.series) / (1.0 * math.sqrt(math.pi * 0.25))


def _pts_tie(quick):
    angles = (45.0,) if quick else (15.0, 30.0, 45.0, 60.0, 75.0)
    return [Point("h (K_I^2 + K_II^2) / (E J_membrane)", b, dict(angle_deg=b)) for b in angles]


def _identity_membrane(p, recs, scene):
    """The worst domain (largest |ratio - 1|) over the tips' valid domains of h (K_I^2 + K_II^2) / (E J_membrane):
    the interaction integrals' factors against the EDI's J of the same solve."""
    E, h = scene.material.E, scene.plate.thickness
    ratios = [h * (ki**2 + kii**2) / (E * j) for t in recs[0]["tips"]
              for j, ki, kii, ok in zip(t["J_membrane"], t["K_I"], t["K_II"], t["domains_valid"]) if ok]
    return max(ratios, key=lambda v: abs(v - 1.0))


def _ref_identity(p):
    return 1.0, ("the energy identity J_membrane = h (K_I^2 + K_II^2) / E of plane stress (closed form; J from the "
                 "EDI, K_I and K_II from the interaction integrals of the same solve)")


def _pts_44m(quick):
    angles = (0.0, 45.0) if quick else (0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0)
    return [Point(key, ang, dict(thickness=1.0, angle_deg=ang, nu=0.3)) for key in ("K1", "K2", "K3", "plate_scale")
            for ang in angles]


def _f_plate_modes(p, recs, scene):
    tips = recs[0]["tips"]
    if p.series == "plate_scale":      # the raw integrals' distance from Eq. (41): the worst valid domain
        return max((c for t in tips for c, ok in zip(t["plate_scale"], t["domains_valid"]) if ok),
                   key=lambda c: abs(c - 1.0))
    return _tips_mean(tips, p.series) / (1.0 * math.sqrt(0.5))


def _pts_pmfe(quick):
    angles = (45.0,) if quick else (15.0, 45.0, 75.0)
    return [Point(key, b, dict(angle_deg=b)) for key in ("K1", "K2", "K3") for b in angles]


def _scene_pmfe(*, spacing, domains, angle_deg):
    """The 4.4 crack (2a = 1, h/a = 2) in a plate 40 a wide with nu = 0: close to the infinite plate under remote
    bending (no anticlastic moment from the supports at nu = 0)."""
    return scenes.inclined_crack_bending(spacing=spacing, thickness=1.0, half_crack=0.5, width=20.0, nu=0.0,
                                         angle_deg=angle_deg, domains=domains)


@functools.lru_cache(maxsize=None)
def _plate_mode_refs() -> tuple[float, float, float]:
    """F1, F2, F3 of the infinite plate at h/a = 2, nu = 0 (computed references)."""
    tw = {round(float(r["h_over_a"]), 4): r for r in reference_rows("reissner_twist_fe.csv")}
    return _ref_table(INFINITE_PLATE, 0.0)[2.0], float(tw[2.0]["F2_nu0.0"]), float(tw[2.0]["F3_nu0.0"])


def _ref_pmfe(p):
    f1, f2, f3 = _plate_mode_refs()
    b = math.radians(p.x)
    val = {"K1": f1 * math.cos(b) ** 2, "K2": f2 * math.sin(b) * math.cos(b), "K3": f3 * math.sin(b) * math.cos(b)}
    return (val[p.series], "infinite Reissner plate, computed for this project (not published): F1 from "
                           "reissner_through_crack_bending.csv (integral equations), F2, F3 from reissner_twist_fe.csv "
                           "(MITC4 FE, remote twist), h/a = 2, nu = 0, superposed: K1 = F1 M cos^2 b sqrt(a), "
                           "K2 = F2 M sin b cos b sqrt(a), K3 = F3 M sin b cos b sqrt(a)")


def _checks_pmfe(rows, quick):
    """K1 within 1 % and K2 within 5 % of the infinite plate where K1 is the larger factor (15 and 45 degrees);
    measured at dx = 0.04 (2026-12-17, the uniform field along the crack removed): K1 +0.8 / -0.4 %, K2 +2.7 / +0.5 %
    (before that removal +0.5 / -0.4 % and +4.2 / +0.5 %; at 15 degrees K2, a fifth of K1, takes about 1 % of K1 from
    the other mode; at 45 degrees and dx = 0.02 K1 -0.3 %, K2 +0.4 %); quick (dx = 0.08, 45 degrees): measured K1
    -2.8 %, K2 +0.6 % (a = 6.25 spacings), held to 4 % both. Not checked: 75 degrees (K1 a third of K2 there, +1.9 %,
    +6.8 % before the removal: the modes leak into each other by about 1 % of the larger one) and K3 (6-34 % off at
    dx = 0.04 and 0.02; docs/fracture.md)."""
    band = {"K1": 0.04 if quick else 0.01, "K2": 0.04 if quick else 0.05}
    out = []
    for r in rows:
        if r["series"] in band and r["x"] <= 45.0:
            out.append((f"plate modes vs FE: {r['series']} at {r['x']:g} deg within {band[r['series']]:.0%} of the "
                        f"infinite plate ({r['rel_err']:+.2%})", abs(r["rel_err"]) <= band[r["series"]]))
    return out


def _checks_44m(rows, quick):
    by = _by_series(rows)
    k1 = {r["x"]: r["value"] for r in by.get("K1", [])}
    k2 = {r["x"]: r["value"] for r in by.get("K2", [])}
    k3 = {r["x"]: r["value"] for r in by.get("K3", [])}
    out = [("4.4 modes: at phi = 0 the crack is in pure mode 1 (|K2|, |K3| < 1 % of K1)",
            abs(k2[0.0]) < 0.01 * k1[0.0] and abs(k3[0.0]) < 0.01 * k1[0.0]),
           ("4.4 modes: K1 falls as the crack turns toward the bending stress (cos^2-like)",
            all(b < a for a, b in zip([k1[x] for x in sorted(k1)], [k1[x] for x in sorted(k1)][1:])))]
    if 45.0 in k2:
        out.append(("4.4 modes: the inclined crack has a twisting mode (|K2| > 10 % of K1 at 45 deg)",
                    abs(k2[45.0]) > 0.1 * k1[45.0]))
    return out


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


def _kirsch_u(x, y, E=1000.0, nu=0.3, s=1.0, R=1.0):
    """Kirsch displacement (ux, uy) for tension s along y (the x-tension formula in the frame turned by 90 deg)."""
    G, kap = E / (2 * (1 + nu)), (3 - nu) / (1 + nu)
    r, th = math.hypot(x, y), math.atan2(y, x)
    t2 = th - math.pi / 2
    ur = s / (8 * G * r) * ((kap - 1) * r**2 + 2 * R**2 + 2 * math.cos(2 * t2) * (r**2 + R**2 * (kap + 1) - R**4 / r**2))
    ut = -s / (4 * G * r) * math.sin(2 * t2) * (r**2 + R**2 * (kap - 1) + R**4 / r**2)
    return ur * math.cos(th) - ut * math.sin(th), ur * math.sin(th) + ut * math.cos(th)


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
        vals.append(_kirsch_u(x, y)[ax])
    return (vals[0] - vals[1]) * 1000.0, KIRSCH


def _checks_error_falls(label: str):
    """Per series: the |rel err| at the finest spacing (the largest R/dx) below the coarsest's."""
    def chk(rows, quick):
        out = []
        for s, rs in _by_series(rows).items():          # sorted by x = R/dx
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



#: the thin cracked plate: W/2h and h/dx of each coarse grid (whole plate n = 2 (h/dx) / h points a side,
#: at least 40 so that a = 6 dx); W/2h = 20 cannot be thinner than h/dx = 1 on 40 points
THIN_CRACK_GRIDS = {20.0: (1.0,), 100.0: (0.5, 0.2), 200.0: (0.8, 0.4, 0.2, 0.1), 400.0: (0.5, 0.2, 0.1, 0.05)}
THIN_CRACK_QUICK = {100.0: (0.2,), 400.0: (0.1, 0.05)}


def _thin_crack(*, spacing, domains, thickness, pair=False):
    domains = tuple(domains) + (edi_rule_domain(0.3, thickness, spacing),) if pair else domains
    one = lambda c: scenes.central_crack(spacing=spacing, thickness=thickness, crack_ratio=c,  # noqa: E731
                                         method="amg", domains=domains)
    return (one(0.3), one(0.3 + spacing)) if pair else one(0.3)   # 0.3 + dx: both tips one spacing on (W = 2)


def _pts_thin_crack(pair):
    def pts(quick):
        grids = THIN_CRACK_QUICK if quick else THIN_CRACK_GRIDS
        if not pair:
            return [Point(f"W/2h={r:g}", hdx, dict(thickness=1.0 / r)) for r, hs in grids.items() for hdx in hs]
        return [Point(f"W/2h={r:g}, {dom}", hdx, dict(thickness=1.0 / r, pair=True))
                for dom in ("domain 4-10", "rule domain") for r, hs in grids.items() for hdx in hs]
    return pts


def _f1_thin(p, recs, scene):
    """F1 of the crack 2a/W = 0.3 (the first solve)."""
    return _f1_pressure(Point(p.series, p.x, dict(crack_ratio=0.3)), recs[:1], scene)


def _sp_thin(quick, p):
    return p.params["thickness"] / p.x


@functools.lru_cache(maxsize=None)
def _thin_crack_fine() -> dict:
    return {round(float(r["W_over_2h"]), 6): r for r in reference_rows("thin_crack_fine.csv")}


def _ref_thin_crack(p):
    """F1 of the model's own energy release rate on the fine grid: its EDI carries the error the EDI has when
    its domain lies at r ~ h (+1.4 / +2.8 / ... % at W/2h = 100 / 200 there, the file's edi_over_G)."""
    r = _thin_crack_fine()[round(2.0 / (2 * p.params["thickness"]), 6)]      # W = 2: W/2h = 1 / h
    return (float(r["F1_G"]), f"computed: the same plate at h/dx = {float(r['h_over_dx']):g} ({r['points_a_side']} "
                              "points a side), K1 from its energy release rate (validation/thin_crack_reference.py)")


def _edi_over_g(p, recs, scene):
    """K1 of the EDI (domain 4-10, the mean of the two solves) over K1 from the model's energy release rate
    G = (f.u(a + dx) - f.u(a)) / (4 dx) (two tips, each one spacing on)."""
    dx = scene.discretization.spacing
    G = energy_release_rate(recs[0]["work"], recs[1]["work"], dx)
    k = 0 if p.series.endswith("4-10") else 1            # the domain: 4-10, or the slender-plate rule's
    jm = np.mean([np.mean([t["J_plate"][k] for t in r["tips"]]) for r in recs])
    return math.sqrt(jm / G)


def _checks_thin_crack(rows, quick):
    """The cap's exact property: below h = dx the model is the plate of thickness dx scaled by (h/dx)^3, so K1
    does not depend on h: grids of the same spacing with h/dx <= 1 agree (to 0.1 %, the solver's tolerance
    and the EDI's round-off). Issue 16: at W/2h = 200, K1 at h/dx = 0.2 within 3 % of K1 at h/dx = 0.8."""
    out = []
    by_dx = {}
    for r in rows:
        if r["x"] <= 1.0:
            by_dx.setdefault(round(r["spacing"], 12), []).append(r["value"])
    groups = {dx: v for dx, v in by_dx.items() if len(v) > 1}
    if groups:
        worst = max((max(v) - min(v)) / abs(np.mean(v)) for v in groups.values())
        out.append((f"thin-crack: K1 independent of h below h = dx (same spacing, {len(groups)} group(s)): spread "
                    f"{worst:.3%} <= 0.1 %", worst <= 1e-3))
    k = {r["x"]: r["value"] for r in rows if r["series"] == "W/2h=200"}
    if 0.2 in k and 0.8 in k:
        d = k[0.2] / k[0.8] - 1
        out.append((f"thin-crack W/2h=200: F1 at h/dx = 0.2 is {d:+.2%} from h/dx = 0.8 (issue 16: within 3 %)",
                    abs(d) <= 0.03))
    return out


def _checks_thin_g(rows, quick):
    """Issue 16's target on the coarse grids (h/dx <= 0.5): the EDI within 2 % of the energy release rate, with
    the slender-plate domain rule (:func:`edi_rule_domain`); and the rule at least as close as domain 4-10."""
    out = []
    rule = [r for r in rows if r["series"].endswith("rule domain")]
    fixed = {(r["series"].split(",")[0], r["x"]): r["value"] for r in rows if r["series"].endswith("4-10")}
    coarse = [r for r in rule if r["x"] <= 0.5]
    if coarse:
        worst = max(abs(r["value"] - 1) for r in coarse)
        out.append((f"thin-crack-G: |EDI / G - 1| <= 2 % at every h/dx <= 0.5 with the rule domain (issue 16; max "
                    f"{worst:.2%} over {len(coarse)} grids)", worst <= 0.02))
    pairs = [(abs(r["value"] - 1), abs(fixed[(r["series"].split(",")[0], r["x"])] - 1)) for r in rule
             if (r["series"].split(",")[0], r["x"]) in fixed]
    if pairs:
        out.append(("thin-crack-G: the rule domain is never worse than 4-10 by more than 0.2 %",
                    all(a <= b + 0.002 for a, b in pairs)))
    return out


def _ref_one(p):
    return 1.0, "the discrete model's own energy release rate (two solves, crack one spacing longer; computed)"


# ------------------------------------------------------------------ registry
def _sp(quick_dx, full_dx):
    return lambda quick, p: quick_dx if quick else full_dx


CASES = {c.name: c for c in [
    Case("4.1", "4.1", "Central crack under uniform pressure (Table 1, Figs. 7-8)", scenes.central_crack, _pts_41,
         _sp(0.025, 0.00625), "F1", _f1_pressure, "2a/W", reference=_ref_41,
         checks=_checks_rising("4.1", 0.5, 0.9), band=0.05,
         band_reason="measured 1-3% off Sosa & Eischen at dx = 0.025 (validation/results/table1_0.025.csv), "
                     "falling below 1% at dx = 0.00625; 5% leaves room for the coarse spacing only",
         figure_style="Fig. 8", notes="Reference: Sosa & Eischen 1986 via the seed's Table 1, W/2h = 2 only, "
                                      "2a/W <= 0.7. W/2h = 6, 10 and 2a/W = 0.8, 0.9: " + NO_REFERENCE + "."),
    Case("4.1-conv", "4.1", "Central crack under pressure, convergence of K1 with the spacing (Fig. 7)",
         scenes.central_crack, _pts_41c, lambda quick, p: p.x, "F1", _f1_pressure, "spacing dx (mm)",
         reference=_ref_41c, checks=_checks_41c, figure_style="Fig. 7",
         notes="W/2h = 2; reference Sosa & Eischen 1986 via the seed's Table 1. --spacing does not apply."),
    Case("4.2", "4.2", "Edge crack under bending (Fig. 10)", scenes.edge_crack_bending, _pts_42,
         _sp(0.04, 0.008), "F1", _f1_edge, "a/W", checks=_checks_42, figure_style="Fig. 10",
         notes="DBEM [15] and RKPM [21] curves of Fig. 10: " + NO_REFERENCE +
               " (the paper: F1 about constant for a/W < 0.6, rising sharply beyond)."),
    Case("4.3", "4.3", "Symmetric double edge cracks under bending (Fig. 12)", scenes.double_edge_crack_bending,
         _pts_43, _sp(0.05, 0.008), "F1", _f1_dedge, "2c/W", checks=_checks_43, figure_style="Fig. 12",
         notes="Sosa & Eischen [12] and DBEM [15] curves of Fig. 12: " + NO_REFERENCE +
               " (the paper: F1 greatly increases with smaller c). 2c = distance between the tips, "
               "a = W/2 - c the edge-crack length in F1 = K1 / (M sqrt(a))."),
    Case("4.4-F1", "4.4", "Inclined centre crack under bending, F1 against h/a at phi = 0 (Fig. 14)",
         scenes.inclined_crack_bending, _pts_44f, _sp(0.1, 0.04), "F1", _f1_moment_halfcrack, "h/a",
         reference=_ref_44, checks=_checks_44f, figure_style="Fig. 14", band=0.05,
         band_reason="measured above the FE of the same plate by +0.5 ... +2.6 % at dx = 0.04 (the largest at h/a = 0.1; "
                     "the full run also checks 3 %) and +2.9 ... +4.7 % at the quick 0.1; first-order convergence to it "
                     "(h/a = 1: +1.5 % at 0.04, +0.5 % at 0.02, +0.1 % at 0.01)",
         notes="Reference: the same finite plate by an independent Mindlin FE, computed for this project (h/a = 0.1, 0.5, "
               "1, 2, 4; verification/references/reissner_finite_plate_fe.csv). The seed's Sih [35] curve is the "
               "infinite Reissner plate (reissner_through_crack_bending.csv, computed): the 10 x 10 plate differs "
               "from it by -1.6 % (nu = 0.3) and +0.75 % (nu = 0) at h/a = 1 (docs/validation.md)."),
    Case("4.4-conv", "4.4", "Inclined centre crack under bending, convergence of F1 with the spacing (h/a = 0.5, 1)",
         scenes.inclined_crack_bending, _pts_44c, lambda quick, p: p.x, "F1", _f1_moment_halfcrack,
         "spacing dx (mm)", reference=_ref_44, checks=_checks_44c, figure_style="Fig. 14",
         notes="Reference: the FE of the same finite plate (computed). --spacing does not apply."),
    Case("4.4-J", "4.4", "Inclined centre crack under bending, J against the crack angle at h/a = 2 (Fig. 15)",
         scenes.inclined_crack_bending, _pts_44j, _sp(0.1, 0.04), "J", _j_total, "crack angle phi (deg)",
         checks=_checks_44j, figure_style="Fig. 15", domains=((2, 4), (3, 5), (4, 6), (4, 8), (4, 10)),
         notes="Reference J from K1, K2, K3 of Refs. [17], [35] (Fig. 15): " + NO_REFERENCE + "."),
    Case("tension-inclined", "in-plane", "Inclined centre crack in tension: K_I, K_II / (s sqrt(pi a)) (mixed mode)",
         scenes.inclined_tension_crack, _pts_ti, _sp(0.025, 0.00625), "F", _f_mixed, "crack angle b (deg)",
         reference=_ref_ti, band=0.03,
         band_reason="the issue's band; measured +0.8 ... +2.6 % at a = 20 spacings in a plate 24 a wide (the largest: "
                     "K_II at 15 deg; tests/post/test_mixed_mode.py); the full run (a = 40 spacings, mode I centred on "
                     "the field's own tip, the uniform field along the crack removed, 2026-12-17): K_I +0.7 ... +1.3 %, "
                     "K_II +1.6 ... +1.8 % (before that removal K_I +0.7 ... +1.9 %, K_II +1.5 ... +2.3 %)",
         figure_style="(closed form)", domains=((4, 8), (4, 10)),
         notes="Free plate 6 x 6, a = 0.25, interaction integrals (docs/fracture.md, mixed mode); the full run at a = 40 "
               "spacings (its solves are shared with tension-inclined-energy), the quick run (a = 10 spacings) is "
               "checked against the same band."),
    Case("tension-inclined-energy", "in-plane", "Inclined centre crack in tension: the energy identity of the mixed-mode factors",
         scenes.inclined_tension_crack, _pts_tie, _sp(0.0125, 0.00625), "ratio", _identity_membrane,
         "crack angle b (deg)", reference=_ref_identity, band=0.01,
         band_reason="issue 14's 1 %, domain by domain (the worst valid domain of either tip is the value); measured at "
                     "a = 20 spacings: within 0.6 % up to 45 deg, 1.6 / 1.1 % at 60 / 75 deg (mode I centred on the "
                     "field's own tip, mode II on the nominal one; 1.6 / 2.2 % before the removal of the uniform "
                     "field along the crack); the full run (a = 40 spacings, 24 a wide, dx = 0.00625, 2026-12-17): "
                     "within 0.54 % at every angle (0.46 % before that removal, 0.64 % before the side rule for points "
                     "on an inclined crack's line, 0.6 % before the tip finding)",
         figure_style="(closed form)", domains=((4, 8), (4, 10)),
         notes="The same scenes as tension-inclined (shared solves when both run); the full run at a = 40 spacings, the "
               "quick one at 45 deg and a = 20 spacings. docs/fracture.md, \"The discrete tip\": the gap is the Williams "
               "fields' centring (the PD crack's tip lies 0.1-0.4 spacings beyond the crack end in mode I, found from the "
               "field; mode II is left on the nominal tip) and closes as that offset over the crack length."),
    Case("4.4-modes", "4.4", "Inclined centre crack under bending: K1, K2, K3 / (M sqrt(a)) against the angle (h/a = 2)",
         scenes.inclined_crack_bending, _pts_44m, _sp(0.1, 0.04), "F", _f_plate_modes, "crack angle phi (deg)",
         checks=_checks_44m, figure_style="Fig. 15",
         notes="K1, K2, K3 of Refs. [17], [35] (Fig. 15): " + NO_REFERENCE + ". The plate factors come from the "
               "interaction integrals with their equilibrium terms (domain independent), scaled to the EDI's J; the "
               "series plate_scale is that scale (the worst valid domain): sqrt(J_plate / Eq. 41 of the raw factors), "
               "within 1 % of 1 at 0-90 degrees at this spacing with both bending modes on their own tips and the "
               "uniform moment along the crack removed (1.02 at 90 degrees before that removal: the EDI's noise), "
               "falling with the spacing (docs/fracture.md)."),
    Case("plate-modes-fe", "4.4", "Inclined crack, 40 a wide, nu = 0: K1, K2, K3 / (M sqrt(a)) vs the "
         "infinite plate (h/a = 2)",
         _scene_pmfe, _pts_pmfe, _sp(0.08, 0.04), "F", _f_plate_modes, "crack angle b (deg)", reference=_ref_pmfe,
         checks=_checks_pmfe, figure_style="(computed FE)",
         notes="The reported (scaled) plate factors against the infinite plate's computed factors; the plate's own size "
               "is not removed (a few tenths of a per cent). validation/plate_modes_fe.py prints the raw integrals and "
               "every tip-centring choice, docs/fracture.md \"Against independent finite elements\"."),
    Case("thin-navier", "thin", "Simply supported square under pressure, thin plates: w D / (p W^4) at the centre",
         _square, _pts_tn, lambda quick, p: 1.0 / p.params["points_a_side"], "w", _w_navier, "W/h",
         reference=_ref_tn, checks=_checks_tn, band=0.01,
         band_reason="issue 16's 1 % (its 2 % for W/h = 1000 tightened: measured at most 0.32 % on 41 and 101 "
                     "points a side, 0.79 % on the quick run's 21)", figure_style="(closed form)",
         notes="E = 1, nu = 0.3, W = 1, whole plate (an odd number of points a side puts a point at the centre; "
               "the mirror planes then pass through points, which the symmetry reduction leaves alone); h/dx = points a side / (W/h), from 10 "
               "down to 0.004; the capped shear stiffness (docs/model.md)."),
    Case("thin-navier-patch", "thin", "Simply supported square under a central patch pressure (W/5 square): w D / (p W^4)",
         _square_patch, _pts_tn, lambda quick, p: 1.0 / p.params["points_a_side"], "w", _w_navier, "W/h",
         reference=_ref_tnp, band=0.02,
         band_reason="issue 16's 2 % for thin plates; measured at most 0.60 % on 41 and 101 points a side",
         figure_style="(closed form)",
         notes="The patch edges (+-0.1) do not lie on cell boundaries: the cells' covered fractions carry the load "
               "(core/loads.py)."),
    Case("navier-point", "local loads", "Simply supported square, central point force: w D / (P W^2) at (W/4, 0)",
         _square_point, _pts_np, lambda quick, p: 1.0 / p.params["points_a_side"], "w", _w_quarter, "W/h",
         reference=_ref_np, checks=_checks_np, band=0.02,
         band_reason="measured at most 1.48 % on 21 points a side (W/h = 10), 0.36 % on 41, 0.11 % on 81",
         figure_style="(closed form)",
         notes="The force is spread over the four points around it (bilinear weights; core/loads.py); "
               "the Mindlin series is singular at the force, so w is compared a quarter span away."),
    Case("kirsch", "holes", "Circular hole in a plate under tension (Kirsch): the hole's change of diameter E / (s R)",
         _kirsch, _pts_kirsch, lambda quick, p: 1.0 / p.x, "d", _kirsch_value, "R/dx", reference=_ref_kirsch,
         checks=_checks_error_falls("kirsch"), band=0.06,
         band_reason="measured +5.1 / +2.4 % along the load at R/dx = 5 / 10 (first order), within 0.5 % across; the "
                     "finite plate (W = 40 R) adds about 0.5 %", figure_style="(closed form)",
         notes="Free plate 40 R x 40 R, uniform stress s on top and bottom, R = 1; points strictly inside the hole "
               "removed, bonds through it cut. The hoop stress at the rim is in validation/kirsch.py (docs)."),
    Case("kirsch-rim", "holes", "Circular hole in a plate under tension (Kirsch): the stress concentration on the rim",
         _kirsch, _pts_kirsch_rim, lambda quick, p: 1.0 / p.x, "SCF", _scf("scf_membrane"), "R/dx",
         reference=_ref_kirsch_scf, figure_style="(closed form)",
         notes="The same solves as kirsch. SCF = the largest hoop resultant N_tt on the rim itself over s h "
               "(SUMMARY.json holes, post/rim.py). No band: the model's near-rim field is not converged "
               "(+5.0 / +6.9 / +4.0 % at R/dx = 5 / 10 / 20, measured 2026-12-24), although the rim recovery is: on "
               "Kirsch's exact displacements it gives 2.966 / 2.994 at R/dx = 10 / 20 (docs/boundaries.md)."),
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
    Case("thin-crack", "thin", "Central crack under pressure on coarse grids (h < dx): F1 against the fine grid",
         _thin_crack, _pts_thin_crack(False), _sp_thin, "F1", _f1_thin, "h/dx", reference=_ref_thin_crack,
         checks=_checks_thin_crack, figure_style="(computed)", domains=((4, 10),),
         notes="The seed's 4.1 plate (2a/W = 0.3) at W/2h = 20, 100, 200, 400; the reference is the same plate on the "
               "finest grid with h/dx >= 1 (computed, stored)."),
    Case("thin-crack-G", "thin", "Central crack, thin plates: EDI K1 over K1 from the energy release rate",
         _thin_crack, _pts_thin_crack(True), _sp_thin, "EDI/G", _edi_over_g, "h/dx", reference=_ref_one,
         checks=_checks_thin_g, figure_style="(computed)", domains=((4, 10),),
         notes="Two solves a point (a and a + dx), as validation/thin_plates.py; h/dx = 0.8 (W/2h = 200) is "
               "shown but outside the issue's coarse range (0.05 ... 0.5): measured +3.2 % there (docs/model.md)."),
    Case("tension-centre", "in-plane", "Centre crack in tension, K_I / (s sqrt(pi a))", scenes.tension_crack,
         _pts_tc, _sp(0.05, 0.0125), "F_I", _fi_centre, "2a/W", reference=_ref_tc, band=0.06,
         band_reason="measured 2-3% above the formula at dx = 0.05; the plate is L/W = 2, not an infinitely "
                     "long strip, which raises K_I slightly for long cracks",
         figure_style="(handbook)", notes="Free plate, uniform stress s on top and bottom (self-equilibrated)."),
    Case("tension-edge", "in-plane", "Edge crack in tension, K_I / (s sqrt(pi a))", scenes.tension_crack, _pts_te,
         _sp(0.05, 0.0125), "F_I", _fi_edge, "a/W", reference=_ref_te, band=0.06,
         band_reason="measured about 3% above the formula at dx = 0.05; the formula is for a plate long enough "
                     "(half-length >= W) with uniform end stress and ends free to rotate, which this "
                     "free L/W = 2 plate matches",
         figure_style="(handbook)", notes="Free plate, uniform stress s on top and bottom (self-equilibrated)."),
] + list(growth_cases(Case, Point))}

FIELDS = ["case", "series", "x", "quantity", "value", "reference", "rel_err", "source", "spacing", "dofs",
          "symmetry", "solve_s", "total_s", "converged"]


def solve_record(text: str) -> dict:
    """Solve one scene text and keep what a suite row needs (runs in this process or on a Dask worker): the
    tips' fracture parameters, the work of the loads ``f . u`` and the deflection at the point nearest the
    plate's centre."""
    t0 = time.perf_counter()
    res = run(load_scene_text(text))
    pts = res.grid.points
    k = int(np.argmin(np.hypot(pts[:, 0], pts[:, 1])))
    # the grid row and column nearest the axes (the lower / left one when two are equally near; a hole may
    # have taken the centre itself)
    y0, x0 = pts[np.argmin(np.abs(pts[:, 1])), 1], pts[np.argmin(np.abs(pts[:, 0])), 0]
    row = np.flatnonzero(np.abs(pts[:, 1] - y0) <= 1e-9 * res.grid.dx)
    col = np.flatnonzero(np.abs(pts[:, 0] - x0) <= 1e-9 * res.grid.dx)
    return {"tips": [t.to_json() for t in res.fracture], "dofs": res.dofs, "symmetry": "".join(res.symmetry),
            "solve_s": res.timings["solve"], "converged": bool(res.converged), "seconds": time.perf_counter() - t0,
            "work": res.external_work(), "centre": [float(pts[k, 0]), float(pts[k, 1]), float(res.u[k, 2])],
            "row": [[float(pts[i, 0]), float(pts[i, 1]), *map(float, res.u[i, :3])] for i in row],
            # the moments and membrane forces along that row, for the hole cases (computed only there)
            "row_resultants": _row_resultants(res, row) if res.scene.holes or not res.scene.cracks else None,
            "holes": res.holes,
            "column": [[float(pts[i, 0]), float(pts[i, 1]), *map(float, res.u[i, :3])] for i in col]}


def _row_resultants(res, row) -> list:
    """``[M_xx, M_yy, N_xx, N_yy]`` at the points ``row`` (post.resultants.resultant_fields)."""
    f = resultant_fields(res)
    return [[float(f[k][i]) for k in ("M_xx", "M_yy", "N_xx", "N_yy")] for i in row]


def _csv_row(row: dict) -> dict:
    return {k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()}


def _plan(case: Case, quick: bool, spacing: float | None) -> list:
    """``(index, point, spacing, scene texts)`` per point (a point may need several solves, e.g. two crack
    lengths for an energy release rate); the series of a mixed-mode case share solves."""
    plan = []
    for p in case.points(quick):
        dx = case.spacing(quick, p) if (spacing is None or case.name.endswith("-conv")) else spacing
        texts = case.builder(spacing=dx, domains=case.domains, **p.params)
        plan.append((len(plan) + 1, p, dx, (texts,) if isinstance(texts, str) else tuple(texts)))
    return plan


def _row(case: Case, p: Point, dx: float, recs: list, scene) -> dict:
    rec = recs[0]
    val = case.value(p, recs, scene)
    ref = case.reference(p) if case.reference else None
    return dict(case=case.name, series=p.series, x=p.x, quantity=case.quantity, value=val,
                reference=ref[0] if ref else float("nan"), rel_err=(val - ref[0]) / ref[0] if ref else float("nan"),
                source=ref[1] if ref else NO_REFERENCE, spacing=dx, dofs=rec["dofs"], symmetry=rec["symmetry"],
                solve_s=sum(r["solve_s"] for r in recs), total_s=sum(r["seconds"] for r in recs),
                converged=int(all(r["converged"] for r in recs)))


def _write_csv(path: str, rows: list, mode: str = "w") -> None:
    with open(path, mode, newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=FIELDS)
        if mode == "w":
            w.writeheader()
        w.writerows(_csv_row(row) for row in rows)


def run_cases(cases: list, *, quick: bool, out_dir: str, say=print, spacing: float | None = None, client=None,
              workers: int | None = None, scheduler: str | None = None):
    """Solve every point of every case and yield each case's summary when its last solve is in.

    The distinct scenes of all the cases are one list of tasks (:func:`pd_implicit.study.run_tasks`): here one
    after the other, case by case, or all at once on a Dask ``client`` / ``workers`` / ``scheduler``, so no
    worker waits for a case's last solve. ``out_dir/<case>[_quick].csv`` gets each row as its solve finishes
    (nothing is lost if the run stops) and is rewritten in the points' order when the case is complete."""
    from ..study import run_tasks

    os.makedirs(out_dir, exist_ok=True)
    plans = {c.name: _plan(c, quick, spacing) for c in cases}
    texts = list(dict.fromkeys(t for plan in plans.values() for *_, ts in plan for t in ts))
    waiting = {c.name: {(i, t) for i, *_, ts in plans[c.name] for t in ts} for c in cases}
    records, rows = {}, {c.name: [] for c in cases}
    seconds = {c.name: 0.0 for c in cases}
    paths = {c.name: os.path.join(out_dir, f"{c.name}{'_quick' if quick else ''}.csv") for c in cases}
    for c in cases:
        _write_csv(paths[c.name], [])
    for k, rec in run_tasks(solve_record, texts, client=client, workers=workers, scheduler=scheduler):
        text = texts[k]
        records[text] = rec
        scene = None          # parsed once, when a point that starts with this text is complete
        for case in cases:
            plan = plans[case.name]
            hit = {(i, t) for i, t in waiting[case.name] if t == text}
            if not hit:
                continue
            waiting[case.name] -= hit
            seconds[case.name] += rec["seconds"]
            for i, p, dx, ts in plan:
                if (i, text) not in hit or any((i, t) in waiting[case.name] for t in ts):
                    continue          # not this point's solve, or the point still waits for another
                recs = [records[t] for t in ts]
                first = scene if ts[0] == text and scene is not None else load_scene_text(ts[0])
                if ts[0] == text:
                    scene = first
                row = _row(case, p, dx, recs, first)
                rows[case.name].append((i, row))
                _write_csv(paths[case.name], [row], mode="a")
                msg = (f"[{case.name} {i}/{len(plan)}] {p.series} {case.xlabel.split(' ')[0]}={p.x:g} dx={dx:g}: "
                       f"{case.quantity} = {row['value']:.4g}")
                if row["reference"] == row["reference"]:
                    msg += f" (ref {row['reference']:.4g}, {row['rel_err']:+.2%})"
                say(msg + f", {rec['dofs']} DOFs, {row['total_s']:.1f} s")
            if not waiting[case.name]:
                done = [r for _, r in sorted(rows[case.name], key=lambda t: t[0])]
                _write_csv(paths[case.name], done)
                errs = [abs(r["rel_err"]) for r in done if r["rel_err"] == r["rel_err"]]
                yield dict(case=case, rows=done, checks=evaluate(case, done, quick), csv=paths[case.name],
                           runtime_s=seconds[case.name], max_err=max(errs) if errs else None)


def run_case(case: Case, *, quick: bool, out_dir: str, say=print, spacing: float | None = None,
             client=None) -> dict:
    """One case's summary (:func:`run_cases`)."""
    return next(run_cases([case], quick=quick, out_dir=out_dir, say=say, spacing=spacing, client=client))


def evaluate(case: Case, rows: list, quick: bool) -> list:
    """The checks of ``case`` on its rows: the reference band (if any), the case's trend checks, convergence."""
    checks = []
    errs = [abs(r["rel_err"]) for r in rows if r["rel_err"] == r["rel_err"]]
    if case.band is not None and errs:
        checks.append((f"{case.name}: max |rel err| {max(errs):.2%} <= {case.band:.0%} ({case.band_reason})",
                       max(errs) <= case.band))
    if case.checks:
        checks += case.checks(rows, quick)
    checks.append((f"{case.name}: every solve converged", all(r["converged"] for r in rows)))
    return checks


def read_rows(path: str) -> list:
    """Rows of a suite CSV with the numbers as floats (what :func:`run_case` builds)."""
    with open(path) as fh:
        rows = list(csv.DictReader(fh))
    for r in rows:
        for k in ("x", "value", "reference", "rel_err", "spacing", "solve_s", "total_s"):
            r[k] = float(r[k])
        r["dofs"], r["converged"] = int(r["dofs"]), int(r["converged"])
    return rows


def figure(summary: dict, path: str) -> str:
    """Paper-style plot: value against the abscissa, one line per series, references as open markers."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    case, rows = summary["case"], summary["rows"]
    fig, ax = plt.subplots(figsize=(5.0, 3.8))
    markers = "os^dv<>"
    if case.name.endswith("-conv"):  # Fig. 7 style: the error against the spacing
        for k, (s, rs) in enumerate(_by_series(rows).items()):
            ax.loglog([r["x"] for r in rs], [100 * abs(r["rel_err"]) for r in rs], "-" + markers[k % 7],
                      label=f"PD (this code), {s}")
        ax.set_xlabel(case.xlabel)
        ax.set_ylabel("|K1 error| vs Sosa & Eischen (%)" if case.section == "4.1" else "|F1 error| vs FE of the same plate (%)")
        ax.set_title(f"{case.section}: {case.title}", fontsize=8)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
        return _save(fig, path)
    for k, (s, rs) in enumerate(_by_series(rows).items()):
        xs = [r["x"] for r in rs]
        line, = ax.plot(xs, [r["value"] for r in rs], "-" + markers[k % 7], label=f"PD (this code), {s}")
        rr = [(r["x"], r["reference"]) for r in rs if r["reference"] == r["reference"]]
        if rr:
            ax.plot(*zip(*rr), markers[k % 7], mfc="none", color="k", ms=8,
                    label=(f"Sosa & Eischen [12] via seed Table 1, {s}" if case.name.startswith("4.1")
                           else "handbook formula (Tada, Paris & Irwin)" if case.section == "in-plane"
                           else f"infinite plate (computed: integral equations, FE), {s}" if case.name == "plate-modes-fe"
                           else f"FE of the same plate (computed), {s}" if case.section == "4.4"
                           else f"Navier + Mindlin (closed form), {s}" if case.name.startswith(("thin-navier", "navier"))
                           else f"Kirsch (closed form), {s}" if case.name == "kirsch"
                           else f"computed reference (FE), {s}" if case.name == "bowie"
                           else f"computed reference, {s}" if case.section == "thin"
                           else f"reference, {s}"))
    ax.set_xlabel(case.xlabel)
    ax.set_ylabel({"F1": "$F_1$", "F_I": "$K_I / (s\\sqrt{\\pi a})$", "J": "J (N/mm)", "w": "$w D / (p W^4)$",
                   "EDI/G": "$K_1$ (EDI) / $K_1$ (energy release rate)",
                   "M": "$M_{yy} / M$ near the rim",
                   "F": "K / (load $\\sqrt{a}$), $\\sqrt{\\pi a}$ in plane"}.get(case.quantity, case.quantity)
                  if case.name not in ("kirsch", "navier-point") else
                  {"kirsch": "change of the hole's diameter  E / (s R)", "navier-point": "$w D / (P W^2)$"}[case.name])
    if case.name in ("4.4-F1", "navier-point") or case.section == "thin":
        ax.set_xscale("log")
        for nu, style in ((0.3, "--"), (0.0, ":")):
            tab = sorted(_ref_table(INFINITE_PLATE, nu).items())
            ax.plot([t[0] for t in tab], [t[1] for t in tab], style, color="0.4", lw=1,
                    label=f"infinite Reissner plate (computed), nu = {nu:g}")
    dxs = sorted({r["spacing"] for r in rows})
    import re

    ax.set_title(f"{case.section}: {re.sub(r' [(](Fig|Table)[^)]*[)]$', '', case.title)}\n(dx = {', '.join(f'{d:g}' for d in dxs)})",
                 fontsize=8)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return _save(fig, path)


def _save(fig, path: str) -> str:
    import matplotlib.pyplot as plt

    fig.tight_layout()
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def md_table(csv_path: str) -> str:
    """Markdown table of one case's CSV (used to write docs/validation.md)."""
    with open(csv_path) as fh:
        rows = list(csv.DictReader(fh))
    if not rows:
        return "(no rows)\n"
    q = rows[0]["quantity"]
    has_ref = any(r["reference"] not in ("nan", "") for r in rows)
    head = f"| series | x | {q} (PD) |" + (" reference | rel. err |" if has_ref else "") + " dx | DOFs | s |\n"
    head += "|---" * (head.count("|") - 1) + "|\n"
    body = ""
    for r in rows:
        ref = r["reference"] not in ("nan", "")
        body += (f"| {r['series']} | {float(r['x']):g} | {float(r['value']):.4g} |" +
                 ((f" {float(r['reference']):.4g} | {float(r['rel_err']):+.2%} |" if ref else " - | - |")
                  if has_ref else "") + f" {r['spacing']} | {r['dofs']} | {float(r['total_s']):.1f} |\n")
    errs = [abs(float(r["rel_err"])) for r in rows if r["rel_err"] not in ("nan", "")]
    total = sum(float(r["total_s"]) for r in rows)
    tail = (f"\nMax |rel. err|: {max(errs):.2%} over {len(errs)} referenced points. " if errs else "\n") + \
        f"Sum of solve-and-post times: {total:.0f} s.\n"
    return head + body + tail


if __name__ == "__main__":  # python3 -m validation.suite table CSV...
    import sys

    for p in sys.argv[2:] if sys.argv[1:2] == ["table"] else []:
        print(f"### {os.path.basename(p)}\n\n{md_table(p)}")
