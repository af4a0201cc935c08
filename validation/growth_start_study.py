"""What a growth step's CG could be started from or preconditioned with (docs/growth.md, "Cost of a step").

The seed's plate at N x N points (quarter, out of plane), its crack grown three times by two spacings per tip; the
fourth geometry solved from each start the doc's table lists (zero, the previous solution, Galerkin projections,
extrapolation, each + an exact local solve within R spacings of the tips; CG preconditioned by the previous
factorization when PARDISO is installed). Prints CG iterations to rtol 1e-8 and each start's relative residual.

    python3 validation/growth_start_study.py [--n 160] [--radii 8 16 32]
"""
from __future__ import annotations

import argparse

import numpy as np
import scipy.sparse.linalg as spl

from bench_growth import _grown  # validation/ is the script's directory, first on sys.path
from pd_implicit import gallery
from pd_implicit.core.system import block_system, discretize
from pd_implicit.linalg import multigrid
from pd_implicit.linalg.amg import hierarchy_key
from pd_implicit.linalg.constraints import op_smoother
from pd_implicit.pipeline import _restricted, run
from pd_implicit.scene import load_scene_text
from pd_implicit.study import timed

BLOCK = "out_of_plane"


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=160)
    p.add_argument("--radii", type=float, nargs="+", default=[8, 16, 32])
    args = p.parse_args()
    dx = 2.0 / args.n
    s0 = load_scene_text(gallery.central_crack(spacing=dx, domains=[(4, 6), (4, 8), (4, 10)]))
    scenes = [_grown(s0, 2 * k * dx) for k in range(4)]
    cache: dict = {}
    sols = [run(s, amg_cache=cache, method="amg", fracture=False).u for s in scenes[:3]]
    model = discretize(scenes[3], held=False)
    system = block_system(model, BLOCK)
    op, f = system.operator(), system.f
    u0, u1, u2 = (_restricted(u, model, BLOCK) for u in sols)
    Dinv, P, coarse, levels, lam = cache[hierarchy_key(system.n, system.blocksize)]
    M = multigrid.vcycle(op_smoother(op), Dinv, P, coarse, levels, lam_max=lam)   # as the pipeline's (amg.py)
    nf, rtol = float(np.linalg.norm(f)), scenes[3].solver.rtol

    def apply(v, out):
        out[:] = op @ v

    def cg_from(x, name, prec=M):
        r = f - op @ x
        nr = float(np.linalg.norm(r))
        (d, hist), t, _ = timed(multigrid.pcg, apply, r, prec, rtol * nf / nr, 1000)
        true = float(np.linalg.norm(f - op @ (x + d))) / nf
        print(f"  {name:44s} start residual {nr / nf:7.3g}  CG iterations {len(hist) - 1:3d}  ({t:.2f} s, "
              f"final {true:.1e})")

    def galerkin(vs):
        V = np.column_stack(vs)
        AV = np.column_stack([op @ v for v in V.T])
        return V @ np.linalg.solve(V.T @ AV, V.T @ f)

    print(f"{args.n} x {args.n} points, {system.n:,} DOFs, the fourth geometry (crack grown by 6 spacings a tip)")
    starts = {"previous solution (grow)": u2, "Galerkin on previous, last correction": galerkin([u2, u2 - u1]),
              "Galerkin on previous, last two corrections": galerkin([u2, u2 - u1, u1 - u0]),
              "extrapolated 2 u_prev - u_prevprev": 2 * u2 - u1}
    cg_from(np.zeros_like(f), "zero (cold)")
    for name, x in starts.items():
        cg_from(x, name)
    K = system.K.tocsr()
    g = model.grid
    X = g.x[: g.n_real]
    tips = [np.array(c.start) for c in scenes[3].cracks] + [np.array(c.end) for c in scenes[3].cracks]
    dist = np.min([np.hypot(X[:, 0] - t[0], X[:, 1] - t[1]) for t in tips], axis=0)
    nc = system.blocksize
    for R in args.radii:
        pts = np.flatnonzero(dist <= R * dx)
        dofs = (pts[:, None] * nc + np.arange(nc)).ravel()
        lu = spl.splu(K[dofs][:, dofs].tocsc())
        for name in ("previous solution (grow)", "extrapolated 2 u_prev - u_prevprev"):
            x = starts[name].copy()
            x[dofs] += lu.solve((f - K @ x)[dofs])
            cg_from(x, f"{name} + local solve R = {R:g} dx ({dofs.size} DOFs)")
    try:
        import pypardiso
    except ImportError:
        print("  (PARDISO not installed: no factorization preconditioner)")
        return
    Kold = block_system(discretize(scenes[2], held=False), BLOCK).K.tocsr()
    solver = pypardiso.PyPardisoSolver()
    t = timed(solver.factorize, Kold)[1]

    class Previous:
        def matvec(self, r):
            return solver.solve(Kold, r)

    changed = int((abs(K - Kold).sum(axis=1) > 0).sum())
    print(f"  previous geometry's PARDISO factorization ({t:.2f} s; {changed} rows of K changed by the step):")
    cg_from(u2, "previous solution, PCG with it", prec=Previous())


if __name__ == "__main__":
    main()
