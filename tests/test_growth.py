"""Crack growth (pd_implicit/growth.py, io/growth_output.py, ``pd-implicit grow``): the [growth] table's checks, polyline
cracks in the tip enumeration, the step rules, and small end-to-end runs (tiny grids; the refined measurements are in
docs/growth.md and validation/growth_cases.py)."""
from __future__ import annotations

import csv
import json
import math
import os

import numpy as np
import pytest

from pd_implicit import gallery
from pd_implicit.cli import main
from pd_implicit.growth import CSV_COLUMNS, GrowthRun, Tip, _paris_cycles, k_eq, plan_step
from pd_implicit.post.fracture import crack_tips, joined_ends
from pd_implicit.scene import load_scene_text

GROWTH = """
[growth]
increment = 0.05
steps = 2
criterion = "max_hoop"
"""

#: the 45-degree centre crack in tension, a = 6 spacings, a plate 10 a wide (coarse: the unit tests' size)
INCLINED = gallery.inclined_tension_crack(spacing=0.25 / 6, half_crack=0.25, width=2.5, domains=[(2, 4), (3, 5)])


def _bad(tmp_path, capsys, text):
    p = tmp_path / "s.toml"
    p.write_text(text)
    code = main(["grow", str(p), "--out", str(tmp_path / "o"), "-q"])
    err = capsys.readouterr().err.strip()
    return code, err


@pytest.mark.parametrize("growth, field", [
    ("increment = -0.05\nsteps = 2\n", "growth.increment"),
    ("increment = 0.05\nsteps = 2\ncriterion = \"max_energy\"\n", "growth.criterion"),
    ("increment = 0.05\nsteps = 2\nparis = { m = 3.0 }\n", "growth.paris.C"),
    ("increment = 0.05\nsteps = 2\nparis = { C = 1e-12 }\n", "growth.paris.m"),
    ("increment = 0.05\nsteps = 2\nparis = { C = 1e-12, m = 3.0, delta = 1.0, R = 0.1 }\n", "growth.paris.R"),
    ("increment = 0.05\nsteps = 2\nparis = { C = 1e-12, n = 3.0 }\n", "growth.paris.n"),
    ("increment = 0.05\n", "growth.steps"),
    ("increment = 0.05\nsteps = 2\nfinal_length = 1.0\n", "growth.steps"),
    ("increment = 0.05\nsteps = 2.5\n", "growth.steps"),
    ("increment = 0.05\nsteps = 2\nk_c = 0.0\n", "growth.k_c"),
    ("increment = 0.05\nsteps = 2\nk_eq = \"max\"\n", "growth.k_eq"),
    ("incremnt = 0.05\nsteps = 2\n", "growth.incremnt"),
])
def test_bad_growth_input_is_one_line_exit_2(tmp_path, capsys, growth, field):
    code, err = _bad(tmp_path, capsys, INCLINED + "\n[growth]\n" + growth)
    assert code == 2
    assert err.startswith(f"error: {field}:"), err
    assert len(err.splitlines()) == 1 and "Traceback" not in err


def test_scene_without_cracks_or_growth_table_is_exit_2(tmp_path, capsys):
    no_crack = "\n".join(l for l in INCLINED.splitlines() if not l.startswith(("[[crack]]", "start", "end")))
    code, err = _bad(tmp_path, capsys, no_crack + GROWTH)
    assert code == 2 and err.startswith("error: growth: the scene has no [[crack]]"), err
    code, err = _bad(tmp_path, capsys, INCLINED)
    assert code == 2 and err.startswith("error: growth: missing section"), err
    p = tmp_path / "g.toml"
    p.write_text(INCLINED + GROWTH)
    assert main(["grow", str(p), "--out", str(tmp_path / "o2"), "-q", "--path", str(tmp_path / "x.xyz")]) == 2
    assert capsys.readouterr().err.startswith("error: --path:")


def test_growth_table_parsed():
    s = load_scene_text(INCLINED + "\n[growth]\nincrement = 0.02\nfinal_length = 1.0\nk_c = 3.0\n"
                                   "paris = { C = 1e-10, m = 3.5, R = 0.25 }\n")
    g = s.growth
    assert (g.increment, g.steps, g.final_length, g.k_c, g.criterion, g.k_eq) == (0.02, None, 1.0, 3.0, "max_hoop", "hoop")
    assert (g.paris.C, g.paris.m, g.paris.delta) == (1e-10, 3.5, 0.75)     # delta = 1 - R


def test_polyline_joints_are_not_tips():
    # a crack of three segments (a grown crack) has two tips, at its two free ends; a crack that ran into another one
    # (its end on the other's interior) has none there
    poly = np.array([[-0.2, 0.0, 0.2, 0.0], [0.2, 0.0, 0.3, 0.05], [-0.2, 0.0, -0.3, -0.05]])
    tips = crack_tips(poly, 2.0, 2.0)
    assert sorted(tuple(np.round(t, 12)) for t, _ in tips) == [(-0.3, -0.05), (0.3, 0.05)]
    d = dict((tuple(np.round(t, 12)), e) for t, e in tips)[(0.3, 0.05)]
    assert np.allclose(d, np.array([0.1, 0.05]) / math.hypot(0.1, 0.05))    # along the newest segment
    t_join = np.array([[-0.2, 0.0, 0.2, 0.0], [0.0, 0.5, 0.0, 0.0]])
    assert joined_ends(t_join, 2.0).tolist() == [[False, False], [False, True]]
    assert len(crack_tips(t_join, 2.0, 2.0)) == 3


def test_k_eq_hoop_is_k_i_in_mode_one_and_positive_at_the_kink():
    # sigma_tt sqrt(2 pi r) = cos(t/2) [K_I cos^2(t/2) - 1.5 K_II sin t] (Erdogan & Sih 1963): K_I at t = 0; at the
    # 45-degree crack's kink (K_II = K_I = 1, t = -53.13 deg) 1.5 ... closed form: cos(26.57)^3 + 1.5 cos(26.57) sin(53.13)
    assert k_eq("hoop", 2.0, 0.0, 0.0, 0.0, 1.0) == 2.0
    t = math.radians(-53.130102354)
    ref = math.cos(t / 2) ** 3 - 1.5 * math.cos(t / 2) * math.sin(t)
    assert k_eq("hoop", 1.0, 1.0, math.degrees(t), 0.0, 1.0) == pytest.approx(ref, rel=1e-12)
    assert k_eq("energy", 1.0, 1.0, 0.0, 4.0, 2.0) == pytest.approx(math.sqrt(8.0))
    assert k_eq("opening", 1.5, 1.0, 10.0, 4.0, 2.0) == 1.5


def test_paris_cycles_trapezoid():
    # da / (C dK^m) by the trapezoid over one step: (da / 2) (1 / (C K0^m) + 1 / (C K1^m)), by hand
    s = load_scene_text(INCLINED + "\n[growth]\nincrement = 0.05\nsteps = 2\nparis = { C = 1e-3, m = 2.0 }\n")
    assert _paris_cycles(s.growth, 2.0, 4.0, 0.1) == pytest.approx(0.05 * (1 / 4e-3 + 1 / 16e-3))
    assert _paris_cycles(s.growth, 2.0, None, 0.1) == pytest.approx(0.1 / 4e-3)


def test_fatigue_scales_the_slower_tip_and_k_c_stops():
    # Paris: the leading tip moves one increment, another by increment (dK_i / dK_max)^m (the same cycles)
    s = load_scene_text(INCLINED + "\n[growth]\nincrement = 0.05\nsteps = 2\nk_c = 10.0\n"
                                   "paris = { C = 1e-3, m = 3.0 }\n")
    run = GrowthRun(polylines=[[[-0.2, 0.0], [0.2, 0.0]]], tips=[Tip(0, 0), Tip(0, 1)])
    for t, k in zip(run.tips, (1.0, 2.0)):
        t.last = {"K_eq": k, "kink_angle_deg": 0.0, "direction": [-1.0, 0.0] if t.end == 0 else [1.0, 0.0]}
    moves, info = plan_step(run, s)
    assert info["lead"] == 1 and info["critical_load_factor"] == pytest.approx(5.0)
    assert np.allclose(moves[1][0], [0.25, 0.0]) and np.allclose(moves[0][0], [-0.2 - 0.05 / 8, 0.0])
    run.tips[1].last["K_eq"] = 12.0
    moves, info = plan_step(run, s)
    assert moves == {} and {t.status for t in run.tips} == {"k_c"}


@pytest.fixture(scope="module")
def inclined_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("grow")
    p = d / "s.toml"
    p.write_text(INCLINED + GROWTH)
    code = main(["grow", str(p), "--out", str(d / "o"), "-q", "--path", str(d / "path.png")])
    return code, d


def test_inclined_crack_first_kink_and_half_turn_paths(inclined_run):
    code, d = inclined_run
    assert code == 0
    with open(d / "o" / "growth.csv", newline="") as fh:
        rd = csv.reader(fh)
        assert tuple(next(rd)) == CSV_COLUMNS                     # the fixed columns (shared/interface.md)
        rows = [dict(zip(CSV_COLUMNS, r)) for r in rd]
    assert [(r["step"], r["tip"]) for r in rows] == [("1", "0"), ("1", "1"), ("2", "0"), ("2", "1")]
    # the first kink: maximum hoop stress with K_II / K_I = 1 (45 degrees, infinite plate): 2 atan((1 - 3) / 4)
    # = -53.13 degrees (Erdogan & Sih 1963); within 2 degrees at a = 6 spacings (measured -53.3)
    ref = math.degrees(2 * math.atan((1 - math.sqrt(1 + 8)) / 4))
    for r in rows[:2]:
        assert float(r["kink_angle_deg"]) == pytest.approx(ref, abs=2.0)
        assert r["status"] == "ok" and r["cycles"] == ""
    # the two paths are each other's half-turn image (the scene is; it is solved on the half-turn half)
    dx = 0.25 / 6
    for a, b in ((rows[0], rows[1]), (rows[2], rows[3])):
        assert math.hypot(float(a["x"]) + float(b["x"]), float(a["y"]) + float(b["y"])) < dx
    # each step's summary, the crack's length (2a + 2 x 2 increments), the time series
    assert float(rows[-1]["length"]) == pytest.approx(0.5 + 4 * 0.05)
    for n in range(3):
        s = json.load(open(d / "o" / "steps" / str(n) / "SUMMARY.json"))
        assert s["growth"]["criterion"] == "max_hoop" and s["growth"]["step"] == n
        assert s["symmetry"]["half_turn"] is True
    assert not (d / "o" / "steps" / "3").exists()                  # no more steps than were solved
    pvd = open(d / "o" / "growth.pvd").read()
    assert pvd.count("<DataSet") == 3 and os.path.exists(d / "o" / "steps" / "2" / "RESULT_cracks.vtu")
    g = json.load(open(d / "o" / "growth.json"))
    assert g["steps_solved"] == 2 and g["steps_facts"][2]["warm_start"] in (True, False)
    assert os.path.getsize(d / "path.png") > 1000
    assert main(["plot", str(d / "o"), "--output", str(d / "last.png"), "--field", "v"]) == 0   # a growth folder
    assert os.path.getsize(d / "last.png") > 1000


def test_resume_continues_and_refuses_another_scene(inclined_run, capsys):
    code, d = inclined_run
    p = d / "s.toml"
    assert main(["grow", str(p), "--out", str(d / "o"), "-q"]) == 2          # a run is there: --resume or another DIR
    assert "use --resume" in capsys.readouterr().err
    assert main(["grow", str(p), "--out", str(d / "o"), "-q", "--resume", "--set", "growth.increment=0.04"]) == 2
    assert "another scene" in capsys.readouterr().err
    assert main(["grow", str(p), "--out", str(d / "o"), "-q", "--resume", "--set", "growth.steps=3"]) == 0
    with open(d / "o" / "growth.csv", newline="") as fh:
        steps = [r["step"] for r in csv.DictReader(fh)]
    assert steps == ["1", "1", "2", "2", "3", "3"]


def test_edge_crack_reaching_the_free_edge_stops(tmp_path, capsys):
    # an edge crack in mode I grows straight; its second segment reaches the opposite free edge (cut there), which
    # splits the free plate in two: that geometry is not solved, its row says so, no step 2 is written
    text = gallery.tension_crack(spacing=0.1, kind="edge", crack_ratio=0.5, width=2.0, domains=[(2, 4)])
    code, err = _run_text(tmp_path, capsys, text + "\n[growth]\nincrement = 0.55\nsteps = 5\n")
    assert code == 0, err
    with open(tmp_path / "o" / "growth.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [(r["step"], r["status"]) for r in rows] == [("1", "ok"), ("2", "separated")]
    assert float(rows[0]["x"]) == pytest.approx(0.55) and float(rows[1]["x"]) == pytest.approx(1.0)   # cut at the edge
    for r in rows:
        assert float(r["y"]) == 0.0 and float(r["kink_angle_deg"]) == 0.0     # mode I: straight along the crack
    g = json.load(open(tmp_path / "o" / "growth.json"))
    assert g["steps_solved"] == 1 and "reached the plate's edge" in g["tips"][0]["note"]
    assert not (tmp_path / "o" / "steps" / "2").exists()


def _run_text(tmp_path, capsys, text):
    p = tmp_path / "s.toml"
    p.write_text(text)
    code = main(["grow", str(p), "--out", str(tmp_path / "o"), "-q"])
    return code, capsys.readouterr().err


def _scene_with_hole():
    return load_scene_text(INCLINED + "\n[[hole]]\nshape = \"circle\"\ncenter = [0.6, 0.0]\nradius = 0.1\n"
                           + GROWTH)


def test_advance_cuts_at_a_hole_rim_and_joins_meeting_tips():
    from pd_implicit.growth import _advance

    s = _scene_with_hole()
    # a tip heading into the hole stops on its rim (x = 0.5 on the line y = 0: the circle about (0.6, 0), R = 0.1)
    run = GrowthRun(polylines=[[[0.0, 0.0], [0.4, 0.0]]], tips=[Tip(0, 1)])
    _advance(run, s, {0: (np.array([0.7, 0.0]), "ok", "")})
    assert run.polylines[0][-1] == pytest.approx([0.5, 0.0], abs=1e-9)     # straight on: the segment is extended
    assert len(run.polylines[0]) == 2 and run.tips[0].status == "hole"
    # two tips whose new ends come within half an increment meet at the midpoint; both stop, joined
    run = GrowthRun(polylines=[[[-0.5, 0.0], [-0.1, 0.01]], [[0.1, -0.01], [0.5, 0.0]]], tips=[Tip(0, 1), Tip(1, 0)])
    _advance(run, s, {0: (np.array([-0.09, 0.0]), "ok", ""), 1: (np.array([-0.07, 0.0]), "ok", "")})
    assert run.polylines[0][-1] == pytest.approx([-0.08, 0.0]) and run.polylines[1][0] == pytest.approx([-0.08, 0.0])
    assert [t.status for t in run.tips] == ["joined", "joined"]
    # a tip whose segment crosses another crack stops on it
    run = GrowthRun(polylines=[[[-0.3, -0.2], [-0.3, -0.1]], [[-0.5, 0.0], [0.3, 0.0]]], tips=[Tip(0, 1)])
    _advance(run, s, {0: (np.array([-0.3, 0.05]), "ok", "")})
    assert run.polylines[0][-1] == pytest.approx([-0.3, 0.0]) and run.tips[0].status == "joined"
    tips = crack_tips(np.array([[*a, *b] for pl in run.polylines for a, b in zip(pl[:-1], pl[1:])]), 2.5, 2.5)
    assert len(tips) == 3                     # the joined end is no tip; the other crack keeps its two


def test_paris_cycles_are_the_trapezoid_of_the_runs_own_factors(tmp_path, capsys):
    # a mode-I centre crack with Paris' law: the cumulative cycles in growth.csv equal the trapezoid of
    # da / (C (delta K_I)^m) over the K_I the run itself reports (each row's K_I is the factor before its step, the
    # last step's factor after it is in its SUMMARY.json), recomputed here independently of the loop. (The comparison
    # with Feddersen's closed form needs finer spacings: validation/growth_cases.py paris, docs/growth.md.)
    text = gallery.tension_crack(spacing=0.1, kind="centre", crack_ratio=0.4, width=2.0, length=2.0, domains=[(2, 3)])
    C, m, delta, inc = 1e-3, 3.0, 0.5, 0.1
    code, err = _run_text(tmp_path, capsys, text + f"\n[growth]\nincrement = {inc}\nsteps = 2\n"
                                                   f"paris = {{ C = {C}, m = {m}, delta = {delta} }}\n")
    assert code == 0, err
    with open(tmp_path / "o" / "growth.csv", newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if r["tip"] == "1"]
    K = [float(r["K_I"]) for r in rows]
    last = json.load(open(tmp_path / "o" / "steps" / "2" / "SUMMARY.json"))["growth"]["tips"][1]["K_eq"]
    K.append(last)
    f = [1.0 / (C * (delta * k) ** m) for k in K]
    expect = np.cumsum([0.5 * inc * (a + b) for a, b in zip(f[:-1], f[1:])])
    assert [float(r["cycles"]) for r in rows] == pytest.approx(expect, rel=1e-12)
    assert [float(r["length"]) for r in rows] == pytest.approx([0.8 + 2 * inc * k for k in (1, 2)])
    assert all(float(r["y"]) == 0.0 for r in rows)                                      # mode I: straight on


def test_bending_crack_turns_by_the_plate_criterion(tmp_path, capsys):
    # the seed's 4.4 plate with the crack at 45 degrees under edge moments (coarse): the plate part of J dominates,
    # the kink is the maximum hoop stress angle of K1, K2 (the bending analogue), both tips alike (half-turn)
    from pd_implicit.post.fracture import kink_angle_deg

    text = gallery.inclined_crack_bending(spacing=0.25, thickness=1.0, angle_deg=45.0, half_crack=1.0, width=10.0,
                                          domains=[(2, 3)])
    code, err = _run_text(tmp_path, capsys, text + "\n[growth]\nincrement = 0.75\nsteps = 1\n")
    assert code == 0, err
    s = json.load(open(tmp_path / "o" / "steps" / "0" / "SUMMARY.json"))
    assert {t["basis"] for t in s["growth"]["tips"]} == {"plate"}
    with open(tmp_path / "o" / "growth.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    for r in rows:
        assert float(r["K_I"]) == 0.0 and float(r["K1"]) > 0.0 and float(r["K2"]) != 0.0
        assert float(r["kink_angle_deg"]) == pytest.approx(kink_angle_deg(float(r["K1"]), float(r["K2"])), rel=1e-12)
        assert -70.6 < float(r["kink_angle_deg"]) < -20.0         # turned toward perpendicular to the bending stress
    assert float(rows[0]["x"]) == pytest.approx(-float(rows[1]["x"])) and \
        float(rows[0]["y"]) == pytest.approx(-float(rows[1]["y"]))


def test_whole_plate_run_gives_the_same_half_turn_paths(inclined_run, tmp_path):
    # the same growth solved on the whole plate (no reduction): the paths are each other's half-turn image without the
    # symmetry being imposed, and they are the half-turn run's (the reduced problem is the same discrete problem)
    code, d = inclined_run
    p = tmp_path / "s.toml"
    p.write_text(INCLINED + GROWTH)
    assert main(["grow", str(p), "--out", str(tmp_path / "w"), "-q", "--set", "discretization.symmetry=false"]) == 0
    read = lambda f: [r for r in csv.DictReader(open(f, newline=""))]  # noqa: E731
    whole, half = read(tmp_path / "w" / "growth.csv"), read(d / "o" / "growth.csv")
    assert json.load(open(tmp_path / "w" / "steps" / "1" / "SUMMARY.json"))["symmetry"]["reduction"] == "none"
    dx = 0.25 / 6
    for a, b in zip(whole[::2], whole[1::2]):
        assert math.hypot(float(a["x"]) + float(b["x"]), float(a["y"]) + float(b["y"])) < 1e-6 * dx
    for w, h in zip(whole, half[: len(whole)]):
        assert (w["step"], w["tip"]) == (h["step"], h["tip"])
        assert math.hypot(float(w["x"]) - float(h["x"]), float(w["y"]) - float(h["y"])) < 1e-6 * dx
        assert float(w["kink_angle_deg"]) == pytest.approx(float(h["kink_angle_deg"]), abs=1e-6)


def test_held_check_only_where_a_new_segment_can_change_the_pieces():
    # a segment ending inside the material, more than a horizon and a spacing (here 4.015 x 0.0417 = 0.167) from the
    # outline, holes and other cracks, cannot cut a piece loose: the held check is skipped; near any of them it runs
    from dataclasses import replace

    from pd_implicit.growth import needs_held_check
    from pd_implicit.scene import Crack

    s = _scene_with_hole()                                             # hole: circle about (0.6, 0), R = 0.1
    base = (Crack((-0.2, -0.2), (0.0, 0.0)),)
    grown = lambda *segs: replace(s, cracks=base + tuple(Crack(a, b) for a, b in segs))  # noqa: E731
    before = replace(s, cracks=base)
    assert not needs_held_check(before, before)
    assert not needs_held_check(before, grown(((0.0, 0.0), (0.1, 0.05))))
    assert needs_held_check(before, grown(((0.0, 0.0), (0.35, 0.0))))          # 0.15 from the hole's rim
    assert needs_held_check(before, grown(((0.0, 0.0), (0.0, 1.1))))           # 0.15 from the top edge
    other = replace(s, cracks=base + (Crack((0.2, 0.3), (0.2, 0.6)),))
    assert needs_held_check(other, replace(other, cracks=other.cracks + (Crack((0.0, 0.0), (0.1, 0.2)),)))
    assert not needs_held_check(other, replace(other, cracks=other.cracks + (Crack((0.0, 0.0), (0.0, -0.1)),)))


def test_growth_step_solution_is_the_cold_solve_to_rtol():
    # a growth step (pipeline.run from the previous step's solution, with its pd-sa hierarchy, the held check only
    # where needs_held_check asks, as grow does) solves the same discrete problem as a cold solve of the grown scene:
    # reference = the direct solve (factorization) of that scene.  Both iterative answers meet rtol = 1e-8 on the
    # residual; measured here the displacements differ from the direct one by 6e-11 (step) and 6e-11 (cold) relative,
    # so the bound asserted is rtol itself (a warm start or a stale preconditioner that stopped early would miss it).
    from dataclasses import replace

    from pd_implicit.growth import needs_held_check
    from pd_implicit.pipeline import run
    from pd_implicit.scene import Crack

    dx = 2.0 / 32
    s0 = load_scene_text(gallery.central_crack(spacing=dx, method="amg", domains=[(2, 4)]))
    c = s0.cracks[0]
    s1 = replace(s0, cracks=(Crack((c.start[0] - 2 * dx, c.start[1]), (c.end[0] + 2 * dx, c.end[1])),))
    rtol = s0.solver.rtol
    cache: dict = {}
    prev = run(s0, amg_cache=cache)
    step = run(s1, x0=prev.u, amg_cache=cache, held=needs_held_check(s0, s1))
    res = step.blocks["out_of_plane"].result
    assert any("warm start" in n for n in res.notes) and res.iterations > 0      # the warm path ran
    assert not needs_held_check(s0, s1)
    cold = run(s1)
    ref = run(s1, method="direct")
    assert ref.blocks["out_of_plane"].result.method == "direct"
    for r in (step, cold):
        assert r.converged
        assert np.linalg.norm(r.u - ref.u) <= rtol * np.linalg.norm(ref.u)
        assert r.fracture[0].K1[0] == pytest.approx(ref.fracture[0].K1[0], rel=rtol)
    assert np.linalg.norm(step.u - cold.u) <= rtol * np.linalg.norm(cold.u)


def test_regrid_near_the_new_segments_gives_the_same_run(tmp_path):
    # a step rebuilds its grids near the new segments only (core.regrid: the same arrays as a whole rebuild), so the
    # run is the same bit for bit: growth.csv and every step's solution equal with regrid on and off
    from pd_implicit.growth import grow

    s = load_scene_text(INCLINED + "\n[growth]\nincrement = 0.05\nsteps = 2\n")
    runs = {}
    for flag in (True, False):
        out = tmp_path / f"r{flag}"
        grow(s, str(out), progress=False, regrid=flag)
        runs[flag] = out
    assert (runs[True] / "growth.csv").read_bytes() == (runs[False] / "growth.csv").read_bytes()
    for n in (1, 2):
        a = np.load(runs[True] / "steps" / str(n) / "RESULT.npz")
        b = np.load(runs[False] / "steps" / str(n) / "RESULT.npz")
        assert np.array_equal(a["u"], b["u"])
