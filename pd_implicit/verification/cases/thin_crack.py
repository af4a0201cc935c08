"""The central crack on coarse grids (h < dx, issue 16): F1 against the same plate on the finest grid, and the
EDI against the model's own energy release rate with the slender-plate domain rule."""
from __future__ import annotations

import functools
import math

import numpy as np

from ... import gallery as scenes
from ...post.fracture import edi_rule_domain, energy_release_rate
from ..case import Case, Point, f1_pressure, reference_rows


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
    return f1_pressure(Point(p.series, p.x, dict(crack_ratio=0.3)), recs[:1], scene)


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


CASES = [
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
]
