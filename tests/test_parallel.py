"""The kernels' two paths give bit for bit the same results: on threads (the parallel kernels over chunks of rows)
and serially (the range helpers called from Python, below ``pd_implicit.linalg.parallel.PARALLEL_MIN_POINTS``).

Expected: equality of every array, since both paths compute each row with the same code in the same order.
"""
from __future__ import annotations

import numba as nb
import numpy as np
import pytest

import pd_implicit.linalg.parallel as par
from pd_implicit.core.force import MatrixFreeOperator
from pd_implicit.core.stiffness import assemble, assemble_bond_only_bsr, count_nonzeros
from pd_implicit.core.system import discretize
from pd_implicit.gallery import DEMOS
from pd_implicit.linalg import multigrid as mg
from pd_implicit.scene import load_scene_text

pytestmark = pytest.mark.skipif(nb.get_num_threads() < 2, reason="one Numba thread: the kernels never run parallel")


def _products(model, block, rng_seed=3):
    """K, the bond-only operator, K's count, K u matrix-free, Kp u (BSR) and the prolongator of one block."""
    m = model
    K = assemble(m.grid, m.consts, m.factors, m.mu, block)
    Kp = assemble(m.grid, m.consts, m.factors, m.mu, block, dilatation=False)
    u = np.random.default_rng(rng_seed).standard_normal(K.shape[0])
    op = MatrixFreeOperator(m.grid, m.consts, m.factors, m.mu, block)
    bs = 3 if block == "out_of_plane" else 2
    Kb = mg.to_bsr(Kp, bs)
    y = np.empty(K.shape[0])
    mg._bsr_matvec(Kb.indptr, Kb.indices, Kb.data, u, y)
    B = np.zeros((K.shape[0], bs))
    for c in range(bs):
        B[c::bs, c] = 1.0
    P, _, _ = mg.prolongator(Kb, B, bs)
    A32, d32 = assemble_bond_only_bsr(m.grid, m.consts, m.factors, m.mu, block, dtype=np.float32)
    return {"Kpb32": (A32.indptr, A32.indices, A32.data, d32), "K": (K.indptr, K.indices, K.data), "Kp": (Kp.indptr, Kp.indices, Kp.data),
            "nnz": count_nonzeros(m.grid, block), "Ku": op @ u, "Ktwin_u": op.smoother() @ u, "Kpu": y, "P": (P.indptr, P.indices, P.data)}


@pytest.mark.parametrize("demo", ["crack", "holes"])
def test_threads_and_serial_paths_agree(demo, monkeypatch):
    model = discretize(load_scene_text(DEMOS[demo]))      # 1,600 points (crack, quarter), 12,060 (holes)
    for block in model.scene.blocks:
        monkeypatch.setattr(par, "PARALLEL_MIN_POINTS", 10**12)
        assert not par.use_threads(model.grid.n_real)
        serial = _products(model, block)
        monkeypatch.setattr(par, "PARALLEL_MIN_POINTS", 0)
        assert par.use_threads(model.grid.n_real)
        threaded = _products(model, block)
        for key, a in serial.items():
            b = threaded[key]
            for x, y in zip(a, b) if isinstance(a, tuple) else [(a, b)]:
                assert np.array_equal(x, y), (demo, block, key)
