"""``pd-implicit validate``'s crack growth cases (pd_implicit/verification/cases/growth.py): the quick cases run and
pass with their references re-derived here, and their checks fail where the issue's requirement is missed."""
from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from pd_implicit.cli import main
from pd_implicit.verification.cases import growth as gc
from pd_implicit.verification import suite

NAMES = ("growth-inclined", "growth-paris", "growth-bowie", "growth-bending")


def _rows(path):
    with open(path) as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("validate_growth")
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = main(["validate", "--quick", "--out", str(out), *NAMES])
    return rc, buf.getvalue(), out


def test_growth_cases_are_registered():
    for n in NAMES:
        assert n in suite.CASES and suite.CASES[n].section == "growth"


def test_quick_growth_cases_pass(quick_run):
    rc, out, d = quick_run
    assert rc == 0, out
    for n in NAMES:
        assert f"{n}:" in out and (d / f"{n}_quick.csv").exists()
        assert (d / f"validate_{n}_quick.png").stat().st_size > 1000
    assert "FAIL" not in out


def test_quick_inclined_against_the_closed_form(quick_run):
    _rc, _out, d = quick_run
    rows = {r["series"]: r for r in _rows(d / "growth-inclined_quick.csv")}
    # Erdogan & Sih's maximum hoop stress angle for K_II / K_I = 1, re-derived: the angle where the hoop stress's
    # derivative K_I sin t + K_II (3 cos t - 1) vanishes, on (-90, 0) degrees
    from scipy.optimize import brentq

    t = math.degrees(brentq(lambda t: math.sin(t) + (3 * math.cos(t) - 1), -math.pi / 2, -1e-3))
    kink = rows["first kink (deg)"]
    assert float(kink["reference"]) == pytest.approx(t, abs=1e-3)          # the CSV keeps 6 significant digits
    assert "Erdogan & Sih" in kink["source"]
    assert abs(float(kink["value"]) - t) <= 3.0                      # the quick band (measured -51.8)
    perp = rows["newest segments to the load (deg)"]
    assert float(perp["reference"]) == 90.0 and 80.0 <= float(perp["value"]) <= 90.0
    assert float(rows["half-turn image distance (spacings)"]["value"]) < 1e-6      # solved on the half-turn half
    assert {r["converged"] for r in rows.values()} == {"1"}


def test_quick_paris_against_an_independent_quadrature(quick_run):
    _rc, _out, d = quick_run
    rows = _rows(d / "growth-paris_quick.csv")
    assert sorted(float(r["x"]) for r in rows) == [0.25, 0.5]              # increments a0/2 and a0/4
    # Feddersen's K (unit stress), W = 20 a0, integrated here by Simpson's rule on 2001 points
    a0, W, C, m = 0.1, 2.0, 1e-10, 3.0
    a = np.linspace(a0, 4 * a0, 2001)
    f = 1.0 / (C * (np.sqrt(np.pi * a) * np.sqrt(1.0 / np.cos(np.pi * a / W))) ** m)
    h = a[1] - a[0]
    simpson = h / 3 * (f[0] + f[-1] + 4 * f[1:-1:2].sum() + 2 * f[2:-1:2].sum())
    for r in rows:
        assert float(r["reference"]) == pytest.approx(simpson, rel=1e-5)   # the CSV keeps 6 significant digits
        assert "Feddersen" in r["source"]
        assert abs(float(r["value"]) / simpson - 1) <= 0.10            # quick band (measured 0.960 / 0.936)


def test_quick_bowie_and_bending_grow(quick_run):
    _rc, _out, d = quick_run
    b = {r["series"]: r for r in _rows(d / "growth-bowie_quick.csv")}
    x = b["tip x at the last step"]
    assert float(x["reference"]) == pytest.approx(1.0 + 0.5 + 3 * 0.25)     # R + s + 3 increments
    assert float(x["value"]) == pytest.approx(float(x["reference"]), abs=1e-5)
    assert float(b["largest |y| of the tip (spacings)"]["value"]) <= 1.0
    rows = _rows(d / "growth-bending_quick.csv")
    k1 = [float(r["value"]) for r in rows if r["series"].startswith("K1")]
    assert len(k1) == 3 and k1 == sorted(k1)
    steps = [r for r in rows if r["series"].startswith("steps")][0]
    assert float(steps["value"]) == 3.0


# ------------------------------------------------------------------ the checks' pass / fail logic (no solves)
def _r(series, value, reference=float("nan"), x=0.2, spacing=0.01):
    rel = (value - reference) / reference if reference == reference else float("nan")
    return dict(series=series, x=x, value=value, reference=reference, rel_err=rel, spacing=spacing, converged=1)


def _ok(checks):
    return [ok for _t, ok in checks]


def test_inclined_checks_fail_outside_the_issue_bands():
    good = [_r(gc.INCLINED_SERIES[0], -53.0, gc.KINK_45), _r(gc.INCLINED_SERIES[1], 86.4, 90.0),
            _r(gc.INCLINED_SERIES[2], 1e-13)]
    assert _ok(gc._checks_inclined(good, False)) == [True, True, True]
    bad = [_r(gc.INCLINED_SERIES[0], -50.5, gc.KINK_45), _r(gc.INCLINED_SERIES[1], 84.0, 90.0),
           _r(gc.INCLINED_SERIES[2], 1.5)]
    assert _ok(gc._checks_inclined(bad, False)) == [False, False, False]
    # quick: 3 and 10 degrees (stated loose), the image band the same
    assert _ok(gc._checks_inclined(bad, True)) == [True, True, False]
    nan = [_r(gc.INCLINED_SERIES[0], float("nan"), gc.KINK_45), _r(gc.INCLINED_SERIES[1], float("nan"), 90.0),
           _r(gc.INCLINED_SERIES[2], float("inf"))]
    assert _ok(gc._checks_inclined(nan, True)) == [False, False, False]


def test_paris_checks_fail_outside_the_issue_bands():
    q = 5.2e9
    good = [_r("cycles", 0.985 * q, q, x=0.25), _r("cycles", 0.983 * q, q, x=0.125)]
    assert _ok(gc._checks_paris(good, False)) == [True, True, True]
    off = [_r("cycles", 0.96 * q, q, x=0.25), _r("cycles", 0.975 * q, q, x=0.125)]     # 4 % off, halving 1.6 %
    assert _ok(gc._checks_paris(off, False)) == [False, True, False]
    assert _ok(gc._checks_paris(off, True)) == [True, True, True]
    stopped = [_r("cycles", float("nan"), q, x=0.25), _r("cycles", q, q, x=0.125)]  # a run that stopped early
    assert _ok(gc._checks_paris(stopped, True)) == [False, True, False]


def test_bowie_and_bending_checks_fail_when_the_path_leaves_its_line():
    x = 1.0 + 0.5 + 6 * 0.25
    assert _ok(gc._checks_bowie([_r(gc.BOWIE_SERIES[0], x, x, x=6), _r(gc.BOWIE_SERIES[1], 0.0, x=6)], False)) == \
        [True, True]
    assert _ok(gc._checks_bowie([_r(gc.BOWIE_SERIES[0], x - 0.25, x, x=6), _r(gc.BOWIE_SERIES[1], 1.2, x=6)],
                                False)) == [False, False]
    grows = [_r("K1 before the step", v, x=k) for k, v in ((1, 0.34), (2, 0.5), (3, 0.79))]
    tail = [_r("steps solved with every tip growing", 3.0, x=3), _r("half-turn image distance (spacings)", 0.0, x=3)]
    assert _ok(gc._checks_bending(grows + tail, True)) == [True, True, True]
    stalled = [_r("K1 before the step", v, x=k) for k, v in ((1, 0.34), (2, 0.5), (3, 0.45))]
    short = [_r("steps solved with every tip growing", 2.0, x=3), _r("half-turn image distance (spacings)", 2.0, x=3)]
    assert _ok(gc._checks_bending(stalled + short, True)) == [False, False, False]
