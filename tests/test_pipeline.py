"""The orchestration (pd_implicit.pipeline): what run() returns, and make_result's assembly of blocks.

Expected values: the same scene solved without the symmetry reduction (the reduced problem is the same
discrete problem, docs/model.md), and the timings/notes the interface documents."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import PRESSURE_SS, PRESSURE_SS_CRACK
from pd_implicit.core.system import block_system, discretize
from pd_implicit.linalg.options import SolveOptions
from pd_implicit.linalg.solve import solve
from pd_implicit.pipeline import BlockSolution, make_result, run, solve_options
from pd_implicit.scene import load_scene_text


def test_run_returns_the_whole_plate_with_timings_and_notes():
    sc = load_scene_text(PRESSURE_SS_CRACK)
    r = run(sc)
    assert r.u.shape == (100, 5) and r.grid.n_real == 100 and r.solve_grid.n_real == 25
    assert r.symmetry == ("x", "y") and r.converged and r.dofs == 75
    phases = {f"discretize_{k}" for k in ("grid", "held", "symmetry", "correction")}      # issue 17
    assert set(r.timings) == {"discretize", "assemble", "solve", "fracture", "total"} | phases
    assert r.timings["total"] >= r.timings["solve"] > 0
    assert any(n.startswith("symmetry: solved the quarter") for n in r.notes)
    # (a 10 x 10 grid: the domains reach past the plate, so K1 means little here; it is there and finite)
    assert len(r.fracture) == 2 and np.isfinite(r.fracture[0]["K1_mean"])
    assert not r.u[:, :2].any()                  # only the excited block (out of plane) is solved
    whole = run(sc, symmetry=False)
    np.testing.assert_allclose(r.u, whole.u, rtol=0, atol=1e-9 * np.abs(whole.u).max())


def test_make_result_expands_a_quarter_solution():
    sc = load_scene_text(PRESSURE_SS)
    model = discretize(sc)
    s = block_system(model, "out_of_plane")
    res = solve(s, "direct", SolveOptions(rtol=1e-10))
    r = make_result(model, {"out_of_plane": BlockSolution(s, res)})
    assert r.u.shape == (model.full.n_real, 5)
    w = r.u[:, 2].reshape(10, 10)
    np.testing.assert_allclose(w, w[:, ::-1], rtol=1e-12)     # even in x
    np.testing.assert_allclose(w, w[::-1, :], rtol=1e-12)     # even in y
    np.testing.assert_allclose(r.u[:, 3].reshape(10, 10), -r.u[:, 3].reshape(10, 10)[::-1, :], rtol=1e-12,
                               atol=1e-300)                   # theta_x = w_,y odd in y


def test_solve_options_follow_the_scene():
    sc = load_scene_text(PRESSURE_SS, ["solver.max_iterations=7", 'solver.direct_backend="superlu"'])
    o = solve_options(sc, amg_engine="pyamg-sa", adr_snapshots=[1e-2])
    assert (o.rtol, o.max_iterations, o.direct_backend, o.amg_engine, o.adr_snapshots) == \
        (1e-10, 7, "superlu", "pyamg-sa", (1e-2,))


def test_thin_plate_carries_a_warning_note():
    sc = load_scene_text(PRESSURE_SS, ["plate.thickness=0.05"])      # h/dx = 0.25 < 0.5
    r = run(sc)
    assert any(n.startswith("thin plate: h/dx = 0.25") for n in r.notes)
    with pytest.raises(ValueError):
        run(sc, method="magic")


def test_external_work_is_twice_the_strain_energy_of_the_whole_plate():
    # at equilibrium f.u = u.K.u (Clapeyron); the whole plate's work is what a quarter solve expands to
    # (the same scene without the symmetry reduction: the same discrete problem)
    sc = load_scene_text(PRESSURE_SS_CRACK)
    whole = run(sc, symmetry=False, fracture=False)
    sol = whole.blocks["out_of_plane"]
    x = sol.result.u
    assert whole.external_work() == pytest.approx(float(x @ (sol.K @ x)), rel=1e-9)
    assert run(sc, fracture=False).external_work() == pytest.approx(whole.external_work(), rel=1e-9)


def test_slender_plate_note_names_a_better_domain():
    # the seed's central crack at W/2h = 200 on 160 points a side (h/dx = 0.4): the EDI with the default
    # domains 4-6 ... 4-10 was measured +1.1 % above the energy release rate's K1 (thin-crack-G), the fit
    # (docs/fracture.md) predicts about 1.2 %: a note with the rule's domain; the thick Table 1 plate has none
    from pd_implicit.gallery import central_crack
    from pd_implicit.post.fracture import slender_edi_bias

    r = run(load_scene_text(central_crack(spacing=0.0125, thickness=0.005, method="amg")))
    notes = [n for n in r.notes if "slender plate" in n]
    assert len(notes) == 2 and "domains [6, 15]" in notes[0]        # r_in = ceil(0.25 x 0.3 / 0.0125) = 6
    bias, a, rule = slender_edi_bias(r.scene, r.fracture[0], 4, 10, 0.005, 0.0125)
    assert a == pytest.approx(0.3) and rule == (6, 15.0)
    assert bias == pytest.approx(0.0024 * 24**1.2 * 4**-0.4 * 10**-0.8, rel=1e-12)
    thick = run(load_scene_text(central_crack(spacing=0.05, thickness=0.5, method="direct")))
    assert not [n for n in thick.notes if "slender plate" in n]


def test_holes_point_support_and_patch_solve_alike_by_every_method():
    # the holes demo on a coarse grid (three holes, a crack from one, a patch, partial and point supports): ADR
    # (matrix-free force with the pinned point support) and pd-sa (matrix-free finest level) reach the direct
    # solution (measured 1.5e-8 and 5e-13 of max |u| at rtol 1e-8 / 1e-10)
    from pd_implicit.gallery import HOLES_SCENE

    t = HOLES_SCENE.replace("spacing = 0.0125", "spacing = 0.05")
    ref = run(load_scene_text(t, ['solver.method="direct"', "solver.rtol=1e-10"]), fracture=False)
    for method, rtol, tol in (("adr", 1e-8, 1e-6), ("amg", 1e-10, 1e-8)):
        r = run(load_scene_text(t, [f'solver.method="{method}"', f"solver.rtol={rtol}"]), fracture=False)
        assert r.converged
        assert np.abs(r.u - ref.u).max() <= tol * np.abs(ref.u).max()


@pytest.mark.parametrize("text", ["pressure", "tension"])
def test_warm_start_and_reused_hierarchy_give_the_cold_solution(text):
    # a crack growth step (issue 29): the grown plate solved from the previous solution with the previous step's pd-sa
    # hierarchy must be the grown plate's own solution -- the expected value is its cold solve (same discrete problem;
    # both to rtol 1e-10, so they agree to ~1e-9 of the field); a supported plate (out of plane) and a free one under
    # self-equilibrated tension (in plane: rigid modes pinned and removed)
    from dataclasses import replace

    from conftest import TENSION_FREE
    from pd_implicit.scene import Crack

    base = PRESSURE_SS_CRACK if text == "pressure" else TENSION_FREE + "\n[[crack]]\nstart = [-0.3, 0.0]\nend = [0.3, 0.0]\n"
    s0 = load_scene_text(base, ["discretization.spacing=0.05", "solver.rtol=1e-10"])
    s1 = replace(s0, cracks=(Crack(start=(-0.4, 0.0), end=(0.4, 0.0)),))
    cache: dict = {}
    prev = run(s0, method="amg", amg_cache=cache, fracture=False)
    assert len(cache) == 1                                       # the hierarchy kept
    warm = run(s1, method="amg", x0=prev.u, amg_cache=cache, fracture=False)
    cold = run(s1, method="amg", fracture=False)
    blk = next(iter(warm.blocks.values())).result
    assert warm.converged and blk.relative_residual <= 1e-10 * (1 + 1e-6)
    assert any("warm start" in n for n in blk.notes) and blk.backend.startswith("pd-sa")
    # the residual reported is the correction's, ||r - K du|| / ||f|| (no product of its own): it must be the whole
    # system's ||f - K u|| / ||f|| recomputed, to within the rounding of evaluating f - K u (rounding_floor's bound)
    from pd_implicit.linalg.result import relative_residual, rounding_floor

    system = next(iter(warm.blocks.values())).system
    op = system.operator()
    assert abs(blk.relative_residual - relative_residual(op, blk.u, system.f)) <= rounding_floor(op, blk.u, system.f)
    np.testing.assert_allclose(warm.u, cold.u, rtol=0, atol=1e-8 * np.abs(cold.u).max())


def test_k3_carries_its_note_where_it_is_not_zero():
    # K3 is not validated (docs/fracture.md: 6-34 % off an independent FE): a plate crack with a K3 gets the note,
    # a symmetric mode-1 crack (K3 the zero of the symmetry, round-off) does not
    from pd_implicit import gallery
    from pd_implicit.pipeline import K3_NOTE

    inclined = run(load_scene_text(gallery.inclined_crack_bending(spacing=0.1, angle_deg=30.0)))
    assert K3_NOTE in inclined.notes
    central = run(load_scene_text(gallery.central_crack(spacing=0.1)))
    assert K3_NOTE not in central.notes
