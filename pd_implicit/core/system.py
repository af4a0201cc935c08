"""The block-system builder: scene -> discrete model -> one linear system per DOF block.

Every caller that solves (the pipeline, ``pd-implicit bench``, the studies in ``validation/``) goes
through here, so the chain scene -> grid -> surface factors -> constants -> K, f, near-nullspace, bond-only
operator, matrix-free operator is written once and reads the material from the scene.

:func:`discretize`
    the whole plate's grid, the check that every piece is held, the mirror planes the scene allows
    (:mod:`pd_implicit.core.symmetry`), the grid that is solved (half or quarter under symmetry), its
    surface-correction factors and the PD constants: a :class:`DiscreteModel`.
:func:`block_system`
    f of one block, with what the solvers may need beside it: a :class:`BlockSystem`, which is a
    :class:`pd_implicit.linalg.options.LinearSystem`.  K itself (the two-horizon stencil), the bond-only
    operator (AMG's hierarchy) and the matrix-free operator (AMG's CG and smoothing, ADR's steps and mass) are
    built on first use and kept: a pd-sa or ADR solve never assembles K (issue 17: at 1000 x 1000 points it
    would be ~700 M nonzeros).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from ..linalg.constraints import PinnedOperator, pin_bsr_in_place, pinned_matrix
from ..scene import Scene, SceneError
from . import free_edge, rim_fit
from . import symmetry as sym
from .constants import PDConstants
from .correction import surface_factors
from .force import MatrixFreeOperator
from .grid import Grid, block_size, build_grid, grid_layout
from .loads import load_vector
from .modes import check_held, near_nullspace, pin_dofs, point_support_points, rigid_modes
from .regrid import regrid_cracks
from .stiffness import assemble, assemble_bond_only_bsr, count_nonzeros

__all__ = ["DiscreteModel", "BlockSystem", "discretize", "block_system"]


@dataclass
class DiscreteModel:
    """The discrete model of a scene: grids, surface-correction factors, PD constants."""

    scene: Scene
    _full: Grid | None         # the whole plate's grid (built on first use of ``full`` under symmetry)
    grid: Grid                 # the grid that is solved (``full``, or a half/quarter under symmetry)
    symmetry: tuple            # mirror planes used ("x": x = 0, "y": y = 0), or ("point",): the half-turn
    factors: np.ndarray        # surface-correction factors of ``grid`` (n_all, 6 or 11)
    mu: float                  # their bond-averaging weight
    correction_report: dict
    consts: PDConstants
    #: seconds of each phase of :func:`discretize`: the whole plate's grid, the held check, the symmetry
    #: detection with the reduced grid, the surface correction (``timings_s.discretize_<phase>``)
    phases: dict = field(default_factory=dict)
    #: the whole plate's points alone (no families; :meth:`pd_implicit.core.grid.Layout.grid`) under symmetry:
    #: its cells, load vectors and point supports, what a reduced run needs of the whole plate
    whole_points: Grid | None = None

    @property
    def full(self) -> Grid:
        """The whole plate's grid: the solved one without symmetry; under symmetry built on first use (the
        reduced run's checks, solve and fracture parameters do not need it; the whole plate's fields do)."""
        if self._full is None:
            self._full = build_grid(self.scene)
        return self._full

    @property
    def n_whole(self) -> int:
        """Plate points of the whole plate (without building its grid)."""
        if self._full is not None:
            return self._full.n_real
        return self.whole_points.n_real

    @property
    def h_over_dx(self) -> float:
        return self.scene.plate.thickness / self.scene.discretization.spacing


def discretize(scene: Scene, *, symmetry: bool | None = None, grid: Grid | None = None,
               held: bool = True, previous: tuple | None = None) -> DiscreteModel:
    """The discrete model of ``scene`` (module docstring).  ``symmetry``: reduce by mirror planes where the
    scene allows it (default: the scene's ``discretization.symmetry``).  ``grid``: solve on this grid
    instead (no check, no reduction; for studies that build their own).  ``previous``: ``(whole-plate grid, solve
    grid)`` of a scene that differs from this one in its cracks only (a crack growth step): the grids are rebuilt
    near the changed segments only (:func:`pd_implicit.core.regrid.regrid_cracks`, the same arrays); a third item,
    that scene's loads, lets the symmetry check skip the load vectors when they are the same."""
    phases = {}
    clock = time.perf_counter()

    def lap(name):
        nonlocal clock
        now = time.perf_counter()
        phases[name] = now - clock
        clock = now

    whole = None
    if grid is not None:
        full, planes = grid, tuple(grid.symmetry)
    else:
        use = scene.discretization.symmetry if symmetry is None else symmetry
        planes = sym.detect(scene) if use else ()
        if planes:      # the checks on the whole plate's layout, not its grid (issue 30)
            layout = grid_layout(scene)
            # an empty plate (holes over all of it) is refused by the whole plate's held check, below
            # a growth step whose loads are the previous step's (``previous[2]``, compared): that step's reduction checked
            # their symmetry, so only the cracks' part of the check is repeated
            known = (tuple(previous[1].symmetry) if previous is not None and previous[1] is not None
                     and len(previous) > 2 and previous[2] == scene.loads else ())
            planes = sym.detect(scene, layout=layout, loads_known=known) if layout.n_real else ()
            whole = layout.grid() if planes else None
        lap("symmetry")
        if planes:
            full = None
            if previous is not None and previous[1] is not None and set(previous[1].symmetry) == set(planes):
                grid = regrid_cracks(previous[1], scene)        # a growth step: rebuilt near the new segments only
            else:
                grid = build_grid(scene, symmetry=planes)
            lap("grid")
            if held:        # False: the caller knows the pieces are those of a scene already checked (crack growth)
                sym.check_held_reduced(scene, grid, whole, scene.blocks)
            lap("held")
        else:
            full = grid = (regrid_cracks(previous[0], scene) if previous is not None and previous[0] is not None
                           else build_grid(scene))
            lap("grid")
            if held:
                check_held(scene, full, scene.blocks)
            lap("held")
    fac, mu, report = surface_factors(grid, enabled=scene.discretization.surface_correction)
    if report.get("scheme") == "moments":
        fac, edge_report = free_edge.apply(scene, grid, fac)
        report.update(edge_report)
        if rim_fit.enabled() and scene.holes:
            fac, rim_report = rim_fit.apply(scene, grid, fac)
            report.update(rim_report)
    lap("correction")
    return DiscreteModel(scene=scene, _full=full, grid=grid, symmetry=planes, factors=fac, mu=mu,
                         correction_report=report, consts=PDConstants.of_scene(scene), phases=phases,
                         whole_points=whole)


@dataclass
class BlockSystem:
    """One DOF block of a discrete model as a linear system (``pd_implicit.linalg.options.LinearSystem``)."""

    block: str
    model: DiscreteModel
    f: np.ndarray
    nullspace: np.ndarray | None = None   # the rigid modes, for an unsupported plate
    pins: np.ndarray | None = None        # the DOFs pinned to remove them
    fixed: np.ndarray | None = None       # DOFs held at zero by point supports (already pinned in K and f)
    #: keep the bond-only matrix after a pd-sa hierarchy is built from it (for another solve of the same system);
    #: the pipeline, which solves each system once, sets False: the matrix is then freed before the matrix-free
    #: operator is built (issue 17: the two are the largest arrays of a solve, 2.8 and 1.2 KB a point)
    keep_bond_only: bool = True
    #: the values' dtype of :meth:`bond_only`: float32 halves its memory (1.4 against 2.5 KB a point, the largest
    #: array of a pd-sa setup); it builds the preconditioner only (the hierarchy; the smoother's diagonal blocks stay
    #: float64), never the K that CG applies or the residual (docs/performance.md "Memory a point")
    preconditioner_dtype: type = np.float32
    # built on first use; ``dataclasses.replace(system)`` is a copy without them (to time their building)
    _bond_only: sp.csr_matrix | None = field(default=None, init=False, repr=False)
    _operator: MatrixFreeOperator | None = field(default=None, init=False, repr=False)
    _K: sp.csr_matrix | None = field(default=None, init=False, repr=False)
    _nnz: int | None = field(default=None, init=False, repr=False)

    @property
    def K(self) -> sp.csr_matrix:
        """The assembled stiffness (the full two-horizon stencil, point supports pinned), assembled on first use:
        the direct solvers, PyAMG's engine and the cross-checks read it; the pd-sa multigrid and ADR do not
        (they apply K matrix-free, pd-sa builds its hierarchy on :meth:`bond_only`, ADR's mass and the rounding
        floor come from :meth:`operator`'s ``diag_abs_rowsum`` / ``abs_matvec``)."""
        if self._K is None:
            m = self.model
            K = assemble(m.grid, m.consts, m.factors, m.mu, self.block)
            self._K = pinned_matrix(K, self.fixed) if self.fixed is not None else K
        return self._K

    @property
    def near_nullspace(self) -> np.ndarray:
        """AMG's candidates (:func:`pd_implicit.core.modes.near_nullspace`), computed on each call from the points
        (the same bits every time) and not held: at 2000 x 2000 points they are 0.58 GB (144 B a point) that a pd-sa
        solve reads once, when it builds the tentative prolongator (issue 30)."""
        return near_nullspace(self.model.grid, self.block)

    @property
    def assembled(self) -> bool:
        """Whether K has been assembled (it is not after a matrix-free pd-sa or ADR solve)."""
        return self._K is not None

    @property
    def n(self) -> int:
        return int(self.f.shape[0])

    @property
    def nnz(self) -> int:
        """Stored entries of K: counted without assembling it when it was not needed
        (:func:`pd_implicit.core.stiffness.count_nonzeros`)."""
        if self._K is not None:
            return int(self._K.nnz)
        if self._nnz is None:
            m = self.model
            self._nnz = count_nonzeros(m.grid, self.block, second_order_shear=m.consts.second_order_shear)
        return self._nnz

    @property
    def grid(self) -> Grid:
        return self.model.grid

    @property
    def blocksize(self) -> int:
        return block_size(self.block)

    @property
    def h_over_dx(self) -> float:
        return self.model.h_over_dx

    @property
    def thin(self) -> bool:
        """Out of plane and thinner than the spacing (h/dx < 1): ill-conditioned for AMG."""
        return self.block == "out_of_plane" and self.h_over_dx < 1.0

    def bond_only(self, dtype=None) -> sp.bsr_matrix:
        """The bond-only operator (no dilatation terms: a one-horizon stencil, half the nonzeros,
        spectrally close to K) that AMG builds its hierarchy on; assembled on first use, in BSR straight from
        the assembler (:func:`pd_implicit.core.stiffness.assemble_bond_only_bsr`), its values in ``dtype``
        (default :attr:`preconditioner_dtype`, float32: it only builds preconditioners), its diagonal blocks
        in float64 as ``diag_blocks`` (the smoother's, bit for bit the float64 operator's)."""
        dtype = np.dtype(self.preconditioner_dtype if dtype is None else dtype)
        if self._bond_only is None or self._bond_only.dtype != dtype:
            self._bond_only = None
            m = self.model
            A, diag = assemble_bond_only_bsr(m.grid, m.consts, m.factors, m.mu, self.block, dtype=dtype)
            if self.fixed is not None:
                pin_bsr_in_place(A, diag, self.fixed)
            A.diag_blocks = diag
            self._bond_only = A
        return self._bond_only

    def done_with_bond_only(self) -> None:
        """The solver's hierarchy no longer needs :meth:`bond_only`: drop it unless :attr:`keep_bond_only`
        (it is assembled again if asked for)."""
        if not self.keep_bond_only:
            self._bond_only = None

    def operator(self) -> MatrixFreeOperator:
        """``K u`` without K (:mod:`pd_implicit.core.force`); built on first use."""
        if self._operator is None:
            m = self.model
            self._operator = MatrixFreeOperator(m.grid, m.consts, m.factors, m.mu, self.block)
            if self.fixed is not None:
                self._operator = PinnedOperator(self._operator, self.fixed)
        return self._operator


def block_system(model: DiscreteModel, block: str) -> BlockSystem:
    """f of ``block`` on the model's grid, K and the operators built when first needed (module docstring)."""
    g = model.grid
    f = load_vector(model.scene, g, block)
    unsupported = model.scene.unsupported
    fixed = None
    if block == "out_of_plane" and model.scene.point_supports:
        fixed = point_support_points(model.scene, g) * block_size(block)     # w of each held point (pinned in K)
        f = f.copy()
        f[fixed] = 0.0              # the support's reaction takes the load there
    R = rigid_modes(g, block) if unsupported else None
    if R is not None:
        check_equilibrium(f, R, block)
        if R.shape[1] == 0:
            R = None            # a symmetry-reduced free plate: the mirror planes hold every rigid mode
    return BlockSystem(block=block, model=model, f=f, nullspace=R,
                       pins=pin_dofs(g, block, R) if R is not None else None,
                       fixed=fixed if fixed is not None and fixed.size else None)


def check_equilibrium(f: np.ndarray, R: np.ndarray, block: str) -> None:
    """An unsupported plate's load must do no work on its rigid modes (``R^T f = 0`` to round-off), else no
    static solution exists: a SceneError naming ``load``."""
    r = R.T @ f
    scale = np.linalg.norm(R, axis=0) * np.linalg.norm(f)
    if np.any(np.abs(r) > 1e-9 * np.maximum(scale, 1e-300)):
        what = "transverse force or moment" if block == "out_of_plane" else "in-plane force or moment"
        raise SceneError("load", f"the loads on the unsupported plate are not self-equilibrated (their net {what} "
                                 "is not zero): add supports or balance the loads")
