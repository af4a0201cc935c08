"""Crack growth cases of ``pd-implicit validate`` (issue 29's "Done when"; docs/growth.md).

Each case is a :class:`~pd_implicit.verification.case.Case` like the one-solve cases: its points share one scene
text with a ``[growth]`` table (the suite solves that scene once, as step 0), and a point's ``value`` is read from
the growth run of that scene (:func:`pd_implicit.growth.grow`, into a temporary folder; one run per scene, shared by
the case's points, :func:`growth_facts`).  The rows of a case therefore share one run: each row's ``total_s`` is the
whole run's time (step 0 of the suite's record included), its ``converged`` that every step converged.

* ``growth-inclined``: the 45-degree centre crack in tension: the first kink against the maximum hoop stress value
  (closed form), the newest segments against perpendicular to the load after each tip has grown by a, the two paths
  as each other's half-turn image;
* ``growth-paris``: Paris-law cycles of a centre crack grown from a0 to 4 a0 against the quadrature of
  ``da / (C dK^m)`` with Feddersen's finite-width factor, at two increments (the halving study);
* ``growth-bowie``: a crack from a hole's rim grows straight across the load;
* ``growth-bending``: the section 4.4 plate with its 45-degree crack under edge moments grows (no reference path).

:data:`CASES` holds them (the family of growth cases in the registry, :mod:`pd_implicit.verification.cases`).
"""
from __future__ import annotations

import csv
import functools
import math
import os
import re
import tempfile
import time

import numpy as np

from ..case import Case, Point

#: the maximum hoop stress kink of a crack with K_II / K_I = 1 (45 degrees to a uniaxial load, infinite plate):
#: theta = 2 atan((K_I - sqrt(K_I^2 + 8 K_II^2)) / (4 K_II)) = 2 atan((1 - 3) / 4) (Erdogan & Sih 1963)
KINK_45 = math.degrees(2.0 * math.atan((1.0 - 3.0) / 4.0))
ERDOGAN_SIH = ("closed form: maximum hoop stress criterion (Erdogan & Sih 1963) with K_II / K_I = 1, "
               "2 atan((1 - 3) / 4) = -53.13 deg")
PERPENDICULAR = ("closed form: under the maximum hoop stress criterion a kinked crack turns until K_II = 0, i.e. "
                 "perpendicular to the remote uniaxial load (Erdogan & Sih 1963): 90 deg to the load")
FEDDERSEN = ("quadrature (scipy quad) of da / (C dK^m) from a0 to 4 a0 with Feddersen's finite-width factor "
             "K = s sqrt(pi a) sqrt(sec(pi a / W)) (Tada, Paris & Irwin, The Stress Analysis of Cracks Handbook)")
STRAIGHT = ("exact: a crack on a mirror line of the scene, grown straight, has its tip at R + s + steps x increment "
            "on that line")
NO_PATH = "no reference path at hand for the plate criterion: the run's own trend"

#: the inclined crack: half-length (the plate is 10 a wide)
INCLINED_A = 0.25
#: the Paris crack: a0, W = 20 a0, plate length 2 W, C and m (the cycles scale with 1 / C; m = 3 as for steels)
PARIS_A0, PARIS_C, PARIS_M = 0.1, 1e-10, 3.0


def _growth_table(increment: float, steps: int | None = None, final_length: float | None = None,
                  extra: str = "") -> str:
    stop = f"steps = {steps}" if steps is not None else f"final_length = {final_length!r}"
    return f"\n[growth]\nincrement = {increment!r}\n{stop}\ncriterion = \"max_hoop\"\n{extra}\n"


# ------------------------------------------------------------------ the growth run behind a case's points
def _key(scene) -> str:
    return re.sub(r" at 0x[0-9a-f]+", "", repr(scene))


@functools.lru_cache(maxsize=8)
def _run_growth(key: str, scene_holder) -> dict:
    from ...growth import grow

    scene = scene_holder[0]
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="pd-growth-") as out:
        run = grow(scene, out, progress=False)
        with open(os.path.join(out, "growth.csv"), newline="") as fh:
            rows = list(csv.DictReader(fh))
    return {"rows": rows, "steps": run.step, "stopped": run.stopped, "statuses": [t.status for t in run.tips],
            "history": run.history, "seconds": time.perf_counter() - t0,
            "converged": all(h.get("converged", False) for h in run.history),
            "symmetry": sorted({h["symmetry"] for h in run.history})}


class _Holder(tuple):
    """The scene in a tuple hashed by the cache key only (a Scene need not be hashable)."""

    def __hash__(self):
        return hash(self[1])

    def __eq__(self, other):
        return isinstance(other, _Holder) and self[1] == other[1]


def growth_facts(scene, recs: list | None = None) -> dict:
    """The growth run of ``scene`` (its ``[growth]`` table), once per scene: ``rows`` (growth.csv as dicts),
    ``steps`` solved, why it ``stopped``, the tips' ``statuses``, the steps' facts (``history``), ``seconds``,
    ``converged``.  ``recs``: the suite's records of the scene (step 0's solve): the first gets the run's time and
    convergence (the row of a point reports the run)."""
    key = _key(scene)
    facts = _run_growth(key, _Holder((scene, key)))
    if recs:
        rec = recs[0]
        if not rec.get("_growth"):
            rec["_growth"] = True
            rec["seconds"] = float(rec["seconds"]) + facts["seconds"]
            rec["solve_s"] = float(rec["solve_s"]) + sum(h.get("solve_s", 0.0) for h in facts["history"])
            rec["converged"] = bool(rec["converged"]) and facts["converged"]
    return facts


def _last(rows: list) -> list:
    return [r for r in rows if r["step"] == rows[-1]["step"]] if rows else []


def _dir_deg(r) -> float:
    """The direction of a row's newest segment, degrees from the x axis in (-180, 180]."""
    return math.degrees(math.atan2(float(r["dir_y"]), float(r["dir_x"])))


def _to_load(r) -> float:
    """The angle between the row's newest segment and the load (the y axis), in [0, 90] degrees."""
    d = abs(_dir_deg(r)) % 180.0
    return 90.0 - min(d, 180.0 - d)


def _image_distance(rows: list) -> float:
    """The largest distance, over the steps, of tip 1 from the half-turn image of tip 0 (two tips a step)."""
    by = {}
    for r in rows:
        by.setdefault(r["step"], []).append((float(r["x"]), float(r["y"])))
    return max((math.hypot(p[0][0] + p[1][0], p[0][1] + p[1][1]) for p in by.values() if len(p) == 2),
               default=float("inf"))


def _finite(v) -> bool:
    return v == v and abs(v) != float("inf")


# ------------------------------------------------------------------ inclined centre crack in tension
def _inclined(*, spacing, domains, steps_per_a):
    """The 45-degree crack (a = 0.25, plate 10 a wide, free, uniform stress on top and bottom), grown by a per tip
    in ``steps_per_a`` steps; the domains lie inside one increment (docs/growth.md: a domain that holds the kink
    mixes the old crack's field in), so the suite's ``domains`` are not used."""
    from ... import gallery

    a = INCLINED_A
    inc = a / steps_per_a
    r_out = min(4.0, 0.999 * inc / spacing)
    doms = [(2, r_out), (2.5, r_out)] if r_out > 3.0 else [(1.0, r_out), (1.5, r_out)]
    return gallery.inclined_tension_crack(spacing=spacing, half_crack=a, width=10 * a, domains=doms) + \
        _growth_table(inc, steps_per_a)


INCLINED_SERIES = ("first kink (deg)", "newest segments to the load (deg)", "half-turn image distance (spacings)")


def _pts_inclined(quick):
    return [Point(s, 0.2, dict(steps_per_a=5)) for s in INCLINED_SERIES]


def _sp_inclined(quick, p):
    # quick: a = 12 spacings (increment 2.4 spacings, domains [1, 2.4] and [1.5, 2.4]); full: a = 24 spacings
    # (increment 4.8 spacings, domains [2, 4] and [2.5, 4]), validation/growth_cases.py inclined's run
    return INCLINED_A / (12 if quick else 24)


def _v_inclined(p, recs, scene):
    f = growth_facts(scene, recs)
    rows = f["rows"]
    if p.series == INCLINED_SERIES[0]:
        first = [float(r["kink_angle_deg"]) for r in rows if r["step"] == "1"]
        return float(np.mean(first)) if first else float("nan")
    if p.series == INCLINED_SERIES[1]:              # the worse of the two tips
        last = _last(rows)
        return min(_to_load(r) for r in last) if last else float("nan")
    return _image_distance(rows) / scene.discretization.spacing


def _ref_inclined(p):
    if p.series == INCLINED_SERIES[0]:
        return KINK_45, ERDOGAN_SIH
    if p.series == INCLINED_SERIES[1]:
        return 90.0, PERPENDICULAR
    return None                     # exact 0 (the scene is half-turn symmetric): the check states it


def _checks_inclined(rows, quick):
    """Issue 29: the first kink within 2 degrees of -53.13 (measured -53.07 at a = 24 spacings; quick, a = 12
    spacings with domains of r_out = 2.4 spacings: within 3 degrees, stated loose); the newest segments within 5
    degrees of perpendicular to the load after a growth of a (measured 3.6; quick within 10: the small domains make
    each segment's direction noisier, +-5 to 13 degrees in the a/10 study of docs/growth.md); the paths each other's
    half-turn image within one spacing (the run is solved on the half-turn half: measured 8e-14)."""
    by = {r["series"]: r for r in rows}
    kink, perp, img = (by.get(s) for s in INCLINED_SERIES)
    out = []
    band_k, band_p = (3.0, 10.0) if quick else (2.0, 5.0)
    if kink:
        d = kink["value"] - KINK_45
        out.append((f"growth-inclined: first kink {kink['value']:+.2f} deg, {d:+.2f} from the maximum hoop stress value "
                    f"{KINK_45:.2f} (within {band_k:g})", _finite(d) and abs(d) <= band_k))
    if perp:
        d = 90.0 - perp["value"]
        out.append((f"growth-inclined: after a growth of a the newest segments run {d:.2f} deg off perpendicular to the "
                    f"load (within {band_p:g})", _finite(d) and d <= band_p))
    if img:
        out.append((f"growth-inclined: the two paths are each other's half-turn image to {img['value']:.2g} spacings "
                    "(within 1)", _finite(img["value"]) and img["value"] <= 1.0))
    return out


# ------------------------------------------------------------------ Paris law, centre crack
def _paris(*, spacing, domains, steps_per_a0):
    """Centre crack 2 a0 (a0 = 0.1) in a free plate W = 20 a0 wide, 2 W long, pulled on its ends, grown to 2a = 8 a0
    (a = 4 a0) in increments of a0 / ``steps_per_a0`` with da/dN = C dK^m (C = 1e-10, m = 3, delta = 1)."""
    from ... import gallery

    a0, W = PARIS_A0, 20 * PARIS_A0
    doms = [(4, 8), (4, 10)] if a0 / spacing >= 10 - 1e-9 else [(2, 3), (2, 4)]
    text = gallery.tension_crack(spacing=spacing, kind="centre", crack_ratio=2 * a0 / W, width=W, length=2 * W,
                                 domains=doms)
    return text + _growth_table(a0 / steps_per_a0, final_length=8 * a0,
                                extra=f"paris = {{ C = {PARIS_C!r}, m = {PARIS_M!r}, delta = 1.0 }}")


def _pts_paris(quick):
    n = 2 if quick else 4
    return [Point("cycles", 1.0 / k, dict(steps_per_a0=k)) for k in (n, 2 * n)]


def _sp_paris(quick, p):
    # quick: a0 = 5 spacings (domains [2, 3], [2, 4]); full: a0 = 10 spacings (domains [4, 8], [4, 10])
    return PARIS_A0 / (5 if quick else 10)


def _feddersen_k(a: float, W: float) -> float:
    return math.sqrt(math.pi * a) * math.sqrt(1.0 / math.cos(math.pi * a / W))


@functools.lru_cache(maxsize=None)
def paris_quadrature() -> float:
    """The cycles from a0 to 4 a0 with Feddersen's K (unit stress): the quadrature of da / (C K^m)."""
    from scipy.integrate import quad

    W = 20 * PARIS_A0
    val, _err = quad(lambda a: 1.0 / (PARIS_C * _feddersen_k(a, W) ** PARIS_M), PARIS_A0, 4 * PARIS_A0)
    return float(val)


def _v_paris(p, recs, scene):
    f = growth_facts(scene, recs)
    rows = f["rows"]
    if not rows or not rows[-1]["cycles"]:
        return float("nan")
    if abs(float(rows[-1]["length"]) - 8 * PARIS_A0) > 1e-9 * PARIS_A0:   # the run stopped before 4 a0
        return float("nan")
    return float(rows[-1]["cycles"])


def _ref_paris(p):
    return paris_quadrature(), FEDDERSEN


def _checks_paris(rows, quick):
    """Issue 29: the cycles within 3 % of the quadrature (measured 0.9852 at a0/4 and 0.9829 at a0/8, a0 = 10
    spacings: the PD K_I lies 0.35-1.3 % above Feddersen's, cubed); halving the increment changes them by less than
    1 % (measured 0.24 %).  Quick (a0 = 5 spacings, increments a0/2 and a0/4): the K_I excess of a coarse crack, cubed,
    and the trapezoid's error of the coarse increment: within 10 %, halving within 3 % (stated loose)."""
    band, halve = (0.10, 0.03) if quick else (0.03, 0.01)
    out = []
    for r in rows:
        out.append((f"growth-paris: cycles at increment a0/{1 / r['x']:.0f} are {r['value'] / r['reference']:.4f} of "
                    f"the quadrature with Feddersen's factor (within {band:.0%})",
                    _finite(r["rel_err"]) and abs(r["rel_err"]) <= band))
    if len(rows) == 2:
        coarse, fine = sorted(rows, key=lambda r: -r["x"])
        d = fine["value"] / coarse["value"] - 1.0
        out.append((f"growth-paris: halving the increment changes the cycles by {d:+.2%} (within {halve:.0%})",
                    _finite(d) and abs(d) <= halve))
    return out


# ------------------------------------------------------------------ Bowie: a crack from a hole's rim
BOWIE_R, BOWIE_S, BOWIE_INC, BOWIE_STEPS = 1.0, 0.5, 0.25, 6


def _bowie(*, spacing, domains, steps):
    """One crack of s = 0.5 R from a hole of radius R = 1 in a free plate 10 R wide under tension across the crack,
    grown by R/4 a step."""
    from ... import gallery

    return gallery.bowie_plate(spacing=spacing, crack_length=BOWIE_S, radius=BOWIE_R, width=10.0, cracks=1,
                               domains=[(2, 4), (3, 5)]) + _growth_table(BOWIE_INC, steps)


BOWIE_SERIES = ("tip x at the last step", "largest |y| of the tip (spacings)")


def _pts_bowie(quick):
    steps = 3 if quick else BOWIE_STEPS
    return [Point(s, float(steps), dict(steps=steps)) for s in BOWIE_SERIES]


def _sp_bowie_growth(quick, p):
    return BOWIE_R / (10 if quick else 20)


def _v_bowie(p, recs, scene):
    rows = growth_facts(scene, recs)["rows"]
    if not rows:
        return float("nan")
    if p.series == BOWIE_SERIES[0]:
        return float(rows[-1]["x"])
    return max(abs(float(r["y"])) for r in rows) / scene.discretization.spacing


def _ref_bowie_growth(p):
    if p.series == BOWIE_SERIES[0]:
        return BOWIE_R + BOWIE_S + p.params["steps"] * BOWIE_INC, STRAIGHT
    return None                     # exact 0: the check states it


def _checks_bowie(rows, quick):
    """Issue 29: the crack grows straight across the load, within one spacing (measured: |y| = 0, K_II ~ 1e-17: the
    scene is mirror-symmetric about the crack's line, solved on the half); and it grew every step (the tip where
    straight growth puts it, to 1e-9)."""
    by = {r["series"]: r for r in rows}
    out = []
    if BOWIE_SERIES[0] in by:
        r = by[BOWIE_SERIES[0]]
        out.append((f"growth-bowie: the tip at x = {r['value']:.4f} after {r['x']:g} steps, where straight growth puts it "
                    f"({r['reference']:.4f})", _finite(r["rel_err"]) and abs(r["rel_err"]) <= 1e-9))
    if BOWIE_SERIES[1] in by:
        v = by[BOWIE_SERIES[1]]["value"]
        out.append((f"growth-bowie: the tip stays within {v:.2g} spacings of the crack's line (within 1)",
                    _finite(v) and v <= 1.0))
    return out


# ------------------------------------------------------------------ bending: the section 4.4 plate
def _bending(*, spacing, domains, steps, increment_spacings):
    """Seed section 4.4's plate (10 x 10, h = 1, simply supported top and bottom, edge moments), crack 2a = 1 at 45
    degrees, grown by ``increment_spacings`` spacings a step (domains [2, 4] and [3, 4]: inside one increment)."""
    from ... import gallery

    return gallery.inclined_crack_bending(spacing=spacing, thickness=1.0, angle_deg=45.0, half_crack=0.5, width=10.0,
                                          domains=[(2, 4), (3, 4)]) + \
        _growth_table(increment_spacings * spacing, steps)


def _pts_bending(quick):
    steps = 3 if quick else 5
    kw = dict(steps=steps, increment_spacings=4)
    return ([Point("K1 before the step", float(k), dict(kw)) for k in range(1, steps + 1)]
            + [Point("steps solved with every tip growing", float(steps), dict(kw)),
               Point("half-turn image distance (spacings)", float(steps), dict(kw))])


def _sp_bending(quick, p):
    return 0.1 if quick else 0.05


def _v_bending(p, recs, scene):
    f = growth_facts(scene, recs)
    rows = f["rows"]
    if p.series.startswith("K1"):
        k1 = [float(r["K1"]) for r in rows if r["step"] == f"{p.x:g}"]
        return float(np.mean(k1)) if k1 else float("nan")
    if p.series.startswith("steps"):
        steps = {r["step"] for r in rows}            # the steps after which every tip still grows
        return float(sum(all(r["status"] == "ok" for r in rows if r["step"] == s) for s in steps))
    return _image_distance(rows) / scene.discretization.spacing


def _checks_bending(rows, quick):
    """Issue 29: the bending case grows (every step solved, both tips still growing; the path picture is
    docs/figures/growth_bending.png, from the full run's settings with ``--path``); its paths are each other's
    half-turn image (the scene is half-turn symmetric) within one spacing; K1 rises as the branches turn toward
    perpendicular to the bending stress (measured 0.34 -> 0.79 over five steps at dx = 0.05)."""
    by = {}
    for r in rows:
        by.setdefault(r["series"].split(" ")[0], []).append(r)
    out = []
    for r in by.get("steps", []):
        out.append((f"growth-bending: {r['value']:g} of {r['x']:g} steps solved with every tip growing",
                    r["value"] == r["x"]))
    for r in by.get("half-turn", []):
        out.append((f"growth-bending: the two paths are each other's half-turn image to {r['value']:.2g} spacings "
                    "(within 1)", _finite(r["value"]) and r["value"] <= 1.0))
    k1 = [r["value"] for r in sorted(by.get("K1", []), key=lambda r: r["x"])]
    if len(k1) >= 2:
        out.append((f"growth-bending: K1 rises step by step ({', '.join(f'{v:.3f}' for v in k1)})",
                    all(_finite(v) for v in k1) and all(b > a for a, b in zip(k1, k1[1:]))))
    return out


# ------------------------------------------------------------------ registry
def _cases() -> tuple:
    """The growth cases as ``Case`` objects."""
    note = ("A growth run per scene (pd_implicit.growth.grow): the rows share it, each row's s is the run's; the "
            "suite's step-0 solve is repeated by the run. --spacing sets the spacing (the increments and domains "
            "follow where they are given in spacings).")
    return (
        Case("growth-inclined", "growth", "Inclined centre crack (45 deg) in tension grown by a per tip (issue 29)",
             _inclined, _pts_inclined, _sp_inclined, "deg", _v_inclined, "increment / a",
             reference=_ref_inclined, checks=_checks_inclined, figure_style="(closed form)",
             notes=note + " Plate 10 a wide, free; quick a = 12 spacings, full a = 24."),
        Case("growth-paris", "growth", "Paris-law cycles of a centre crack grown from a0 to 4 a0 (issue 29)",
             _paris, _pts_paris, _sp_paris, "cycles", _v_paris, "increment / a0", reference=_ref_paris,
             checks=_checks_paris, figure_style="(handbook)",
             notes=note + " W = 20 a0, length 2 W; quick a0 = 5 spacings (increments a0/2, a0/4), full a0 = 10 "
                          "(a0/4, a0/8)."),
        Case("growth-bowie", "growth", "Crack from the rim of a hole (Bowie) grows straight (issue 29)", _bowie,
             _pts_bowie, _sp_bowie_growth, "value", _v_bowie, "steps", reference=_ref_bowie_growth,
             checks=_checks_bowie, figure_style="(exact)",
             notes=note + " One crack s = 0.5 R, plate 10 R wide; quick dx = R/10 (3 steps), full R/20 (6 steps)."),
        Case("growth-bending", "growth", "Section 4.4 plate, 45-degree crack under edge moments, grows (issue 29)",
             _bending, _pts_bending, _sp_bending, "value", _v_bending, "step", checks=_checks_bending,
             figure_style="(trend)",
             notes=note + " " + NO_PATH + "; quick dx = 0.1 (3 steps of 0.4), full dx = 0.05 (5 steps of 0.2)."),
    )


#: the growth family's cases, in the order ``validate`` runs them
CASES = list(_cases())
