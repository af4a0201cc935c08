"""Orchestration: scene -> discrete model -> one system per block -> solve -> expand -> (fracture) -> Result.

Nothing numerical lives here; each step calls the room that owns it (``core`` builds the model and its
systems, ``linalg`` solves them, ``post`` computes the fracture parameters) and times it.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from .core import symmetry as sym
from .core.grid import BLOCK_COMPONENTS, Grid, block_size
from .core.system import BlockSystem, DiscreteModel, block_system, discretize
from .linalg.memory import peak_memory_mb  # noqa: F401  (re-exported: it lived here)
from .linalg.options import SolveOptions
from .linalg.result import SolveResult
from .linalg.solve import solve
from .scene import Scene


@dataclass
class BlockSolution:
    system: BlockSystem
    result: SolveResult

    @property
    def block(self) -> str:
        return self.system.block

    @property
    def K(self):
        return self.system.K

    @property
    def f(self) -> np.ndarray:
        return self.system.f

    @property
    def rigid_modes_removed(self) -> bool:
        return self.system.nullspace is not None


@dataclass
class Result:
    """A solved scene (:func:`run`, :func:`pd_implicit.solve_scene`), always for the whole plate (under symmetry
    ``grid`` and ``u`` are built from the solved part, ``solve_grid`` and ``solve_u``, when first read).

    ``u`` (N, 5): u, v, w, theta_x, theta_y at ``grid.points`` (N, 2); ``fracture``: one
    :class:`~pd_implicit.post.fracture.TipResult` per crack tip; ``blocks``: each DOF block's system and
    solve (method, iterations, residual); ``timings`` in seconds; ``notes`` what the user should know;
    ``symmetry`` the mirror planes or half-turn used. ``print(result)`` says what was solved; :meth:`plot`,
    :meth:`field`, :meth:`write_npz`, :meth:`write_vtu`, :meth:`write_json` and :meth:`fracture_table` give
    its pictures, fields, files and the table of tips."""

    scene: Scene
    grid: Grid                        # the whole plate
    u: np.ndarray                     # (n_real, 5)
    blocks: dict = field(default_factory=dict)
    timings: dict = field(default_factory=dict)
    fracture: list = field(default_factory=list)     # pd_implicit.post.fracture.TipResult per tip
    factors: np.ndarray | None = None
    mu: float = 0.0
    correction_report: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)
    holes: list = field(default_factory=list)        # per hole: the rim values (pd_implicit.post.rim.rim_values)
    solve_grid: Grid | None = None    # the grid that was solved (a half/quarter under symmetry)
    symmetry: tuple = ()              # mirror planes used ("x": x = 0, "y": y = 0), or ("point",): the half-turn
    solve_u: np.ndarray | None = None  # the solution on ``solve_grid`` (n_solved, 5)
    _kinematics: object = field(default=None, init=False, repr=False, compare=False)
    _solve_kinematics: object = field(default=None, init=False, repr=False, compare=False)
    #: under symmetry, the discrete model whose whole grid ``grid`` and ``u`` are built from on first use
    _model: object = field(default=None, init=False, repr=False, compare=False)

    def _whole(self, name: str) -> None:
        """Under symmetry, on first use: the whole plate's grid (``name == "grid"``), or the solution expanded onto
        the whole plate's points (``"u"``, which needs only their cells: no families are built)."""
        model = self._model
        if name == "grid":
            self.__dict__["_grid"] = model.full
        else:
            whole = model.whole_points if model.whole_points is not None else model.full
            self.__dict__["_u"] = sym.expand(whole, self.solve_grid, self.solve_u)

    @property
    def n_points(self) -> int:
        """Plate points of the whole plate (without building its grid under symmetry)."""
        if self.__dict__.get("_grid") is None and self._model is not None:
            return self._model.n_whole
        return int(self.grid.n_real)

    @property
    def solve_kinematics(self):
        """:attr:`kinematics` on the solved grid (the fracture parameters of a reduced solve use it)."""
        if self._solve_kinematics is None:
            if self.solve_grid is None or self.solve_u is None or not self.symmetry:
                return self.kinematics
            from .post.resultants import scene_kinematics

            self._solve_kinematics = scene_kinematics(self.scene, self.solve_grid, self.solve_u)
        return self._solve_kinematics

    @property
    def converged(self) -> bool:
        return all(b.result.converged for b in self.blocks.values())

    @property
    def dofs(self) -> int:
        return int(sum(b.system.n for b in self.blocks.values()))

    @property
    def nnz(self) -> int:
        return int(sum(b.system.nnz for b in self.blocks.values()))

    @property
    def kinematics(self):
        """Gradients and resultants of ``u`` (:func:`pd_implicit.post.resultants.kinematics`), computed once
        and shared by the fracture parameters and the exported fields."""
        if self._kinematics is None:
            from .post.resultants import result_kinematics

            self._kinematics = result_kinematics(self)
        return self._kinematics

    # ------------------------------------------------- for users: pictures, files, tables (io does the work)
    def plot(self, field: str = "w", output=None, *, levels: int = 20, dpi: int = 150):
        """Filled contours of ``field`` (``u, v, w, theta_x, theta_y``, ``M_xx`` ... ``N_xy``, the strain energy
        densities, ``broken_bond_fraction``) with the cracks and holes drawn, as ``pd-implicit plot`` draws it.
        With ``output`` (a .png, .pdf or .svg path) the picture is written and its path returned; without, the
        matplotlib figure is returned (shown by a notebook, or ``plt.show()``)."""
        from .io.figures import figure, render

        data = self._fields(field)
        if output is None:
            return figure(data, field, levels=levels)
        render(data, field, output, levels=levels, dpi=dpi)
        return str(output)

    def field(self, name: str):
        """The values of the field ``name`` (as :meth:`plot` names them) at ``grid.points``, an (N,) array."""
        from .io.figures import field_values

        return field_values(self._fields(name), name)

    def _fields(self, name: str) -> dict:
        """RESULT.npz's arrays (:func:`pd_implicit.io.results.npz_arrays`), once ``name`` is known to be one."""
        from .errors import InputError
        from .io.figures import available_fields
        from .io.results import npz_arrays

        data = npz_arrays(self)
        names = available_fields(data)
        if name not in names:
            raise InputError("field", f"unknown field {name!r}; available: {', '.join(names)}")
        return data

    def write_npz(self, path) -> str:
        """Write RESULT.npz (:func:`pd_implicit.io.results.write_npz`); returns its path."""
        from .io.results import write_npz

        write_npz(self, path)
        return str(path)

    def write_vtu(self, path, *, history: bool = True) -> list[str]:
        """Write the ParaView files (:func:`pd_implicit.io.mesh.write_mesh`: ``path`` as .vtu or .xdmf, with
        its crack and hole siblings and, after an ADR solve with snapshots, a time series); returns the
        paths written."""
        from .io.mesh import check_mesh_path, write_mesh

        check_mesh_path(path)
        return write_mesh(self, path, history=history)

    def write_json(self, path) -> str:
        """Write SUMMARY.json (:func:`pd_implicit.io.results.summary_dict`); returns its path."""
        from .io.results import summary_dict, write_json

        write_json(summary_dict(self), path)
        return str(path)

    def fracture_table(self):
        """One row per crack tip (:func:`pd_implicit.io.results.tip_rows`: place, direction, the means over
        the domains of K1, K2, K3, K_I, K_II and J, the kink angle, the spread of K1 and K_I over the domains):
        a pandas DataFrame when pandas is installed, else a list of dicts."""
        from .io.results import as_table, tip_rows

        return as_table(tip_rows(self))

    def __repr__(self) -> str:
        """What was solved: the plate, its grid, each block's solver and outcome, the tips' K."""
        sc, p = self.scene, self.scene.plate
        what = [f"{len(sc.cracks)} crack(s)" if sc.cracks else "", f"{len(sc.holes)} hole(s)" if sc.holes else "",
                "loads " + ", ".join(sorted({ld.kind for ld in sc.loads}))]
        lines = [f"Result: plate {p.width:g} x {p.length:g} x {p.thickness:g}, E = {sc.material.E:g}, "
                 f"nu = {sc.material.nu:g}; " + "; ".join(w for w in what if w),
                 f"  grid: spacing {sc.discretization.spacing:g}, {self.n_points:,} points"
                 + (f" ({sym.describe(self.symmetry)} solved)" if self.symmetry else "")]
        for name, b in self.blocks.items():
            r = b.result
            lines.append(f"  {name}: {b.system.n:,} DOFs by {r.method}" + (f" ({r.backend})" if r.backend else "")
                         + f", {'converged' if r.converged else 'NOT converged'}, {r.iterations} iterations, "
                         f"relative residual {r.relative_residual:.2e}")
        if "total" in self.timings:
            lines.append(f"  time {self.timings['total']:.2f} s")
        for i, tip in enumerate(self.fracture):
            lines.append(f"  tip {i} at ({tip['tip'][0]:.4g}, {tip['tip'][1]:.4g}): K1 {tip['K1_mean']:.4g}, "
                         f"K_I {tip['K_I_mean']:.4g}, J {tip['J_mean']:.4g}")
        for i, hole in enumerate(self.holes):
            rim = [f"{key} max {hole[key + '_max']:.4g} at {hole[key + '_angle_deg']:.1f} deg"
                   + (f" (SCF {hole[scf]:.4g})" if hole.get(scf) is not None else "")
                   for key, scf in (("N_tt", "scf_membrane"), ("M_tt", "scf_bending"))
                   if hole.get(key + "_max") is not None]
            if rim:
                lines.append(f"  hole {i} at ({hole['center'][0]:.4g}, {hole['center'][1]:.4g}): " + "; ".join(rim))
        return "\n".join(lines)

    def external_work(self) -> float:
        """``f . u`` of the whole plate: the work of the loads, twice the strain energy at equilibrium (the
        potential energy is ``-f . u / 2``). Energy release rates by crack extension are differences of it."""
        from .core.loads import load_vector

        return float(sum(load_vector(self.scene, self.grid, b) @ self.u[:, list(BLOCK_COMPONENTS[b])].ravel()
                         for b in self.blocks))


def _lazy_whole(name: str) -> property:
    key = "_" + name

    def get(self):
        if self.__dict__.get(key) is None and self.__dict__.get("_model") is not None:
            self._whole(name)
        return self.__dict__.get(key)

    def put(self, value):
        self.__dict__[key] = value

    return property(get, put, doc=f"the whole plate's ``{name}`` (under symmetry built from the solved part on "
                                  "first use: the fields and files need it, the fracture parameters do not)")


Result.grid = _lazy_whole("grid")
Result.u = _lazy_whole("u")


#: below this h/dx an out-of-plane result carries a warning note (docs/stability.md)
THIN_WARNING = 0.5


def solve_options(scene: Scene, *, amg_engine: str = "auto", adr_snapshots=()) -> SolveOptions:
    """The linear solvers' options of a scene's ``[solver]`` table."""
    s = scene.solver
    return SolveOptions(rtol=s.rtol, max_iterations=s.max_iterations, direct_backend=s.direct_backend,
                        amg_engine=amg_engine, adr_snapshots=tuple(adr_snapshots))


def run(scene: Scene, *, method: str | None = None, fracture: bool = True, progress=None,
        symmetry: bool | None = None, adr_snapshots=(), amg_engine: str = "auto", x0: np.ndarray | None = None,
        amg_cache: dict | None = None, held: bool = True, previous: tuple | None = None) -> Result:
    """Solve a scene end to end. ``progress(msg)`` is called at each stage if given.

    ``symmetry`` (default: the scene's ``discretization.symmetry``) solves the half or quarter plate
    when the scene is mirror-symmetric, the half when it is half-turn-symmetric
    (:mod:`pd_implicit.core.symmetry`); everything returned is for the whole plate.  ``adr_snapshots`` (relative residuals) keeps copies of an ADR run's state for
    the ParaView time series (:func:`pd_implicit.io.mesh.write_mesh`).  ``amg_engine`` (``auto``,
    ``pd-sa``, ``pyamg-sa``) is passed to :func:`pd_implicit.linalg.amg.solve_amg` (for studies).
    ``x0``: a whole-plate solution (n_real, 5) on the same plate points (a previous step of a crack growth run):
    the iterative methods then solve for the correction ``K du = f - K x0`` (:func:`warm_solve`); the direct one
    ignores it.  ``amg_cache``: a dict that keeps each block's pd-sa hierarchy for the next run of the same grid
    (:func:`pd_implicit.linalg.amg.solve_amg`); the caller owns it.  ``held=False`` skips the check that every
    piece is held (:func:`pd_implicit.core.modes.check_held`): for a caller that knows the pieces have not changed
    (:func:`pd_implicit.growth.needs_held_check`).  ``previous``: ``(result.grid, result.solve_grid)`` of a solve of
    this scene with other cracks (a growth step): the grids are rebuilt near the changed segments only
    (:func:`pd_implicit.core.system.discretize`).
    """
    say = progress or (lambda msg: None)
    method = method or scene.solver.method
    options = solve_options(scene, amg_engine=amg_engine, adr_snapshots=adr_snapshots)
    if amg_cache is not None:
        options = replace(options, amg_cache=amg_cache)
    t_all = time.perf_counter()
    timings = {}

    _check_scene_fits(scene, method, options, symmetry)
    t = time.perf_counter()
    say("discretizing")
    model = discretize(scene, symmetry=symmetry, held=held, previous=previous)
    timings["discretize"] = time.perf_counter() - t
    timings.update({f"discretize_{k}": v for k, v in model.phases.items()})

    sols = {}
    timings["assemble"] = 0.0
    timings["solve"] = 0.0
    for block in scene.blocks:
        t = time.perf_counter()
        say(f"assembling the {block.replace('_', '-')} block")
        system = block_system(model, block)
        system.keep_bond_only = False           # solved once: pd-sa frees it once its hierarchy is built
        _build_operators(system, method, options)
        timings["assemble"] += time.perf_counter() - t
        t = time.perf_counter()
        say(f"solving {system.n} DOFs ({method})")
        start = None if x0 is None else _restricted(x0, model, block)
        sols[block] = BlockSolution(system, warm_solve(system, method, options, start))
        timings["solve"] += time.perf_counter() - t

    result = make_result(model, sols, timings=timings)
    t = time.perf_counter()
    if fracture and scene.cracks:
        say("computing fracture parameters")
        from .post.fracture import fracture_parameters

        result.fracture = fracture_parameters(result)
        result.notes += _slender_notes(scene, result.fracture) + _k3_notes(scene, result.fracture)
    timings["fracture"] = time.perf_counter() - t
    if scene.holes:
        t = time.perf_counter()
        say("computing the rim values of the holes")
        from .post.rim import rim_values

        result.holes = rim_values(result)
        timings["rim"] = time.perf_counter() - t
    timings["total"] = time.perf_counter() - t_all
    return result


def _restricted(x0: np.ndarray, model: DiscreteModel, block: str) -> np.ndarray:
    """A whole-plate solution's DOFs of ``block`` on the model's solve grid (its plate points are cells of the
    whole plate, offset by i0, j0 under a symmetry reduction)."""
    g = model.grid
    ij = g.ij[: g.n_real]
    whole = model.whole_points if model.whole_points is not None else model.full
    k = whole.point_of_cell(ij[:, 0] + g.i0, ij[:, 1] + g.j0)
    return np.ascontiguousarray(x0[k][:, list(BLOCK_COMPONENTS[block])]).ravel()


def warm_solve(system: BlockSystem, method: str, options, x0: np.ndarray | None) -> SolveResult:
    """:func:`pd_implicit.linalg.solve.solve` started from ``x0`` (None: cold): the iterative methods solve the
    correction ``K du = f - K x0`` to ``rtol ||f|| / ||f - K x0||`` and return ``x0 + du`` with the whole
    system's true residual; a direct solve (``method`` direct, or ``auto`` choosing it) ignores ``x0``."""
    from .linalg.solve import choose_method

    chosen = choose_method(system, options)[0] if method == "auto" else method
    if x0 is None or chosen == "direct" or not np.any(x0):
        return solve(system, method, options)
    from .linalg.result import relative_residual

    f = system.f
    op = system.operator()
    if system.nullspace is not None:
        from .linalg.constraints import remove_modes

        x0 = remove_modes(x0, system.nullspace)
    r = f - op @ x0
    from .linalg.multigrid import norm2

    nf, nr = norm2(f), norm2(r)
    if nr <= options.rtol * nf:
        return SolveResult(u=x0, method=chosen, converged=True, iterations=0, relative_residual=nr / nf,
                           notes=["warm start: the previous solution already meets rtol"])
    system.f = r
    try:
        res = solve(system, method, replace(options, rtol=min(0.5, options.rtol * nf / nr)))
    finally:
        system.f = f
    res.u = x0 + res.u
    # AMG's residual is the true one of the correction, ||r - K du|| / ||r||, and f - K (x0 + du) = r - K du: the
    # whole system's to rounding (4 eps |K||u|, far below rtol ||f|| but for the thinnest plates), without one more
    # product (1 of a growth step's 51, docs/growth.md); the other methods' residuals are recomputed
    res.relative_residual = (res.relative_residual * nr / nf if res.method == "amg"
                             else relative_residual(op, res.u, f))
    res.converged = bool(np.all(np.isfinite(res.u)) and res.relative_residual <= options.rtol * (1 + 1e-6))
    res.notes.append(f"warm start from the previous step (initial relative residual {nr / nf:.3g})")
    return res


#: stored entries of K per entry of the bond-only operator (its stencil is two horizons wide, the bond-only
#: one; measured 2.1 out of plane at delta = 3.015), rounded up for the in-plane block
K_PER_BOND_ENTRY = 4.0


def _matrix_free(method: str, options) -> bool:
    """Does ``method`` apply K without assembling it (ADR, and pd-sa: ``amg`` unless PyAMG's engine is asked
    for)?"""
    return method == "adr" or (method in ("amg", "auto") and options.amg_engine != "pyamg-sa")


def _check_memory(what: str, bond_entries: float, matrix_free: bool) -> None:
    """Refuse up front (exit 3) a solve whose estimate exceeds the memory available, with the remedy."""
    from .linalg.memory import check_fits, estimate_solve_bytes

    need = estimate_solve_bytes(bond_entries, matrix_entries=0 if matrix_free else K_PER_BOND_ENTRY * bond_entries)
    check_fits(need, what, "use the mirror or half-turn symmetry the scene has (it is on by default), a coarser "
                           "spacing" + ("" if matrix_free else ", or --solver amg (K is then applied matrix-free)"))


def _check_scene_fits(scene: Scene, method: str, options, symmetry) -> None:
    """Before the grid is built: a low estimate of each block's memory from the scene alone (points, the
    symmetry its geometry allows, pi (delta/dx)^2 + 1 bonds a point where the grid has ~ 36 at delta = 3.015),
    refused like :func:`_build_operators`' exact check: what this refuses cannot fit, the exact check after
    discretizing catches the rest (a 2000 x 2000 whole plate used to build its 4 M-point grid for 54 s before
    being refused; now 0.8 s)."""
    import math

    points = sym.solved_points(scene, symmetry)
    per_point = math.pi * scene.discretization.horizon ** 2 + 1.0
    for block in scene.blocks:
        nc = block_size(block)
        _check_memory(f"the solve of about {points * nc:,.0f} DOFs ({block.replace('_', '-')}, estimated from the "
                      "scene)", points * per_point * nc * nc, _matrix_free(method, options))


def _build_operators(system: BlockSystem, method: str, options) -> None:
    """Build what ``method`` will apply (so that ``timings_s.assemble`` holds it): for the pd-sa multigrid the
    bond-only matrix (the matrix-free operator is built in the solve, after the hierarchy, when the bond-only
    matrix has been freed; K itself is never assembled), for PyAMG's engine K and the
    bond-only matrix, for ADR the matrix-free operator (its Gerschgorin mass is computed from it when the solve
    starts, K is never assembled), for a direct solve K; the memory is checked first."""
    from .linalg.solve import choose_method

    if method == "auto":
        method, _ = choose_method(system, options)
    g = system.grid
    bond_entries = (int(g.fam_ptr[g.n_real]) + g.n_real) * system.blocksize ** 2     # within 0.3 % (measured)
    _check_memory(f"the {method} solve of {system.n:,} DOFs ({system.block.replace('_', '-')})", bond_entries,
                  _matrix_free(method, options))
    reused = False
    if options.amg_cache is not None:
        from .linalg.amg import hierarchy_key

        reused = hierarchy_key(system.n, system.blocksize) in options.amg_cache
    if method == "amg" and reused:
        pass                                    # the hierarchy of a previous step is reused: no bond-only matrix
    elif method == "amg":
        system.bond_only()
        if not _matrix_free(method, options):
            system.K
        # pd-sa builds the matrix-free operator itself, after its hierarchy, once the bond-only matrix is freed
    elif method == "adr":
        system.operator()
    else:
        system.K


def make_result(model: DiscreteModel, sols: dict, *, timings: dict | None = None) -> Result:
    """The :class:`Result` of solved blocks (``{block: BlockSolution}``): the blocks' solutions put
    together point by point and, under symmetry, mirrored onto the whole plate."""
    grid = model.grid
    u = np.zeros((grid.n_real, 5))
    for block, sol in sols.items():
        u[:, list(BLOCK_COMPONENTS[block])] = sol.result.u.reshape(-1, block_size(block))
    lazy = bool(model.symmetry) and model.whole_points is not None
    whole_u = sym.expand(model.full, grid, u) if model.symmetry and not lazy else u
    res = Result(scene=model.scene, grid=None if lazy else model.full, u=None if lazy else whole_u, blocks=dict(sols),
                 timings=timings if timings is not None else {}, factors=model.factors, mu=model.mu,
                 correction_report=model.correction_report, notes=_notes(model.scene, model), solve_grid=grid,
                 symmetry=model.symmetry, solve_u=u)
    if lazy:
        res._model = model          # the whole grid and u are built on first use (Result._whole)
    return res


#: |K3| below this fraction of the larger of |K1|, |K2| is the zero of a symmetric field (round-off), not a value
K3_ZERO = 1e-8
K3_NOTE = ("K3 is indicative only: against an independent FE of an inclined crack under remote bending (h/a = 2) it was "
           "26-34 % low at 15 degrees, 25-27 % high at 45 and 6-8 % high at 75 (dx = 0.04 and 0.02), with no convergence "
           "shown, and it moved from +25 % to -30 % when the 45-degree crack was shifted by a quarter spacing off the "
           "grid points it runs through; K1 and K2 there within 1-4 % (docs/fracture.md, \"Against independent finite "
           "elements\" and \"K3: a completed auxiliary field\")")


def _k3_notes(scene: Scene, tips) -> list:
    """The note on K3 (:data:`K3_NOTE`) when a plate-crack tip has one that is not the zero of a symmetric field."""
    if "out_of_plane" not in scene.blocks:
        return []
    for tip in tips:
        ok = [i for i, v in enumerate(tip.domains_valid) if v] or list(range(len(tip.K3)))    # as the reported mean
        if not ok:
            continue
        k1, k2, k3 = (abs(float(np.mean([getattr(tip, k)[i] for i in ok]))) for k in ("K1", "K2", "K3"))
        if np.isfinite(k3) and k3 > K3_ZERO * max(k1, k2, 1e-300):
            return [K3_NOTE]
    return []


def _slender_notes(scene: Scene, tips) -> list:
    """A note per plate-crack tip whose EDI is expected to be biased high by the slenderness (measured fit,
    docs/fracture.md "Slender plates"), with the domain that keeps it within about 1 %."""
    if "out_of_plane" not in scene.blocks:
        return []
    from .post.fracture import slender_edi_bias

    dx, h = scene.discretization.spacing, scene.plate.thickness
    out = []
    for k, tip in enumerate(tips):
        doms = [d for d, ok in zip(tip.domains, tip.domains_valid) if ok] or list(tip.domains)
        est = [slender_edi_bias(scene, tip, r_in, r_out, h, dx) for r_in, r_out in doms]
        bias = float(np.mean([e[0] for e in est]))          # of the reported mean over the valid domains
        _, a, rule = est[0]
        if bias > 0.01:
            out.append(f"tip {k}: a slender plate for these fracture domains (a / max(h, dx) = {a / max(h, dx):.0f}): "
                       f"K1 may be about {100 * bias:.0f} % high (J twice that; a measured trend, docs/fracture.md); "
                       f"domains [{rule[0]:g}, {rule[1]:g}] keep it within about 1 %")
    return out


def _notes(scene: Scene, model) -> list:
    notes = []
    alpha = scene.discretization.shear_stabilization
    if "out_of_plane" in scene.blocks and model.h_over_dx < THIN_WARNING and alpha == 0.0:
        notes.append(f"thin plate: h/dx = {model.h_over_dx:.3g} < "
                     f"{THIN_WARNING:g}; below h/dx ~ 0.5 the PD Mindlin discretization is not reliable (measured "
                     "against the model's own energy release rate: EDI K1 within 0.5 % for h/dx >= 1, 1-2 % at "
                     "0.5, 30 % to a wrong sign at 0.2-0.05; docs/stability.md): use a spacing <= h or the "
                     "default shear_stabilization")
    elif "out_of_plane" in scene.blocks and model.h_over_dx < THIN_WARNING:
        s = min(1.0, model.h_over_dx**2 / alpha)
        notes.append(f"thin plate: h/dx = {model.h_over_dx:.3g} < {THIN_WARNING:g}; the shear stiffness is capped at "
                     f"k_s G h^3 / ({alpha:g} dx^2) (x{s:.3g}), which removes shear locking (measured, docs/model.md: "
                     "EDI K1 within 1.1 % of the model's energy release rate at h/dx = 0.4 ... 0.1, W/2h = 200); K1 "
                     "still carries the error of the coarse spacing")
    if model.symmetry:
        notes.append(f"symmetry: solved the {sym.describe(model.symmetry)}, {model.grid.n_real} of "
                     f"{model.n_whole} points; all results are for the whole plate")
    return notes
