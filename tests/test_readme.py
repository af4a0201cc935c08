"""The README's Python example runs as printed: the README's first scene built without TOML text, solved,
plotted and exported in at most 8 lines (issue 31), and what it makes is the scene file's result.

Expected values: the scene built from Python equals the one parsed from the README's own scene file block
(the TOML reference path); the files are checked by reading them back."""
from __future__ import annotations

import pathlib
import re

import numpy as np

from pd_implicit.io.results import read_npz
from pd_implicit.scene import load_scene_text

README = pathlib.Path(__file__).resolve().parents[1] / "README.md"


def _block(lang: str, needle: str) -> str:
    blocks = re.findall(rf"```{lang}\n(.*?)```", README.read_text(), flags=re.S)
    found = [b for b in blocks if needle in b]
    assert len(found) == 1, f"one ```{lang} block of the README holds {needle!r}"
    return found[0]


def test_the_readme_python_example_runs(tmp_path, monkeypatch, capsys):
    code = _block("python", "make_scene(")
    assert len(code.strip().splitlines()) <= 8
    assert "toml" not in code.lower()
    monkeypatch.chdir(tmp_path)
    env: dict = {}
    exec(compile(code, str(README), "exec"), env)
    # the same scene as the README's scene file (its commented-out lines are defaults or alternatives)
    assert env["scene"] == load_scene_text(_block("toml", "[plate]"))
    res = env["res"]
    assert res.converged and len(res.fracture) == 2
    for name in ("w.png", "result.vtu", "result_cracks.vtu", "result.npz"):
        assert (tmp_path / name).stat().st_size > 0, name
    np.testing.assert_array_equal(read_npz(tmp_path / "result.npz")["u"], res.u)
    out = capsys.readouterr().out
    assert out.startswith("Result: plate 2 x 2 x 0.5")
    # the printed table (a pandas DataFrame, which may elide columns, or a list of dicts) has the K1_mean column
    table = res.fracture_table()
    cols = list(table.columns) if hasattr(table, "columns") else list(table[0])
    assert "K1_mean" in cols and len(table) == 2
