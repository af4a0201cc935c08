"""Orchestration: scene -> grid -> factors -> operator per block -> solve -> (fracture) -> result.

Nothing numerical lives here; each step calls the module that owns it and times it.
"""
from __future__ import annotations

import resource
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from .correction import surface_factors
from .discretization import BLOCK_COMPONENTS, Grid, build_grid
from .loads import load_vector, near_nullspace, rigid_modes
from .material import PDConstants
from .operator import assemble
from .scene import EDGES, Scene, SceneError
from .solvers import SolveResult, SolverError, relative_residual, solve


@dataclass
class BlockSolution:
    block: str
    K: sp.csr_matrix
    f: np.ndarray
    result: SolveResult
    rigid_modes_removed: bool = False


@dataclass
class Result:
    scene: Scene
    grid: Grid
    u: np.ndarray                     # (n_real, 5)
    blocks: dict = field(default_factory=dict)
    timings: dict = field(default_factory=dict)
    fracture: list = field(default_factory=list)
    factors: np.ndarray | None = None
    mu: float = 0.0
    correction_report: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)
    solve_grid: Grid | None = None    # the grid that was solved (a half/quarter under symmetry)
    symmetry: tuple = ()              # mirror planes used ("x": x = 0, "y": y = 0)

    @property
    def converged(self) -> bool:
        return all(b.result.converged for b in self.blocks.values())

    @property
    def dofs(self) -> int:
        return int(sum(b.K.shape[0] for b in self.blocks.values()))

    @property
    def nnz(self) -> int:
        return int(sum(b.K.nnz for b in self.blocks.values()))


#: below this h/dx an out-of-plane result carries a warning note (docs/stability.md)
THIN_WARNING = 0.5


def peak_memory_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _ghost_edges(grid: Grid) -> np.ndarray:
    """Bitmask of the edges (left 1, right 2, bottom 4, top 8) each point lies beyond."""
    i, j = grid.ij[:, 0], grid.ij[:, 1]
    return ((i < 0) * 1 + (i >= grid.nx) * 2 + (j < 0) * 4 + (j >= grid.ny) * 8).astype(np.int64)


def check_held(scene: Scene, grid: Grid, blocks) -> None:
    """Every piece the cracks leave must be held against the rigid modes of each loaded block."""
    n = grid.n_real
    p = np.repeat(np.arange(grid.n_all), np.diff(grid.fam_ptr))
    q = grid.fam_j.astype(np.int64)
    real = (p < n) & (q < n)
    A = sp.csr_matrix((np.ones(real.sum()), (p[real], q[real])), shape=(n, n))
    ncomp, label = connected_components(A, directed=False)
    if ncomp == 1 and all(scene.support_kind(e) == "free" for e in EDGES):
        return  # unsupported, self-equilibrated: rigid modes removed later
    if ncomp > 1 and all(scene.support_kind(e) == "free" for e in EDGES):
        sizes = np.bincount(label)
        small = int(np.argmin(sizes))
        c = grid.points[label == small].mean(axis=0)
        raise SceneError("crack", f"the cracks cut the unsupported plate into {ncomp} pieces "
                                  f"(one of {sizes[small]} points around ({c[0]:.4g}, {c[1]:.4g}))")
    # supports each piece touches, through bonds from its points into the fictitious layers
    edges = _ghost_edges(grid)
    ghost = (p < n) & (q >= n)
    kinds = {e: scene.support_kind(e) for e in EDGES}
    bit = {"left": 1, "right": 2, "bottom": 4, "top": 8}
    touch = np.zeros(ncomp, dtype=np.int64)
    np.bitwise_or.at(touch, label[p[ghost]], edges[q[ghost]])
    for c in range(ncomp):
        t = int(touch[c])
        clamped = any(t & bit[e] and kinds[e] == "clamped" for e in EDGES)
        ss = [e for e in EDGES if t & bit[e] and kinds[e] == "simply_supported"]
        ok = True
        if "out_of_plane" in blocks and not (clamped or len(ss) >= 2):
            ok = False
        if "in_plane" in blocks and not (clamped or (any(e in ("left", "right") for e in ss)
                                                      and any(e in ("bottom", "top") for e in ss))):
            ok = False
        if not ok:
            pts = grid.points[label == c]
            cx, cy = pts.mean(axis=0)
            what = "the plate" if ncomp == 1 else f"a piece of {len(pts)} points around ({cx:.4g}, {cy:.4g})"
            raise SceneError("crack" if ncomp > 1 else "support",
                             f"{what} is not held by any support against rigid motion "
                             f"(touches: {', '.join(ss) or 'no supported edge'})")


def _pin_dofs(grid: Grid, block: str) -> np.ndarray:
    """DOFs whose pinning removes the rigid modes of an unsupported block (then projected out)."""
    nc = 3 if block == "out_of_plane" else 2
    pts = grid.points
    a = int(np.argmin(pts[:, 0] + pts[:, 1]))          # lower-left corner
    b = int(np.argmax(pts[:, 0] - pts[:, 1]))          # lower-right corner
    c = int(np.argmax(-pts[:, 0] + pts[:, 1]))         # upper-left corner
    if block == "in_plane":
        return np.array([a * nc + 0, a * nc + 1, b * nc + 1])
    return np.array([a * nc, b * nc, c * nc])


def _matrix_free(scene: Scene, grid: Grid, block: str, consts=None, fac=None, mu=None):
    """The matrix-free operator of a block for ADR and AMG (factors recomputed when not given)."""
    from .forces import MatrixFreeOperator

    if fac is None or mu is None:
        fac, mu, _ = surface_factors(grid, enabled=scene.discretization.surface_correction)
    if consts is None:
        mat = scene.material
        consts = PDConstants.of(mat.E, mat.nu, scene.plate.thickness, grid.delta, mat.shear_correction)
    return MatrixFreeOperator(grid, consts, fac, mu, block)


def solve_block(scene: Scene, grid: Grid, K, f, block: str, method: str, rtol: float, *,
                consts=None, fac=None, mu=None, precond_operator=None, adr_snapshots=(),
                amg_engine: str = "auto") -> BlockSolution:
    """Solve one block.  ``method="adr"`` integrates with the matrix-free internal force
    (:mod:`pd_implicit.forces`; K only supplies the Gerschgorin mass), and AMG uses the same operator for
    its CG and finest level; ``consts``, ``fac``, ``mu`` are reused for it when given, else recomputed
    from the scene."""
    nc = 3 if block == "out_of_plane" else 2
    R = rigid_modes(grid, block)
    unsupported = all(scene.support_kind(e) == "free" for e in EDGES)
    Bn = near_nullspace(grid, block)
    kw = dict(B=Bn, maxiter=scene.solver.max_iterations, blocksize=nc, precond_operator=precond_operator,
              direct_backend=scene.solver.direct_backend, engine=amg_engine,
              h_over_dx=scene.plate.thickness / scene.discretization.spacing,
              thin=block == "out_of_plane" and scene.plate.thickness < scene.discretization.spacing)
    if not np.any(f):
        # the loads of this block cancel point by point (e.g. +M and -M on one edge): u = 0 exactly
        res = SolveResult(u=np.zeros(K.shape[0]), method=method, converged=True, iterations=0,
                          relative_residual=0.0, notes=[f"the {block.replace('_', '-')} loads cancel: zero solution"])
        return BlockSolution(block, K, f, res)
    mf = _matrix_free(scene, grid, block, consts, fac, mu) if method == "adr" else None
    if method != "adr":
        # AMG's CG and finest-level smoothing use the matrix-free K u (built only if AMG runs)
        kw["operator"] = lambda: _matrix_free(scene, grid, block, consts, fac, mu)
    if not unsupported:
        if mf is not None:
            kw["adr_options"] = {"operator": mf, "snapshots": tuple(adr_snapshots)}
        return BlockSolution(block, K, f, solve(K, f, method, rtol, **kw))
    # self-equilibrated load on a free plate: pin 3 DOFs, solve, project the rigid modes out.
    # ADR integrates the reduced system (the pinned DOFs removed); the other methods solve the same
    # system at full size with the pinned rows and columns set to the identity (and a zero load there),
    # which keeps the nodal blocks whole for the multigrid (pd-sa) and changes nothing for direct solves.
    from .forces import PinnedOperator, ReducedOperator, pinned_matrix

    pins = _pin_dofs(grid, block)
    keep = np.setdiff1d(np.arange(K.shape[0]), pins)
    # The pins carry a reaction of the order of the reduced system's residual in its softest
    # (rigid-like) modes, exactly the ones an iterative method resolves last: measured 6.4x rtol for
    # ADR on a free plate.  Iterative methods therefore solve the pinned system to rtol/20; the
    # whole system's residual is then checked against rtol below (converged only if it meets it).
    rtol_pin = rtol if method == "direct" else rtol / 20.0
    if mf is not None:
        kw["B"] = Bn[keep]
        kw["adr_options"] = {"operator": ReducedOperator(mf, keep)}
        res = solve(K[keep][:, keep].tocsr(), f[keep], method, rtol_pin, **kw)
        sol = res.u
    else:
        if precond_operator is not None:
            full_op = precond_operator
            kw["precond_operator"] = lambda: pinned_matrix(full_op() if callable(full_op) else full_op, pins)
        kw["operator"] = lambda: PinnedOperator(_matrix_free(scene, grid, block, consts, fac, mu), pins)
        fp = f.copy()
        fp[pins] = 0.0
        res = solve(pinned_matrix(K, pins), fp, method, rtol_pin, **kw)
        sol = res.u[keep]
    v = np.zeros(K.shape[0])      # the pinned solution (zero at the pins)
    v[keep] = sol
    u = v - R @ np.linalg.lstsq(R, v, rcond=None)[0]   # K R = 0: the residual does not change
    res.relative_residual = relative_residual(K, u, f)
    res.u = u
    res.converged = bool(res.converged and res.relative_residual <= max(rtol, res.tolerance or rtol))
    res.notes.append("unsupported plate under a self-equilibrated load: rigid-body modes removed "
                     "(the solution is L2-orthogonal to them)")
    return BlockSolution(block, K, f, res, rigid_modes_removed=True)


def run(scene: Scene, *, method: str | None = None, fracture: bool = True, progress=None,
        symmetry: bool | None = None, adr_snapshots=(), amg_engine: str = "auto") -> Result:
    """Solve a scene end to end. ``progress(msg)`` is called at each stage if given.

    ``symmetry`` (default: the scene's ``discretization.symmetry``) solves the half or quarter plate
    when the scene is mirror-symmetric (:mod:`pd_implicit.symmetry`); everything returned is for
    the whole plate.  ``adr_snapshots`` (relative residuals) keeps copies of an ADR run's state for
    the ParaView time series (:func:`pd_implicit.export.write_mesh`).  ``amg_engine`` (``auto``,
    ``pd-sa``, ``pyamg-sa``) is passed to :func:`pd_implicit.solvers.solve_amg` (for studies).
    """
    from . import symmetry as sym

    say = progress or (lambda msg: None)
    method = method or scene.solver.method
    use_sym = scene.discretization.symmetry if symmetry is None else symmetry
    t_all = time.perf_counter()
    timings = {}

    t = time.perf_counter()
    say("discretizing")
    full = build_grid(scene)
    blocks = scene.blocks
    check_held(scene, full, blocks)
    planes = sym.detect(scene, full) if use_sym else ()
    grid = build_grid(scene, symmetry=planes) if planes else full
    fac, mu, corr = surface_factors(grid, enabled=scene.discretization.surface_correction)
    timings["discretize"] = time.perf_counter() - t

    mat = scene.material
    consts = PDConstants.of(mat.E, mat.nu, scene.plate.thickness, grid.delta, mat.shear_correction)
    u = np.zeros((grid.n_real, 5))
    sols = {}
    timings["assemble"] = 0.0
    timings["solve"] = 0.0
    for block in blocks:
        t = time.perf_counter()
        say(f"assembling the {block.replace('_', '-')} block")
        K = assemble(grid, consts, fac, mu, block)
        f = load_vector(scene, grid, block)
        # AMG builds its hierarchy on the bond-only operator (one-horizon stencil, half the nonzeros),
        # assembled only if AMG runs (its time is then part of the solve)
        Kp = (lambda block=block: assemble(grid, consts, fac, mu, block, dilatation=False))
        timings["assemble"] += time.perf_counter() - t
        t = time.perf_counter()
        say(f"solving {K.shape[0]} DOFs ({method})")
        sol = solve_block(scene, grid, K, f, block, method, scene.solver.rtol,
                          consts=consts, fac=fac, mu=mu, precond_operator=Kp, adr_snapshots=adr_snapshots,
                          amg_engine=amg_engine)
        timings["solve"] += time.perf_counter() - t
        nc = len(BLOCK_COMPONENTS[block])
        u[:, list(BLOCK_COMPONENTS[block])] = sol.result.u.reshape(-1, nc)
        sols[block] = sol

    notes = []
    if "out_of_plane" in blocks and scene.plate.thickness < THIN_WARNING * scene.discretization.spacing:
        notes.append(f"thin plate: h/dx = {scene.plate.thickness / scene.discretization.spacing:.3g} < "
                     f"{THIN_WARNING:g}; below h/dx ~ 0.5 the PD Mindlin discretization is not reliable (measured "
                     "against the model's own energy release rate: EDI K1 within 0.5 % for h/dx >= 1, 1-2 % at "
                     "0.5, 30 % to a wrong sign at 0.2-0.05; docs/stability.md): use a spacing <= h")
    if planes:
        u = sym.expand(full, grid, u)
        notes.append(f"symmetry: solved the {sym.describe(planes)}, {grid.n_real} of {full.n_real} points; "
                     "all results are for the whole plate")
    result = Result(scene=scene, grid=full, u=u, blocks=sols, timings=timings, factors=fac, mu=mu,
                    correction_report=corr, notes=notes, solve_grid=grid, symmetry=planes)
    t = time.perf_counter()
    if fracture and scene.cracks:
        say("computing fracture parameters")
        from .fracture import fracture_parameters

        result.fracture = fracture_parameters(result)
    timings["fracture"] = time.perf_counter() - t
    timings["total"] = time.perf_counter() - t_all
    return result
