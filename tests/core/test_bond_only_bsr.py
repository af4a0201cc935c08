"""The bond-only operator written as BSR by the assembler (``assemble_bond_only_bsr``) and kept in float32 for
the preconditioner (issue 30: memory a point).

Expected values: the CSR assembler's own matrix (``assemble(..., dilatation=False)``, the operator used before),
converted by SciPy's ``tobsr`` (an independent conversion, not ours) and, for the diagonal blocks, sliced from
its dense array: equal bit for bit in float64, and bit for bit its float32 rounding in float32.  For the
solves: the same system solved with the hierarchy built from the float64 operator (the reference) must take the
same CG iterations and give the same solution to within the solve's tolerance.
"""
from __future__ import annotations

import numpy as np
import pytest

from conftest import PRESSURE_SS_CRACK, TENSION_FREE
from pd_implicit.core.stiffness import assemble, assemble_bond_only_bsr
from pd_implicit.core.system import block_system, discretize
from pd_implicit.linalg.constraints import pin_bsr_in_place, pinned_matrix
from pd_implicit.linalg.bsr import to_bsr_inplace
from pd_implicit.linalg.multigrid import block_diag_inv
from pd_implicit.linalg.options import SolveOptions
from pd_implicit.linalg.solve import solve
from pd_implicit.scene import load_scene_text


def _model(text, symmetry=False):
    return discretize(load_scene_text(text), symmetry=symmetry)


@pytest.mark.parametrize("text, block, symmetry", [(PRESSURE_SS_CRACK, "out_of_plane", False),
                                                   (PRESSURE_SS_CRACK, "out_of_plane", True),
                                                   (TENSION_FREE, "in_plane", False)])
def test_bsr_assembly_is_the_csr_assembly(text, block, symmetry):
    m = _model(text, symmetry)
    nc = 3 if block == "out_of_plane" else 2
    Kp = assemble(m.grid, m.consts, m.factors, m.mu, block, dilatation=False)
    ref = Kp.tobsr(blocksize=(nc, nc))            # SciPy's conversion of the CSR the solver used before
    ref.sort_indices()
    dense = Kp.toarray()
    ref_diag = np.stack([dense[i * nc:(i + 1) * nc, i * nc:(i + 1) * nc] for i in range(m.grid.n_real)])
    for dtype in (np.float64, np.float32):
        A, diag = assemble_bond_only_bsr(m.grid, m.consts, m.factors, m.mu, block, dtype=dtype)
        assert A.format == "bsr" and A.blocksize == (nc, nc) and A.data.dtype == dtype
        assert np.array_equal(A.indptr, ref.indptr) and np.array_equal(A.indices, ref.indices)
        assert np.array_equal(A.data, ref.data.astype(dtype))        # float64: bit for bit; float32: its rounding
        assert diag.dtype == np.float64 and np.array_equal(diag, ref_diag)
    # and our in-place conversion (the path before) agrees too
    old = to_bsr_inplace(assemble(m.grid, m.consts, m.factors, m.mu, block, dilatation=False), nc)
    assert np.array_equal(old.data, ref.data)


def test_pinned_bsr_is_the_pinned_csr():
    m = _model(TENSION_FREE)
    Kp = assemble(m.grid, m.consts, m.factors, m.mu, "in_plane", dilatation=False)
    pins = np.array([0, 1, 7, 40, 41])
    ref = pinned_matrix(Kp, pins).tobsr(blocksize=(2, 2))
    ref.sort_indices()
    A, diag = assemble_bond_only_bsr(m.grid, m.consts, m.factors, m.mu, "in_plane")
    pin_bsr_in_place(A, diag, pins)
    assert np.array_equal(A.indices, ref.indices) and np.array_equal(A.data, ref.data)
    dense = ref.toarray()
    assert np.array_equal(diag, np.stack([dense[2 * i:2 * i + 2, 2 * i:2 * i + 2] for i in range(m.grid.n_real)]))


def test_block_inverses_of_a_float32_operator_are_the_float64_ones():
    s = block_system(_model(PRESSURE_SS_CRACK), "out_of_plane")
    A64 = s.bond_only(np.float64)
    ref = block_diag_inv(A64, 3)
    A32 = s.bond_only()
    assert A32.dtype == np.float32 and s.bond_only() is A32
    assert np.array_equal(block_diag_inv(A32, 3), ref)        # from its float64 diagonal blocks


def test_block_inverses_in_place_are_the_same_bits_and_kept_on_the_operator():
    # issue 30: a pd-sa setup inverts the float64 diagonal blocks in place (one copy, not two); reference: the
    # inverses into a new array of an identical operator assembled again
    s = block_system(_model(PRESSURE_SS_CRACK), "out_of_plane")
    ref = block_diag_inv(block_system(_model(PRESSURE_SS_CRACK), "out_of_plane").bond_only(), 3)
    A = s.bond_only()
    blocks = A.diag_blocks
    got = block_diag_inv(A, 3, overwrite=True)
    assert got is blocks and np.array_equal(got, ref)
    assert A.diag_blocks is None and A.diag_inv is got
    assert block_diag_inv(A, 3) is got                        # a kept operator gives them again


@pytest.mark.parametrize("text, spacing, thickness", [(PRESSURE_SS_CRACK, "0.05", None),
                                                      (PRESSURE_SS_CRACK, "0.05", "0.02"),
                                                      (TENSION_FREE, "0.05", None)])
def test_float32_preconditioner_same_iterations_and_solution(text, spacing, thickness):
    text = text.replace("spacing = 0.2", f"spacing = {spacing}").replace("spacing = 0.1", f"spacing = {spacing}")
    if thickness is not None:
        text = text.replace("thickness = 0.5", f"thickness = {thickness}")
    model = _model(text)
    out = {}
    for dtype in (np.float64, np.float32):
        for block in model.scene.blocks:
            s = block_system(model, block)
            s.preconditioner_dtype = dtype
            r = solve(s, "amg", SolveOptions(rtol=1e-8, amg_engine="pd-sa"))
            assert r.converged
            out.setdefault(block, []).append(r)
    for block, (r64, r32) in out.items():
        assert r32.iterations == r64.iterations, block
        assert r32.backend == r64.backend
        # both solutions meet rtol 1e-8; they agree to it
        assert np.linalg.norm(r32.u - r64.u) <= 1e-8 * np.linalg.norm(r64.u), block
