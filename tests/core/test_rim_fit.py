"""The rim fit (pd_implicit.core.rim_fit, an option behind PD_IMPLICIT_RIM_FIT): it changes only the G_S factors
of the points next to a circular rim, keeps every bond factor at least FLOOR x the bulk's, keeps K symmetric, gives
a symmetry-reduced grid the whole plate's factors, and lowers the residual of Kirsch's exact fields."""
import numpy as np
import pytest

from pd_implicit.core import rim_fit
from pd_implicit.core.system import block_system, discretize
from pd_implicit.gallery import kirsch_plate
from pd_implicit.scene import load_scene_text

R_DX = 4.0          # coarse: the fit is a QP over every point within 3 delta + dx of the rim


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    mp = pytest.MonkeyPatch()
    mp.setenv("PD_IMPLICIT_CACHE_DIR", str(tmp_path_factory.mktemp("cache")))
    scene = load_scene_text(kirsch_plate(spacing=1.0 / R_DX, width=16.0))
    base = discretize(scene, symmetry=False)
    mp.setenv("PD_IMPLICIT_RIM_FIT", "1")
    rim_fit.fit.cache_clear()
    fitted = discretize(scene, symmetry=False)
    quarter = discretize(scene, symmetry=True)
    mp.undo()
    return scene, base, fitted, quarter


def _phi(c, s):
    return np.stack([c**4, c**3 * s, c**2 * s**2, c * s**3, s**4], axis=-1)


def test_only_the_rim_band_changes_and_only_G_S(models):
    scene, base, fitted, _ = models
    g = base.grid
    x = g.x[: g.n_real]
    d = np.hypot(x[:, 0], x[:, 1]) - 1.0
    changed = np.any(base.factors[: g.n_real] != fitted.factors[: g.n_real], axis=1)
    assert changed.any()
    assert d[changed].max() < 3 * g.delta + g.dx
    # the dilatation and shear factors are never touched; the far points bit for bit the same
    assert np.array_equal(base.factors[:, [0, 1, 2, 8, 9, 10]], fitted.factors[:, [0, 1, 2, 8, 9, 10]])
    far = d >= 3 * g.delta + g.dx
    assert np.array_equal(base.factors[: g.n_real][far], fitted.factors[: g.n_real][far])


def test_bond_factors_stay_above_the_floor_and_K_symmetric(models):
    scene, base, fitted, _ = models
    g = fitted.grid
    n = g.n_real
    k_of = np.repeat(np.arange(n), np.diff(g.fam_ptr[: n + 1]))
    o = g.fam_off[: g.fam_ptr[n]].astype(np.int64)
    ph = _phi(g.off_c[o], g.off_s[o])
    gs = np.einsum("ij,ij->i", ph, fitted.factors[k_of, 3:8])
    g0 = np.einsum("ij,ij->i", ph, base.factors[k_of, 3:8])
    bulk = rim_fit.bulk_axial(base.grid)
    # on every bond of a changed point: at least FLOOR x the bulk factor, or the moments scheme's where that is lower
    sel = np.any(fitted.factors[k_of, 3:8] != base.factors[k_of, 3:8], axis=1)
    assert sel.any()
    assert np.all(gs[sel] >= np.minimum(rim_fit.FLOOR * bulk, g0[sel]) * (1 - 1e-6))
    K = block_system(fitted, "in_plane").K
    assert abs(K - K.T).max() <= 1e-14 * abs(K).max()


def test_the_fit_lowers_the_residual_of_kirschs_fields(models):
    # the QP's own measure (module docstring): the largest residual of the three exact fields near the rim, in
    # units of E h dx; measured 0.54 -> 0.11 at R/dx = 5 (docs/boundaries.md)
    _, _, fitted, _ = models
    rep = [h for h in fitted.correction_report["rim_fit_holes"] if "residual_after" in h][0]
    assert rep["residual_after"] < 0.5 * rep["residual_before"]
    assert rep["min_bond_factor_over_bulk"] >= rim_fit.FLOOR * (1 - 1e-6)


def test_a_quarter_model_gets_the_whole_plates_factors(models):
    _, _, fitted, quarter = models
    assert quarter.symmetry
    full, red = fitted.grid, quarter.grid
    key = {(round(a, 9), round(b, 9)): i for i, (a, b) in enumerate(full.x[: full.n_real])}
    idx = np.array([key[(round(a, 9), round(b, 9))] for a, b in red.x[: red.n_real]])
    assert np.array_equal(quarter.factors[: red.n_real, 3:8], fitted.factors[idx, 3:8])
