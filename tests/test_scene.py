"""Input validation: every bad scene exits with status 2 and one line naming the field.

The contract (shared/interface.md, "Exit status"): status 2, one line ``error: <field>: <what>``,
no traceback.  Each case goes through ``pd_implicit.cli.main`` with a scene file in tmp_path.
"""
from __future__ import annotations

import pytest

from conftest import PRESSURE_SS, PRESSURE_SS_CRACK, TENSION_FREE, write_scene
from pd_implicit.cli import main
from pd_implicit.scene import SceneError, load_scene_text, parse_override


def sub(text: str, old: str, new: str) -> str:
    """``text`` with ``old`` (which must occur) replaced by ``new``."""
    assert old in text, old
    return text.replace(old, new)


CRACK = """
[[crack]]
start = {start}
end = {end}
"""
SUPPORT = """
[[support]]
edge = "{edge}"
kind = "{kind}"
"""

# (id, scene text, field the error line must name)
BAD_SCENES = [
    # non-positive sizes
    ("width-zero", sub(PRESSURE_SS, "width = 2.0", "width = 0.0"), "plate.width"),
    ("length-negative", sub(PRESSURE_SS, "length = 2.0", "length = -2.0"), "plate.length"),
    ("thickness-zero", sub(PRESSURE_SS, "thickness = 0.5", "thickness = 0"), "plate.thickness"),
    ("E-negative", sub(PRESSURE_SS, "E = 1.0e6", "E = -1.0e6"), "material.E"),
    ("spacing-zero", sub(PRESSURE_SS, "spacing = 0.2", "spacing = 0.0"), "discretization.spacing"),
    ("spacing-negative", sub(PRESSURE_SS, "spacing = 0.2", "spacing = -0.2"), "discretization.spacing"),
    ("shear-correction-zero", sub(PRESSURE_SS, "nu = 0.3", "nu = 0.3\nshear_correction = 0.0"),
     "material.shear_correction"),
    ("shear-stabilization-negative", sub(PRESSURE_SS, "spacing = 0.2", "spacing = 0.2\nshear_stabilization = -1.0"),
     "discretization.shear_stabilization"),
    ("shear-strain-unknown", sub(PRESSURE_SS, "spacing = 0.2", 'spacing = 0.2\nshear_strain = "simpson"'),
     "discretization.shear_strain"),
    # Poisson's ratio outside (-1, 0.5): both ends are excluded
    ("nu-half", sub(PRESSURE_SS, "nu = 0.3", "nu = 0.5"), "material.nu"),
    ("nu-minus-one", sub(PRESSURE_SS, "nu = 0.3", "nu = -1.0"), "material.nu"),
    ("nu-large", sub(PRESSURE_SS, "nu = 0.3", "nu = 0.7"), "material.nu"),
    # below scene.NU_MIN = -0.8 the corrected PD energy is indefinite at free corners (test_operator.py)
    ("nu-below-stable-range", sub(PRESSURE_SS, "nu = 0.3", "nu = -0.9"), "material.nu"),
    # not a whole multiple of the spacing (2.0 / 0.3 = 6.67 cells)
    ("spacing-not-divisor", sub(PRESSURE_SS, "spacing = 0.2", "spacing = 0.3"), "discretization.spacing"),
    ("spacing-not-divisor-length",
     sub(sub(PRESSURE_SS, "length = 2.0", "length = 2.1"), "spacing = 0.2", "spacing = 0.2"),
     "discretization.spacing"),
    ("spacing-larger-than-plate", sub(PRESSURE_SS, "spacing = 0.2", "spacing = 4.0"), "discretization.spacing"),
    # horizon outside [1, 10]
    ("horizon-small", sub(PRESSURE_SS, "spacing = 0.2", "spacing = 0.2\nhorizon = 0.5"), "discretization.horizon"),
    ("horizon-large", sub(PRESSURE_SS, "spacing = 0.2", "spacing = 0.2\nhorizon = 10.5"), "discretization.horizon"),
    ("surface-correction-int", sub(PRESSURE_SS, "spacing = 0.2", "spacing = 0.2\nsurface_correction = 1"),
     "discretization.surface_correction"),
    # cracks
    ("crack-zero-length", PRESSURE_SS + CRACK.format(start="[0.1, 0.0]", end="[0.1, 0.0]"), "crack[0].end"),
    ("crack-outside", PRESSURE_SS + CRACK.format(start="[1.5, 0.0]", end="[3.0, 0.5]"), "crack[0]"),
    ("crack-on-edge-line", PRESSURE_SS + CRACK.format(start="[-0.5, 1.0]", end="[0.5, 1.0]"), "crack[0]"),
    ("crack-second-bad", PRESSURE_SS + CRACK.format(start="[-0.3, 0.0]", end="[0.3, 0.0]")
     + CRACK.format(start="[0.0, 0.0]", end="[0.0, 0.0]"), "crack[1].end"),
    ("crack-point-not-pair", PRESSURE_SS + CRACK.format(start="[0.1]", end="[0.3, 0.0]"), "crack[0].start"),
    ("crack-point-string", PRESSURE_SS + CRACK.format(start='["a", 0.0]', end="[0.3, 0.0]"), "crack[0].start"),
    ("crack-missing-end", PRESSURE_SS + '\n[[crack]]\nstart = [0.0, 0.0]\n', "crack[0].end"),
    ("crack-not-array", PRESSURE_SS + '\n[crack]\nstart = [0.0, 0.0]\nend = [0.1, 0.0]\n', "crack"),
    # unknown keys anywhere: a typo must not be silently ignored
    ("typo-plate", sub(PRESSURE_SS, "thickness = 0.5", "thicknes = 0.5"), "plate.thicknes"),
    ("typo-material", sub(PRESSURE_SS, "nu = 0.3", "nu = 0.3\npoisson = 0.3"), "material.poisson"),
    ("typo-discretization", sub(PRESSURE_SS, "spacing = 0.2", "spacing = 0.2\nhorizn = 3.0"),
     "discretization.horizn"),
    ("typo-crack", PRESSURE_SS + '\n[[crack]]\nstart = [0.0, 0.0]\nend = [0.3, 0.0]\nwidth = 0.01\n',
     "crack[0].width"),
    ("typo-support", sub(PRESSURE_SS, 'edge = "top"', 'edge = "top"\nkinds = "clamped"'), "support[1].kinds"),
    ("typo-load", sub(PRESSURE_SS, "value = 1.0", "value = 1.0\nvalu = 2.0"), "load[0].valu"),
    ("typo-solver", sub(PRESSURE_SS, "rtol = 1e-10", "rtoll = 1e-10"), "solver.rtoll"),
    ("typo-fracture", PRESSURE_SS + "\n[fracture]\ndomain = [[4, 6]]\n", "fracture.domain"),
    ("typo-section", PRESSURE_SS + "\n[plates]\nwidth = 1.0\n", "plates"),
    ("section-not-table", sub(PRESSURE_SS, "[plate]\nwidth = 2.0\nlength = 2.0\nthickness = 0.5\n", "plate = 3\n"),
     "plate"),
    # unknown edges and kinds, wrong choices
    ("support-edge-unknown", PRESSURE_SS + SUPPORT.format(edge="middle", kind="clamped"), "support[2].edge"),
    ("support-kind-unknown", sub(PRESSURE_SS, 'kind = "simply_supported"\n[[support]]',
                                 'kind = "pinned"\n[[support]]'), "support[0].kind"),
    ("load-kind-unknown", sub(PRESSURE_SS, 'kind = "pressure"', 'kind = "gravity"'), "load[0].kind"),
    ("load-edge-unknown", PRESSURE_SS + '\n[[load]]\nkind = "edge_moment"\nedge = "side"\nvalue = 1.0\n',
     "load[1].edge"),
    ("load-edge-missing", PRESSURE_SS + '\n[[load]]\nkind = "edge_moment"\nvalue = 1.0\n', "load[1].edge"),
    ("pressure-with-edge", sub(PRESSURE_SS, 'kind = "pressure"', 'kind = "pressure"\nedge = "top"'),
     "load[0].edge"),
    ("solver-method-unknown", sub(PRESSURE_SS, 'method = "direct"', 'method = "cholesky"'), "solver.method"),
    ("solver-rtol-one", sub(PRESSURE_SS, "rtol = 1e-10", "rtol = 1.0"), "solver.rtol"),
    ("solver-maxit-fraction", sub(PRESSURE_SS, "rtol = 1e-10", "rtol = 1e-10\nmax_iterations = 1.5"),
     "solver.max_iterations"),
    ("solver-maxit-zero", sub(PRESSURE_SS, "rtol = 1e-10", "rtol = 1e-10\nmax_iterations = 0"),
     "solver.max_iterations"),
    ("fracture-domain-reversed", PRESSURE_SS + "\n[fracture]\ndomains = [[6, 4]]\n", "fracture.domains[0]"),
    ("fracture-domains-empty", PRESSURE_SS + "\n[fracture]\ndomains = []\n", "fracture.domains"),
    # supports
    ("duplicate-support", PRESSURE_SS + SUPPORT.format(edge="bottom", kind="clamped"), "support[2].edge"),
    ("pressure-one-ss-edge", sub(PRESSURE_SS, '[[support]]\nedge = "top"\nkind = "simply_supported"\n', ""),
     "support"),
    ("pressure-no-support", sub(sub(PRESSURE_SS, '[[support]]\nedge = "top"\nkind = "simply_supported"\n', ""),
                                '[[support]]\nedge = "bottom"\nkind = "simply_supported"\n', ""), "support"),
    ("moments-unbalanced-free", sub(TENSION_FREE, 'kind = "edge_traction"\nedge = "left"\nvalue = 1.0\n'
                                    '[[load]]\nkind = "edge_traction"\nedge = "right"\nvalue = 1.0',
                                    'kind = "edge_moment"\nedge = "left"\nvalue = 1.0\n'
                                    '[[load]]\nkind = "edge_moment"\nedge = "right"\nvalue = 2.0'), "support"),
    ("traction-one-edge-free", sub(TENSION_FREE, "[[load]]\nkind = \"edge_traction\"\nedge = \"left\"\n"
                                   "value = 1.0\n", ""), "support"),
    ("traction-ss-one-direction", TENSION_FREE + SUPPORT.format(edge="top", kind="simply_supported")
     + SUPPORT.format(edge="bottom", kind="simply_supported"), "support"),
    ("no-load", sub(PRESSURE_SS, "value = 1.0", "value = 0.0"), "load"),
    ("missing-required", sub(PRESSURE_SS, "thickness = 0.5\n", ""), "plate.thickness"),
    ("missing-section", sub(PRESSURE_SS, "[material]\nE = 1.0e6\nnu = 0.3\n", ""), "material"),
    # NaN / inf (TOML allows them) and wrong types
    ("thickness-nan", sub(PRESSURE_SS, "thickness = 0.5", "thickness = nan"), "plate.thickness"),
    ("E-inf", sub(PRESSURE_SS, "E = 1.0e6", "E = inf"), "material.E"),
    ("nu-nan", sub(PRESSURE_SS, "nu = 0.3", "nu = nan"), "material.nu"),
    ("load-minus-inf", sub(PRESSURE_SS, "value = 1.0", "value = -inf"), "load[0].value"),
    ("crack-nan", PRESSURE_SS + CRACK.format(start="[nan, 0.0]", end="[0.3, 0.0]"), "crack[0].start"),
    ("thickness-string", sub(PRESSURE_SS, "thickness = 0.5", 'thickness = "0.5"'), "plate.thickness"),
    ("E-bool", sub(PRESSURE_SS, "E = 1.0e6", "E = true"), "material.E"),
    ("spacing-array", sub(PRESSURE_SS, "spacing = 0.2", "spacing = [0.2]"), "discretization.spacing"),
    ("edge-not-string", sub(PRESSURE_SS, 'edge = "top"', "edge = 3"), "support[1].edge"),
    ("domain-bool", PRESSURE_SS + "\n[fracture]\ndomains = [[true, 6]]\n", "fracture.domains[0]"),
    ("backend-unknown", sub(PRESSURE_SS, 'method = "direct"', 'method = "direct"\ndirect_backend = "mumps"'),
     "solver.direct_backend"),
]


def run_cli(argv, capsys):
    code = main(argv)
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def assert_input_error(code, err, field):
    assert code == 2, err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"error: {field}: "), lines[0]


@pytest.mark.parametrize("text, field", [c[1:] for c in BAD_SCENES], ids=[c[0] for c in BAD_SCENES])
def test_bad_scene_exits_2_naming_field(tmp_path, capsys, text, field):
    path = write_scene(tmp_path, text)
    code, _out, err = run_cli(["solve", path, "-q", "--json", str(tmp_path / "s.json")], capsys)
    assert_input_error(code, err, field)
    assert not (tmp_path / "s.json").exists()  # nothing is written for an invalid input


def test_crack_cutting_piece_loose_is_rejected(tmp_path, capsys):
    # a crack across the whole width leaves each half on one simply supported edge: not held (check_held)
    text = PRESSURE_SS + CRACK.format(start="[-1.5, 0.0]", end="[1.5, 0.0]")
    code, _out, err = run_cli(["solve", write_scene(tmp_path, text), "-q"], capsys)
    assert_input_error(code, err, "crack")


def test_crack_cutting_unsupported_plate_in_two_is_rejected(tmp_path, capsys):
    text = TENSION_FREE + CRACK.format(start="[0.0, -1.0]", end="[0.0, 1.0]")
    code, _out, err = run_cli(["solve", write_scene(tmp_path, text), "-q"], capsys)
    assert_input_error(code, err, "crack")


def test_non_toml_file(tmp_path, capsys):
    path = write_scene(tmp_path, "this is [not toml\n = = \n")
    code, _out, err = run_cli(["solve", path], capsys)
    assert_input_error(code, err, "scene")


def test_binary_file(tmp_path, capsys):
    path = tmp_path / "scene.toml"
    path.write_bytes(b"\xff\xfe\x00\x01binary")
    code, _out, err = run_cli(["solve", str(path)], capsys)
    assert_input_error(code, err, "scene")


def test_missing_file(tmp_path, capsys):
    code, _out, err = run_cli(["solve", str(tmp_path / "nope.toml")], capsys)
    assert_input_error(code, err, "scene")


def test_directory_as_scene(tmp_path, capsys):
    code, _out, err = run_cli(["solve", str(tmp_path)], capsys)
    assert_input_error(code, err, "scene")


BAD_SETS = [
    ("no-equals", "plate.thickness", "--set"),
    ("empty-key", "=1.0", "--set"),
    ("into-number", "plate.width.x.y=1", "--set"),
    ("into-number-leaf", "plate.width.x=1", "--set"),
    ("index-missing", "support.5.kind=clamped", "--set"),
    ("index-last", "support.0=1", "--set"),
    ("negative-thickness", "plate.thickness=-1", "plate.thickness"),
    ("nan-thickness", "plate.thickness=nan", "plate.thickness"),
    ("string-thickness", "plate.thickness=thick", "plate.thickness"),
    ("unknown-key", "plate.thicknes=1", "plate.thicknes"),
    ("bad-spacing", "discretization.spacing=0.3", "discretization.spacing"),
    ("bad-kind", "support.0.kind=hinged", "support[0].kind"),
    ("bad-nu", "material.nu=0.5", "material.nu"),
]


@pytest.mark.parametrize("override, field", [c[1:] for c in BAD_SETS], ids=[c[0] for c in BAD_SETS])
def test_bad_set_exits_2(tmp_path, capsys, override, field):
    path = write_scene(tmp_path, PRESSURE_SS)
    code, _out, err = run_cli(["solve", path, "-q", "--set", override], capsys)
    assert_input_error(code, err, field)


def test_bad_solver_option_exits_2(tmp_path, capsys):
    # argparse rejects the choice: status 2 and an "error:" line, no traceback (it also prints a usage line)
    path = write_scene(tmp_path, PRESSURE_SS)
    with pytest.raises(SystemExit) as exc:
        main(["solve", path, "--solver", "magic"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert any(line.startswith("error: ") and "--solver" in line for line in err.splitlines())


# ------------------------------------------------------------------ valid input, parsed values
def test_valid_scene_values_and_defaults():
    s = load_scene_text(PRESSURE_SS)
    assert (s.plate.width, s.plate.length, s.plate.thickness) == (2.0, 2.0, 0.5)
    assert (s.material.E, s.material.nu) == (1.0e6, 0.3)
    assert s.material.shear_correction == pytest.approx(5.0 / 6.0)  # interface.md default 5/6
    assert s.discretization.horizon == 3.015                        # interface.md default
    assert s.discretization.surface_correction is True
    assert s.discretization.shear_stabilization == 1.0              # issue 16: k_s G h min(1, h^2 / dx^2)
    assert s.discretization.shear_strain == "second-order"          # issue 28 (docs/model.md)
    assert load_scene_text(sub(PRESSURE_SS, "spacing = 0.2", 'spacing = 0.2\nshear_strain = "trapezoid"')
                           ).discretization.shear_strain == "trapezoid"
    assert (s.nx, s.ny) == (10, 10)                                 # 2.0 / 0.2
    assert s.support_kind("bottom") == "simply_supported" and s.support_kind("left") == "free"
    assert s.blocks == ("out_of_plane",)
    assert s.solver.method == "direct" and s.solver.rtol == 1e-10
    assert s.fracture.domains == ((4.0, 6.0), (4.0, 7.0), (4.0, 8.0), (4.0, 9.0), (4.0, 10.0))


def test_integers_accepted_where_floats_are_expected():
    s = load_scene_text(sub(sub(PRESSURE_SS, "width = 2.0", "width = 2"), "E = 1.0e6", "E = 1000000"))
    assert s.plate.width == 2.0 and isinstance(s.plate.width, float) and s.material.E == 1.0e6


def test_overrides_apply_and_parse_toml_values():
    s = load_scene_text(PRESSURE_SS, ["discretization.spacing=0.1", "support.0.kind=clamped",
                                      "solver.method=amg", "solver.max_iterations=7"])
    assert s.discretization.spacing == 0.1 and (s.nx, s.ny) == (20, 20)
    assert s.support_kind("bottom") == "clamped"
    assert s.solver.method == "amg" and s.solver.max_iterations == 7
    # a value that is not TOML stays a string; TOML values keep their type
    assert parse_override("solver.method=amg") == (["solver", "method"], "amg")
    assert parse_override("crack[0].start=[0, 0.5]") == (["crack", 0, "start"], [0, 0.5])
    assert parse_override("plate.thickness = 1e-2") == (["plate", "thickness"], 0.01)


def test_override_adds_a_missing_section():
    s = load_scene_text(PRESSURE_SS, ["fracture.domains=[[4, 8]]"])
    assert s.fracture.domains == ((4.0, 8.0),)


def test_scene_error_carries_field():
    with pytest.raises(SceneError) as exc:
        load_scene_text(sub(PRESSURE_SS, "thickness = 0.5", "thicknes = 0.5"))
    assert exc.value.field == "plate.thicknes"
    assert "did you mean 'thickness'" in str(exc.value)


def test_self_equilibrated_in_plane_load_on_free_plate_is_valid():
    s = load_scene_text(TENSION_FREE)
    assert s.blocks == ("in_plane",) and all(s.support_kind(e) == "free" for e in ("left", "right", "bottom", "top"))


def test_in_plane_load_with_rollers_in_both_directions_is_valid():
    text = sub(TENSION_FREE, '[[load]]\nkind = "edge_traction"\nedge = "left"\nvalue = 1.0\n', "")
    s = load_scene_text(text + SUPPORT.format(edge="left", kind="simply_supported")
                        + SUPPORT.format(edge="bottom", kind="simply_supported"))
    assert s.blocks == ("in_plane",)


def test_pardiso_requested_but_not_installed_exits_2(tmp_path, capsys, monkeypatch):
    import pd_implicit.scene.parse as scene_parse

    monkeypatch.setattr(scene_parse, "pardiso_available", lambda: False)
    text = sub(PRESSURE_SS, 'method = "direct"', 'method = "direct"\ndirect_backend = "pardiso"')
    code, _out, err = run_cli(["solve", write_scene(tmp_path, text), "-q"], capsys)
    assert_input_error(code, err, "solver.direct_backend")
    assert "not installed" in err
    # "superlu" is always there, and is what the summary then reports
    text = sub(PRESSURE_SS, 'method = "direct"', 'method = "direct"\ndirect_backend = "superlu"')
    code, _out, err = run_cli(["solve", write_scene(tmp_path, text), "-q", "--json", str(tmp_path / "s.json")],
                              capsys)
    import json

    assert code == 0, err
    assert json.loads((tmp_path / "s.json").read_text())["solver"]["backend"] == "superlu"


# ------------------------------------------------------------------ fuzzing every field
#: every field a user sets a value in (as --set names it), and the error line's field prefix
FUZZ_FIELDS = [
    ("plate.width", "plate.width"), ("plate.length", "plate.length"), ("plate.thickness", "plate.thickness"),
    ("material.E", "material.E"), ("material.nu", "material.nu"),
    ("material.shear_correction", "material.shear_correction"),
    ("discretization.spacing", "discretization.spacing"), ("discretization.horizon", "discretization.horizon"),
    ("discretization.surface_correction", "discretization.surface_correction"),
    ("discretization.symmetry", "discretization.symmetry"),
    ("discretization.shear_stabilization", "discretization.shear_stabilization"),
    ("load.0.value", "load"), ("load.0.kind", "load[0].kind"), ("support.0.edge", "support"),
    ("solver.rtol", "solver.rtol"), ("solver.max_iterations", "solver.max_iterations"),
    ("solver.method", "solver.method"), ("solver.direct_backend", "solver.direct_backend"),
    ("crack.0.start", "crack[0].start"), ("crack.0.end", "crack[0]"), ("fracture.domains", "fracture.domains"),
]
#: huge, tiny, non-finite and wrong-typed values (TOML: nan and inf are floats)
FUZZ_VALUES = ["1e308", "-1e308", "1e-308", "5e-324", "-5e-324", "nan", "inf", "-inf", "0", "-1",
               '"text"', "true", "[1, 2]", "[1e308, 0]", "[[1e308, 1e309]]", "{a = 1}"]


@pytest.mark.parametrize("key, field", FUZZ_FIELDS, ids=[k for k, _ in FUZZ_FIELDS])
def test_fuzzed_field_gives_one_line_and_exit_2_or_a_finite_result(tmp_path, capsys, key, field):
    """Whatever value a field is given, the command either rejects it (exit 2, one line naming the field,
    no traceback) or solves the scene and writes finite numbers (exit 0, or 3 if a solver honestly did not
    converge); never a traceback, never a NaN."""
    import json

    import numpy as np

    path = write_scene(tmp_path, PRESSURE_SS_CRACK)
    for val in FUZZ_VALUES:
        js, out = tmp_path / "s.json", tmp_path / "r.npz"
        for p in (js, out):
            if p.exists():
                p.unlink()
        code, _out, err = run_cli(["solve", path, "-q", "--set", f"{key}={val}", "--json", str(js),
                                   "--out", str(out)], capsys)
        assert "Traceback" not in err, (key, val, err)
        assert code in (0, 2, 3), (key, val, code, err)
        if code == 2:
            lines = err.strip().splitlines()
            assert len(lines) == 1 and lines[0].startswith(f"error: {field}"), (key, val, err)
            assert not js.exists()
        else:
            with np.load(out) as z:
                assert np.all(np.isfinite(z["u"])), (key, val)
            s = json.loads(js.read_text())
            assert s["solver"]["relative_residual"] is not None and all(
                v is not None for t in s["fracture"] for v in t["K1"]), (key, val)


@pytest.mark.parametrize("override", ["material.E=1e15", "material.E=1e-15", "plate.thickness=1e-3",
                                      "load.0.value=1e15", "load.0.value=-1e-15"])
def test_values_at_the_accepted_magnitudes_solve_to_finite_numbers(tmp_path, capsys, override):
    """The magnitude bounds (scene.MAGNITUDE) are where the arithmetic stays finite: values at the bounds
    are accepted and give finite results (exit 0, or 3 when a very thin plate cannot reach rtol)."""
    import json

    path = write_scene(tmp_path, PRESSURE_SS_CRACK)
    js = tmp_path / "s.json"
    code, _out, err = run_cli(["solve", path, "-q", "--set", override, "--json", str(js)], capsys)
    assert code in (0, 3) and "Traceback" not in err, err
    s = json.loads(js.read_text())
    assert s["solver"]["relative_residual"] is not None
    assert all(v is not None for t in s["fracture"] for v in t["K1"] + t["J"])


def test_a_tiny_coordinate_is_a_coordinate():
    # cos(90 deg) * a = 3e-17: a crack end at (-3e-17, -0.5) is on the y axis, not a magnitude error (the
    # magnitude bounds are for sizes, moduli and loads; coordinates have only the upper one)
    text = PRESSURE_SS + CRACK.format(start="[-3.061616997868383e-17, -0.3]", end="[3.061616997868383e-17, 0.3]")
    s = load_scene_text(text)
    assert s.cracks[0].start == (-3.061616997868383e-17, -0.3)


#: issue 15's scene parts: a hole, a patch load, a point force, a partial and a point support
HOLES_BASE = """
[plate]
width = 2.0
length = 2.0
thickness = 0.2
[material]
E = 1.0e3
nu = 0.3
[discretization]
spacing = 0.2
[[hole]]
shape = "circle"
center = [0.5, 0.4]
radius = 0.3
[[support]]
edge = "bottom"
kind = "simply_supported"
from = -0.6
to = 0.8
[[support]]
edge = "top"
kind = "simply_supported"
[[support]]
kind = "point"
at = [-0.7, 0.0]
[[load]]
kind = "patch_pressure"
value = 1.0
region = { shape = "circle", center = [-0.3, 0.2], radius = 0.4 }
[[load]]
kind = "point_force"
value = 1.0
at = [0.2, -0.5]
[[load]]
kind = "edge_force"
edge = "left"
value = 0.5
from = -0.5
to = 0.5
[solver]
method = "direct"
"""
FUZZ_FIELDS_15 = [
    ("hole.0.center", "hole[0]"), ("hole.0.radius", "hole[0]"), ("hole.0.shape", "hole[0]"),
    ("load.0.region", "load[0].region"), ("load.0.region.radius", "load[0]"), ("load.1.at", "load[1]"),
    ("load.2.from", "load[2]"), ("load.2.to", "load[2]"), ("support.0.from", "support"),
    ("support.2.at", "support"),
]


@pytest.mark.parametrize("key, field", FUZZ_FIELDS_15, ids=[k for k, _ in FUZZ_FIELDS_15])
def test_fuzzed_hole_and_local_load_fields(tmp_path, capsys, key, field):
    """As above for the new keys: one line naming the field and exit 2, or finite numbers."""
    import numpy as np

    path = write_scene(tmp_path, HOLES_BASE)
    for val in FUZZ_VALUES:
        out = tmp_path / "r.npz"
        if out.exists():
            out.unlink()
        code, _out, err = run_cli(["solve", path, "-q", "--set", f"{key}={val}", "--out", str(out)], capsys)
        assert "Traceback" not in err, (key, val, err)
        assert code in (0, 2, 3), (key, val, code, err)
        if code == 2:
            lines = err.strip().splitlines()
            assert len(lines) == 1 and lines[0].startswith(f"error: {field}"), (key, val, err)
        else:
            with np.load(out) as z:
                assert np.all(np.isfinite(z["u"])), (key, val)
