"""The interaction integrals' helpers (pd_implicit.post.interaction)."""
import numpy as np

from pd_implicit.post.interaction import congruence


def test_congruence_is_einsums_sums_bit_for_bit():
    # expected value: np.einsum's own three-operand sums, which congruence writes out in the same order (so that the
    # fracture parameters keep their bits); random tensors of mixed magnitudes in rotated frames
    rng = np.random.default_rng(3)
    for angle in (0.0, 0.37, -2.1, np.pi / 2):
        R = np.array([[np.cos(angle), np.sin(angle)], [-np.sin(angle), np.cos(angle)]])
        for n in (0, 1, 7, 4000):
            t = rng.standard_normal((n, 2, 2)) * 10.0 ** rng.integers(-8, 8, size=(n, 1, 1))
            assert np.array_equal(congruence(R, t), np.einsum("ia,nij,jb->nab", R, t, R))
