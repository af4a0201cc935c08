"""What a validation case is (:class:`Case`, :class:`Point`) and the helpers the case families share: the
reference CSVs shipped with the package, the tips' mean over their valid domains, rows by series.

Reference numbers come only from the package's ``verification/references/*.csv`` (each row names its source;
read through :mod:`importlib.resources`, so an installed package has them; their provenance is in
``validation/reference/README.md`` of the source tree) or from a closed-form handbook formula named in the
case; where no published number is at hand the case says so and checks the trend the paper describes instead.
"""
from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from importlib import resources
from typing import Callable

import numpy as np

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


def tips_mean(tips, key):
    """The tips' mean of ``key`` (each tip's mean over its valid domains)."""
    return float(np.mean([_valid_mean(t, key) for t in tips]))


def reference_rows(name: str) -> list[dict]:
    """Rows of a reference CSV shipped with the package (``verification/references/<name>``)."""
    text = resources.files(__package__).joinpath("references", name).read_text(encoding="utf-8")
    lines = [ln for ln in text.splitlines() if not ln.startswith("#")]      # a header of comments: the method
    return list(csv.DictReader(io.StringIO("\n".join(lines))))


def by_series(rows):
    """``{series: rows}``, each list sorted by x."""
    out = {}
    for r in rows:
        out.setdefault(r["series"], []).append(r)
    for v in out.values():
        v.sort(key=lambda r: r["x"])
    return out


def f1_pressure(p, recs, scene):
    """F1 = K1 / (p (W/2)^2 sqrt(a)) of the central crack under pressure p = 1 (4.1, thin-crack)."""
    tips = recs[0]["tips"]
    a = p.params["crack_ratio"] * scene.plate.width / 2
    return tips_mean(tips, "K1") / (1.0 * (scene.plate.width / 2) ** 2 * math.sqrt(a))


#: the infinite Reissner plate (verification/references, method in the file's header): 4.4, mixed mode, figures
INFINITE_PLATE = "reissner_through_crack_bending.csv"


def ref_table(name: str, nu: float) -> dict:
    """``{h/a: F1}`` at Poisson's ratio ``nu`` of a section-4.4 reference table."""
    col = f"F1_nu{nu:g}" if nu else "F1_nu0.0"
    return {round(float(r["h_over_a"]), 4): float(r[col]) for r in reference_rows(name)}


def fixed_spacing(quick_dx, full_dx):
    """A case's ``spacing``: one spacing for the quick run, one for the full run."""
    return lambda quick, p: quick_dx if quick else full_dx
