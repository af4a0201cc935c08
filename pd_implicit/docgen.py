"""References generated from the code, for the documentation site (docs/conf.py writes them at build time):
the scene file's keys from the parser's own schema (:data:`pd_implicit.scene._SCHEMA`, whose :class:`Key`
entries are the names the parser accepts), and the command line from its argparse parser
(:func:`pd_implicit.cli.build_parser`). Nothing here is written by hand, so the pages cannot drift from what
the code accepts (tests/test_docgen.py checks the scene reference against the parser)."""
from __future__ import annotations

import argparse

from . import scene as sc

__all__ = ["scene_reference", "cli_reference", "scene_keys"]

_ARRAYS = {"crack", "hole", "support", "load"}


def scene_keys() -> dict[str, tuple]:
    """``{table: keys}`` of the scene file, plus ``load.region`` (a region table) and ``growth.paris``: what the
    reference lists."""
    out = {t: tuple(keys) for t, keys in sc._SCHEMA.items()}
    out["load.region"] = tuple(sc.REGION_KEYS)
    out["growth.paris"] = tuple(sc.PARIS_KEYS)
    return out


def _num(v) -> str:
    return f"{v:g}" if isinstance(v, (int, float)) and not isinstance(v, bool) else repr(v)


def _bounds(k) -> str:
    """The accepted values of a key, from its spec."""
    parts = []
    if getattr(k, "choices", ()):
        parts.append(" \\| ".join(f'`"{c}"`' for c in k.choices))
    lo, hi = getattr(k, "lo", None), getattr(k, "hi", None)
    if lo is not None or hi is not None:
        left = "(" if k.open_lo or lo is None else "["
        right = ")" if k.open_hi or hi is None else "]"
        parts.append(f"{left}{'-inf' if lo is None else _num(lo)}, {'inf' if hi is None else _num(hi)}{right}")
    if getattr(k, "dimensional", False):
        lo_m, hi_m = sc.MAGNITUDE
        zero = "" if lo == 0.0 and k.open_lo else "0 or "
        parts.append(f"magnitude {zero}in [{lo_m:g}, {hi_m:g}]")
    return "; ".join(parts) or "-"


def _default(k) -> str:
    d = getattr(k, "default", None)
    if d is None:
        return "-"
    if d == sc.REQUIRED:
        return "**required**"
    if isinstance(d, bool):
        return f"`{str(d).lower()}`"
    if isinstance(d, str):
        return f'`"{d}"`'
    if isinstance(d, list):
        return "`[" + ", ".join("[" + ", ".join(f"{v:g}" for v in p) + "]" for p in d) + "]`"
    return f"`{_num(d)}`"


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|")


def scene_reference() -> str:
    """The scene file reference as Markdown (MyST): one table per section, every key with its type,
    default, accepted values and meaning."""
    lines = ["# Scene file reference", "",
             "Generated from the parser's own schema (`pd_implicit.scene._SCHEMA`) when the site is built: these "
             "are exactly the keys a scene file accepts (an unknown key is an error naming the closest known one). "
             "Any consistent unit system; the plate is the rectangle `[-width/2, width/2] x [-length/2, length/2]`. "
             "Every number must be finite; `[x, y]` is a pair of numbers. The same keys are the keywords and the "
             "dict of `pd_implicit.make_scene`.", ""]
    for table, keys in scene_keys().items():
        if table == "load.region":
            title = "`region` of a `patch_pressure` load (a region table)"
        elif table == "growth.paris":
            title = "`paris` of `[growth]` (an inline table, e.g. `paris = { C = 1e-12, m = 3.0 }`)"
        else:
            title = f"`[[{table}]]`" if table in _ARRAYS else f"`[{table}]`"
        lines += [f"## {title}", ""]
        if table in _ARRAYS:
            lines += [f"An array of tables: any number of `[[{table}]]` entries (errors name them "
                      f"`{table}[0]`, `{table}[1]`, ...).", ""]
        if table == "load.region":
            lines += ["Each shape takes its own keys: " + "; ".join(
                f"`{s}`: " + ", ".join(f"`{k}`" for k in ks[1:]) for s, ks in sc.REGION_SHAPE_KEYS.items())
                + ". A `[[hole]]` takes the same keys, without `rectangle`.", ""]
        lines += ["| key | type | default | accepted | meaning |", "|---|---|---|---|---|"]
        for k in keys:
            lines.append(f"| `{table}.{k}` | {_cell(getattr(k, 'kind', '?'))} | {_default(k)} | {_bounds(k)} | "
                         f"{_cell(getattr(k, 'doc', '(undocumented)'))} |")
        lines.append("")
    return "\n".join(lines)


def _subparsers(parser: argparse.ArgumentParser) -> dict:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def _argument_row(action: argparse.Action) -> str:
    name = ", ".join(f"`{o}`" for o in action.option_strings) or f"`{action.metavar or action.dest}`"
    if action.option_strings and action.nargs != 0:
        name += f" {action.metavar or action.dest.upper()}"
    choices = " \\| ".join(f"`{c}`" for c in action.choices) if action.choices else ""
    default = action.default
    shown = "" if default in (None, False, [], argparse.SUPPRESS) or action.nargs == 0 else f"`{default}`"
    help_ = (action.help or "").replace("%%", "%")
    return f"| {_cell(name)} | {choices} | {shown} | {_cell(help_)} |"


def cli_reference() -> str:
    """The ``pd-implicit`` command reference as Markdown: each command's usage and arguments, from the
    argparse parser the command line itself uses."""
    from .cli import COMMANDS, EXIT_INPUT, EXIT_NOT_CONVERGED, EXIT_OK, build_parser

    parser = build_parser()
    lines = ["# Command-line reference", "",
             "Generated from the `pd-implicit` argparse parser (`pd_implicit.cli.build_parser`) when the site is "
             f"built. Exit status: `{EXIT_OK}` solved; `{EXIT_INPUT}` invalid input (one line "
             f"`error: <field>: <problem>`); `{EXIT_NOT_CONVERGED}` a solver did not reach `rtol` (outputs still "
             "written, marked not converged).", "",
             "```text", parser.format_usage().strip(), "```", ""]
    helps = {name: help_ for name, _, help_ in COMMANDS}
    for name, sub in _subparsers(parser).items():
        lines += [f"## `pd-implicit {name}`", "", helps.get(name, ""), "",
                  "```text", " ".join(sub.format_usage().split()), "```", ""]
        rows = [_argument_row(a) for a in sub._actions if not isinstance(a, argparse._HelpAction)]
        if rows:
            lines += ["| argument | choices | default | meaning |", "|---|---|---|---|"] + rows + [""]
    return "\n".join(lines)
