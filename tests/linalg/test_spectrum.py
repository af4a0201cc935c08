"""omega_min^2 of the pencil K x = omega^2 Lam x (pd_implicit.linalg.spectrum), both methods.

Expected values: a dense generalized eigen-solve (LAPACK ``eigh(K, Lam)``) of the same pencil, independent of
LOBPCG, the multigrid and ARPACK; for an unsupported plate the lowest eigenvalue after the zero ones (one per
rigid mode), which is the lowest on the Lam-orthogonal complement of the rigid modes.
"""
from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

from conftest import PRESSURE_SS, TENSION_FREE
from pd_implicit.core.system import block_system, discretize
from pd_implicit.gallery import central_crack
from pd_implicit.linalg.spectrum import EIG_RTOL, lowest_eigenvalue
from pd_implicit.scene import load_scene_text


def _system(text, block, symmetry=None):
    return block_system(discretize(load_scene_text(text), symmetry=symmetry), block)


def _dense(K, skip=0):
    Kd = K.toarray()
    lam = 0.25 * np.abs(Kd).sum(axis=1)
    return sla.eigh(Kd, np.diag(lam), eigvals_only=True, subset_by_index=[skip, skip])[0]


CASES = {"thick": (PRESSURE_SS, "out_of_plane", None),
         # h/dx = 0.2 (thin, capped shear): omega_min^2 ~1e-4 of the thick plate's
         "thin": (central_crack(spacing=0.1, thickness=0.02), "out_of_plane", None),
         "free_in_plane": (TENSION_FREE, "in_plane", False)}


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("method", ["lobpcg", "eigsh"])
def test_lowest_eigenvalue_matches_a_dense_solve(case, method):
    text, block, symmetry = CASES[case]
    s = _system(text, block, symmetry)
    K = s.K
    nz = 0 if s.nullspace is None else s.nullspace.shape[1]
    assert nz == (3 if case == "free_in_plane" else 0)
    exact = _dense(K, skip=nz)
    r = lowest_eigenvalue(K, B=s.near_nullspace, blocksize=s.blocksize, precond_operator=s.bond_only(),
                          nullspace=s.nullspace, pins=s.pins, method=method)
    assert r["method"] == method and r["converged"], r
    # converged to eta / theta <= EIG_RTOL; the enclosure [theta - eta, theta] holds the exact value, and the
    # Ritz value's error is second order in eta (1e-6 relative covers it)
    assert r["eta"] <= EIG_RTOL * r["omega_min2"]
    assert r["lower"] <= exact * (1 + 1e-9) and r["omega_min2"] >= exact * (1 - 1e-9)
    assert r["omega_min2"] == pytest.approx(exact, rel=1e-6)


def test_auto_policy_and_bad_arguments():
    s = _system(PRESSURE_SS, "out_of_plane")
    assert lowest_eigenvalue(s.K, B=s.near_nullspace, blocksize=s.blocksize)["method"] == "eigsh"  # 300 DOFs
    assert lowest_eigenvalue(s.K)["method"] == "eigsh"                     # no multigrid data
    with pytest.raises(ValueError, match="unknown eigenvalue method"):
        lowest_eigenvalue(s.K, method="arnoldi")
    with pytest.raises(ValueError, match="near-nullspace"):
        lowest_eigenvalue(s.K, method="lobpcg")
    with pytest.raises(ValueError, match="together"):
        lowest_eigenvalue(s.K, pins=np.array([0]))
