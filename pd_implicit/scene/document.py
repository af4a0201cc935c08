"""The scene as a document: TOML text or a file, ``--set`` overrides (``section.key=value``), Python dicts
(:func:`make_scene`); each goes through :func:`pd_implicit.scene.parse.scene_from_dict`."""
from __future__ import annotations

import copy
from typing import Any

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib

from ..errors import InputError, SceneError
from .model import Scene
from .parse import scene_from_dict


def parse_key(key: str, label: str = "--set") -> list[str | int]:
    """``section.key`` / ``crack.0.start`` / ``crack[0].start`` -> the path of names and indices."""
    key = key.strip()
    if not key:
        raise SceneError(label, f"empty key in {key!r}")
    path: list[str | int] = []
    for part in key.replace("[", ".").replace("]", "").split("."):
        if part == "":
            continue
        path.append(int(part) if part.isdigit() else part)
    if not path:
        raise SceneError(label, f"no field name in {key!r}")
    return path


def parse_override(text: str) -> tuple[list[str | int], Any]:
    """``section.key=value`` (or ``crack.0.start=[0,0]``) -> (path, value); value parsed as TOML."""
    if "=" not in text:
        raise SceneError("--set", f"expected key=value, got {text!r}")
    key, raw = text.split("=", 1)
    if not key.strip():
        raise SceneError("--set", f"empty key in {text!r}")
    try:
        value = tomllib.loads(f"v = {raw.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw.strip()
    path = parse_key(key)
    if not path:  # pragma: no cover - parse_key refuses it
        raise SceneError("--set", f"no field name in {text!r}")
    return path, value


def assign(data: dict, path: list, value, text: str, label: str = "--set") -> None:
    """Set ``value`` at ``path`` in a parsed scene document (creating missing tables), as ``--set`` does;
    errors name ``label`` and quote ``text``."""
    node: Any = data
    for i, part in enumerate(path[:-1]):
        nxt = path[i + 1]
        if isinstance(part, int):
            if not isinstance(node, list) or part >= len(node):
                raise SceneError(label, f"{text!r}: index {part} does not exist")
            node = node[part]
        else:
            if not isinstance(node, dict):
                where = ".".join(map(str, path[:i])) or "the scene"
                raise SceneError(label, f"{text!r}: {where} is not a table")
            if part not in node:
                node[part] = [] if isinstance(nxt, int) else {}
            node = node[part]
    last = path[-1]
    if isinstance(last, int):
        raise SceneError(label, f"{text!r}: the key must end with a field name")
    if not isinstance(node, dict):
        raise SceneError(label, f"{text!r}: {'.'.join(map(str, path[:-1]))} is not a table")
    node[last] = value


def apply_overrides(data: dict, overrides: list[str]) -> dict:
    data = copy.deepcopy(data)
    for text in overrides or []:
        path, value = parse_override(text)
        assign(data, path, value, text)
    return data


def parse_text(text: str) -> dict:
    """A scene's TOML text as a document (SceneError ``scene`` when it is not TOML)."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError("scene", f"not valid TOML: {exc}") from None


def load_scene_text(text: str, overrides: list[str] | None = None) -> Scene:
    """A :class:`Scene` from the TOML text of a scene file, with ``--set`` style ``overrides``."""
    return scene_from_dict(apply_overrides(parse_text(text), overrides or []))


def load_scene(path, overrides: list[str] | None = None) -> Scene:
    """Read and validate a scene file; a file that cannot be read raises :class:`InputError` (``scene``),
    invalid content :class:`SceneError`."""
    try:
        with open(path, "rb") as fh:
            raw = fh.read()
    except OSError as exc:
        raise InputError("scene", f"cannot read {path}: {exc.strerror}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise InputError("scene", f"{path} is not UTF-8 text") from None
    return load_scene_text(text, overrides)


def make_scene(data: dict[str, Any] | None = None, /, *, overrides: list[str] | None = None, **tables) -> Scene:
    """A :class:`Scene` from Python: a dict shaped like the scene file, and/or its tables as keywords
    (``make_scene(plate=dict(width=2, length=2, thickness=0.5), ..., load=[dict(kind="pressure", value=1)])``;
    a keyword replaces the dict's table of that name). Tuples and NumPy numbers and arrays are read as the
    TOML lists and numbers they stand for; the document then goes through the parser of the scene file
    (:func:`scene_from_dict`, ``overrides`` as ``--set`` applies them), so the checks and the errors
    (:class:`SceneError` naming the field) are those of the file."""
    if data is not None and not isinstance(data, dict):
        raise SceneError("scene", f"must be a dict shaped like the scene file, got {type(data).__name__} "
                                  "(a file: load_scene(path); TOML text: load_scene_text(text))")
    doc = dict(data or {})
    doc.update(tables)
    return scene_from_dict(apply_overrides(_as_document(doc), overrides or []))


def _as_document(value):
    """Python data as the parsed TOML it stands for: tuples and arrays as lists, NumPy scalars as numbers
    (anything else is left for the parser to judge)."""
    if isinstance(value, dict):
        return {k: _as_document(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_as_document(v) for v in value]
    if hasattr(value, "tolist") and hasattr(value, "dtype"):     # a NumPy array or scalar
        return _as_document(value.tolist())
    return value
