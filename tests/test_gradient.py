"""The nonlocal gradient (seed Eqs. 33-34) reproduces linear fields exactly, also where cracks cut families."""
import numpy as np
import pytest

from pd_implicit.discretization import build_grid
from pd_implicit.gradient import nonlocal_gradient, shape_inverse
from pd_implicit.scene import load_scene_text

# a free plate (no fictitious layers) with a straight and an inclined crack; tiny so Numba compile dominates
SCENE = """
[plate]
width = 2.0
length = 2.0
thickness = 0.2
[material]
E = 1.0e3
nu = 0.3
[discretization]
spacing = 0.1
[[crack]]
start = [-0.95, 0.0]
end = [0.35, 0.0]
[[crack]]
start = [0.1, 0.45]
end = [0.62, 0.83]
[[load]]
kind = "edge_traction"
edge = "top"
value = 1.0
[[load]]
kind = "edge_traction"
edge = "bottom"
value = 1.0
"""


@pytest.fixture(scope="module")
def grid():
    return build_grid(load_scene_text(SCENE))


def test_linear_fields_exact_everywhere(grid):
    # Expected: the gradient of f = c0 + c1 x + c2 y is (c1, c2) exactly (closed form): Eq. 33 with the
    # shape tensor of Eq. 34 is a least-squares fit that linear fields satisfy with zero residual, for any
    # family with two independent directions (interior, edges, corners, crack faces alike).
    rng = np.random.default_rng(0)
    c = rng.normal(size=(3, 5))
    x, y = grid.points[:, 0], grid.points[:, 1]
    f = c[0] + np.outer(x, c[1]) + np.outer(y, c[2])
    g = nonlocal_gradient(grid, f, np.ones((grid.n_all, 5)))
    assert g.shape == (grid.n_real, 5, 2)
    err = np.abs(g - np.stack([np.broadcast_to(c[1], (grid.n_real, 5)),
                               np.broadcast_to(c[2], (grid.n_real, 5))], axis=-1))
    cut = grid.n_broken[: grid.n_real] > 0
    assert cut.sum() > 40                      # the test really covers points next to crack faces
    assert err.max() < 1e-12 * np.abs(c).max()
    assert err[cut].max() < 1e-12 * np.abs(c).max()


def test_jump_across_crack_is_not_seen(grid):
    # Expected: f = x + 3 y + 10 H(y) (a jump across the crack y = 0, -0.95 < x < 0.35) has gradient
    # (1, 3) on both faces wherever no intact bond reaches across, i.e. farther than delta + dx from the
    # crack ends (closed form).  A gradient using cut bonds would see the jump (error ~ 10 / dx).
    x, y = grid.points[:, 0], grid.points[:, 1]
    f = x + 3.0 * y + 10.0 * (y > 0)
    g = nonlocal_gradient(grid, f)
    reach = grid.delta + grid.dx
    face = (np.abs(y) < grid.delta) & (x > -0.95 + reach) & (x < 0.35 - reach)
    assert face.sum() >= 12
    assert np.abs(g[face, 0] - 1.0).max() < 1e-11
    assert np.abs(g[face, 1] - 3.0).max() < 1e-11
    # and near the crack end the jump is seen (bonds pass around the tip): the test is not vacuous
    near_end = (np.abs(y) < grid.dx) & (np.abs(x - 0.4) < grid.dx)
    assert np.abs(g[near_end, 1] - 3.0).max() > 1.0


def test_shape_tensor_and_validation(grid):
    Kinv, ok = shape_inverse(grid)
    assert ok.all()
    # Expected (closed form): the inverse of a symmetric positive definite 2x2 tensor is symmetric positive definite
    assert np.allclose(Kinv[:, 0, 1], Kinv[:, 1, 0])
    assert (np.linalg.eigvalsh(Kinv) > 0).all()
    with pytest.raises(ValueError):
        nonlocal_gradient(grid, np.zeros(grid.n_real + 1))
    with pytest.raises(ValueError):
        nonlocal_gradient(grid, np.full(grid.n_real, np.nan))
