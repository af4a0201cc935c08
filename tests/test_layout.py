"""The package's imports run one way (docs/architecture.md): no import circle among its files, every
import counted (module level and inside functions), and the rooms keep to their places."""
from __future__ import annotations

import ast
import pathlib

import pytest

PKG = pathlib.Path(__file__).resolve().parents[1] / "pd_implicit"


def _module_name(path: pathlib.Path) -> str:
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _imports(path: pathlib.Path, modules: set[str]) -> set[str]:
    """The package modules ``path`` imports (``from . import x`` counts as importing ``x`` when it is a
    module, else the package)."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            targets = [f"{mod}.{a.name}" if f"{mod}.{a.name}" in modules else mod for a in node.names]
        else:
            continue
        for t in targets:
            while t and t not in modules:
                t = t.rpartition(".")[0]
            if t and t != name:
                out.add(t)
    return out


def _graph():
    files = sorted(PKG.rglob("*.py"))
    modules = {_module_name(p) for p in files}
    graph = {_module_name(p): _imports(p, modules) for p in files}
    # importing a package runs its __init__: an import of pkg.sub also imports pkg -- except a package that
    # holds the importing module itself: it is initialised first (an __init__ that imports its own submodules,
    # pd_implicit.scene, is no circle; an explicit import of the package, ``from . import name``, still counts)
    for m, deps in graph.items():
        for d in list(deps):
            parts = d.split(".")
            for k in range(2, len(parts)):
                parent = ".".join(parts[:k])
                if not m.startswith(parent + "."):
                    deps.add(parent)
    for m in graph:
        graph[m].discard(m)
    return graph


def _cycle(graph):
    """One import circle as a list of modules, or None."""
    state, stack = {}, []

    def visit(m):
        state[m] = 1
        stack.append(m)
        for d in sorted(graph.get(m, ())):
            if state.get(d) == 1:
                return stack[stack.index(d):] + [d]
            if d not in state:
                found = visit(d)
                if found:
                    return found
        stack.pop()
        state[m] = 2
        return None

    for m in sorted(graph):
        if m not in state:
            found = visit(m)
            if found:
                return found
    return None


def test_the_checker_finds_a_circle():
    # the test below is a real test: a two-module loop is found
    assert _cycle({"a": {"b"}, "b": {"a"}}) == ["a", "b", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


def test_no_import_circle():
    graph = _graph()
    assert len(graph) > 30       # the walk saw the package
    assert _cycle(graph) is None, " -> ".join(_cycle(graph))


# what each room may import from the package (besides itself); the leaves import nothing of it
ALLOWED = {
    "pd_implicit.errors": set(),
    "pd_implicit.geometry": set(),
    "pd_implicit.gallery": set(),
    "pd_implicit.linalg": {"pd_implicit.errors"},
    "pd_implicit.scene": {"pd_implicit.errors", "pd_implicit.geometry", "pd_implicit.linalg"},
    "pd_implicit.core": {"pd_implicit.errors", "pd_implicit.geometry", "pd_implicit.linalg", "pd_implicit.scene"},
    "pd_implicit.post": {"pd_implicit.core", "pd_implicit.geometry"},   # geometry: a leaf (crack lengths)
    # io reads a Result by its attributes: no pipeline import, so that Result.plot / write_* can call io
    "pd_implicit.io": {"pd_implicit.core", "pd_implicit.post", "pd_implicit.errors", "pd_implicit.geometry",
                       "pd_implicit.linalg"},
}


@pytest.mark.parametrize("room", sorted(ALLOWED))
def test_rooms_import_only_below_themselves(room):
    graph = _graph()
    for mod, deps in graph.items():
        if mod != room and not mod.startswith(room + "."):
            continue
        outside = {d for d in deps if d != room and not d.startswith(room + ".")}
        rooms = {d if d.count(".") < 1 else ".".join(d.split(".")[:2]) for d in outside} - {"pd_implicit"}
        assert rooms <= ALLOWED[room], f"{mod} imports {sorted(rooms - ALLOWED[room])}"


def test_only_the_command_line_imports_the_commands():
    for mod, deps in _graph().items():
        if any(d.startswith("pd_implicit.commands") for d in deps):
            assert mod == "pd_implicit.cli" or mod.startswith("pd_implicit.commands"), mod


#: issue 32: no file of the package over 700 lines


def test_no_file_over_700_lines():
    sizes = {p.relative_to(PKG).as_posix(): len(p.read_text().splitlines()) for p in PKG.rglob("*.py")}
    assert len(sizes) > 30
    over = {f: n for f, n in sizes.items() if n > 700}
    assert not over, over
