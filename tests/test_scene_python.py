"""A scene from Python (:func:`pd_implicit.scene.make_scene`): the same document, the same checks and the
same errors as the scene file.

Expected values: each scene built from Python is compared with the one the TOML parser builds from the
equivalent file text (the reference path, tests/test_scene.py), and each error with the parser's error for
the file (the whole list of bad scenes of tests/test_scene.py)."""
from __future__ import annotations

import copy

import numpy as np
import pytest

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib

from conftest import PRESSURE_SS_CRACK
from test_scene import BAD_SCENES
from pd_implicit import make_scene
from pd_implicit.scene import SceneError, load_scene_text

KWARGS = dict(plate=dict(width=2.0, length=2.0, thickness=0.5), material=dict(E=1.0e6, nu=0.3),
              discretization=dict(spacing=0.2),
              support=[dict(edge="bottom", kind="simply_supported"), dict(edge="top", kind="simply_supported")],
              load=[dict(kind="pressure", value=1.0)], solver=dict(method="direct", rtol=1e-10),
              crack=[dict(start=(-0.3, 0.0), end=(0.3, 0.0))])


def test_keywords_and_dict_build_the_scene_the_file_builds():
    want = load_scene_text(PRESSURE_SS_CRACK)
    assert make_scene(**KWARGS) == want
    assert make_scene(tomllib.loads(PRESSURE_SS_CRACK)) == want
    # tuples, NumPy numbers and arrays stand for the TOML lists and numbers
    kw = copy.deepcopy(KWARGS)
    kw["discretization"] = dict(spacing=np.float64(0.2))
    kw["crack"] = [dict(start=np.array([-0.3, 0.0]), end=(np.float64(0.3), np.int64(0)))]
    kw["solver"] = dict(method="direct", rtol=1e-10, max_iterations=np.int64(50))
    got = make_scene(**kw)
    assert got.cracks == want.cracks and got.discretization == want.discretization
    assert got.solver.max_iterations == 50 and isinstance(got.solver.max_iterations, int)


def test_a_keyword_replaces_the_dicts_table_and_overrides_apply_as_set_does():
    doc = tomllib.loads(PRESSURE_SS_CRACK)
    before = copy.deepcopy(doc)
    got = make_scene(doc, plate=dict(width=4.0, length=2.0, thickness=0.5), overrides=["material.nu=0.25"])
    assert got.plate.width == 4.0 and got.material.nu == 0.25
    assert doc == before                       # the caller's dict is not changed


@pytest.mark.parametrize("case,text,field", BAD_SCENES, ids=[c[0] for c in BAD_SCENES])
def test_the_errors_are_the_files_errors(case, text, field):
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        pytest.skip("not TOML: no document to pass from Python")
    with pytest.raises(SceneError) as from_file:
        load_scene_text(text)
    with pytest.raises(SceneError) as from_python:
        make_scene(doc)
    assert str(from_python.value) == str(from_file.value)
    assert str(from_python.value).startswith(field)


@pytest.mark.parametrize("change,field,words", [
    (dict(plate=dict(width="2", length=2.0, thickness=0.5)), "plate.width", "must be a number"),
    (dict(plate=dict(width=2.0, length=2.0, thicknes=0.5)), "plate.thicknes", "did you mean 'thickness'"),
    (dict(crack=dict(start=(0, 0), end=(0.3, 0))), "crack", "must be an array of tables"),
    (dict(load=[dict(kind="pressure", value=float("nan"))]), "load[0].value", "must be finite"),
    (dict(crack=[dict(start=(0, 0, 0), end=(0.3, 0))]), "crack[0].start", "must be a pair"),
    (dict(holes=[dict(shape="circle", center=(0, 0), radius=0.1)]), "holes", "did you mean 'hole'"),
])
def test_python_values_get_the_files_messages(change, field, words):
    kw = {**KWARGS, **change}
    with pytest.raises(SceneError) as exc:
        make_scene(**kw)
    assert exc.value.field == field and words in str(exc.value)


def test_a_path_or_text_instead_of_a_dict_is_an_input_error():
    with pytest.raises(SceneError) as exc:
        make_scene("scene.toml")
    assert exc.value.field == "scene" and "load_scene(path)" in str(exc.value)
