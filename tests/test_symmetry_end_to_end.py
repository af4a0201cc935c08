"""Symmetry end to end (issue 30): a reduced run builds no whole grid for its checks, computes the fracture
parameters on the tips it holds and maps them to their images, and builds the whole plate's fields only when
they are read.

Expected values, all independent computations of the same quantities:
* "today's path": the same reduced solve expanded to the whole plate and post-processed there (forcing
  ``result.u`` makes :func:`pd_implicit.post.fracture.fracture_parameters` take the whole-plate path): the same
  sums over mapped values, so 1e-10 of each quantity's scale (round-off of the mapping and of the summation
  order, seen ~1e-14);
* the whole plate solved (``symmetry=False``, the direct solver): the same discrete problem, 1e-9 (seen ~1e-12);
* the whole grid's checks (:func:`pd_implicit.core.symmetry.detect` with the whole grid,
  :func:`pd_implicit.core.modes.check_held`): the same planes, the same refusals with the same messages.
"""
from __future__ import annotations

import numpy as np
import pytest

from pd_implicit.core.grid import build_grid, grid_layout
from pd_implicit.core.symmetry import detect
from pd_implicit.io.results import format_summary, summary_dict
from pd_implicit.pipeline import run
from pd_implicit.post.fracture import fracture_parameters
from pd_implicit.post.rim import rim_values
from pd_implicit.scene import SceneError, load_scene_text


def scene_toml(cracks=(), supports=(("bottom", "simply_supported"), ("top", "simply_supported")),
               loads=(("pressure", None, 1.0),), width=2.0, length=2.0, spacing=0.1, extra=""):
    s = ["[plate]\nwidth = %s\nlength = %s\nthickness = 0.2\n" % (width, length),
         "[material]\nE = 1000.0\nnu = 0.3\n", f"[discretization]\nspacing = {spacing}\n",
         "[solver]\nmethod = \"direct\"\nrtol = 1e-10\n", "[fracture]\ndomains = [[2, 4], [2, 5], [3, 6]]\n"]
    for a, b in cracks:
        s.append(f"[[crack]]\nstart = [{a[0]}, {a[1]}]\nend = [{b[0]}, {b[1]}]\n")
    for e, k in supports:
        s.append(f"[[support]]\nedge = \"{e}\"\nkind = \"{k}\"\n")
    for kind, edge, val in loads:
        s.append(f"[[load]]\nkind = \"{kind}\"\nvalue = {val}\n" + (f"edge = \"{edge}\"\n" if edge else ""))
    return "\n".join(s) + extra


def mirrored(seg, sx, sy):
    (a, b) = seg
    return ((sx * a[0], sy * a[1]), (sx * b[0], sy * b[1]))


INCL = ((0.2, 0.15), (0.6, 0.45))
CLAMPED_LR = (("left", "clamped"), ("right", "clamped"), ("bottom", "simply_supported"), ("top", "simply_supported"))
BOTH = (("pressure", None, 1.0), ("edge_traction", "top", 5.0), ("edge_traction", "bottom", 5.0))
PRESSURE = (("pressure", None, 1.0),)
BENDING = (("edge_moment", "top", 1.0), ("edge_moment", "bottom", 1.0))
HOLE = '\n[[hole]]\nshape = "circle"\ncenter = [0.0, 0.0]\nradius = 0.3\n'

SCENES = {
    # the seed's crack: two tips on the plane y = 0, one held (x > 0), the other its mirror image
    "quarter-central": (scene_toml([((-0.5, 0.0), (0.5, 0.0))], supports=CLAMPED_LR, loads=BOTH), ("x", "y")),
    # four inclined cracks, each the others' mirror images: mixed mode, K2 and K_II flip under a mirror
    "quarter-mixed": (scene_toml([mirrored(INCL, sx, sy) for sx in (1, -1) for sy in (1, -1)], supports=CLAMPED_LR,
                                 loads=BOTH), ("x", "y")),
    # two inclined cracks mirrored about x = 0 only
    "half-x": (scene_toml([INCL, mirrored(INCL, -1, 1)], supports=CLAMPED_LR, loads=BOTH), ("x",)),
    # an edge crack from the left edge: the plane y = 0 only, the one tip on it
    "half-y": (scene_toml([((-1.5, 0.0), (-0.4, 0.0))], loads=BENDING), ("y",)),
    # the seed's 4.4 inclined crack: the half-turn, the tips each other's images
    "half-turn": (scene_toml([((-0.5, -0.2), (0.5, 0.2))], supports=CLAMPED_LR, loads=BOTH), ("point",)),
    # cracks from a hole (Bowie's plate): one tip a side, the hole's rim values as well
    # a free plate with a hole in tension and bending (Kirsch's concentration): the rim values alone
    "quarter-hole": (scene_toml(supports=(), loads=(("edge_traction", "top", 1.0), ("edge_traction", "bottom", 1.0),
                                                    ("edge_moment", "top", 1.0), ("edge_moment", "bottom", 1.0)),
                                extra=HOLE), ("x", "y")),
    "quarter-hole-cracks": (scene_toml([((0.3, 0.0), (0.7, 0.0)), ((-0.3, 0.0), (-0.7, 0.0))], supports=CLAMPED_LR,
                                       loads=BOTH, extra=HOLE), ("x", "y")),
}

#: the keys compared at the scale of a group (the largest magnitude of the group at any tip)
GROUPS = {("K1", "K2", "K3", "K1_mean", "K2_mean", "K3_mean"): "plate",
          ("K_I", "K_II", "K_I_mean", "K_II_mean"): "membrane",
          ("J", "J_plate", "J_membrane", "J_mean"): "J", ("T_plate",): "T_plate", ("T_membrane",): "T_membrane"}
#: keys in spacings, degrees or ratios: compared absolutely
ABSOLUTE = ("tip_shift_I", "tip_shift_II", "tip_shift_1", "tip_shift_2", "plate_scale", "kink_angle_deg")
#: the factor each tip shift is the tip of (the shift is the iteration's step divided by that factor)
SHIFT_MODE = {"tip_shift_I": "K_I", "tip_shift_II": "K_II", "tip_shift_1": "K1", "tip_shift_2": "K2"}
EXACT = ("tip", "direction", "domains", "domains_valid")


def compare_tips(a_tips, b_tips, rtol):
    assert len(a_tips) == len(b_tips) > 0
    a_js, b_js = [t.to_json() for t in a_tips], [t.to_json() for t in b_tips]
    for keys in GROUPS:
        scale = max(float(np.max(np.abs(t[k]))) for t in b_js for k in keys) or 1.0
        for a, b in zip(a_js, b_js):
            for k in keys:
                err = float(np.max(np.abs(np.subtract(a[k], b[k]))))
                assert err <= rtol * scale, (k, a[k], b[k], err / scale)
    scale = {k: max(float(np.max(np.abs(t[k]))) for t in b_js for k in keys) or 1.0 for keys in GROUPS for k in keys}
    for a, b in zip(a_js, b_js):
        for k in ABSOLUTE:
            mode = SHIFT_MODE.get(k)
            if mode and max(abs(v) for v in b[mode]) < 1e-8 * scale[mode]:
                continue        # a mode zero by symmetry: its tip shift divides by round-off (either answer)
            d = np.abs(np.subtract(a[k], b[k]))
            if k == "kink_angle_deg":       # +-180 degrees are one direction (a closed crack with K2 zero to round-off)
                d = np.minimum(d, 360.0 - d)
            assert np.max(d) <= 100 * rtol, (k, a[k], b[k])
        for k in EXACT:
            assert a[k] == b[k], (k, a[k], b[k])


def _without_timings(summary):
    return {k: v for k, v in summary.items() if k not in ("timings_s", "peak_memory_mb")}


@pytest.mark.parametrize("name", list(SCENES))
def test_reduced_against_todays_path_and_the_whole_plate(name):
    text, planes = SCENES[name]
    sc = load_scene_text(text)
    red = run(sc)
    assert red.symmetry == planes
    # nothing of the whole plate was built: no grid, no expanded field (the rim values come from the reduced grid)
    assert red.__dict__["_grid"] is None and red.__dict__["_u"] is None and red._model._full is None
    lazy_summary = summary_dict(red)
    lazy_text = format_summary(red, lazy_summary)
    assert red.__dict__["_grid"] is None and red.__dict__["_u"] is None
    # today's path: the whole plate's fields from the same solve, the fracture parameters summed over them
    assert red.u.shape == (red.grid.n_real, 5)
    if sc.cracks:
        compare_tips(red.fracture, fracture_parameters(red), 1e-10)
    compare_holes(red.holes, rim_values(red), 1e-10)
    assert _without_timings(lazy_summary) == _without_timings(summary_dict(red))
    strip = lambda s: [ln for ln in s.splitlines() if not ln.startswith("time ")]   # noqa: E731
    assert strip(lazy_text) == strip(format_summary(red, lazy_summary))
    # the whole plate solved: the same discrete problem
    whole = run(sc, symmetry=False)
    if sc.cracks:
        compare_tips(red.fracture, whole.fracture, 1e-9)
    compare_holes(red.holes, whole.holes, 1e-9)


def compare_holes(a_holes, b_holes, rtol):
    assert len(a_holes) == len(b_holes)
    for a, b in zip(a_holes, b_holes):
        assert a.keys() == b.keys()
        for k, v in b.items():
            if isinstance(v, float) and not k.endswith("angle_deg"):
                assert abs(a[k] - v) <= rtol * abs(v), (k, a[k], v)
            elif k.endswith("angle_deg") and v is not None:
                # the first sample in the whole plate's order among those that tie to round-off (post.rim._largest)
                assert abs(a[k] - v) <= 1e-6, (k, a[k], v)
            else:
                assert a[k] == v, (k, a[k], v)


def test_mirror_flips_the_odd_modes():
    """The mixed-mode quarter: the image tips' K2 and K_II are the held tips' with the other sign (the mirror
    reverses the tip frame's e2), K1, K_I, J the same; the diagonal image (a half-turn) keeps all."""
    text, _ = SCENES["quarter-mixed"]
    tips = run(load_scene_text(text)).fracture
    by_place = {(round(t.tip[0], 9), round(t.tip[1], 9)): t for t in tips}
    for (x, y), t in by_place.items():
        if x > 0 and y > 0:
            for sx, sy in ((-1, 1), (1, -1), (-1, -1)):
                im = by_place[(round(sx * x, 9), round(sy * y, 9))]
                s = sx * sy
                assert abs(t.K2[0]) > 1e-3 * abs(t.K1[0]) and abs(t.K_II[0]) > 1e-3 * abs(t.K_I[0])
                assert im.K1 == t.K1 and im.J == t.J and im.K_I == t.K_I
                assert im.K2 == tuple(s * v for v in t.K2) and im.K_II == tuple(s * v for v in t.K_II)


CHECK_SCENES = [
    scene_toml([((-0.5, 0.0), (0.5, 0.0))]),
    # the side rule of points on a crack line breaks the x mirror (tests/core/test_symmetry.py)
    scene_toml([((0.05, -0.3), (0.05, 0.3)), ((-0.05, -0.3), (-0.05, 0.3))]),
    # and the half-turn
    scene_toml([((0.05, 0.1), (0.05, 0.6)), ((-0.05, -0.6), (-0.05, -0.1))]),
    scene_toml([((-0.5, -0.2), (0.5, 0.2))], supports=CLAMPED_LR, loads=BOTH),
    scene_toml([((0.3, 0.0), (0.7, 0.0)), ((-0.3, 0.0), (-0.7, 0.0))], supports=CLAMPED_LR, loads=BOTH, extra=HOLE),
    scene_toml(loads=BOTH, supports=CLAMPED_LR, extra='\n[[hole]]\nshape = "circle"\ncenter = [0.45, 0.35]\n'
               'radius = 0.2\n\n[[hole]]\nshape = "circle"\ncenter = [-0.45, -0.35]\nradius = 0.2\n'),
]


@pytest.mark.parametrize("text", CHECK_SCENES)
def test_detect_from_the_layout_as_from_the_whole_grid(text):
    sc = load_scene_text(text)
    assert detect(sc, layout=grid_layout(sc)) == detect(sc, build_grid(sc))


def _square(cx, cy, r):
    c = [(cx - r, cy - r), (cx + r, cy - r), (cx + r, cy + r), (cx - r, cy + r)]
    return [(c[k], c[(k + 1) % 4]) for k in range(4)]


@pytest.mark.parametrize("cracks, supports, loads", [
    (_square(0.0, 0.0, 0.32), (("bottom", "simply_supported"), ("top", "simply_supported")), PRESSURE),
    (sum((_square(sx * 0.5, sy * 0.5, 0.22) for sx in (1, -1) for sy in (1, -1)), []), CLAMPED_LR, BOTH),
    (_square(0.0, 0.0, 0.32), (), (("edge_traction", "top", 1.0), ("edge_traction", "bottom", 1.0))),
    (sum((_square(sx * 0.5, 0.0, 0.22) for sx in (1, -1)), []), (), BENDING),
], ids=["centre-piece", "four-pieces", "free-centre-piece", "free-two-pieces"])
def test_held_check_on_the_reduced_grid(cracks, supports, loads):
    """Pieces cut loose by closed cracks: the reduced run refuses the scene with the whole plate's message."""
    sc = load_scene_text(scene_toml(cracks, supports=supports, loads=loads))
    assert detect(sc, build_grid(sc)) != ()
    with pytest.raises(SceneError) as whole:
        run(sc, symmetry=False)
    with pytest.raises(SceneError) as red:
        run(sc)
    assert str(red.value) == str(whole.value)
    assert red.value.field == whole.value.field
