"""Prototype (issue 28, 2026-12-25): the two-horizon energy E = a E(m2) + (1 - a) E(m1), a = m1^2 / (m1^2 - m2^2)
(m1 = 3.015, m2 = 2.015: the two horizons' O(delta^2) terms cancel; Richardson in the horizon), measured, not built.

Each block's K in the pipeline is replaced by ``a K(m2) + (1 - a) K(m1)``, K(m2) assembled on a second discretization
of the same scene at horizon m2 (its own constants, surface factors and layers; the same plate points), and every
solve is direct.  Prints the clamped and simply supported strips of tests/test_closed_form.py (L/h = 20 and 100,
span/20, /40, /80) and, with ``--k3``, the plate-modes-fe plate's factors at 45 degrees, dx = 0.04 (docs/model.md,
"clamped"; docs/fracture.md, "K3: a completed auxiliary field").

    PYTHONPATH=$PWD python3 validation/two_horizon.py [--k3]
"""
from __future__ import annotations

import dataclasses
import math
import sys

import numpy as np

import pd_implicit.linalg.solve as solve_module
import pd_implicit.pipeline as P
from pd_implicit.core.stiffness import assemble
from pd_implicit.core.system import discretize, pinned_matrix

M1, M2 = 3.015, 2.015
A = M1**2 / (M1**2 - M2**2)
_block_system = P.block_system


def two_horizon_block_system(model, block):
    s = _block_system(model, block)
    sc = model.scene
    m2 = discretize(dataclasses.replace(sc, discretization=dataclasses.replace(sc.discretization, horizon=M2)),
                    symmetry=bool(model.symmetry))
    n = model.grid.n_real
    assert m2.grid.n_real == n and np.array_equal(m2.grid.ij[:n], model.grid.ij[:n])
    K2 = assemble(m2.grid, m2.consts, m2.factors, m2.mu, block)
    if s.fixed is not None:
        K2 = pinned_matrix(K2, s.fixed)
    s._K = (A * K2 + (1 - A) * s.K).tocsr()
    return s


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    P.block_system = two_horizon_block_system
    solve_module.choose_method = lambda system, options=None: ("direct", None)
    sys.path.insert(0, "tests")
    import test_closed_form as T

    for kind, ref in (("clamped", T.beam_clamped_pressure), ("simply_supported", T.beam_ss_pressure)):
        for h in (0.1, 0.02):
            errs = T.cylindrical(kind, [("pressure", None, T.P)], ref, h, ns=(20, 40, 80))[2]
            print(f"{kind}, L/h = {T.L_SPAN / h:g}: " + ", ".join(f"{e:+.2%}" for e in errs), flush=True)
    if "--k3" in argv:
        from pd_implicit.post import fracture as fr
        from pd_implicit.scene import load_scene_text
        from pd_implicit.verification.case import Point
        from pd_implicit.verification.cases.mixed import _ref_pmfe, _scene_pmfe

        res = P.run(load_scene_text(_scene_pmfe(spacing=0.04, domains=None, angle_deg=45.0)))
        ref = {k: _ref_pmfe(Point(k, 45.0, {}))[0] for k in ("K1", "K2", "K3")}
        for f in fr.K3_FIELDS:
            tips = fr.fracture_parameters(res, k3_field=f)
            raw = {k: np.mean([np.mean(np.array(getattr(t, k)) / np.array(t.plate_scale)) for t in tips])
                   / math.sqrt(0.5) for k in ref}
            print(f"45 deg, dx = 0.04, {f}: raw " + ", ".join(f"{k} {raw[k] / ref[k] - 1:+.2%}" for k in ref), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
