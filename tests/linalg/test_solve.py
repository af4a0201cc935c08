"""Solver layer: direct/AMG agreement, AMG convergence factor, auto fallback, memory refusal."""
from __future__ import annotations

import numpy as np
import pytest

import pd_implicit.linalg.memory as memory
import pd_implicit.linalg.solve as policy
from pd_implicit.errors import SolverError
from pd_implicit.linalg import direct
from pd_implicit.linalg.amg import amg_smoothing_for, solve_amg
from pd_implicit.linalg.options import MatrixSystem, SolveOptions
from pd_implicit.linalg.result import relative_residual, rounding_floor
from pd_implicit.linalg.solve import solve
from pd_implicit.core.correction import surface_factors
from pd_implicit.core.grid import build_grid
from pd_implicit.core.loads import load_vector
from pd_implicit.core.modes import near_nullspace, rigid_modes
from pd_implicit.core.constants import PDConstants
from pd_implicit.core.stiffness import assemble
from pd_implicit.scene import load_scene_text

from pd_implicit.gallery import central_crack  # the seed's central crack under pressure (2 x 2 mm)


def system(n=40, h=0.5, second_order_shear=True):
    sc = load_scene_text(central_crack(spacing=2.0 / n, thickness=h))
    g = build_grid(sc)
    fac, mu, _ = surface_factors(g)
    c = PDConstants.of(1e6, 0.3, h, g.delta, second_difference=1.0 / 12.0 if second_order_shear else 0.0)
    K = assemble(g, c, fac, mu, "out_of_plane")
    Kp = assemble(g, c, fac, mu, "out_of_plane", dilatation=False)
    return g, K, Kp, load_vector(sc, g, "out_of_plane")


@pytest.fixture(scope="module")
def sys40():
    return system()


BACKENDS = [pytest.param("superlu"),
            pytest.param("pardiso", marks=pytest.mark.skipif(not direct.pardiso_available(),
                                                             reason="PyPardiso not installed"))]


@pytest.fixture
def small_direct_limit(monkeypatch):
    """auto's size threshold below the 4,800-DOF test systems, so that they exercise the AMG branch."""
    monkeypatch.setattr(policy, "AUTO_DIRECT_MAX_DOFS", {"superlu": 1000, "pardiso": 1000})


@pytest.mark.parametrize("engine, max_factor", [("pd-sa", 0.35), ("pyamg-sa", 0.15)])
def test_amg_matches_direct_and_converges_fast(sys40, engine, max_factor):
    g, K, Kp, f = sys40
    rd = solve(MatrixSystem(K, f), "direct", SolveOptions(rtol=1e-10))
    ra = solve(MatrixSystem(K, f, near_nullspace=near_nullspace(g, "out_of_plane"),
               blocksize=3, bond_only_matrix=Kp), "amg", SolveOptions(rtol=1e-10, amg_engine=engine))
    assert rd.converged and ra.converged and ra.backend == engine
    assert ra.relative_residual <= 1e-10
    # K is SPD with cond(K) << 1e4 here, so a 1e-10 residual bounds the relative error well below 1e-6
    assert np.linalg.norm(ra.u - rd.u) / np.linalg.norm(rd.u) < 1e-6
    # PyAMG-style check on the residual history: the mean convergence factor of CG + SA on this thick
    # plate (h/dx = 10) is small (measured: pd-sa 0.26, 18 iterations, whose cycle costs two K products;
    # pyamg-sa 0.070, 9 iterations, with four Gauss-Seidel sweeps); unpreconditioned CG measures 0.92
    hist = np.asarray(ra.residual_history)
    factor = (hist[-1] / hist[0]) ** (1.0 / (len(hist) - 1))
    assert factor < max_factor, factor


def test_kirchhoff_modes_are_low_energy_and_rigid_modes_null():
    # unsupported plate: K annihilates the rigid modes (model-notes section 6); the quadratic Kirchhoff
    # modes carry no shear strain, only bending: their energy scales like h^3, not h
    txt = central_crack(spacing=0.2, thickness=0.1).replace('[[support]]\nedge = "bottom"\nkind = "simply_supported"\n', "")
    txt = txt.replace('[[support]]\nedge = "top"\nkind = "simply_supported"\n', "")
    txt = txt.replace('kind = "pressure"\nvalue = 1.0', 'kind = "edge_moment"\nedge = "top"\nvalue = 1.0\n'
                      '[[load]]\nkind = "edge_moment"\nedge = "bottom"\nvalue = 1.0')
    energies = []
    for h in (0.1, 0.01):
        sc = load_scene_text(txt.replace("thickness = 0.1", f"thickness = {h!r}"))
        g = build_grid(sc)
        fac, mu, _ = surface_factors(g)
        K = assemble(g, PDConstants.of(1e6, 0.3, h, g.delta), fac, mu, "out_of_plane")
        R = rigid_modes(g, "out_of_plane")
        assert np.abs(K @ R).max() < 1e-9 * abs(K).max()
        N = near_nullspace(g, "out_of_plane")[:, 3:]
        energies.append(np.einsum("ij,ij->j", N, K @ N))
    ratio = np.asarray(energies[0]) / np.asarray(energies[1])
    assert np.allclose(ratio, 1000.0, rtol=1e-6), ratio   # (0.1 / 0.01)^3: pure bending


@pytest.mark.parametrize("backend", BACKENDS)
def test_auto_falls_back_to_direct_when_amg_stalls(sys40, small_direct_limit, backend):
    g, K, Kp, f = sys40
    r = solve(MatrixSystem(K, f, near_nullspace=near_nullspace(g, "out_of_plane"),
              blocksize=3, bond_only_matrix=Kp), "auto",
              SolveOptions(rtol=1e-10, max_iterations=1, direct_backend=backend))
    assert r.method == "direct" and r.converged and r.backend == backend
    assert any("fell back to direct" in n for n in r.notes)


def test_amg_cap_reports_not_converged(sys40):
    g, K, Kp, f = sys40
    r = solve(MatrixSystem(K, f, near_nullspace=near_nullspace(g, "out_of_plane"),
              blocksize=3, bond_only_matrix=Kp), "amg", SolveOptions(rtol=1e-12, max_iterations=2))
    assert not r.converged and r.relative_residual > 1e-12


@pytest.mark.parametrize("backend", BACKENDS)
def test_direct_refuses_when_memory_would_not_suffice(sys40, monkeypatch, backend):
    g, K, Kp, f = sys40
    monkeypatch.setattr(memory, "available_memory_bytes", lambda: 10 * 2**20)   # pretend 10 MiB
    with pytest.raises(SolverError, match=f"direct \\({backend}\\) factorization .* would need about"):
        solve(MatrixSystem(K, f), "direct", SolveOptions(rtol=1e-8, direct_backend=backend))
    # auto: the factorization does not fit, so AMG runs; it stalls (cap 1) and the refused fallback is
    # reported, not attempted
    r = solve(MatrixSystem(K, f, near_nullspace=near_nullspace(g, "out_of_plane"),
              blocksize=3, bond_only_matrix=Kp), "auto",
              SolveOptions(rtol=1e-10, max_iterations=1, direct_backend=backend))
    assert r.method == "amg" and not r.converged and any("no direct fallback" in n for n in r.notes)


@pytest.mark.skipif(not direct.pardiso_available(), reason="PyPardiso not installed")
def test_pardiso_checks_its_own_memory_report_after_the_analysis(sys40, monkeypatch):
    # The rough estimate passes, then PARDISO's analysis reports the real need: a budget just below it
    # must refuse before the numerical factorization.
    g, K, Kp, f = sys40
    fac = direct._Pardiso(K, None)
    need = fac.bytes
    fac.free()
    assert 0.2 * direct.estimate_direct_bytes(K, "pardiso") < need < 5 * direct.estimate_direct_bytes(K, "pardiso")
    with pytest.raises(SolverError, match="would need about"):
        direct._Pardiso(K, 0.9 * need)


@pytest.mark.parametrize("backend", BACKENDS)
def test_direct_backends_agree_and_report_themselves(sys40, backend):
    # Independent computation: SuperLU and PARDISO factorize the same K; each solution's true residual
    # is below rtol, and the two agree to what that residual implies (condition number ~ 1e4 here).
    g, K, Kp, f = sys40
    r = solve(MatrixSystem(K, f), "direct", SolveOptions(rtol=1e-10, direct_backend=backend))
    ref = solve(MatrixSystem(K, f), "direct", SolveOptions(rtol=1e-10, direct_backend="superlu"))
    assert r.converged and r.backend == backend and r.summary()["backend"] == backend
    assert np.abs(r.u - ref.u).max() < 1e-8 * np.abs(ref.u).max()


def test_auto_backend_falls_back_to_superlu_without_pardiso(monkeypatch):
    monkeypatch.setattr(direct, "pardiso_available", lambda: False)
    assert direct.resolve_direct_backend("auto") == "superlu"
    with pytest.raises(SolverError, match="not installed"):
        direct.resolve_direct_backend("pardiso")


@pytest.mark.parametrize("backend", BACKENDS)
def test_direct_singular_is_an_error(backend):
    import scipy.sparse as sp

    K = sp.csr_matrix(np.array([[1.0, 1.0], [1.0, 1.0]]))
    with pytest.raises(SolverError, match="singular"):
        direct.solve_direct(K, np.array([1.0, 0.0]), 1e-8, check_memory=False, backend=backend)


@pytest.mark.parametrize("backend", BACKENDS)
def test_auto_prefers_direct_for_large_thin_plates(small_direct_limit, backend, monkeypatch):
    # thin = h < dx: above AUTO_THIN_DIRECT_MIN_DOFS auto factorizes with PARDISO when it fits in memory
    # (measured crossover, docs/performance.md), never with SuperLU (> 10 min where pd-sa takes seconds on the
    # seed's plate at h/dx = 0.8, issue 16); the limit is lowered here so that the 4,800-DOF system is "large"
    g, K, Kp, f = system(n=40, h=0.01)    # dx = 0.05, h/dx = 0.2
    thin = MatrixSystem(K, f, near_nullspace=near_nullspace(g, "out_of_plane"), blocksize=3, bond_only_matrix=Kp,
                        thin=True)
    options = SolveOptions(rtol=1e-8, direct_backend=backend)
    r = solve(thin, "auto", options)
    assert r.method == "amg" and r.converged          # below the limit: AMG (faster there)
    monkeypatch.setattr(policy, "AUTO_THIN_DIRECT_MIN_DOFS", {"pardiso": 4_000, "superlu": None})
    r = solve(thin, "auto", options)
    if backend == "pardiso":
        assert r.method == "direct" and any("thin plate" in n for n in r.notes)
    else:
        assert r.method == "amg" and r.converged and not any("thin plate" in n for n in r.notes)
    r = solve(MatrixSystem(K, f, near_nullspace=near_nullspace(g, "out_of_plane"),
              blocksize=3, bond_only_matrix=Kp, thin=False), "auto",
              SolveOptions(rtol=1e-8, max_iterations=5, direct_backend=backend))
    assert r.method in ("amg", "direct") and not any("thin plate" in n for n in r.notes)


def test_amg_failure_on_a_very_thin_plate_is_never_reported_as_converged():
    # h/dx = 0.05 with a 5-iteration cap: whatever AMG returns, the true residual decides, so the result
    # is marked not converged rather than handed back as fine (docs/stability.md: on 160 x 160 at
    # h/dx = 0.2 CG + SA does stall)
    g, K, Kp, f = system(n=40, h=0.0025)
    r = solve(MatrixSystem(K, f, near_nullspace=near_nullspace(g, "out_of_plane"),
              blocksize=3, bond_only_matrix=Kp), "amg", SolveOptions(rtol=1e-8, max_iterations=5))
    assert not r.converged and r.relative_residual > 1e-8
    assert r.relative_residual == pytest.approx(relative_residual(K, r.u, f), rel=1e-12)


@pytest.mark.parametrize("engine, h_over_dx, max_its, max_factor, second", [
    # measured on this 40 x 40 plate (4,800 DOFs), rtol 1e-8, the shear unscaled (no cap: the stress test; the
    # default cap keeps every plate at the h/dx = 1 row), second-order shear strain (2026-12-25): pd-sa 19 / 55 / 122
    # iterations (convergence factors 0.37 / 0.71 / 0.85) at h/dx = 1 / 0.2 / 0.05; pyamg-sa (Jacobi degree 2 with
    # candidate improvement) 13 / 47 (0.24 / 0.67), and at 0.05 no convergence in 300 iterations (0.96), so that
    # row is the trapezoid strain's K (the earlier model: 41 iterations, 0.63; docs/stability.md).  The trapezoid K
    # took pd-sa 16 / 49 / 83 and pyamg-sa 10 / 27 / 41.  The bounds leave ~20 % for platform and thread-count
    # differences in rounding; the energy-smoothed PyAMG hierarchy used before did not converge within 300
    # iterations on 80 x 80 at h/dx = 0.2, and on 160 x 160 at h/dx <= 0.5 only pd-sa converges (docs/stability.md).
    ("pd-sa", 1.0, 23, 0.45, True), ("pd-sa", 0.2, 66, 0.8, True), ("pd-sa", 0.05, 146, 0.9, True),
    ("pyamg-sa", 1.0, 16, 0.3, True), ("pyamg-sa", 0.2, 56, 0.72, True), ("pyamg-sa", 0.05, 60, 0.7, False)])
def test_amg_stays_robust_for_thin_plates(engine, h_over_dx, max_its, max_factor, second):
    g, K, Kp, f = system(n=40, h=h_over_dx * 0.05, second_order_shear=second)
    r = solve_amg(K, f, 1e-8, B=near_nullspace(g, "out_of_plane"), blocksize=3, precond_operator=Kp,
                          maxiter=300, engine=engine, h_over_dx=h_over_dx)
    assert r.backend == engine
    assert r.converged and r.relative_residual <= 1e-8 and r.iterations <= max_its
    hist = np.asarray(r.residual_history)
    assert (hist[-1] / hist[0]) ** (1.0 / (len(hist) - 1)) < max_factor


def test_near_cut_ligament_solves_with_every_method():
    # 2a/W = 0.95 leaves a ligament of 0.05 mm = 1 spacing on each side: still one piece, held by the
    # simply supported edges; AMG must agree with the direct solve (as rtol implies, cond(K) < 1e4 here)
    sc = load_scene_text(central_crack(spacing=0.05, crack_ratio=0.95))
    g = build_grid(sc)
    from pd_implicit.core.modes import check_held

    check_held(sc, g, sc.blocks)          # not cut loose
    fac, mu, _ = surface_factors(g)
    c = PDConstants.of(1e6, 0.3, 0.5, g.delta)
    K = assemble(g, c, fac, mu, "out_of_plane")
    Kp = assemble(g, c, fac, mu, "out_of_plane", dilatation=False)
    f = load_vector(sc, g, "out_of_plane")
    rd = solve(MatrixSystem(K, f), "direct", SolveOptions(rtol=1e-10))
    ra = solve(MatrixSystem(K, f, near_nullspace=near_nullspace(g, "out_of_plane"),
               blocksize=3, bond_only_matrix=Kp), "amg", SolveOptions(rtol=1e-10))
    assert rd.converged and ra.converged
    assert np.linalg.norm(ra.u - rd.u) / np.linalg.norm(rd.u) < 1e-6


def test_cg_drift_is_corrected_not_restarted():
    # Measured (validation/speed_accuracy.py, quarter plate of the seed's scene at dx = 0.00625, W/2h = 10):
    # CG's recurrence residual reaches 5.8e-11 < rtol = 1e-10 while the true one is 3.3e-10 (the residual
    # gap of finite-precision CG: a correction solve only reaches 3.0e-10 here); restarting pyamg's cg from
    # that iterate diverged to 1e62.  Required: a finite answer no worse than the first CG's, its true
    # residual reported, and converged only if that meets rtol.
    from pd_implicit.core.symmetry import detect

    sc = load_scene_text(central_crack(spacing=0.00625, thickness=0.1))
    full = build_grid(sc)
    g = build_grid(sc, symmetry=detect(sc, full))
    fac, mu, _ = surface_factors(g)
    c = PDConstants.of(1e6, 0.3, 0.1, g.delta)
    K = assemble(g, c, fac, mu, "out_of_plane")
    Kp = assemble(g, c, fac, mu, "out_of_plane", dilatation=False)
    f = load_vector(sc, g, "out_of_plane")
    r = solve(MatrixSystem(K, f, near_nullspace=near_nullspace(g, "out_of_plane"),
              blocksize=3, bond_only_matrix=Kp), "amg", SolveOptions(rtol=1e-10))
    assert np.all(np.isfinite(r.u))
    assert r.relative_residual == pytest.approx(relative_residual(K, r.u, f), rel=1e-12)
    assert r.relative_residual < 3.4e-10                  # no worse than the first CG (3.3e-10)
    # that residual gap is rounding: the system's floor 4 eps || |K||u| || / ||f|| is 2.9e-9 here, so the
    # answer is accepted at the floor, and says so; it is never called converged above both
    floor = rounding_floor(K, r.u, f)
    assert r.converged == (r.relative_residual <= max(1e-10, floor))
    assert r.converged and (r.relative_residual <= 1e-10 or any("rounding floor" in n for n in r.notes))


@pytest.mark.parametrize("backend", BACKENDS)
def test_direct_accepts_a_thin_plate_at_its_rounding_floor_and_says_so(backend):
    # h/dx = 0.05: the relative residual cannot be certified below 4 eps || |K||u| || / ||f|| (measured
    # 2.3e-7 at 80 x 80); asking for 1e-12 ends at the floor, accepted with a note, never silently.
    g, K, Kp, f = system(n=40, h=0.0025)
    r = solve(MatrixSystem(K, f), "direct", SolveOptions(rtol=1e-12, direct_backend=backend))
    floor = 4 * np.finfo(float).eps * np.linalg.norm(abs(K) @ np.abs(r.u)) / np.linalg.norm(f)
    assert r.relative_residual > 1e-12                       # rtol itself is out of reach
    assert r.converged and r.tolerance == pytest.approx(floor, rel=1e-12)
    assert r.relative_residual <= floor
    assert any("rounding floor" in n for n in r.notes)
    # a thick plate reaches the rtol asked for, and no floor is invoked
    g, K, Kp, f = system(n=16)
    r = solve(MatrixSystem(K, f), "direct", SolveOptions(rtol=1e-12, direct_backend=backend))
    assert r.converged and r.relative_residual <= 1e-12 and r.tolerance == 1e-12 and not r.notes


def test_amg_accepts_a_lazily_built_preconditioner_operator(sys40):
    g, K, Kp, f = sys40
    B = near_nullspace(g, "out_of_plane")
    a = solve(MatrixSystem(K, f, near_nullspace=B, blocksize=3, bond_only_matrix=Kp),
              "amg", SolveOptions(rtol=1e-10))
    b = solve(MatrixSystem(K, f, near_nullspace=B, blocksize=3, bond_only_matrix=lambda: Kp),
              "amg", SolveOptions(rtol=1e-10))
    # (PyAMG's setup is not bitwise reproducible run to run; the answers agree to what rtol implies)
    assert a.iterations == b.iterations and np.abs(a.u - b.u).max() < 1e-8 * np.abs(a.u).max()


def test_amg_without_candidates_falls_back_to_pyamg_and_a_system_property_is_a_getter(sys40):
    # solve_amg's documented fallback: pd-sa needs B, so a system with none goes to PyAMG's engine; a BlockSystem
    # (whose near_nullspace is a property, issue 30) hands solve_amg a getter, a MatrixSystem its stored value
    from pd_implicit.linalg.solve import _candidates

    g, K, Kp, f = sys40
    r = solve(MatrixSystem(K, f, near_nullspace=None, blocksize=3, bond_only_matrix=Kp), "amg",
              SolveOptions(rtol=1e-8))
    assert r.converged and r.backend == "pyamg-sa"
    B = near_nullspace(g, "out_of_plane")
    assert _candidates(MatrixSystem(K, f, near_nullspace=B)) is B

    class Lazy:
        near_nullspace = property(lambda self: B)

    assert callable(_candidates(Lazy())) and _candidates(Lazy())() is B


def test_prolongation_smoothing_follows_thickness(sys40):
    # pyamg-sa: energy smoothing for h/dx >= 2 (faster on thick plates), Jacobi below and when h/dx is unknown
    assert amg_smoothing_for(10.0) == "energy" and amg_smoothing_for(2.0) == "energy"
    assert amg_smoothing_for(1.0) == "jacobi" and amg_smoothing_for(None) == "jacobi"
    # both pyamg-sa hierarchies converge fast on the thick 40 x 40 plate (h/dx = 10; measured 7 iterations
    # with Jacobi, 10 with energy smoothing)
    g, K, Kp, f = sys40
    for hd in (10.0, None):
        r = solve(MatrixSystem(K, f, near_nullspace=near_nullspace(g, "out_of_plane"),
                  blocksize=3, bond_only_matrix=Kp, h_over_dx=hd), "amg",
                  SolveOptions(rtol=1e-8, amg_engine="pyamg-sa"))
        assert r.converged and r.iterations <= 12 and r.backend == "pyamg-sa"


def test_pipeline_amg_runs_matrix_free_and_matches_direct():
    # the pipeline hands AMG the matrix-free K u (pd_implicit.core.force); its answer must be the direct one
    # to what rtol implies (SPD, cond(K) << 1e4 on this 20 x 20 plate)
    from pd_implicit.pipeline import run

    sc = load_scene_text(central_crack(spacing=0.1, thickness=0.5, rtol=1e-10))
    ra = run(sc, method="amg", symmetry=False, fracture=False)
    rd = run(sc, method="direct", symmetry=False, fracture=False)
    res = ra.blocks["out_of_plane"].result
    assert res.converged and res.backend == "pd-sa (matrix-free)" and res.summary()["backend"] == res.backend
    assert np.linalg.norm(ra.u - rd.u) / np.linalg.norm(rd.u) < 1e-6


def test_free_plate_pins_keep_whole_blocks_for_pd_sa():
    # an unsupported plate under self-equilibrated tractions is pinned at 3 DOFs; AMG solves the pinned
    # system at full size (identity rows), so the multigrid keeps its nodal blocks and runs matrix-free,
    # and the answer (rigid modes projected out) is the direct solve's
    from pd_implicit.pipeline import run
    from pd_implicit.gallery import tension_crack

    sc = load_scene_text(tension_crack(spacing=0.1))
    ra = run(sc, method="amg", symmetry=False, fracture=False)
    rd = run(sc, method="direct", symmetry=False, fracture=False)
    res = ra.blocks["in_plane"].result
    assert ra.blocks["in_plane"].rigid_modes_removed and res.converged
    assert res.backend == "pd-sa (matrix-free)"
    assert np.linalg.norm(ra.u - rd.u) / np.linalg.norm(rd.u) < 1e-6


def test_choose_method_is_a_pure_policy(monkeypatch):
    # auto's policy depends on the size, thinness and the memory budget only (no solve is run): sparse
    # identities of the sizes that matter stand in for K
    import scipy.sparse as sp

    from pd_implicit.linalg.solve import choose_method

    def sys_(n, thin=False):
        return MatrixSystem(sp.identity(n, format="csr"), np.ones(n), thin=thin)

    small, big = policy.AUTO_DIRECT_MAX_DOFS["superlu"], policy.AUTO_THIN_DIRECT_MIN_DOFS["pardiso"] + 1
    opts = SolveOptions(direct_backend="superlu")
    assert choose_method(sys_(small), opts) == ("direct", None)
    assert choose_method(sys_(small + 1), opts) == ("amg", None)
    # a large thin system: SuperLU never (issue 16), PARDISO when installed
    assert choose_method(sys_(big, thin=True), opts) == ("amg", None)
    monkeypatch.setattr(direct, "pardiso_available", lambda: True)
    method, note = choose_method(sys_(big, thin=True), SolveOptions(direct_backend="pardiso"))
    assert method == "direct" and "thin plate" in note and "pardiso" in note
    assert choose_method(sys_(big, thin=False), opts) == ("amg", None)
    monkeypatch.setattr(memory, "available_memory_bytes", lambda: 2**20)   # nothing fits: AMG
    assert choose_method(sys_(small), opts) == ("amg", None)
    assert choose_method(sys_(big, thin=True), SolveOptions(direct_backend="pardiso")) == ("amg", None)


def test_pinned_solve_is_refined_until_the_whole_system_meets_rtol(monkeypatch):
    """A free plate's pins carry the sum of the free rows' residual; when the whole system's residual after the
    pinned solve is above rtol, correction solves bring it below (found on a 119,052-DOF free quarter plate in
    bending: 2.9e-8 at rtol 1e-8). Forced here on a small plate by solving the pinned system only to 10 rtol
    (PIN_RTOL_FACTOR = 0.1): the first pass cannot meet rtol, one correction (another 10 rtol of its residual)
    can."""
    from pd_implicit.core.system import block_system, discretize
    from pd_implicit.gallery import bending_hole_plate

    monkeypatch.setattr(policy, "PIN_RTOL_FACTOR", 0.1)
    model = discretize(load_scene_text(bending_hole_plate(spacing=0.25, thickness=0.1, width=10.0)))
    system = block_system(model, "out_of_plane")
    assert system.nullspace is not None and system.nullspace.shape[1] == 1     # the quarter plate keeps w = 1
    res = solve(system, "amg", SolveOptions(rtol=1e-6))
    refined = [n for n in res.notes if n.startswith("pinned solve refined")]
    assert 1 <= len(refined) <= policy.PIN_REFINEMENTS
    assert res.converged and res.relative_residual <= 1e-6
    assert res.relative_residual == pytest.approx(relative_residual(system.K, res.u, system.f), rel=1e-12)
    # without the refinement the same solve ends above rtol
    monkeypatch.setattr(policy, "PIN_REFINEMENTS", 0)
    raw = solve(system, "amg", SolveOptions(rtol=1e-6))
    assert raw.relative_residual > 1e-6


def test_cg_progress_line_after_a_few_seconds(monkeypatch):
    """Issue 17: a pd-sa solve that runs longer than PROGRESS_AFTER_S writes one line on stderr, rewritten in
    place: ``cg: iteration k, relative residual r (t s)``, ended by a newline; a short one writes nothing."""
    import io

    import pd_implicit.linalg.amg as amg

    out = io.StringIO()
    bar = amg.CGProgress(True, stream=out)
    bar(1, 0.5)
    bar.close()
    assert out.getvalue() == ""                      # not yet PROGRESS_AFTER_S
    monkeypatch.setattr(amg, "PROGRESS_AFTER_S", 0.0)
    bar = amg.CGProgress(True, stream=out)
    for k, r in ((1, 0.5), (2, 0.01)):
        bar(k, r)
    bar.close()
    text = out.getvalue()
    assert text.startswith("\rcg: iteration 1, relative residual 5.00e-01") and text.endswith("\n")
    assert "\rcg: iteration 2, relative residual 1.00e-02" in text and text.count("\n") == 1
    assert not amg.CGProgress(None, stream=io.StringIO()).on          # not a terminal: off by default


def test_pd_sa_rounding_floor_is_matrix_free():
    # issue 17: a pd-sa solve that misses rtol on a thin plate (h/dx = 0.05) is accepted at its rounding floor
    # 4 eps || |K||u| || / ||f|| computed from the matrix-free |K| product, without assembling K; expected
    # value: the floor of the assembled K (an independent computation, SciPy's abs(K) @ |u|), the same bits
    from pd_implicit.linalg.result import rounding_floor
    from pd_implicit.pipeline import run

    sc = load_scene_text(central_crack(spacing=0.05, thickness=0.0025, rtol=1e-12))
    b = run(sc, method="amg", symmetry=False, fracture=False).blocks["out_of_plane"]
    res = b.result
    assert res.relative_residual > 1e-12 and res.converged and any("rounding floor" in n for n in res.notes)
    assert not b.system.assembled
    assert res.tolerance == rounding_floor(b.system.K, res.u, b.f)


@pytest.mark.parametrize("h", [0.5, 0.1])
def test_pd_sa_smoothing_with_the_trapezoid_operator(h, monkeypatch):
    # The second-order K's V-cycle smooths with the trapezoid strain's operator (op.smoother()): CG still solves K
    # (expected: the direct solution of the assembled K, to the solve's tolerance), in the iterations that smoothing
    # with K itself takes, +1 (measured on this 40 x 40 plate at rtol 1e-10, 2026-12-25: 18 and 18 at h/dx = 10,
    # 15 against 14 at h/dx = 2)
    from pd_implicit.core.force import MatrixFreeOperator

    sc = load_scene_text(central_crack(spacing=0.05, thickness=h))
    g = build_grid(sc)
    fac, mu, _ = surface_factors(g)
    c = PDConstants.of(1e6, 0.3, h, g.delta)
    assert c.second_order_shear
    K = assemble(g, c, fac, mu, "out_of_plane")
    Kp = assemble(g, c, fac, mu, "out_of_plane", dilatation=False)
    f = load_vector(sc, g, "out_of_plane")
    u_ref = direct.solve_direct(K, f, 1e-12, backend="superlu").u
    its = {}
    for own in (False, True):
        op = MatrixFreeOperator(g, c, fac, mu, "out_of_plane")
        if own:
            monkeypatch.setattr(op, "smoother", lambda: op)
        r = solve_amg(K, f, 1e-10, B=near_nullspace(g, "out_of_plane"), blocksize=3, precond_operator=Kp,
                      operator=op, engine="pd-sa")
        assert r.converged and r.relative_residual <= 1e-10
        assert relative_residual(K, r.u, f) <= 2e-10     # the assembled K's residual (rounding differs at 1e-11)
        assert np.linalg.norm(r.u - u_ref) <= 1e-8 * np.linalg.norm(u_ref)
        its[own] = r.iterations
    assert its[False] <= its[True] + 1, its
