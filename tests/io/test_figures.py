"""``pd-implicit plot``: picture written, fields offered, crack masking, input errors (exit 2, one line).

The NPZ files here are built by hand (a 10 x 10 cell-centred grid on [-1, 1]^2, spacing 0.2, the layout
of output.write_npz), except one end-to-end run through ``solve --out``.
"""
from __future__ import annotations

import numpy as np
import pytest

from conftest import PRESSURE_SS_CRACK, write_scene
from pd_implicit.cli import main
from pd_implicit.io import figures

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def grid_points(n=10, width=2.0):
    dx = width / n
    c = -width / 2 + (np.arange(n) + 0.5) * dx
    x, y = np.meshgrid(c, c, indexing="xy")  # row-major: index = j * n + i
    return np.column_stack([x.ravel(), y.ravel()]), dx


def write_npz(path, **extra):
    pts, dx = grid_points()
    u = np.zeros((len(pts), 5))
    u[:, 2] = 1.0 - pts[:, 0] ** 2 + np.where(pts[:, 1] > 0, 0.1, 0.0)  # a jump across y = 0
    u[:, 3] = pts[:, 1] - 0.2  # both signs
    data = dict(points=pts, u=u, converged=np.bool_(True), cracks=np.array([[-0.33, 0.0, 0.33, 0.0]]),
                spacing=dx, thickness=0.5, residual_history_out_of_plane=np.array([1.0, 1e-3]))
    data.update(extra)
    np.savez_compressed(path, **data)
    return str(path)


def run_plot(capsys, *argv):
    code = main(["plot", *map(str, argv)])
    cap = capsys.readouterr()
    return code, cap.err


def test_plot_writes_a_png(tmp_path, capsys):
    import matplotlib.image as mpimg

    npz = write_npz(tmp_path / "r.npz")
    png = tmp_path / "sub" / "w.png"
    code, err = run_plot(capsys, npz, "--output", png, "--field", "w")
    assert code == 0, err
    assert png.read_bytes()[:8] == PNG_MAGIC
    img = mpimg.imread(png)
    assert img.shape[0] > 300 and img.shape[1] > 300
    assert img[..., :3].std() > 0.05  # not a blank canvas


@pytest.mark.parametrize("field", ["theta_x", "u", "M_xx"])
def test_other_fields(tmp_path, capsys, field):
    # theta_x has both signs (diverging map), u is identically zero (constant field), M_xx is an extra NPZ key
    npz = write_npz(tmp_path / "r.npz", M_xx=np.linspace(-1.0, 2.0, 100))
    code, err = run_plot(capsys, npz, "-o", tmp_path / "f.png", "--field", field)
    assert code == 0, err
    assert (tmp_path / "f.png").read_bytes()[:8] == PNG_MAGIC


def test_available_fields():
    pts, _ = grid_points()
    data = {"points": pts, "u": np.zeros((100, 5)), "M_xx": np.zeros(100), "cracks": np.zeros((1, 4)),
            "spacing": np.float64(0.2), "residual_history_out_of_plane": np.zeros(7), "converged": np.bool_(True)}
    # per-point 1-D arrays only: not cracks (1, 4), spacing (), the residual history (7,) or converged ()
    assert figures.available_fields(data) == ["u", "v", "w", "theta_x", "theta_y", "M_xx"]


def test_unknown_field_lists_the_available_ones(tmp_path, capsys):
    npz = write_npz(tmp_path / "r.npz", N_xx=np.ones(100))
    code, err = run_plot(capsys, npz, "-o", tmp_path / "x.png", "--field", "sigma")
    assert code == 2
    assert err == "error: --field: unknown field 'sigma'; available: u, v, w, theta_x, theta_y, N_xx\n"
    assert not (tmp_path / "x.png").exists()


def test_crack_masks_the_triangles_it_cuts():
    # Squares between rows y = -0.1 and 0.1 are split along the diagonal a-c ((i, j) -> (i+1, j+1)).  The
    # crack y = 0, |x| <= 0.33 cuts the vertical edges x = -0.3, -0.1, 0.1, 0.3.  Squares x in [-0.3, 0.3]
    # lose both triangles (3 x 2); the square [-0.5, -0.3] loses only (a, b, c), which has the cut edge
    # x = -0.3 (its diagonal crosses y = 0 at x = -0.4), and [0.3, 0.5] only (a, c, d): 8 triangles.
    pts, dx = grid_points()
    i, j, d = figures.grid_layout(pts, dx)
    assert d == dx and i.max() == 9 and j.max() == 9
    tri, mask = figures.triangles(pts, i, j, np.array([[-0.33, 0.0, 0.33, 0.0]]), 4e-12)
    assert len(tri) == 2 * 81 and mask.sum() == 8
    cut = pts[tri[mask]]
    assert np.all(cut[:, :, 1].min(axis=1) < 0) and np.all(cut[:, :, 1].max(axis=1) > 0)
    assert np.all(np.abs(cut[:, :, 0]).max(axis=1) <= 0.5 + 1e-12)
    _, none = figures.triangles(pts, i, j, np.zeros((0, 4)), 4e-12)
    assert not none.any()


def test_missing_and_invalid_files(tmp_path, capsys):
    out = tmp_path / "x.png"
    code, err = run_plot(capsys, tmp_path / "nope.npz", "-o", out)
    assert code == 2 and err.startswith("error: RESULT.npz: cannot read") and err.count("\n") == 1
    txt = tmp_path / "t.npz"
    txt.write_text("not a zip")
    code, err = run_plot(capsys, txt, "-o", out)
    assert code == 2 and err.startswith("error: RESULT.npz:") and "not an .npz" in err
    np.savez(tmp_path / "nou.npz", points=grid_points()[0])
    code, err = run_plot(capsys, tmp_path / "nou.npz", "-o", out)
    assert code == 2 and err.startswith("error: RESULT.npz:") and "'u'" in err
    bad = write_npz(tmp_path / "bad.npz", u=np.zeros((100, 3)))
    code, err = run_plot(capsys, bad, "-o", out)
    assert code == 2 and "'u' must be an (100, 5)" in err
    holes = write_npz(tmp_path / "holes.npz", points=grid_points()[0] + np.r_[0.05, 0.0] * (np.arange(100) % 2)[:, None])
    code, err = run_plot(capsys, holes, "-o", out)
    assert code == 2 and "regular grid" in err
    code, err = run_plot(capsys, write_npz(tmp_path / "r.npz"), "-o", tmp_path / "x.notaformat")
    assert code == 2 and err.startswith("error: --output:")
    assert not out.exists()


def test_plot_after_solve(tmp_path, capsys):
    npz = tmp_path / "r.npz"
    assert main(["solve", write_scene(tmp_path, PRESSURE_SS_CRACK), "-q", "--no-fracture", "--out", str(npz)]) == 0
    capsys.readouterr()
    code, err = run_plot(capsys, npz, "-o", tmp_path / "w.png")
    assert code == 0, err
    assert (tmp_path / "w.png").read_bytes()[:8] == PNG_MAGIC
