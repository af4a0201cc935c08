"""``pd-implicit validate``: the quick suite runs, writes its outputs where told, checks real bands, and
rejects unknown cases with one line and exit 2."""
from __future__ import annotations

import csv
import math

import pytest

from pd_implicit.cli import main


def _rows(path):
    with open(path) as fh:
        return list(csv.DictReader(fh))


def test_quick_centre_crack_against_table1(tmp_path, capsys):
    rc = main(["validate", "--quick", "--out", str(tmp_path), "4.1"])
    out = capsys.readouterr().out
    assert rc == 0, out
    rows = _rows(tmp_path / "4.1_quick.csv")
    assert len(rows) == 2
    assert "[4.1 1/2]" in out and "[4.1 2/2]" in out          # one progress line per solve
    assert (tmp_path / "validate_4.1_quick.png").stat().st_size > 1000
    for r in rows:
        assert "Sosa & Eischen" in r["source"]
        # Table 1 (Ref. [12]) values, re-derived independently of the suite's reader
        ref = {0.3: 0.426, 0.5: 0.452}[round(float(r["x"]), 3)]
        assert float(r["reference"]) == ref
        # the quick band (5%) is the suite's; at dx = 0.025 the measured error is 1-2%
        assert abs(float(r["value"]) / ref - 1) < 0.05


def test_quick_in_plane_edge_crack_against_tada(tmp_path, capsys):
    rc = main(["validate", "--quick", "--out", str(tmp_path), "tension-edge"])
    assert rc == 0, capsys.readouterr().out
    rows = _rows(tmp_path / "tension-edge_quick.csv")
    for r in rows:
        x = float(r["x"])
        tada = 1.12 - 0.231 * x + 10.55 * x**2 - 21.72 * x**3 + 30.39 * x**4
        assert math.isclose(float(r["reference"]), tada, rel_tol=1e-5)
        assert "Tada" in r["source"]
        assert abs(float(r["value"]) / tada - 1) < 0.06


def test_band_failure_gives_exit_1(tmp_path, capsys, monkeypatch):
    """A check that fails must make the command fail (the bands are not decoration)."""
    from pd_implicit.verification.cases import CASES

    monkeypatch.setattr(CASES["tension-centre"], "band", 1e-6)
    rc = main(["validate", "--quick", "--out", str(tmp_path), "tension-centre"])
    out = capsys.readouterr().out
    assert rc == 1
    assert "FAIL tension-centre: max |rel err|" in out


def test_unknown_case_is_one_line_exit_2(tmp_path, capsys):
    rc = main(["validate", "--quick", "--out", str(tmp_path), "4.9"])
    err = capsys.readouterr().err
    assert rc == 2
    assert err.startswith("error: case: unknown case '4.9'") and err.count("\n") == 1
    assert not list(tmp_path.iterdir())


def test_bad_spacing_is_exit_2(tmp_path, capsys):
    rc = main(["validate", "--quick", "--out", str(tmp_path), "--spacing", "-1", "4.1"])
    assert rc == 2
    assert capsys.readouterr().err.startswith("error: --spacing:")


def test_reference_csv_matches_the_formulas_the_suite_uses():
    from pd_implicit.verification.case import Point, reference_rows
    from pd_implicit.verification.cases import inplane

    rows = reference_rows("inplane_tada.csv")     # the CSV shipped with the package
    assert {r["case"] for r in rows} == {"tension-centre", "tension-edge"}
    for r in rows:
        ref = {"tension-centre": inplane._ref_tc, "tension-edge": inplane._ref_te}[r["case"]]
        v, src = ref(Point("", float(r["x"]), {}))
        assert math.isclose(float(r["F_I"]), v, rel_tol=1e-4) and "Tada" in r["source"]
    # the secant formula at 2a/W = 0.5: sqrt(sec(pi/4)) = 2**0.25
    assert math.isclose(inplane._ref_tc(Point("", 0.5, {}))[0], 2**0.25, rel_tol=1e-12)


def test_trend_checks_reject_the_wrong_trend():
    """The trend-only cases' checks fail on data that contradict the paper's statements."""
    from pd_implicit.verification.cases import paper

    def rows(series, xs, vs):
        return [dict(series=series, x=x, value=v) for x, v in zip(xs, vs)]

    ok = lambda checks: [passed for _, passed in checks]  # noqa: E731
    # 4.3: F1 must fall as 2c/W grows (for 2c/W <= 0.5) and be much larger at the smallest c
    assert all(ok(paper._checks_43(rows("W/2h=2", [0.1, 0.3, 0.5, 0.9], [2.0, 1.1, 0.9, 1.0]), False)))
    assert not all(ok(paper._checks_43(rows("W/2h=2", [0.1, 0.3, 0.5], [0.9, 1.0, 1.1]), False)))
    # 4.2: flat then rising
    assert all(ok(paper._checks_42(rows("W/h=2", [0.2, 0.4, 0.8], [0.9, 0.92, 1.4]), False)))
    assert not all(ok(paper._checks_42(rows("W/h=2", [0.2, 0.4, 0.8], [0.9, 0.92, 0.91]), False)))
    # 4.4: J(90) must vanish for nu = 0
    j = rows("nu=0", [0.0, 45.0, 90.0], [1.0, 0.5, 0.1])
    assert not all(ok(paper._checks_44j(j, False)))
    j[-1]["value"] = 0.003
    assert all(ok(paper._checks_44j(j, False)))


def test_whole_quick_suite_passes(tmp_path, capsys):
    # issue 6: the coarse version of every case runs in CI (about 15 s here) and its stated bands hold
    rc = main(["validate", "--quick", "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert rc == 0, out
    assert "all checks passed" in out


def test_default_output_folder_is_in_the_current_folder(tmp_path, monkeypatch, capsys):
    # without --out the CSVs and figures go to ./pd-implicit-validate (never into the source tree)
    monkeypatch.chdir(tmp_path)
    rc = main(["validate", "--quick", "4.1-conv"])
    assert rc == 0, capsys.readouterr().out
    out = tmp_path / "pd-implicit-validate"
    assert sorted(p.name for p in out.iterdir()) == ["4.1-conv_quick.csv", "validate_4.1-conv_quick.png"]
    # --out naming a file is an input error
    (tmp_path / "afile").write_text("x")
    assert main(["validate", "--quick", "--out", str(tmp_path / "afile"), "4.1-conv"]) == 2
    assert capsys.readouterr().err.startswith("error: --out:")


def test_quick_thin_plates_against_navier_and_the_energy_release_rate(tmp_path, capsys):
    # issue 16's references: Navier's series (Kirchhoff + Mindlin shear term, recomputed here from the tabulated
    # Kirchhoff coefficient's series in pd_implicit.verification.closed_form) for the SS square at h/dx = 0.21 and
    # 0.021 (21 points a side); and the EDI against the model's own energy release rate (two solves) of the
    # seed's central crack at W/2h = 100 and 400, h/dx = 0.2 ... 0.05 -- the 2 % target
    rc = main(["validate", "--quick", "--out", str(tmp_path), "thin-navier", "thin-crack-G", "thin-navier-patch",
               "navier-point"])
    out = capsys.readouterr().out
    assert rc == 0, out
    nav = _rows(tmp_path / "thin-navier_quick.csv")
    assert [float(r["x"]) for r in nav] == [100.0, 1000.0] and all("Navier" in r["source"] for r in nav)
    for r in nav:     # measured -0.79 % and -0.74 % on 21 points (the suite's band is 1 %)
        assert abs(float(r["value"]) / float(r["reference"]) - 1) < 0.01
    g = _rows(tmp_path / "thin-crack-G_quick.csv")
    assert len(g) == 6       # three grids, each with domain 4-10 and with the slender-plate rule's domain
    for r in g:       # measured within 0.15 % (docs/validation.md)
        assert abs(float(r["value"]) - 1) < 0.02
    # local loads against the local-load series (recomputed in the package, checked in tests/test_closed_form.py):
    # measured +0.17 / +0.25 % (patch) and -0.95 % (point force, a quarter span away) on 21 points
    for name in ("thin-navier-patch", "navier-point"):
        for r in _rows(tmp_path / f"{name}_quick.csv"):
            assert "Navier" in r["source"] and abs(float(r["value"]) / float(r["reference"]) - 1) < 0.02


def test_quick_kirsch_hole_in_tension(tmp_path, capsys):
    # issue 15: the hole's diameter changes against Kirsch's infinite-plate displacements at the same points
    # (pd_implicit.verification.closed_form.kirsch_u, checked in tests/test_closed_form.py); R/dx = 5, W = 40 R:
    # measured +5.07 % along the load and -0.24 % across (the suite's band 6 %, first order: +2.4 % at R/dx = 10)
    rc = main(["validate", "--quick", "--out", str(tmp_path), "kirsch"])
    assert rc == 0, capsys.readouterr().out
    rows = {r["series"]: r for r in _rows(tmp_path / "kirsch_quick.csv")}
    along, across = rows["diameter along the load (y)"], rows["diameter across (x)"]
    assert "Kirsch" in along["source"]
    # the infinite plate's rim values (6 s R / E and -2 s R / E, E = 1000), read dx/2 off the rim and the axis
    assert float(along["reference"]) == pytest.approx(6.0, rel=0.01)
    assert float(across["reference"]) == pytest.approx(-2.1, rel=0.03)
    assert abs(float(along["rel_err"])) < 0.06 and abs(float(across["rel_err"])) < 0.01


def test_quick_bowie_and_bending_hole(tmp_path, capsys):
    # issue 15: two cracks from a hole in tension (Bowie's problem) on the W = 20 R plate, R/dx = 10, K_I from the
    # model's energy release rate, against the independent plane-stress FE of the same plate
    # (verification/references/bowie_fe.csv: F = 1.9154 at s/R = 0.5, 1.5789 at 1.0); measured +1.67 / +1.20 %.
    # Bending of the same plate with the hole (R/h = 10): M_yy at x = 1.25 R against the Mindlin FE's profile
    # (bending_hole_profile_fe.csv: 1.5762 there); measured +2.11 %.
    rc = main(["validate", "--quick", "--out", str(tmp_path), "bowie", "bending-hole"])
    assert rc == 0, capsys.readouterr().out
    bowie = {float(r["x"]): r for r in _rows(tmp_path / "bowie_quick.csv")}
    assert float(bowie[0.5]["reference"]) == pytest.approx(1.9154, rel=1e-4)
    assert float(bowie[1.0]["reference"]) == pytest.approx(1.5789, rel=1e-4)
    for r in bowie.values():
        assert "FE" in r["source"] and abs(float(r["rel_err"])) < 0.03
    (bend,) = _rows(tmp_path / "bending-hole_quick.csv")
    assert float(bend["reference"]) == pytest.approx(1.5762, rel=1e-3)
    assert abs(float(bend["rel_err"])) < 0.03


def test_quick_plate_modes_against_the_infinite_plate(tmp_path, capsys):
    # plate-modes-fe, quick: the 4.4 crack at 45 degrees in a plate 40 a wide (nu = 0, h/a = 2, dx = 0.08) against the
    # infinite plate's computed factors, superposed here again from the two reference files (h/a = 2, nu = 0:
    # F1 = 0.78039 from reissner_through_crack_bending.csv, F2 = 0.65296, F3 = -0.16879 from reissner_twist_fe.csv;
    # K = F M sin b cos b sqrt(a) for the twisting modes, F1 M cos^2 b sqrt(a) for mode 1, both 1/2 at 45 degrees).
    # Measured 2026-12-17 (a = 6.25 spacings, the uniform field along the crack removed): K1 -2.8 %, K2 +0.6 % (the
    # suite's quick bands: 4 % both), K3 -21 % (not checked: 6-34 % off at finer spacings, docs/fracture.md "Against
    # independent finite elements").
    rc = main(["validate", "--quick", "--out", str(tmp_path), "plate-modes-fe"])
    out = capsys.readouterr().out
    assert rc == 0, out
    rows = {r["series"]: r for r in _rows(tmp_path / "plate-modes-fe_quick.csv")}
    ref = {"K1": 0.78039 / 2, "K2": 0.65296 / 2, "K3": -0.16879 / 2}
    for key, r in rows.items():
        assert float(r["x"]) == 45.0
        assert float(r["reference"]) == pytest.approx(ref[key], rel=1e-12)
        assert "computed" in r["source"]
    assert float(rows["K1"]["value"]) == pytest.approx(ref["K1"], rel=0.04)
    assert float(rows["K2"]["value"]) == pytest.approx(ref["K2"], rel=0.04)
    assert "PASS plate modes vs FE: K2 at 45 deg" in out


def test_quick_hole_rim_concentrations(tmp_path, capsys):
    # issue 28: the stress concentration on the rim itself (SUMMARY.json holes, pd_implicit.post.rim) against
    # Kirsch's 3 (closed form, infinite plate) and the independent Mindlin FE's M_tt(R, 0) / M of the bending hole
    # (references/bending_hole_fe.csv: 1.83545 at R/h = 10, W = 20 R).  Measured at the quick spacings: Kirsch
    # +2.56 % at R/dx = 5 from the traction-free series (post/rim_series.py; the rim samples gave +5.0 %, the
    # model's free-surface layer, docs/boundaries.md), bending hole +0.34 % at R/dx = 10; the bounds below are
    # regression bounds around those measurements, not accuracy claims (the case's own check holds Kirsch to 3 %).
    rc = main(["validate", "--quick", "--out", str(tmp_path), "kirsch-rim", "bending-hole-rim"])
    assert rc == 0, capsys.readouterr().out
    (k,) = _rows(tmp_path / "kirsch-rim_quick.csv")
    assert float(k["reference"]) == 3.0 and "Kirsch" in k["source"]
    assert 0.015 < float(k["rel_err"]) < 0.03
    (b,) = _rows(tmp_path / "bending-hole-rim_quick.csv")
    assert float(b["reference"]) == pytest.approx(1.83545, rel=1e-6) and "FE" in b["source"]
    assert abs(float(b["rel_err"])) < 0.01


def test_quick_free_edge_patch_test_passes(tmp_path, capsys):
    # issue 28: a free strip pulled (bent) uniformly has sigma_yy = s (M_yy = M) everywhere (closed form).  Before
    # the free-edge profile the first row of points gave 0.9194 (0.9224) at W/dx = 40 (docs/boundaries.md); with it
    # the uniform field is an exact discrete equilibrium next to the free sides (tests/core/test_free_edge.py); what
    # is left on the middle row is the loaded ends' own layer two widths away (measured 1.9e-5).
    rc = main(["validate", "--quick", "--out", str(tmp_path), "free-edge"])
    assert rc == 0, capsys.readouterr().out
    rows = {r["series"]: r for r in _rows(tmp_path / "free-edge_quick.csv")}
    for name in ("sigma_yy / s (pulled)", "M_yy / M (bent)"):
        assert float(rows[name]["reference"]) == 1.0 and float(rows[name]["x"]) == 40.0
        assert abs(float(rows[name]["value"]) - 1.0) < 1e-4


def test_registry_holds_each_family_case_once_in_order():
    # issue 32: the registry is the family modules' lists, concatenated; a name used twice would silently drop a
    # case from the dict, so the count is checked against the lists themselves
    from pd_implicit.verification import cases, suite

    listed = [c.name for family in cases.FAMILIES for c in family.CASES]
    assert list(cases.CASES) == listed and len(set(listed)) == len(listed)
    assert suite.CASES is cases.CASES          # the former module's name still reaches the same cases
