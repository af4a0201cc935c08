"""The command-line contract of shared/interface.md: files written, summary keys, overrides, exit codes."""
from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import PRESSURE_SS, PRESSURE_SS_CRACK, TENSION_FREE, write_scene
from pd_implicit.cli import main

SUMMARY_KEYS = ("points", "dofs", "nnz", "blocks", "solver", "timings_s", "peak_memory_mb", "fracture")
SOLVER_KEYS = ("method", "converged", "iterations", "relative_residual")
TIMING_KEYS = ("discretize", "assemble", "solve", "fracture", "total")


def _no_constant(name):
    raise ValueError(f"non-finite constant {name} in the JSON")


def read_json(path) -> dict:
    """Load SUMMARY.json, refusing NaN / Infinity (JSON has no such values)."""
    with open(path) as fh:
        return json.load(fh, parse_constant=_no_constant)


def solve(tmp_path, capsys, text, *extra):
    out, js = tmp_path / "r.npz", tmp_path / "s.json"
    code = main(["solve", write_scene(tmp_path, text), "--out", str(out), "--json", str(js), *extra])
    cap = capsys.readouterr()
    return code, cap, out, js


def test_solve_writes_npz_and_summary(tmp_path, capsys):
    code, cap, out, js = solve(tmp_path, capsys, PRESSURE_SS_CRACK)
    assert code == 0, cap.err
    assert "Traceback" not in cap.err
    with np.load(out) as z:
        pts, u = z["points"], z["u"]
    n = 10 * 10  # 2.0 / 0.2 points per side, no fictitious layers
    assert pts.shape == (n, 2) and u.shape == (n, 5)
    assert np.all(np.isfinite(u)) and np.all(np.isfinite(pts))
    # the plate's own points only: cell centres inside [-1, 1]^2
    assert np.all(np.abs(pts) < 1.0)
    s = read_json(js)
    for k in SUMMARY_KEYS:
        assert k in s, k
    for k in SOLVER_KEYS:
        assert k in s["solver"], k
    for k in TIMING_KEYS:
        assert k in s["timings_s"], k
        assert s["timings_s"][k] >= 0.0
    # the phases of discretize (issue 17), which add up to it (the rest is bookkeeping)
    phases = [s["timings_s"][f"discretize_{k}"] for k in ("grid", "held", "symmetry", "correction")]
    assert all(v >= 0.0 for v in phases) and sum(phases) <= s["timings_s"]["discretize"] * (1 + 1e-9) + 1e-6
    assert s["points"] == n
    # out-of-plane loads only: one block of 3 DOFs per point (model-notes section 1)
    assert s["blocks"] == ["out_of_plane"]
    # dofs/nnz describe the system that was solved: this scene is symmetric about both axes, so the
    # quarter plate (n/4 points, 3 out-of-plane DOFs each) was solved; points are the whole plate's
    assert s["symmetry"]["reduction"] == "quarter" and s["symmetry"]["points_solved"] == n // 4
    assert s["dofs"] == 3 * n // 4
    assert s["nnz"] > 0
    assert s["solver"]["converged"] is True
    assert s["solver"]["relative_residual"] <= 1e-10
    assert isinstance(s["fracture"], list)
    assert s["peak_memory_mb"] > 0
    # the in-plane columns stay zero; the plate deflects along +z under +z pressure (loads.py)
    assert np.all(u[:, :2] == 0.0) and u[:, 2].max() > 0.0
    # the terminal summary is printed
    assert "points" in cap.out and "solver" in cap.out


def test_set_overrides_spacing(tmp_path, capsys):
    code, cap, out, js = solve(tmp_path, capsys, PRESSURE_SS, "-q", "--set", "discretization.spacing=0.1")
    assert code == 0, cap.err
    s = read_json(js)
    # 2.0 / 0.1 per side; the solved system is the quarter plate (symmetric scene)
    assert s["points"] == 20 * 20 and s["dofs"] == 3 * 400 // 4
    with np.load(out) as z:
        assert z["points"].shape == (400, 2)
    assert cap.out == ""  # -q prints nothing but errors


def test_solver_option_overrides_scene(tmp_path, capsys):
    # the scene asks for "direct"; --solver amg wins
    code, cap, _out, js = solve(tmp_path, capsys, PRESSURE_SS, "-q", "--solver", "amg")
    assert code == 0, cap.err
    assert read_json(js)["solver"]["method"] == "amg"


def test_not_converged_exits_3_and_still_writes(tmp_path, capsys):
    # 40 x 40 points (4800 DOFs): AMG needs ~20 CG iterations for 1e-10 here; one iteration cannot reach 1e-12
    text = PRESSURE_SS.replace("spacing = 0.2", "spacing = 0.05").replace(
        "rtol = 1e-10", "rtol = 1e-12\nmax_iterations = 1")
    code, cap, out, js = solve(tmp_path, capsys, text, "-q", "--solver", "amg")
    assert code == 3
    assert "Traceback" not in cap.err
    s = read_json(js)
    assert s["solver"]["converged"] is False
    assert s["solver"]["relative_residual"] > 1e-12
    with np.load(out) as z:
        assert z["u"].shape == (1600, 5)
        assert not bool(z["converged"])
        assert np.all(np.isfinite(z["u"]))


def test_unsupported_tension_removes_rigid_modes(tmp_path, capsys):
    code, cap, out, js = solve(tmp_path, capsys, TENSION_FREE, "-q", "--no-symmetry")
    assert code == 0, cap.err
    s = read_json(js)
    n = 20 * 10
    assert s["blocks"] == ["in_plane"] and s["dofs"] == 2 * n  # in-plane block: u, v per point
    assert s["rigid_modes_removed"] is True
    assert any("rigid" in note for note in s["notes"])
    with np.load(out) as a:
        u_whole = a["u"]
    # with its mirror planes (the default) the quarter plate is solved: the planes hold every rigid motion
    code, cap, out2, js2 = solve(tmp_path, capsys, TENSION_FREE, "-q")
    s2 = read_json(js2)
    assert code == 0 and s2["dofs"] == 2 * n // 4 and s2["rigid_modes_removed"] is False
    with np.load(out2) as b:
        assert np.abs(u_whole - b["u"]).max() <= 1e-6 * np.abs(u_whole).max()
    with np.load(out) as z:
        u, pts = z["u"], z["points"]
    assert np.all(u[:, 2:] == 0.0)
    # L2-orthogonal to the rigid modes: zero mean u, v and zero mean rotation x v - y u
    scale = np.abs(u[:, :2]).max()
    assert abs(u[:, 0].mean()) < 1e-10 * scale
    assert abs(u[:, 1].mean()) < 1e-10 * scale
    assert abs(np.mean(pts[:, 0] * u[:, 1] - pts[:, 1] * u[:, 0])) < 1e-10 * scale
    # pulled along x: the right half moves right (u = s x / E, positive traction pulls outward)
    assert np.all(u[pts[:, 0] > 0.5, 0] > 0) and np.all(u[pts[:, 0] < -0.5, 0] < 0)


def test_both_blocks(tmp_path, capsys):
    text = PRESSURE_SS + '\n[[load]]\nkind = "edge_traction"\nedge = "top"\nvalue = 1.0\n' \
        '[[support]]\nedge = "left"\nkind = "simply_supported"\n'
    code, cap, out, js = solve(tmp_path, capsys, text, "-q")
    assert code == 0, cap.err
    s = read_json(js)
    assert s["blocks"] == ["in_plane", "out_of_plane"] and s["dofs"] == 5 * 100
    with np.load(out) as z:
        u = z["u"]
    assert np.abs(u[:, 1]).max() > 0 and np.abs(u[:, 2]).max() > 0


def test_vtu_is_written(tmp_path, capsys):
    vtu = tmp_path / "r.vtu"
    code = main(["solve", write_scene(tmp_path, PRESSURE_SS), "-q", "--vtu", str(vtu)])
    assert code == 0, capsys.readouterr().err
    assert vtu.exists() and vtu.stat().st_size > 0


def test_demo_runs_and_prints_summary(tmp_path, capsys):
    js = tmp_path / "demo.json"
    code = main(["demo", "--json", str(js)])
    cap = capsys.readouterr()
    assert code == 0, cap.err
    assert "points" in cap.out and "solver" in cap.out
    s = read_json(js)
    assert s["blocks"] == ["out_of_plane"] and s["solver"]["converged"] is True
    assert s["points"] == 80 * 80  # demo spacing 0.025 on the 2 x 2 plate


def test_demo_print_scene(capsys):
    assert main(["demo", "--print-scene"]) == 0
    assert "[plate]" in capsys.readouterr().out


def test_holes_demo_runs(tmp_path, capsys):
    # issue 15's second demo: three holes, a crack from the right one (one tip: its other end is on the rim),
    # a patch load, a partial and a point support; 160 x 80 cells minus the holes
    js = tmp_path / "holes.json"
    assert main(["demo", "--scene", "holes", "--json", str(js), "-q"]) == 0, capsys.readouterr().err
    s = read_json(js)
    assert s["solver"]["converged"] is True and 11_000 < s["points"] < 160 * 80
    assert len(s["fracture"]) == 1 and s["fracture"][0]["tip"] == [0.8, 0.05]


@pytest.mark.parametrize("argv", [[], ["nosuchcommand"]])
def test_bad_command_exits_2(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    assert "Traceback" not in capsys.readouterr().err


# ---------------------------------------------------------------- found in review (one line, exit 2 or 0)
def _one_line_error(cap, field):
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {field}") and "Traceback" not in cap.err, cap.err


def test_cancelling_loads_give_zero_solution_not_nan(tmp_path, capsys):
    # +M and -M on one edge of a free plate: the load vector is zero, so u = 0 exactly (no NaN)
    text = PRESSURE_SS.split("[[support]]")[0] + """
[[load]]
kind = "edge_moment"
edge = "left"
value = 1.0
[[load]]
kind = "edge_moment"
edge = "left"
value = -1.0
"""
    code, cap, out, js = solve(tmp_path, capsys, text)
    assert code == 0, cap.err
    s = read_json(js)
    assert s["solver"]["converged"] and s["solver"]["relative_residual"] == 0.0
    with np.load(out) as z:
        assert np.all(z["u"] == 0.0)


def test_unreachable_rtol_is_an_input_error(tmp_path, capsys):
    code, cap, _, js = solve(tmp_path, capsys, PRESSURE_SS, "--set", "solver.rtol=1e-15")
    assert code == 2 and not js.exists()
    _one_line_error(cap, "solver.rtol")


def test_direct_solver_honours_rtol(tmp_path, capsys):
    # at the floor rtol = 1e-13 the direct solve (with one refinement step) must actually reach it,
    # or report not converged: never "converged" with a residual above rtol
    code, cap, _, js = solve(tmp_path, capsys, PRESSURE_SS, "--set", "solver.rtol=1e-13")
    s = read_json(js)["solver"]
    assert s["converged"] == (s["relative_residual"] <= 1e-13)
    assert code == (0 if s["converged"] else 3)


def test_empty_set_key(tmp_path, capsys):
    code = main(["solve", write_scene(tmp_path, PRESSURE_SS), "--set", ".=1", "-q"])
    assert code == 2
    _one_line_error(capsys.readouterr(), "--set")


@pytest.mark.parametrize("field", ["--out", "--json"])
def test_unwritable_output_is_refused_before_the_solve(tmp_path, capsys, field):
    code = main(["solve", write_scene(tmp_path, PRESSURE_SS), field, str(tmp_path), "-q"])  # a directory
    cap = capsys.readouterr()
    assert code == 2
    _one_line_error(cap, field)


def test_out_path_is_honoured_exactly(tmp_path, capsys):
    out = tmp_path / "result.dat"
    assert main(["solve", write_scene(tmp_path, PRESSURE_SS), "--out", str(out), "-q"]) == 0
    assert out.exists() and not (tmp_path / "result.dat.npz").exists()
    with np.load(out) as z:
        assert z["u"].shape[1] == 5


def test_bench_rejects_bad_grid(capsys):
    with pytest.raises(SystemExit) as e:
        main(["bench", "--grids", "0"])
    assert e.value.code == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_thin_plate_warning(tmp_path, capsys):
    # h/dx = 0.05 / 0.2 = 0.25 < pipeline.THIN_WARNING = 0.5: the summary and stderr say the PD Mindlin
    # discretization is not reliable there (validation/thin_plates.py: the EDI K1 misses the model's own
    # energy release rate by 30 % at h/dx = 0.2 on 40 x 40, and has the wrong sign at 0.1)
    code, cap, _, js = solve(tmp_path, capsys, PRESSURE_SS.replace("thickness = 0.5", "thickness = 0.05"))
    assert code in (0, 3)
    assert any(n.startswith("thin plate") for n in read_json(js)["notes"])
    assert "warning: thin plate" in cap.err
    # and a thick one carries no such note
    code, cap, _, js = solve(tmp_path, capsys, PRESSURE_SS)
    assert not any(n.startswith("thin plate") for n in read_json(js)["notes"])


def test_first_run_says_why_it_is_slow(tmp_path, capsys, monkeypatch):
    # issue 17: a fresh install spends its first minute compiling; the command says so (once the kernels
    # are cached it does not)
    from pd_implicit.commands import solve as solve_cmd

    path = tmp_path / "s.toml"
    path.write_text(PRESSURE_SS)
    monkeypatch.setattr(solve_cmd, "kernels_cached", lambda names: False)
    assert main(["solve", str(path)]) == 0
    assert "compiling kernels (first run only) ..." in capsys.readouterr().err      # issue 17's line
    monkeypatch.setattr(solve_cmd, "kernels_cached", lambda names: True)
    assert main(["solve", str(path)]) == 0
    assert "first run" not in capsys.readouterr().err


def test_first_run_check_looks_for_the_kernels_the_run_needs(tmp_path, monkeypatch):
    """The check reads Numba's cache index files of the kernels the path loads: a large plate after small ones
    (its threaded kernels not compiled yet) or ADR after AMG says it compiles; with the files there it does not."""
    from pd_implicit.commands import solve as solve_cmd
    from pd_implicit.linalg import parallel
    from pd_implicit.scene import load_scene_text

    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    small = load_scene_text(PRESSURE_SS)
    big = load_scene_text(PRESSURE_SS, ["discretization.spacing=0.005"])          # more than PARALLEL_MIN_POINTS
    monkeypatch.setattr(parallel, "use_threads", lambda n: n >= parallel.PARALLEL_MIN_POINTS)
    amg = solve_cmd.needed_kernels(small, "amg")
    assert not solve_cmd.kernels_cached(amg)                  # an empty cache
    sub = tmp_path / "work" / "pkg"
    sub.mkdir(parents=True)
    for name in amg:
        (sub / f"{name}-12.py311.nbi").write_text("")
    assert solve_cmd.kernels_cached(amg)
    assert not solve_cmd.kernels_cached(solve_cmd.needed_kernels(big, "amg"))     # threaded ones missing
    assert not solve_cmd.kernels_cached(solve_cmd.needed_kernels(small, "adr"))   # ADR's row sums missing
    # the points counted are the solved ones: the demo's plate (80 x 80 = 6,400 points, at least
    # PARALLEL_MIN_POINTS = 4,000) is solved as its quarter (1,600, serial), so its run needs no threaded kernel
    from pd_implicit.gallery import DEMOS

    demo = load_scene_text(DEMOS["crack"])
    assert demo.nx * demo.ny >= parallel.PARALLEL_MIN_POINTS > demo.nx * demo.ny // 4
    assert solve_cmd.needed_kernels(demo, "amg") == amg
    assert "energy._bond_coefficients" in solve_cmd.needed_kernels(demo, "amg", symmetry=False)


def test_solve_refuses_up_front_when_the_scene_will_not_fit(tmp_path, capsys, monkeypatch):
    """Issue 17: a scene too large for the memory available stops before anything big is allocated, with exit 3
    and one line giving the estimate and the remedy (never an out-of-memory kill). The estimate is
    linalg.memory.PD_SA_BYTES_PER_ENTRY per bond-only entry (measured 9.7 B at 1000^2)."""
    import pd_implicit.linalg.memory as memory

    monkeypatch.setattr(memory, "available_memory_bytes", lambda: 2**14)     # pretend 16 KiB
    code, cap, out, js = solve(tmp_path, capsys, PRESSURE_SS_CRACK, "-q", "--solver", "amg")
    assert code == 3 and "Traceback" not in cap.err
    lines = [ln for ln in cap.err.splitlines() if ln.strip()]
    # refused from the scene alone, before the grid is built
    assert len(lines) == 1 and "GiB" in lines[0] and "symmetry" in lines[0] and "estimated from the scene" in lines[0]
    assert not out.exists()
    # the exact check after discretizing (the scene-level estimate is a lower one) refuses the same way
    import pd_implicit.pipeline as pipeline

    monkeypatch.setattr(pipeline, "_check_scene_fits", lambda *a: None)
    code, cap, out, js = solve(tmp_path, capsys, PRESSURE_SS_CRACK, "-q", "--solver", "amg")
    lines = [ln for ln in cap.err.splitlines() if ln.strip()]
    assert code == 3 and len(lines) == 1 and "amg solve of" in lines[0] and "GiB" in lines[0]
    # the estimate of this scene: 24 B per bond-only entry, K not assembled (matrix-free); with room it runs
    monkeypatch.setattr(memory, "available_memory_bytes", lambda: 8 * 2**30)
    code, cap, out, js = solve(tmp_path, capsys, PRESSURE_SS_CRACK, "-q", "--solver", "amg")
    assert code == 0, cap.err
