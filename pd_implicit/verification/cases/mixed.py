"""Mixed-mode cracks (interaction integrals): the inclined centre crack in tension against the closed form and
the energy identity, the inclined crack under bending (K1, K2, K3 against the angle) and the same crack in a
wide plate against the infinite plate's computed factors."""
from __future__ import annotations

import functools
import math

from ... import gallery as scenes
from ..case import (INFINITE_PLATE, NO_REFERENCE, Case, Point, by_series, fixed_spacing, ref_table, reference_rows,
                    tips_mean)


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
    return tips_mean(tips, p.series) / (1.0 * math.sqrt(math.pi * 0.25))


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
    return tips_mean(tips, p.series) / (1.0 * math.sqrt(0.5))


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
    return ref_table(INFINITE_PLATE, 0.0)[2.0], float(tw[2.0]["F2_nu0.0"]), float(tw[2.0]["F3_nu0.0"])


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
    by = by_series(rows)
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


CASES = [
    Case("tension-inclined", "in-plane", "Inclined centre crack in tension: K_I, K_II / (s sqrt(pi a)) (mixed mode)",
         scenes.inclined_tension_crack, _pts_ti, fixed_spacing(0.025, 0.00625), "F", _f_mixed, "crack angle b (deg)",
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
         scenes.inclined_tension_crack, _pts_tie, fixed_spacing(0.0125, 0.00625), "ratio", _identity_membrane,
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
         scenes.inclined_crack_bending, _pts_44m, fixed_spacing(0.1, 0.04), "F", _f_plate_modes, "crack angle phi (deg)",
         checks=_checks_44m, figure_style="Fig. 15",
         notes="K1, K2, K3 of Refs. [17], [35] (Fig. 15): " + NO_REFERENCE + ". The plate factors come from the "
               "interaction integrals with their equilibrium terms (domain independent), scaled to the EDI's J; the "
               "series plate_scale is that scale (the worst valid domain): sqrt(J_plate / Eq. 41 of the raw factors), "
               "within 1 % of 1 at 0-90 degrees at this spacing with both bending modes on their own tips and the "
               "uniform moment along the crack removed (1.02 at 90 degrees before that removal: the EDI's noise), "
               "falling with the spacing (docs/fracture.md)."),
    Case("plate-modes-fe", "4.4", "Inclined crack, 40 a wide, nu = 0: K1, K2, K3 / (M sqrt(a)) vs the "
         "infinite plate (h/a = 2)",
         _scene_pmfe, _pts_pmfe, fixed_spacing(0.08, 0.04), "F", _f_plate_modes, "crack angle b (deg)", reference=_ref_pmfe,
         checks=_checks_pmfe, figure_style="(computed FE)",
         notes="The reported (scaled) plate factors against the infinite plate's computed factors; the plate's own size "
               "is not removed (a few tenths of a per cent). validation/plate_modes_fe.py prints the raw integrals and "
               "every tip-centring choice, docs/fracture.md \"Against independent finite elements\"."),
]
