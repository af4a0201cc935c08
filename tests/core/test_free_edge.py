"""The free-edge profile (pd_implicit.core.free_edge): the patch test of a straight traction-free edge passes
exactly, in plane and in bending, on every edge orientation; K stays positive semidefinite; the profile is only
applied where the half-plane configuration it was built for holds."""
import numpy as np
import pytest

from pd_implicit.core import free_edge
from pd_implicit.core.grid import horizon_offsets
from pd_implicit.core.system import block_system, discretize
from pd_implicit.gallery import free_edge_strip, scene_text
from pd_implicit.scene import load_scene_text

E, NU, H = 1000.0, 0.3, 0.1        # free_edge_strip's defaults


def _phi(c, s):
    return np.array([c**4, c**3 * s, c**2 * s**2, c * s**3, s**4])


def test_profile_passes_its_equations_with_positive_bond_factors():
    # The linear program's own constraints (module docstring): residual zero on the rows it reaches, every bond
    # factor >= FLOOR x the bulk factor along an axis; only the first rows change (measured: 3), the deeper ones
    # are the bulk's; the profile is its own mirror image along the edge (no c^3 s, c s^3 terms).
    prof, info = free_edge.profile(3.015, 0.3)
    assert info["status"] == "ok" and info["residual_before"] > 0.05
    assert info["residual_after"] < 1e-10
    assert 1 <= info["rows_changed"] <= free_edge.rows(3.015)[0]
    di, dj, _ = horizon_offsets(3.015)
    dirs = np.column_stack([di, dj]) / np.hypot(di, dj)[:, None]
    bulk = _phi(1.0, 0.0) @ prof[-1]
    vals = np.array([[_phi(c, s) @ p for c, s in dirs] for p in prof])
    assert vals.min() >= free_edge.FLOOR * bulk - 1e-12
    assert np.array_equal(prof[-1], prof[-2])
    assert np.abs(prof[:, [1, 3]]).max() == 0.0


def _strip(spacing, load, along="y"):
    """The free strip 1 x 4 loaded on its short edges; ``along="x"``: the same strip turned (4 x 1, loaded on its
    left and right edges, free top and bottom)."""
    if along == "y":
        return load_scene_text(free_edge_strip(spacing=spacing, load=load, method="direct"))
    return load_scene_text(scene_text(width=4.0, length=1.0, thickness=H, E=E, nu=NU, spacing=spacing, horizon=3.015,
                                      cracks=[], supports=[], loads=[(load, "left", 1.0), (load, "right", 1.0)],
                                      method="direct", rtol=1e-8, domains=None))


@pytest.mark.parametrize("along", ["y", "x"])
@pytest.mark.parametrize("load", ["edge_traction", "edge_moment"])
def test_uniform_field_is_an_exact_equilibrium_next_to_the_free_edges(load, along):
    # Closed form: the strip pulled (bent) along its free sides has the uniform stress (moment) along them, so
    # K u_exact - f must vanish on every row of the free sides, away from the loaded ends (where the point loads
    # and the ends' own layer remain).  Before the profile: up to 0.108 of the point load (docs/boundaries.md).
    sc = _strip(0.025, load, along)
    m = discretize(sc, symmetry=False)
    g = m.grid
    x = g.x[:g.n_real]
    t = 1 if along == "y" else 0                         # the stressed direction
    ends = (sc.plate.length if along == "y" else sc.plate.width) / 2 - np.abs(x[:, t])
    away = ends > 1.0                                    # more than 40 spacings from the loaded ends
    if load == "edge_traction":
        b = block_system(m, "in_plane")
        u = np.zeros((g.n_real, 2))
        u[:, t] = x[:, t] / E
        u[:, 1 - t] = -NU * x[:, 1 - t] / E
        scale = 1.0 * H * g.dx
    else:                # M_tt = M: w = -kappa (x_t^2 - nu x_n^2) / 2 with theta_x = w_,y, theta_y = -w_,x
        b = block_system(m, "out_of_plane")
        kap = 1.0 / (E * H**3 / 12.0)     # M_nn = 0: M_tt = D (1 - nu^2) kappa_tt = E h^3 / 12 kappa_tt, M = 1
        xt, xn = x[:, t], x[:, 1 - t]
        w = -0.5 * kap * (xt**2 - NU * xn**2)
        grad = np.zeros((g.n_real, 2))
        grad[:, t], grad[:, 1 - t] = -kap * xt, kap * NU * xn
        u = np.column_stack([w, grad[:, 1], -grad[:, 0]])
        scale = 1.0 * g.dx
    r = (b.K @ u.ravel() - b.f).reshape(g.n_real, -1)
    assert np.abs(r[away]).max() < 1e-9 * scale
    assert m.correction_report["free_edge_points"] > 0


def test_stiffness_stays_positive_semidefinite_with_only_the_rigid_modes():
    # Independent check: the dense eigenvalues of the strip's in-plane K (W/dx = 40; the profile applied): three
    # zero eigenvalues (the rigid motions of the free plate), the rest positive.
    sc = _strip(0.05, "edge_traction")
    m = discretize(sc, symmetry=False)
    assert m.correction_report["free_edge_points"] == 0      # W/dx = 20: too narrow, the moments scheme stays
    sc = load_scene_text(free_edge_strip(spacing=0.025, length=2.0, method="direct"))
    m = discretize(sc, symmetry=False)
    assert m.correction_report["free_edge_points"] > 0
    w = np.linalg.eigvalsh(block_system(m, "in_plane").K.toarray())
    assert np.abs(w[:3]).max() < 1e-10 * w[-1]
    assert w[3] > 1e-6 * w[-1]


def test_profile_only_where_the_half_plane_holds():
    # Points within free_edge.exclusion spacings of another edge, a hole or a crack keep the moments scheme's factors;
    # supported and loaded edges get no profile at all.
    text = free_edge_strip(spacing=0.025, length=2.0, method="direct")
    text += '\n[[hole]]\nshape = "circle"\ncenter = [0.0, 0.0]\nradius = 0.1\n'
    sc = load_scene_text(text)
    assert free_edge.free_edges(sc) == ["left", "right"]
    m = discretize(sc, symmetry=False)
    from pd_implicit.core.correction import surface_factors
    base, _, _ = surface_factors(m.grid)
    x = m.grid.x[:m.grid.n_real]
    changed = np.abs(m.factors[: m.grid.n_real] - base[: m.grid.n_real]).max(axis=1) > 0
    far = free_edge.exclusion(m.grid.delta / m.grid.dx) * m.grid.dx
    assert changed.sum() > 0
    assert np.all(0.5 - np.abs(x[changed, 0]) < free_edge.rows(3.015)[1] * m.grid.dx)       # first rows only
    assert np.all(1.0 - np.abs(x[changed, 1]) >= far)                                           # not near the ends
    assert np.all(np.hypot(x[changed, 0], x[changed, 1]) - 0.1 >= far)                          # nor the hole


def test_profile_disk_cache_round_trip_is_exact_and_survives_a_corrupt_file(tmp_path, monkeypatch):
    # The profile is kept between runs (PD_IMPLICIT_CACHE_DIR): read back bit for bit (JSON keeps the repr of each
    # float); a corrupt file is recomputed and rewritten, never a wrong profile.
    monkeypatch.setenv("PD_IMPLICIT_CACHE_DIR", str(tmp_path))
    free_edge.profile.cache_clear()
    first, rep = free_edge.profile(3.015, 0.25)
    path = free_edge._cache_file(3.015, 0.25)
    assert path.startswith(str(tmp_path))
    free_edge.profile.cache_clear()
    again, _ = free_edge.profile(3.015, 0.25)
    assert np.array_equal(first, again)
    with open(path, "w") as fh:
        fh.write("{not json")
    free_edge.profile.cache_clear()
    third, _ = free_edge.profile(3.015, 0.25)
    assert np.array_equal(first, third)
    free_edge.profile.cache_clear()


def test_shipped_profiles_are_what_the_code_computes_bit_for_bit():
    # The package ships the demos' profiles (issue 30: a first run then skips the strip's LP and the full-stencil
    # kernels); each must be exactly what _compute_profile gives now, else a change of the construction (or of the
    # assembly it uses) would be hidden behind a stale file.
    import json
    import os

    names = sorted(os.listdir(free_edge.SHIPPED_DIR))
    assert names, "no shipped profile"
    for name in names:
        assert name.startswith(f"free_edge_v{free_edge.PROFILE_VERSION}_") and name.endswith(".json"), name
        with open(os.path.join(free_edge.SHIPPED_DIR, name)) as fh:
            shipped = json.load(fh)
        m = float(name.split("_m")[1].split("_nu")[0])
        nu = float(name.split("_nu")[1].split("_floor")[0])
        assert os.path.basename(free_edge._cache_file(m, nu)) == name       # the name profile() looks for
        prof, report = free_edge._compute_profile(m, nu)
        assert shipped == json.loads(json.dumps({"profile": prof.tolist(), "report": report})), name
