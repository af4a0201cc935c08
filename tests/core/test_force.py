"""The matrix-free internal force equals the assembled Hessian times u (same energy, same P).

Expected values: the assembled K of ``pd_implicit.core.stiffness`` (itself checked against an independent
NumPy energy in test_operator.py).  Both are exact for this quadratic energy, so K u and the
matrix-free gradient agree to rounding: the brief asks for 1e-12 relative on random u.
"""
from __future__ import annotations

import numpy as np
import pytest

from pd_implicit.core.correction import surface_factors
from pd_implicit.core.grid import build_grid
from pd_implicit.core.force import MatrixFreeOperator, internal_force
from pd_implicit.linalg.constraints import ReducedOperator
from pd_implicit.linalg.operators import abs_rowsum
from pd_implicit.core.constants import PDConstants
from pd_implicit.core.stiffness import assemble
from pd_implicit.scene import load_scene_text
from pd_implicit.gallery import central_crack

# A 10 x 8 plate with every kind of edge (clamped left, simply supported bottom and top, free right),
# an interior crack off the grid lines and an edge crack from the free edge: exercises mirrored and fixed
# ghosts, corner ghosts, cut bonds and truncated families.
MIXED = """
[plate]
width = 1.0
length = 0.8
thickness = 0.1
[material]
E = 1.0e6
nu = 0.3
[discretization]
spacing = 0.1
[[crack]]
start = [-0.25, 0.03]
end = [0.21, 0.03]
[[crack]]
start = [0.6, -0.17]
end = [0.3, -0.17]
[[support]]
edge = "left"
kind = "clamped"
[[support]]
edge = "bottom"
kind = "simply_supported"
[[support]]
edge = "top"
kind = "simply_supported"
[[load]]
kind = "pressure"
value = 1.0
"""

FREE = """
[plate]
width = 0.6
length = 0.5
thickness = 0.2
[material]
E = 2.0e5
nu = 0.25
[discretization]
spacing = 0.1
[[load]]
kind = "edge_moment"
edge = "left"
value = 1.0
[[load]]
kind = "edge_moment"
edge = "right"
value = 1.0
"""


def _setup(text, scheme="point", enabled=True):
    scene = load_scene_text(text)
    grid = build_grid(scene)
    fac, mu, _ = surface_factors(grid, scheme=scheme, enabled=enabled)
    consts = PDConstants.of(scene.material.E, scene.material.nu, scene.plate.thickness, grid.delta)
    return grid, consts, fac, mu


@pytest.mark.parametrize("text", [MIXED, FREE], ids=["mixed_edges_cracks", "free_plate"])
@pytest.mark.parametrize("scheme", ["point", "paper", "moments", "none"])
@pytest.mark.parametrize("block", ["in_plane", "out_of_plane"])
def test_matrix_free_equals_K_times_u(text, scheme, block):
    grid, consts, fac, mu = _setup(text, scheme if scheme != "none" else "point", enabled=scheme != "none")
    K = assemble(grid, consts, fac, mu, block)
    op = MatrixFreeOperator(grid, consts, fac, mu, block)
    rng = np.random.default_rng(7)
    for _ in range(3):
        u = rng.standard_normal(K.shape[0])
        ref = K @ u
        got = op.matvec(u)
        assert np.linalg.norm(got - ref) <= 1e-12 * np.linalg.norm(ref)
    # 2-D input keeps its shape; the one-shot wrapper gives the same
    u2 = u.reshape(grid.n_real, -1)
    assert op.matvec(u2).shape == u2.shape
    np.testing.assert_array_equal(internal_force(grid, consts, fac, mu, block, u), op.matvec(u))


def test_mu_zero_asymmetry_matters():
    # With point factors (mu = 0) the factor of bond k-j differs between k's and j's energy near edges.
    # A kernel that used one end's factor for both would still be exact in the bulk; this checks the
    # test scene really has such bonds (so the equality above is a real test of the per-end bookkeeping).
    grid, consts, fac, mu = _setup(MIXED)
    assert mu == 0.0
    k = np.repeat(np.arange(grid.n_all), np.diff(grid.fam_ptr))[: grid.fam_ptr[grid.n_real]]
    j = grid.fam_j[: grid.fam_ptr[grid.n_real]]
    assert np.max(np.abs(fac[k, 2] - fac[j, 2])) > 1e-3


def test_reduced_operator_and_rowsum():
    grid, consts, fac, mu = _setup(FREE)
    K = assemble(grid, consts, fac, mu, "out_of_plane")
    op = MatrixFreeOperator(grid, consts, fac, mu, "out_of_plane")
    keep = np.setdiff1d(np.arange(K.shape[0]), [0, 7, 20])
    u = np.random.default_rng(1).standard_normal(keep.size)
    ref = K[keep][:, keep] @ u
    got = ReducedOperator(op, keep).matvec(u)
    assert np.linalg.norm(got - ref) <= 1e-12 * np.linalg.norm(ref)
    # Gerschgorin sums: matrix-free path assembles once; equals |K| row sums computed densely
    dense = np.abs(K.toarray()).sum(axis=1)
    np.testing.assert_allclose(op.diag_abs_rowsum(), dense, rtol=1e-14)
    np.testing.assert_allclose(abs_rowsum(K), dense, rtol=1e-14)


def test_validation_errors():
    grid, consts, fac, mu = _setup(FREE)
    with pytest.raises(ValueError, match="block"):
        MatrixFreeOperator(grid, consts, fac, mu, "bending")
    with pytest.raises(ValueError, match="fac"):
        MatrixFreeOperator(grid, consts, fac[:-1], mu, "in_plane")
    op = MatrixFreeOperator(grid, consts, fac, mu, "in_plane")
    with pytest.raises(ValueError, match="entries"):
        op.matvec(np.zeros(5))


def test_pinned_matrix_and_operator_match_the_reduced_system():
    # pinning = deleting the DOFs (the reduced system K[keep][:, keep]) with the identity in their place:
    # the pinned system's solution restricted to keep is the reduced one's, and the pinned operator
    # equals the pinned matrix (independent computation: SciPy slicing and spsolve)
    import scipy.sparse.linalg as spla

    from pd_implicit.linalg.constraints import PinnedOperator, pinned_matrix

    sc = load_scene_text(central_crack(spacing=0.2, thickness=0.5))
    g = build_grid(sc)
    fac, mu, _ = surface_factors(g)
    c = PDConstants.of(1e6, 0.3, 0.5, g.delta)
    K = assemble(g, c, fac, mu, "out_of_plane").tocsr()
    pins = np.array([0, 5, 31])
    keep = np.setdiff1d(np.arange(K.shape[0]), pins)
    Kpin = pinned_matrix(K, pins)
    assert Kpin.nnz == K.nnz and abs(K - assemble(g, c, fac, mu, "out_of_plane")).max() == 0  # K untouched
    dense = Kpin.toarray()
    assert np.array_equal(dense[np.ix_(keep, keep)], K.toarray()[np.ix_(keep, keep)])
    assert np.array_equal(dense[pins], np.eye(K.shape[0])[pins]) and np.array_equal(dense[:, pins], np.eye(K.shape[0])[:, pins])
    f = np.random.default_rng(0).standard_normal(K.shape[0])
    f[pins] = 0.0
    u = spla.spsolve(Kpin.tocsc(), f)
    ur = spla.spsolve(K[keep][:, keep].tocsc(), f[keep])
    assert np.allclose(u[keep], ur, rtol=1e-10, atol=1e-12 * np.abs(ur).max()) and np.all(u[pins] == 0)
    op = PinnedOperator(MatrixFreeOperator(g, c, fac, mu, "out_of_plane"), pins)
    x = np.random.default_rng(1).standard_normal(K.shape[0])
    out = np.empty_like(x)
    assert np.allclose(op.matvec(x), Kpin @ x, rtol=1e-12, atol=1e-12 * np.abs(Kpin @ x).max())
    assert np.allclose(op.matvec(x, out=out), Kpin @ x, rtol=1e-12, atol=1e-12 * np.abs(Kpin @ x).max())
    y = x.copy()
    op.matvec(y, out=y)                      # in place (out aliases x): the same answer
    assert np.allclose(y, Kpin @ x, rtol=1e-12, atol=1e-12 * np.abs(Kpin @ x).max())
    # a pinned DOF without a stored diagonal entry is refused, not silently left singular
    Kbad = K.tolil()
    Kbad[5, 5] = 0.0
    Kbad = Kbad.tocsr()
    Kbad.eliminate_zeros()
    with pytest.raises(ValueError, match="diagonal"):
        pinned_matrix(Kbad, pins)
    pinned_matrix(Kbad, np.array([0, 31]))    # the other pins still have theirs
