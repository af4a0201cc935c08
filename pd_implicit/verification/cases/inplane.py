"""In-plane mode-I cracks against Tada, Paris & Irwin's handbook formulas: the centre crack and the edge crack in
tension."""
from __future__ import annotations

import math

from ... import gallery as scenes
from ..case import Case, Point, fixed_spacing, tips_mean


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
    return tips_mean(tips, "K_I") / (1.0 * math.sqrt(math.pi * a))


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
    return tips_mean(tips, "K_I") / (1.0 * math.sqrt(math.pi * p.x * scene.plate.width))


CASES = [
    Case("tension-centre", "in-plane", "Centre crack in tension, K_I / (s sqrt(pi a))", scenes.tension_crack,
         _pts_tc, fixed_spacing(0.05, 0.0125), "F_I", _fi_centre, "2a/W", reference=_ref_tc, band=0.06,
         band_reason="measured 2-3% above the formula at dx = 0.05; the plate is L/W = 2, not an infinitely "
                     "long strip, which raises K_I slightly for long cracks",
         figure_style="(handbook)", notes="Free plate, uniform stress s on top and bottom (self-equilibrated)."),
    Case("tension-edge", "in-plane", "Edge crack in tension, K_I / (s sqrt(pi a))", scenes.tension_crack, _pts_te,
         fixed_spacing(0.05, 0.0125), "F_I", _fi_edge, "a/W", reference=_ref_te, band=0.06,
         band_reason="measured about 3% above the formula at dx = 0.05; the formula is for a plate long enough "
                     "(half-length >= W) with uniform end stress and ends free to rotate, which this "
                     "free L/W = 2 plate matches",
         figure_style="(handbook)", notes="Free plate, uniform stress s on top and bottom (self-equilibrated)."),
]
