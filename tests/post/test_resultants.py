"""Stress resultants and strain energy densities (pd_implicit.post.resultants) of exact fields.

Expected values: closed forms of plate and plane-stress theory for fields the nonlocal gradient reproduces
exactly (linear rotations and displacements, quadratic w), D = E h^3 / (12 (1 - nu^2)):
uniform curvature kappa_xx = a with phi_x = a x, w = -a x^2 / 2 (so the shear strain vanishes bond by bond)
gives M_xx = D a, M_yy = nu D a, Q = 0, W_plate = D a^2 / 2; uniform strain u = e x gives
N_xx = E h e / (1 - nu^2), N_yy = nu N_xx, W_membrane = N_xx e / 2."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import TENSION_FREE
from pd_implicit.core.grid import build_grid
from pd_implicit.pipeline import Result
from pd_implicit.post.resultants import kinematics, resultant_fields
from pd_implicit.scene import load_scene_text

E, NU, KS, H = 1.0e6, 0.3, 5.0 / 6.0, 0.1     # TENSION_FREE's material and thickness


@pytest.fixture(scope="module")
def grid():
    # a free plate (no fictitious layers): the families are truncated at the edges, and the nonlocal
    # gradient with its shape tensor is exact for linear fields on any family, edges included (a mirrored
    # layer would hold the mirror image of the field, which is not this field)
    return build_grid(load_scene_text(TENSION_FREE))


def test_uniform_curvature(grid):
    a = 1e-3
    x = grid.points[:, 0]
    u = np.zeros((grid.n_real, 5))
    u[:, 2] = -a * x**2 / 2          # w
    u[:, 4] = a * x                  # theta_y = phi_x
    k = kinematics(grid, u, E, NU, KS)
    D = E * H**3 / (12 * (1 - NU**2))
    np.testing.assert_allclose(k.M[:, 0, 0], D * a, rtol=1e-10)
    np.testing.assert_allclose(k.M[:, 1, 1], NU * D * a, rtol=1e-10)
    np.testing.assert_allclose(k.M[:, 0, 1], 0.0, atol=1e-10 * D * a)
    np.testing.assert_allclose(k.Q, 0.0, atol=1e-10 * D * a)
    np.testing.assert_allclose(k.W_plate, D * a**2 / 2, rtol=1e-10)


def test_uniform_strain(grid):
    e = 2e-4
    u = np.zeros((grid.n_real, 5))
    u[:, 0] = e * grid.points[:, 0]
    k = kinematics(grid, u, E, NU, KS)
    Nxx = E * H * e / (1 - NU**2)
    np.testing.assert_allclose(k.N[:, 0, 0], Nxx, rtol=1e-10)
    np.testing.assert_allclose(k.N[:, 1, 1], NU * Nxx, rtol=1e-10)
    np.testing.assert_allclose(k.W_membrane, Nxx * e / 2, rtol=1e-10)


def test_fields_come_from_the_results_own_kinematics_computed_once(grid):
    sc = load_scene_text(TENSION_FREE)
    u = np.zeros((grid.n_real, 5))
    u[:, 0] = 1e-4 * grid.points[:, 0]
    res = Result(scene=sc, grid=grid, u=u)
    assert res.kinematics is res.kinematics                # cached: the export and the EDI share it
    f = resultant_fields(res)
    assert set(f) == {"M_xx", "M_yy", "M_xy", "Q_x", "Q_y", "N_xx", "N_yy", "N_xy", "W_plate", "W_membrane", "W"}
    np.testing.assert_array_equal(f["N_xx"], res.kinematics.N[:, 0, 0])
    np.testing.assert_allclose(f["W"], f["W_plate"] + f["W_membrane"], rtol=1e-15)
