"""The nonlocal gradient (seed Eqs. 33-34) reproduces linear fields exactly, also where cracks cut families."""
import numpy as np
import pytest

from pd_implicit.core.grid import build_grid
from pd_implicit.post.gradient import (bond_shear_strain, nonlocal_gradient, one_sided_points, quadratic_fit,
                                      shape_inverse)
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


# ------------------------------------------------------------------ shear strain from the bonds' own strains
def _naive_bond_shear(grid, u, second_order):
    """Loop-by-loop reference of bond_shear_strain: gamma_k = Kinv_k sum_j w_kj xi_kj (xi gamma_kj) V_j with
    gamma_kj = (w_j - w_k)/xi + (phi_k + phi_j) . e/2, phi = (theta_y, -theta_x), ghosts by the boundary map;
    ``second_order``: minus (phi_j - 2 phi_k + phi_m) . e / 12 where k has a bond to m = 2 x_k - x_j (found here
    by position)."""
    Kinv, _ = shape_inverse(grid)
    out = np.zeros((grid.n_real, 2))

    def val(j, c):
        r, r2 = grid.rep[j], grid.rep2[j]
        v = grid.sign[j, c] * u[r, c] if r >= 0 else 0.0
        return v + (grid.sign2[j, c] * u[r2, c] if r2 >= 0 else 0.0)     # a clamped ghost's second entry

    for k in range(grid.n_real):
        acc = np.zeros(2)
        for t in range(grid.fam_ptr[k], grid.fam_ptr[k + 1]):
            j, o = grid.fam_j[t], grid.fam_off[t]
            xi = grid.x[j] - grid.x[k]
            L = np.hypot(*xi)
            e = xi / L
            phik = np.array([u[k, 4], -u[k, 3]])
            phij = np.array([val(j, 4), -val(j, 3)])
            gkj = (val(j, 2) - u[k, 2]) / L + 0.5 * (phik + phij) @ e
            if second_order:
                near = [m for m in grid.fam_j[grid.fam_ptr[k]:grid.fam_ptr[k + 1]]
                        if np.allclose(grid.x[m], 2 * grid.x[k] - grid.x[j], atol=1e-9 * grid.dx)]
                if near:
                    phim = np.array([val(near[0], 4), -val(near[0], 3)])
                    gkj -= (phij - 2 * phik + phim) @ e / 12.0
            acc += (grid.delta / L) ** 2 * grid.off_vol[o] * xi * (L * gkj)
        out[k] = acc @ Kinv[k]
    return out


def test_bond_shear_strain_matches_naive_reference_with_supports_and_cracks():
    # Independent computation: the loop above, on a plate with a simply supported, a clamped and a free
    # edge (ghost layers with mirror signs) and a crack, for a random field; agreement to round-off.
    text = SCENE.replace('[[load]]', '[[support]]\nedge = "left"\nkind = "simply_supported"\n'
                         '[[support]]\nedge = "bottom"\nkind = "clamped"\n[[load]]', 1)
    g = build_grid(load_scene_text(text))
    assert g.n_all > g.n_real                   # the test really covers ghost neighbours
    u = np.random.default_rng(3).normal(size=(g.n_real, 5))
    for second in (True, False):
        ref = _naive_bond_shear(g, u, second)
        assert np.abs(bond_shear_strain(g, u, order=1, second_difference=1.0 / 12.0 if second else 0.0) - ref).max() < 1e-12 * np.abs(ref).max()
    # and the two strains differ, so the comparison tells them apart (measured 3.2 % of the largest value)
    assert np.abs(_naive_bond_shear(g, u, True) - _naive_bond_shear(g, u, False)).max() > 0.01 * np.abs(ref).max()


def test_bond_shear_strain_exact_for_uniform_shear_and_zero_for_kirchhoff_modes(grid):
    # Closed forms.  (1) w = a x + b y with constant phi: every bond strain is (grad w + phi) . e, so the
    # reconstruction returns grad w + phi exactly (it is exact for any uniform shear).  (2) the shear-free
    # quadratic modes w = x^2/2, xy, y^2/2 with phi = -grad w: the chord slope of a quadratic equals the
    # mean of its end slopes, so every bond strain vanishes and so does gamma, at every point, crack faces
    # included -- whereas grad w + phi misses zero wherever a family is truncated.
    x, y = grid.points[:, 0], grid.points[:, 1]
    u = np.zeros((grid.n_real, 5))
    u[:, 2] = 0.3 * x - 0.7 * y
    u[:, 3], u[:, 4] = 0.2, -0.1                      # phi = (theta_y, -theta_x) = (-0.1, -0.2)
    assert np.abs(bond_shear_strain(grid, u) - [0.3 - 0.1, -0.7 - 0.2]).max() < 1e-12
    cut = grid.n_broken[: grid.n_real] > 0
    for w, wx, wy in ((x * x / 2, x, 0 * x), (x * y, y, x), (y * y / 2, 0 * y, y)):
        u = np.zeros((grid.n_real, 5))
        u[:, 2], u[:, 3], u[:, 4] = w, wy, -wx         # theta_x = w_,y, theta_y = -w_,x  (phi = -grad w)
        gam = bond_shear_strain(grid, u)
        assert np.abs(gam).max() < 1e-12
        pointwise = nonlocal_gradient(grid, w, order=1) + np.column_stack([u[:, 4], -u[:, 3]])
        assert np.abs(pointwise[cut]).max() > 1e-3    # the pointwise measure of Eq. 33 is not exact there


# ------------------------------------------------------------------ second order at one-sided families
def _naive_quadratic_gradient(grid, f, k):
    """Reference: the weighted least-squares quadratic fit at point k by numpy's lstsq (weights (delta/xi)^2 V)."""
    rows, rhs, wts = [], [], []
    for t in range(grid.fam_ptr[k], grid.fam_ptr[k + 1]):
        j, o = grid.fam_j[t], grid.fam_off[t]
        ex, ey = grid.x[j] - grid.x[k]
        rows.append([ex, ey, ex * ex / 2, ex * ey, ey * ey / 2])
        rhs.append(f[grid.rep[j]] * 1.0 - f[k])
        wts.append((grid.delta / grid.off_xi[o]) ** 2 * grid.off_vol[o])
    sw = np.sqrt(np.array(wts))
    sol = np.linalg.lstsq(np.array(rows) * sw[:, None], np.array(rhs) * sw, rcond=None)[0]
    return sol[:2]


def test_quadratic_fields_exact_at_one_sided_points_and_interior_unchanged(grid):
    # Expected (closed form): f = x^2 - 2 x y + 3 y^2 + x has gradient (2 x - 2 y + 1, -2 x + 6 y).  Order 2 fits
    # a quadratic at the one-sided points (edges, corners), so it is exact (round-off) there; at the centrally
    # symmetric families the quadratic part drops out of Eq. 33, so order 1 is exact there and order 2 returns
    # the very same numbers; next to the cracks order 2 keeps Eq. 33 (module docstring), the same numbers too.
    x, y = grid.points[:, 0], grid.points[:, 1]
    f = x * x - 2 * x * y + 3 * y * y + x
    exact = np.column_stack([2 * x - 2 * y + 1, -2 * x + 6 * y])
    g2 = nonlocal_gradient(grid, f, np.ones((grid.n_all, 1)))
    g1 = nonlocal_gradient(grid, f, np.ones((grid.n_all, 1)), order=1)
    side = np.zeros(grid.n_real, dtype=bool)
    side[one_sided_points(grid)] = True
    cut = grid.n_broken[: grid.n_real] > 0
    assert side.sum() > 100 and (~side).sum() > 20 and (cut & ~side).sum() > 20    # every kind of point is present
    assert not (side & cut).any()
    assert np.abs(g2[side] - exact[side]).max() < 1e-10
    assert np.array_equal(g1[~side], g2[~side])
    sym = ~side & ~cut & (np.abs(g1 - exact).max(axis=1) < 1e-10)
    assert sym.sum() > 20                                 # Eq. 33 is exact at the symmetric families
    assert np.abs(g1[side] - exact[side]).max() > 1e-2    # and not where the family is one-sided


def test_quadratic_fit_matches_naive_lstsq_and_gives_the_hessian(grid):
    # Independent computation: numpy lstsq of the same weighted fit, at every one-sided point, for a random
    # field; and the Hessian of the quadratic above (closed form: f_xx = 2, f_xy = -2, f_yy = 6).
    rng = np.random.default_rng(5)
    f = rng.normal(size=grid.n_real)
    idx = one_sided_points(grid)
    g, hess, ok = quadratic_fit(grid, f, idx, np.ones((grid.n_all, 1)))
    assert ok.all()
    ref = np.array([_naive_quadratic_gradient(grid, f, k) for k in idx])
    assert np.abs(g[:, 0, :] - ref).max() < 1e-9 * np.abs(ref).max()
    x, y = grid.points[:, 0], grid.points[:, 1]
    _, hess, _ = quadratic_fit(grid, x * x - 2 * x * y + 3 * y * y, idx, np.ones((grid.n_all, 1)))
    assert np.abs(hess[:, 0, :] - [2.0, -2.0, 6.0]).max() < 1e-9
    with pytest.raises(ValueError):
        quadratic_fit(grid, f, [grid.n_real])
    with pytest.raises(ValueError):
        nonlocal_gradient(grid, f, order=3)


def test_bond_shear_strain_second_order_exact_for_quadratic_fields(grid):
    # Closed form: for w quadratic and phi linear, xi gamma_kj is exactly gamma_k . xi plus a quadratic form in
    # xi (module docstring of pd_implicit.post.gradient), so order 2 returns gamma = grad w + phi at every
    # one-sided point (Eq. 33's reconstruction misses it there); the other points keep Eq. 33's numbers.
    x, y = grid.points[:, 0], grid.points[:, 1]
    u = np.zeros((grid.n_real, 5))
    u[:, 2] = 0.5 * x * x + x * y - 0.25 * y * y
    u[:, 4] = 0.3 * x - 0.2 * y + 0.1                     # phi_x = theta_y
    u[:, 3] = -(0.1 * x + 0.4 * y - 0.2)                  # phi_y = -theta_x
    gam_exact = np.column_stack([x + y + u[:, 4], x - 0.5 * y - u[:, 3]])
    side = one_sided_points(grid)
    g2, g1 = bond_shear_strain(grid, u), bond_shear_strain(grid, u, order=1)
    assert np.abs(g2[side] - gam_exact[side]).max() < 1e-10
    assert np.abs(g1[side] - gam_exact[side]).max() > 1e-3
    rest = np.setdiff1d(np.arange(grid.n_real), side)
    assert np.array_equal(g1[rest], g2[rest])


@pytest.mark.parametrize("shape", ["linear", "smooth"])
def test_q_gradient_near_its_annulus_only_is_the_whole_plate_one(grid, shape):
    # domain_weights computes the nonlocal gradient of q only within a horizon (plus a spacing) of its annulus; q is
    # constant over every other point's family, so the whole-plate gradient (rows=None) is zero there: bit for bit
    # the same weights.  The tip is the straight crack's end (cut families), the annulus 2-5 spacings.
    from pd_implicit.post.fracture import domain_weights, q_weights
    from pd_implicit.post.gradient import nonlocal_gradient_of_positions

    tip, dx = np.array([0.35, 0.0]), grid.dx
    Kinv = shape_inverse(grid)[0]
    whole = np.nan_to_num(nonlocal_gradient_of_positions(grid, q_weights(grid.x, tip, 2 * dx, 5 * dx, shape)[0],
                                                         Kinv=Kinv))
    idx, q, dq = domain_weights(grid.points, tip, 2 * dx, 5 * dx, q_shape=shape, q_gradient="nonlocal", grid=grid,
                                Kinv=Kinv)
    sel = np.flatnonzero((np.abs(whole).sum(axis=1) > 0) | (q_weights(grid.points, tip, 2 * dx, 5 * dx, shape)[0] > 0))
    np.testing.assert_array_equal(idx, sel)
    np.testing.assert_array_equal(dq, whole[idx])
    assert np.abs(whole).sum(axis=1).astype(bool).sum() > 20       # the annulus' points carry a gradient
