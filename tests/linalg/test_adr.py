"""ADR (pd_implicit.linalg.adr) reaches the implicit solution of the same discrete system.

Expected values: the direct (SuperLU) solution of the assembled K, and the a-priori bound that a
residual-based stop implies, computed independently here from a dense eigen-decomposition:
for K_r (the system actually solved: K, or K with the pinned DOFs removed on an unsupported plate)
``||u_adr - u_direct|| <= (||r_adr|| + ||r_direct||) / lambda_min(K_r)``, r = f - K u (exact for SPD K_r).
"""
from __future__ import annotations

import json

import numpy as np
import pytest
import scipy.linalg as sla

from conftest import PRESSURE_SS_CRACK, TENSION_FREE, write_scene
from pd_implicit.linalg.adr import default_maxiter, solve_adr
from pd_implicit.cli import main
from pd_implicit.core.modes import pin_dofs as _pin_dofs
from pd_implicit.pipeline import run
from pd_implicit.scene import load_scene_text
from pd_implicit.errors import SolverError

MOMENT_SS_CRACK = PRESSURE_SS_CRACK.replace('''[[load]]
kind = "pressure"
value = 1.0''', '''[[load]]
kind = "edge_moment"
edge = "top"
value = 1.0
[[load]]
kind = "edge_moment"
edge = "bottom"
value = 1.0''')
assert "edge_moment" in MOMENT_SS_CRACK

# unsupported plate, self-equilibrated tractions, a crack that does not split it (pinned-DOF path)
TRACTION_FREE_CRACK = TENSION_FREE + """
[[crack]]
start = [-0.3, 0.05]
end = [0.3, 0.05]
"""

# supported in plane: rollers on left and bottom, traction on right and top, an inclined crack
TRACTION_SS_CRACK = TENSION_FREE.replace('edge = "left"', 'edge = "top"') + """
[[support]]
edge = "left"
kind = "simply_supported"
[[support]]
edge = "bottom"
kind = "simply_supported"
[[crack]]
start = [-0.35, -0.2]
end = [0.25, 0.15]
"""


# clamped top and bottom (the clamped layers' two-entry ghosts, issue 28), simply supported left and right (their
# corner ghosts compose the two maps), pressure and a central crack
PRESSURE_CLAMPED_CRACK = PRESSURE_SS_CRACK.replace('kind = "simply_supported"', 'kind = "clamped"') + """
[[support]]
edge = "left"
kind = "simply_supported"
[[support]]
edge = "right"
kind = "simply_supported"
"""
assert PRESSURE_CLAMPED_CRACK.count('"clamped"') == 2


@pytest.mark.parametrize("text,symmetry", [(PRESSURE_SS_CRACK, False), (PRESSURE_SS_CRACK, True),
                                           (MOMENT_SS_CRACK, False), (TRACTION_SS_CRACK, False),
                                           (TRACTION_FREE_CRACK, False), (PRESSURE_CLAMPED_CRACK, False),
                                           (PRESSURE_CLAMPED_CRACK, True)],
                         ids=["pressure", "pressure_quarter", "edge_moment", "edge_traction", "edge_traction_free",
                              "pressure_clamped", "pressure_clamped_quarter"])
def test_adr_matches_direct_within_rtol_bound(text, symmetry):
    scene = load_scene_text(text)
    rtol = scene.solver.rtol
    rd = run(scene, method="direct", symmetry=symmetry)
    ra = run(scene, method="adr", symmetry=symmetry)
    assert ra.converged and ra.blocks, [b.result.notes for b in ra.blocks.values()]
    assert bool(rd.symmetry) == symmetry   # the quarter plate (mirror ghosts on the symmetry planes)
    assert np.linalg.norm(ra.u - rd.u) <= 1e-6 * np.linalg.norm(rd.u)
    for name, bd in rd.blocks.items():
        res = ra.blocks[name].result
        assert res.method == "adr" and res.iterations > 10
        K, f = bd.K, bd.f
        ud, ua = bd.result.u, res.u
        keep = np.arange(K.shape[0])
        if bd.rigid_modes_removed:
            keep = np.setdiff1d(keep, _pin_dofs(rd.solve_grid, name))
        # ADR stopped on the matrix-free residual of the system it solved (K_r); in the assembled K it
        # is the same to rounding.  (On the pinned free plate the pipeline reports the residual of the
        # full system, which includes the pin reactions, so it is only checked on the kept rows.)
        nf = np.linalg.norm(f[keep])
        assert np.linalg.norm((f - K @ ua)[keep]) <= rtol * nf * (1 + 1e-6)
        if not bd.rigid_modes_removed:
            assert res.relative_residual <= rtol
        # the bound a residual stop implies (module docstring), with the exact lowest eigenvalue
        Kr = K[keep][:, keep].toarray()
        lam_min = sla.eigvalsh(Kr, subset_by_index=[0, 0])[0]
        assert lam_min > 0
        r_a = np.linalg.norm((f - K @ ua)[keep])
        r_d = np.linalg.norm((f - K @ ud)[keep])
        err = np.linalg.norm(ua - ud)
        assert err <= (r_a + r_d) / lam_min
        # ... and it is a real test: the error is of the size rtol implies, not zero
        assert err > 1e-3 * rtol * np.linalg.norm(ud)
        # the ADR error estimate (adr docstring) is the exact Lam-norm bound ||Lam^-1/2 r|| / om2 with
        # om2 estimated by the damping; check it against the exact om2 (generalized eigenproblem
        # K x = om2 Lam x of the system solved) and against the true Lam-weighted error
        lam = 0.25 * np.abs(Kr).sum(axis=1)
        om2 = sla.eigh(Kr, np.diag(lam), eigvals_only=True, subset_by_index=[0, 0])[0]
        assert abs(res.adr_info["omega_min2"] - om2) <= 0.25 * om2
        sl = np.sqrt(lam)
        nu_lam = np.linalg.norm(sl * ud[keep])
        e_lam = np.linalg.norm(sl * (ua - ud)[keep]) / nu_lam
        bound = (np.linalg.norm((f - K @ ua)[keep] / sl) + np.linalg.norm((f - K @ ud)[keep] / sl)) / (om2 * nu_lam)
        if not bd.rigid_modes_removed:   # (the projection after a pinned solve mixes in other DOFs)
            assert e_lam <= bound
        assert res.adr_info["error_estimate"] >= 0.5 * e_lam


def test_capped_run_reports_not_converged_and_exits_3(tmp_path, capsys):
    path = write_scene(tmp_path, PRESSURE_SS_CRACK)
    out, js = tmp_path / "r.npz", tmp_path / "s.json"
    code = main(["solve", path, "--solver", "adr", "--set", "solver.max_iterations=5",
                 "--out", str(out), "--json", str(js)])
    cap = capsys.readouterr()
    assert code == 3
    assert "Traceback" not in cap.err and "not converged" in cap.err
    with open(js) as fh:
        s = json.load(fh)
    assert s["solver"]["converged"] is False and s["solver"]["method"] == "adr"
    assert s["solver"]["iterations"] == 5
    assert any("iteration cap of 5" in n and "max_iterations" in n for n in s["notes"])
    with np.load(out) as z:
        h = z["residual_history_out_of_plane"]
        assert not z["converged"]
        assert np.all(np.isfinite(z["u"]))
    # residual at steps 0..5; step 0 is u = 0, so the relative residual is exactly 1
    assert h.shape == (6,) and abs(h[0] - 1.0) < 1e-12 and h[-1] < 1.0


def test_history_progress_and_cap_message(capsys):
    scene = load_scene_text(PRESSURE_SS_CRACK)
    rd = run(scene, method="direct")
    b = rd.blocks["out_of_plane"]
    res = solve_adr(b.K, b.f, 1e-6, progress=True, progress_every=1)
    err = capsys.readouterr().err
    assert "adr" in err  # the tqdm bar, forced on (it is off when stderr is not a terminal)
    assert res.converged and len(res.residual_history) == res.iterations + 1
    assert res.residual_history[-1] == res.relative_residual <= 1e-6
    # no bar when not asked and stderr is not a terminal (as under pytest)
    solve_adr(b.K, b.f, 1e-3)
    assert capsys.readouterr().err == ""
    capped = solve_adr(b.K, b.f, 1e-12, maxiter=3)
    assert not capped.converged and capped.iterations == 3
    assert "raise [solver] max_iterations" in capped.notes[0]
    assert default_maxiter(10) == 200_000 and default_maxiter(10**6) == 4 * 10**6


def test_zero_load_and_singular_mass():
    scene = load_scene_text(PRESSURE_SS_CRACK)
    b = run(scene, method="direct").blocks["out_of_plane"]
    r = solve_adr(b.K, np.zeros_like(b.f), 1e-8)
    assert r.converged and r.iterations == 0 and not np.any(r.u)
    lam = np.ones_like(b.f)
    lam[3] = 0.0
    with pytest.raises(SolverError, match="singular"):
        solve_adr(b.K, b.f, 1e-8, mass=lam)
    with pytest.raises(ValueError, match="rtol"):
        solve_adr(b.K, b.f, 0.0)


def test_free_plate_adr_stops_on_the_residual_it_reports(tmp_path, capsys):
    # Found by a new user: a free 1 x 1 plate (h = 0.1, dx = 0.025, crack (-0.15, 0) -> (0.15, 0)) pulled by
    # tension 1 on top and bottom, --solver adr, rtol 1e-9.  ADR integrates the pinned (reduced) system;
    # it used to stop on that system's residual (after 1,859 steps), after which the whole system's
    # residual was 2.4e-9 and the run exited 3.  ADR now counts the pinned rows' residual in its stop
    # test, so the residual it stops on is the one reported, and it is the whole system's (recomputed
    # here from the assembled K).
    from pd_implicit.linalg.result import relative_residual

    text = TENSION_FREE + '\n[[crack]]\nstart = [-0.15, 0.0]\nend = [0.15, 0.0]\n'
    overrides = ["plate.width=1.0", "discretization.spacing=0.025", 'load.0.edge="top"', 'load.1.edge="bottom"',
                 'solver.method="adr"', "solver.rtol=1e-9"]
    # whole plate (the quarter plate has no rigid mode left: the mirror planes hold them)
    r = run(load_scene_text(text, overrides), symmetry=False)
    b = r.blocks["in_plane"]
    res = b.result
    assert b.rigid_modes_removed and res.converged
    assert res.relative_residual <= 1e-9 * (1 + 1e-6)
    assert res.relative_residual == pytest.approx(relative_residual(b.K, res.u, b.f), rel=1e-12)
    # the last residual of ADR's history is the one it stopped on: the whole system's, to round-off
    # (matrix-free against CSR products and the rigid-mode projection)
    assert res.residual_history[-1] <= 1e-9
    assert res.residual_history[-1] == pytest.approx(res.relative_residual, rel=1e-6)
    code = main(["solve", write_scene(tmp_path, text), "-q"] + [a for o in overrides for a in ("--set", o)])
    assert code == 0, capsys.readouterr().err


def test_constraint_rows_count_in_the_stop_test():
    # Independent check on a random 20 x 20 SPD system (A A^T + I: Gerschgorin's bound not attained, so the
    # scheme is strictly stable) whose solution has x_19 = 0: ADR on the leading 19 x 19 block (DOF 19
    # pinned) with row 19 as a constraint row reports the residual of all 20 rows, computed here directly;
    # without the row it reports the 19 x 19 block's alone.
    import scipy.sparse as sp

    n = 20
    A = np.random.default_rng(3).standard_normal((n, n))
    K = A @ A.T / n + np.eye(n)
    x = np.sin(np.arange(n) + 1.0)
    x[-1] = 0.0
    f = K @ x
    m = n - 1
    Kr, Kc, fc = sp.csr_matrix(K[:m, :m]), sp.csr_matrix(K[m:, :m]), f[m:]

    def whole(u):
        return np.linalg.norm(f - K[:, :m] @ u) / np.linalg.norm(f)

    r = solve_adr(Kr, f[:m], 1e-10, constraint_rows=(Kc, fc))
    assert r.converged and r.relative_residual == pytest.approx(whole(r.u), rel=1e-9)
    assert r.relative_residual <= 1e-10
    plain = solve_adr(Kr, f[:m], 1e-6)
    reduced = np.linalg.norm(f[:m] - K[:m, :m] @ plain.u) / np.linalg.norm(f[:m])
    assert plain.relative_residual == pytest.approx(reduced, rel=1e-9)
    assert plain.relative_residual != pytest.approx(whole(plain.u), rel=1e-3)


class _NoAbs:
    """The matrix-free operator without its |K| products: what ADR had before issue 17 (products matrix-free,
    the mass and the pinned rows from the assembled K)."""

    def __init__(self, op):
        self.op, self.shape, self.dtype = op, op.shape, op.dtype

    def matvec(self, x, out=None):
        return self.op.matvec(x, out=out)


def _forbid_K(monkeypatch):
    """Any read of an assembled K (full stencil or bond-only) during what follows fails the test."""
    from pd_implicit.core import system as system_mod

    def no_K(self):
        raise AssertionError("ADR read the assembled K")

    def no_assembly(*a, **k):
        raise AssertionError("ADR assembled a stiffness matrix")

    monkeypatch.setattr(system_mod.BlockSystem, "K", property(no_K))
    monkeypatch.setattr(system_mod, "assemble", no_assembly)


@pytest.mark.parametrize("text,symmetry", [(PRESSURE_SS_CRACK, False), (PRESSURE_SS_CRACK, True),
                                           (TRACTION_FREE_CRACK, False)],
                         ids=["supported", "supported_quarter", "free_pinned"])
def test_adr_never_assembles_K(text, symmetry, tmp_path, monkeypatch):
    """Issue 17: an ADR solve applies K, takes its mass and (free plate) its pinned rows from the matrix-free
    operator; K is never assembled, also not by the post-processing and the outputs (fracture, RESULT.npz,
    SUMMARY.json, the ParaView file and the ADR history).  Expected values: the same solve with the mass and
    the pinned rows from the assembled K (the path before issue 17, an independent computation of them):
    the same bits, so the same steps and fields (one Numba thread, so that the parallel reductions of the
    steps add in one order in both)."""
    import numba

    from pd_implicit.core.system import block_system, discretize
    from pd_implicit.linalg.options import MatrixSystem, SolveOptions
    from pd_implicit.linalg.solve import solve

    scene = load_scene_text(text, ["solver.rtol=1e-8"])
    with monkeypatch.context() as m:
        _forbid_K(m)
        r = run(scene, method="adr", symmetry=symmetry)
        assert r.converged and bool(r.symmetry) == symmetry
        assert all(not b.system.assembled for b in r.blocks.values())
        assert r.nnz > 0                      # counted by the assembler's first pass, no values
        path = write_scene(tmp_path, text)
        args = ["solve", path, "-q", "--solver", "adr", "--set", "solver.rtol=1e-8", "--out", str(tmp_path / "r.npz"),
                "--json", str(tmp_path / "s.json"), "--vtu", str(tmp_path / "r.vtu"), "--adr-history"]
        assert main(args + ([] if symmetry else ["--no-symmetry"])) == 0
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        model = discretize(scene, symmetry=symmetry)
        for block in scene.blocks:
            s = block_system(model, block)
            with monkeypatch.context() as m:
                _forbid_K(m)
                new = solve(s, "adr", SolveOptions(rtol=1e-8))
            old = solve(MatrixSystem(s.K, s.f, nullspace=s.nullspace, pins=s.pins, matrix_free=_NoAbs(s.operator())),
                        "adr", SolveOptions(rtol=1e-8))
            assert new.converged and new.iterations == old.iterations > 10
            assert np.array_equal(new.u, old.u)
            assert new.relative_residual == pytest.approx(old.relative_residual, rel=1e-9)
            assert (s.nullspace is not None) == (text == TRACTION_FREE_CRACK)
    finally:
        numba.set_num_threads(threads)
