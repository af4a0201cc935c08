"""The generated references (pd_implicit.docgen) against the code they describe.

The scene reference must list every key the parser accepts and nothing else, with the parser's defaults
and bounds: each listed key is accepted by the parser (a scene with it parses), every key the parsing
functions read (found in the source of pd_implicit/scene/parse.py) is listed, an unlisted key is refused, each documented default
gives the scene the parser builds without the key, and each documented bound is where the parser starts
refusing (naming the field). The expected values are the parser's own behaviour (load_scene_text's path,
scene_from_dict), not the schema.
"""
from __future__ import annotations

import ast
import copy
import inspect
import re

import pytest

from pd_implicit import cli, docgen, scene as sc
from pd_implicit.scene import REQUIRED, SceneError, make_scene

BASE = dict(plate=dict(width=2.0, length=2.0, thickness=0.5), material=dict(E=1.0e6, nu=0.3),
            discretization=dict(spacing=0.2),
            support=[dict(edge="bottom", kind="simply_supported"), dict(edge="top", kind="simply_supported")],
            load=[dict(kind="pressure", value=1.0)])
#: a valid item of each array table that uses the key (key -> the item; the key may be overwritten)
ITEMS = {
    "crack": {"*": dict(start=[-0.3, 0.0], end=[0.3, 0.0])},
    "hole": {"*": dict(shape="circle", center=[0.5, 0.5], radius=0.2),
             "semi_axes": dict(shape="ellipse", center=[0.5, 0.5], semi_axes=[0.3, 0.2]),
             "angle": dict(shape="ellipse", center=[0.5, 0.5], semi_axes=[0.3, 0.2], angle=10.0),
             "vertices": dict(shape="polygon", vertices=[[0.3, 0.3], [0.7, 0.3], [0.5, 0.7]])},
    "support": {"*": dict(edge="left", kind="clamped"), "from": dict(edge="left", kind="clamped", **{"from": -0.5}),
                "to": dict(edge="left", kind="clamped", to=0.5), "at": dict(kind="point", at=[0.5, 0.5])},
    "load": {"*": dict(kind="edge_moment", edge="top", value=1.0),
             "from": dict(kind="edge_moment", edge="top", value=1.0, **{"from": -0.5}),
             "to": dict(kind="edge_moment", edge="top", value=1.0, to=0.5),
             "region": dict(kind="patch_pressure", value=1.0, region=dict(shape="circle", center=[0, 0.5], radius=0.2)),
             "at": dict(kind="point_force", at=[0.3, 0.5], value=1.0)},
}
#: a valid value of each key of a plain table that has no default
SAMPLES = {"solver.max_iterations": 100, "growth.increment": 0.1, "growth.steps": 2, "growth.final_length": 1.0,
           "growth.k_c": 1.0, "growth.paris": {"C": 1e-12, "m": 3.0}}
REGIONS = {"circle": dict(shape="circle", center=[0.0, 0.5], radius=0.2),
           "ellipse": dict(shape="ellipse", center=[0.0, 0.5], semi_axes=[0.3, 0.2], angle=5.0),
           "polygon": dict(shape="polygon", vertices=[[0.3, 0.3], [0.7, 0.3], [0.5, 0.7]]),
           "rectangle": dict(shape="rectangle", min=[-0.2, 0.2], max=[0.2, 0.6])}


def listed() -> set[str]:
    """The dotted keys the generated Markdown lists."""
    return set(re.findall(r"^\| `([a-z_A-Z.]+)` \|", docgen.scene_reference(), flags=re.M))


def doc_with(table: str, key: str, value=None, *, use_value=True) -> dict:
    """BASE with ``table.key`` given (an array table gets one item that takes the key)."""
    doc = copy.deepcopy(BASE)
    if table in ITEMS:
        item = copy.deepcopy(ITEMS[table].get(key, ITEMS[table]["*"]))
        if use_value:
            item[key] = value
        doc.setdefault(table, [])
        doc[table] = [item] + ([] if table in ("support",) and key != "at" else doc[table])
        if table == "support" and key != "at":
            doc[table] = [item]                # a clamped left edge holds the plate alone
    else:
        if table == "growth":           # a growth table needs a crack, an increment and steps or final_length
            doc["crack"] = [dict(start=[-0.3, 0.0], end=[0.3, 0.0])]
            doc["growth"] = dict(increment=0.1, **({} if key == "final_length" else {"steps": 2}))
        doc.setdefault(table, {})
        if use_value:
            doc[table][key] = value
        elif table == "growth":
            doc[table].pop(key, None)
    return doc


def test_the_reference_lists_the_schema_and_the_regions():
    want = {f"{t}.{k}" for t, keys in docgen.scene_keys().items() for k in keys}
    assert listed() == want
    # every key is documented (a plain name added to the schema without its Key fails here)
    for t, keys in docgen.scene_keys().items():
        for k in keys:
            assert isinstance(k, sc.Key) and k.doc, f"{t}.{k} has no spec"
    names = {k for ks in sc.REGION_SHAPE_KEYS.values() for k in ks}
    assert names == {str(k) for k in sc.REGION_KEYS}


@pytest.mark.parametrize("dotted", sorted(f"{t}.{k}" for t, ks in sc._SCHEMA.items() for k in ks))
def test_every_listed_key_is_accepted(dotted):
    table, key = dotted.split(".")
    spec = next(k for k in sc._SCHEMA[table] if k == key)
    if table in ITEMS:                       # an item that holds the key
        assert key in ITEMS[table].get(key, ITEMS[table]["*"])
        doc = doc_with(table, key, use_value=False)
    elif key in BASE.get(table, {}):
        doc = copy.deepcopy(BASE)
    else:
        doc = doc_with(table, key, spec.default if spec.default not in (None, REQUIRED) else SAMPLES[dotted])
    make_scene(doc)


@pytest.mark.parametrize("shape", sorted(REGIONS))
def test_every_region_shape_is_accepted_as_listed(shape):
    doc = copy.deepcopy(BASE)
    doc["load"].append(dict(kind="patch_pressure", value=1.0, region=REGIONS[shape]))
    make_scene(doc)
    assert set(REGIONS[shape]) == set(sc.REGION_SHAPE_KEYS[shape])


def _keys_read_by_the_parser() -> set[str]:
    """String keys the parsing helpers read: the second argument of _number/_choice/_point/_flag, and the
    literal of ``tbl.get("k")``, ``"k" in tbl`` and ``tbl["k"]`` inside the parse functions."""
    from pd_implicit.scene import parse

    tree = ast.parse(inspect.getsource(parse))
    found = set()
    parsers = {"_plate", "_material", "_discretization", "_cracks", "_region", "_supports", "_loads", "_solver",
               "_fracture", "_span", "_growth"}
    for fn in (n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name in parsers):
        for node in ast.walk(fn):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in (
                    "_number", "_choice", "_point", "_flag") and len(node.args) >= 2:
                arg = node.args[1]
                if isinstance(arg, ast.Constant) and isinstance(arg.value, str) and arg.value != "v":
                    found.add(arg.value)
            elif isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == "get":
                if node.args and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str):
                    found.add(node.args[0].value)
            elif isinstance(node, ast.Compare) and isinstance(node.left, ast.Constant) and isinstance(
                    node.left.value, str) and isinstance(node.ops[0], (ast.In, ast.NotIn)):
                found.add(node.left.value)
            elif isinstance(node, ast.Subscript) and isinstance(node.slice, ast.Constant) and isinstance(
                    node.slice.value, str):
                found.add(node.slice.value)
    return found


def test_every_key_the_parser_reads_is_listed():
    names = {k.rsplit(".", 1)[1] for k in listed()} | set(sc._SCHEMA)
    read = _keys_read_by_the_parser()
    assert len(read) > 25                      # the walk saw the parsers
    assert read <= names, sorted(read - names)


@pytest.mark.parametrize("table", sorted(sc._SCHEMA))
def test_a_key_not_listed_is_refused(table):
    doc = doc_with(table, "not_a_key", 1.0)
    with pytest.raises(SceneError) as exc:
        make_scene(doc)
    assert "unknown key" in str(exc.value) and exc.value.field.endswith("not_a_key")


# (getattr: a plain name in the schema fails the spec test above, not the collection of this module)
DEFAULTED = sorted(f"{t}.{k}" for t, ks in sc._SCHEMA.items() for k in ks
                   if getattr(k, "default", None) not in (None, REQUIRED))


@pytest.mark.parametrize("dotted", DEFAULTED)
def test_the_documented_default_is_the_parsers(dotted):
    table, key = dotted.split(".")
    spec = next(k for k in sc._SCHEMA[table] if k == key)
    with_default = make_scene(doc_with(table, key, spec.default))
    without = make_scene(doc_with(table, key, use_value=False) if table in ITEMS or table == "growth" else BASE)
    if table in ITEMS:                   # the item's own sample may set the key: drop it
        d = doc_with(table, key, use_value=False)
        for item in d[table]:
            item.pop(key, None)
        without = make_scene(d)
    assert _comparable(with_default) == _comparable(without)


def _comparable(scene):
    """A scene with its regions (which have no ==) as their attributes."""
    regions = [vars(h.region) for h in scene.holes] + [vars(ld.region) for ld in scene.loads if ld.region]
    return scene.__class__(**{**vars(scene), "holes": (), "loads": tuple(
        ld.__class__(**{**vars(ld), "region": None}) for ld in scene.loads)}), repr(regions)


BOUNDED = sorted(f"{t}.{k}" for t, ks in sc._SCHEMA.items() for k in ks
                 if getattr(k, "lo", None) is not None or getattr(k, "hi", None) is not None)


@pytest.mark.parametrize("dotted", BOUNDED)
def test_the_documented_bounds_are_where_the_parser_refuses(dotted):
    table, key = dotted.split(".")
    spec = next(k for k in sc._SCHEMA[table] if k == key)
    for bound, is_open, side in ((spec.lo, spec.open_lo, -1), (spec.hi, spec.open_hi, +1)):
        if bound is None:
            continue
        step = 1 if spec.kind == "integer" else max(abs(bound), 1.0) * 1e-6
        outside = bound if is_open else bound + side * step
        with pytest.raises(SceneError) as exc:
            make_scene(doc_with(table, key, outside))
        assert exc.value.field == (f"{table}[0].{key}" if table in ITEMS else f"{table}.{key}")
        if not is_open:
            make_scene(doc_with(table, key, bound))          # the closed bound itself is accepted
    assert len(BOUNDED) >= 8


def test_the_cli_reference_lists_every_command_and_option():
    text = docgen.cli_reference()
    parser = cli.build_parser()
    for name, sub in docgen._subparsers(parser).items():
        assert f"## `pd-implicit {name}`" in text
        for action in sub._actions:
            for opt in action.option_strings:
                if opt not in ("-h", "--help"):
                    assert f"`{opt}`" in text, (name, opt)


def test_a_key_pickles_and_copies_with_its_spec():
    import pickle

    k = next(k for k in sc._SCHEMA["material"] if k == "nu")
    for twin in (pickle.loads(pickle.dumps(k)), copy.deepcopy(k)):
        assert twin == "nu" and isinstance(twin, sc.Key)
        assert (twin.kind, twin.doc, twin.default, twin.lo, twin.hi, twin.open_hi) == \
            (k.kind, k.doc, k.default, k.lo, k.hi, k.open_hi)
