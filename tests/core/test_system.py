"""The block-system builder (pd_implicit.core.system): one place builds K, f and what the solvers need,
from the scene's own material.

Expected values: the same objects built by hand from the lower-level functions (PDConstants.of with the
scene's E, nu, k_s (times the shear stabilisation factor); assemble; load_vector; MatrixFreeOperator), compared entry by entry."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from conftest import PRESSURE_SS_CRACK, TENSION_FREE
from pd_implicit.core.constants import PDConstants, shear_scale
from pd_implicit.core.correction import surface_factors
from pd_implicit.core.force import MatrixFreeOperator
from pd_implicit.core.grid import build_grid
from pd_implicit.core.loads import load_vector
from pd_implicit.core.modes import pin_dofs, rigid_modes
from pd_implicit.core.stiffness import assemble
from pd_implicit.core.system import block_system, discretize
from pd_implicit.scene import SHEAR_STABILIZATION, load_scene_text

# a material other than the benchmarks' usual 1e6 / 0.3, so a hard-coded material would show
STEEL = PRESSURE_SS_CRACK.replace("E = 1.0e6", "E = 210.0e3").replace("nu = 0.3", "nu = 0.25\nshear_correction = 0.85")


def test_builder_reads_the_material_from_the_scene():
    sc = load_scene_text(STEEL)
    model = discretize(sc, symmetry=False)
    s = block_system(model, "out_of_plane")
    g = build_grid(sc)
    fac, mu, _ = surface_factors(g)
    # k_s carries the default shear stabilisation h^2 / (h^2 + alpha dx^2) (issue 16)
    c = PDConstants.of(210.0e3, 0.25, 0.5, 3.015 * 0.2, 0.85 * shear_scale(0.5, 0.2, SHEAR_STABILIZATION))
    assert model.consts == c
    K = assemble(g, c, fac, mu, "out_of_plane")
    assert abs(s.K - K).max() == 0.0
    assert np.array_equal(s.f, load_vector(sc, g, "out_of_plane"))
    u = np.random.default_rng(1).standard_normal(K.shape[0])
    np.testing.assert_allclose(s.operator() @ u, MatrixFreeOperator(g, c, fac, mu, "out_of_plane") @ u, rtol=0,
                               atol=1e-12 * np.abs(K @ u).max())
    Kp = assemble(g, c, fac, mu, "out_of_plane", dilatation=False)
    assert abs(s.bond_only(np.float64) - Kp).max() == 0.0
    # the default keeps the values in float32 (it only builds the preconditioner): Kp's rounding, bit for bit
    assert s.bond_only().dtype == np.float32 and np.array_equal(s.bond_only().toarray(), Kp.toarray().astype(np.float32))
    assert s.blocksize == 3 and s.h_over_dx == pytest.approx(2.5) and not s.thin
    assert s.nullspace is None and s.pins is None


def test_lazy_operators_are_built_once_and_replace_drops_them():
    s = block_system(discretize(load_scene_text(PRESSURE_SS_CRACK)), "out_of_plane")
    # nothing built before a solver asks, K included (issue 17: a pd-sa solve applies K matrix-free)
    assert s._bond_only is None and s._operator is None and not s.assembled
    nnz = s.nnz                                                     # counted without assembling
    assert not s.assembled and s.n == s.f.shape[0]
    assert s.bond_only() is s.bond_only() and s.operator() is s.operator() and s.K is s.K
    assert s.assembled and s.K.nnz == nnz                           # the count is the assembly's exactly
    fresh = dataclasses.replace(s)
    assert fresh._bond_only is None and fresh._operator is None and not fresh.assembled


def test_near_nullspace_is_computed_on_each_call_and_not_held():
    # issue 30: the candidates (144 B a point out of plane) are not kept by the system; reference: the function of
    # the grid that computed them before, the same bits
    from pd_implicit.core.modes import near_nullspace

    s = block_system(discretize(load_scene_text(PRESSURE_SS_CRACK)), "out_of_plane")
    ref = near_nullspace(s.grid, "out_of_plane")
    assert np.array_equal(s.near_nullspace, ref) and s.near_nullspace is not s.near_nullspace
    assert not any(isinstance(v, np.ndarray) and v.shape == ref.shape for v in vars(s).values())


def test_pd_sa_solve_does_not_assemble_K():
    """The default AMG engine applies K matrix-free and builds its hierarchy on the bond-only operator: K is
    never assembled, for a supported plate and for a free one (pinned, projected), and the result equals the
    direct solve's (both to rtol 1e-10)."""
    from pd_implicit.linalg.options import SolveOptions
    from pd_implicit.linalg.solve import solve

    for text, block in ((PRESSURE_SS_CRACK, "out_of_plane"), (TENSION_FREE, "in_plane")):
        model = discretize(load_scene_text(text), symmetry=False)
        s = block_system(model, block)
        res = solve(s, "amg", SolveOptions(rtol=1e-10))
        assert res.converged and res.backend.startswith("pd-sa") and not s.assembled, (text, res.backend)
        ref = solve(block_system(model, block), "direct", SolveOptions(rtol=1e-10))
        assert np.abs(res.u - ref.u).max() <= 1e-7 * np.abs(ref.u).max()


def test_pd_sa_frees_the_bond_only_matrix_before_building_the_operator(monkeypatch):
    """Issue 17's memory: a system solved once (``keep_bond_only = False``, as the pipeline's) drops its
    bond-only matrix once pd-sa's hierarchy is built, before the matrix-free operator exists, so the two are
    never held together; the answer is bit for bit the kept system's. By default (another solve may follow)
    the matrix is kept."""
    from pd_implicit.core import system as system_mod
    from pd_implicit.linalg.options import SolveOptions
    from pd_implicit.linalg.solve import solve

    model = discretize(load_scene_text(PRESSURE_SS_CRACK), symmetry=False)
    kept = block_system(model, "out_of_plane")
    ref = solve(kept, "amg", SolveOptions(rtol=1e-10))
    assert kept._bond_only is not None and ref.converged

    once = block_system(model, "out_of_plane")
    once.keep_bond_only = False
    seen = []
    real = system_mod.MatrixFreeOperator

    def spy(*args, **kw):
        seen.append(once._bond_only)
        return real(*args, **kw)

    monkeypatch.setattr(system_mod, "MatrixFreeOperator", spy)
    res = solve(once, "amg", SolveOptions(rtol=1e-10))
    assert seen == [None] and once._bond_only is None and not once.assembled
    assert np.array_equal(res.u, ref.u) and res.iterations == ref.iterations
    assert abs(once.bond_only() - kept.bond_only()).max() == 0.0       # rebuilt when asked for again


def test_free_plate_keeps_one_bond_only_matrix_when_solved_once():
    """A free plate is solved pinned: its pinned bond-only copy is made once, in BSR, and the system's own matrix is
    dropped then when the system is solved once (it held both); the answer is bit for bit the kept system's."""
    from pd_implicit.linalg.options import SolveOptions
    from pd_implicit.linalg.solve import solve

    model = discretize(load_scene_text(TENSION_FREE), symmetry=False)
    kept = block_system(model, "in_plane")
    ref = solve(kept, "amg", SolveOptions(rtol=1e-10))
    assert kept._bond_only is not None and ref.converged and kept.pins is not None
    once = block_system(model, "in_plane")
    once.keep_bond_only = False
    res = solve(once, "amg", SolveOptions(rtol=1e-10))
    assert once._bond_only is None and not once.assembled
    assert np.array_equal(res.u, ref.u) and res.iterations == ref.iterations


def test_symmetric_scene_is_reduced_and_unsupported_one_gets_its_modes():
    model = discretize(load_scene_text(PRESSURE_SS_CRACK))
    assert model.symmetry == ("x", "y") and model.grid.n_real * 4 == model.full.n_real
    assert discretize(load_scene_text(PRESSURE_SS_CRACK), symmetry=False).symmetry == ()
    free = block_system(discretize(load_scene_text(TENSION_FREE), symmetry=False), "in_plane")
    assert free.nullspace.shape == (free.K.shape[0], 3) and free.pins.shape == (3,)
    # K R = 0: the rigid modes are exact zero-energy modes of the assembled block
    assert np.abs(free.K @ free.nullspace).max() < 1e-9 * abs(free.K).max()
    # reduced by its two mirror planes, the free plate has no rigid mode left in plane (the planes hold them)
    red = block_system(discretize(load_scene_text(TENSION_FREE)), "in_plane")
    assert red.model.symmetry == ("x", "y") and red.nullspace is None and red.pins is None
    # and out of plane only w = 1 (w = x, w = y tilt across a plane): one mode, one pin, K R = 0 exactly
    rm = rigid_modes(red.model.grid, "out_of_plane")
    assert rm.shape[1] == 1 and np.array_equal(pin_dofs(red.model.grid, "out_of_plane", rm), [0])
    Kw = block_system(red.model, "out_of_plane").K
    assert np.abs(Kw @ rm).max() < 1e-9 * abs(Kw).max()


def test_capped_shear_leaves_thick_plates_alone_and_scales_thin_ones():
    # issue 16: s = min(1, h^2 / (alpha dx^2)); h/dx = 2.5 here, so the default alpha = 1 changes nothing, bit
    # for bit; at h/dx = 0.25 the shear constant is (h/dx)^2 = 1/16 of the unscaled one (closed form of s)
    def consts(thickness, alpha):
        sc = load_scene_text(PRESSURE_SS_CRACK, [f"plate.thickness={thickness}",
                                                 f"discretization.shear_stabilization={alpha}"])
        return discretize(sc).consts

    assert consts(0.5, 1.0) == consts(0.5, 0.0)
    thin, raw = consts(0.05, 1.0), consts(0.05, 0.0)
    assert thin.C_s == pytest.approx(raw.C_s * (0.05 / 0.2) ** 2, rel=1e-14)
    assert (thin.a_b, thin.b_b, thin.d) == (raw.a_b, raw.b_b, raw.d)     # only the shear term is scaled
    assert shear_scale(0.1, 0.2, 0.0) == 1.0 and shear_scale(0.3, 0.2, 1.0) == 1.0
