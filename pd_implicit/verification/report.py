"""The validation suite's figures (one paper-style plot per case), Markdown tables, and the page
docs/validation.md (:func:`validation_page`: a template's prose around the tables, checks and figures of a
full run's CSVs; ``validation/write_validation_md.py`` is its driver)."""
from __future__ import annotations

import csv
import os
import re

from .case import INFINITE_PLATE, NO_REFERENCE, by_series, ref_table
from .runner import evaluate, read_rows


def figure(summary: dict, path: str) -> str:
    """Paper-style plot: value against the abscissa, one line per series, references as open markers."""
    from ..io.figures import pyplot, save

    plt = pyplot()
    case, rows = summary["case"], summary["rows"]
    fig, ax = plt.subplots(figsize=(5.0, 3.8))
    markers = "os^dv<>"
    if case.name.endswith("-conv"):  # Fig. 7 style: the error against the spacing
        for k, (s, rs) in enumerate(by_series(rows).items()):
            ax.loglog([r["x"] for r in rs], [100 * abs(r["rel_err"]) for r in rs], "-" + markers[k % 7],
                      label=f"PD (this code), {s}")
        ax.set_xlabel(case.xlabel)
        ax.set_ylabel("|K1 error| vs Sosa & Eischen (%)" if case.section == "4.1" else "|F1 error| vs FE of the same plate (%)")
        ax.set_title(f"{case.section}: {case.title}", fontsize=8)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
        return save(fig, path)
    for k, (s, rs) in enumerate(by_series(rows).items()):
        xs = [r["x"] for r in rs]
        line, = ax.plot(xs, [r["value"] for r in rs], "-" + markers[k % 7], label=f"PD (this code), {s}")
        rr = [(r["x"], r["reference"]) for r in rs if r["reference"] == r["reference"]]
        if rr:
            ax.plot(*zip(*rr), markers[k % 7], mfc="none", color="k", ms=8,
                    label=(f"Sosa & Eischen [12] via seed Table 1, {s}" if case.name.startswith("4.1")
                           else "handbook formula (Tada, Paris & Irwin)" if case.section == "in-plane"
                           else f"infinite plate (computed: integral equations, FE), {s}" if case.name == "plate-modes-fe"
                           else f"FE of the same plate (computed), {s}" if case.section == "4.4"
                           else f"Navier + Mindlin (closed form), {s}" if case.name.startswith(("thin-navier", "navier"))
                           else f"Kirsch (closed form), {s}" if case.name == "kirsch"
                           else f"computed reference (FE), {s}" if case.name == "bowie"
                           else f"computed reference, {s}" if case.section == "thin"
                           else f"reference, {s}"))
    ax.set_xlabel(case.xlabel)
    ax.set_ylabel({"F1": "$F_1$", "F_I": "$K_I / (s\\sqrt{\\pi a})$", "J": "J (N/mm)", "w": "$w D / (p W^4)$",
                   "EDI/G": "$K_1$ (EDI) / $K_1$ (energy release rate)",
                   "M": "$M_{yy} / M$ near the rim",
                   "F": "K / (load $\\sqrt{a}$), $\\sqrt{\\pi a}$ in plane"}.get(case.quantity, case.quantity)
                  if case.name not in ("kirsch", "navier-point") else
                  {"kirsch": "change of the hole's diameter  E / (s R)", "navier-point": "$w D / (P W^2)$"}[case.name])
    if case.name in ("4.4-F1", "navier-point") or case.section == "thin":
        ax.set_xscale("log")
        for nu, style in ((0.3, "--"), (0.0, ":")):
            tab = sorted(ref_table(INFINITE_PLATE, nu).items())
            ax.plot([t[0] for t in tab], [t[1] for t in tab], style, color="0.4", lw=1,
                    label=f"infinite Reissner plate (computed), nu = {nu:g}")
    dxs = sorted({r["spacing"] for r in rows})
    ax.set_title(f"{case.section}: {re.sub(r' [(](Fig|Table)[^)]*[)]$', '', case.title)}\n(dx = {', '.join(f'{d:g}' for d in dxs)})",
                 fontsize=8)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return save(fig, path)


def md_table(csv_path: str) -> str:
    """Markdown table of one case's CSV (used to write docs/validation.md)."""
    with open(csv_path) as fh:
        rows = list(csv.DictReader(fh))
    if not rows:
        return "(no rows)\n"
    q = rows[0]["quantity"]
    has_ref = any(r["reference"] not in ("nan", "") for r in rows)
    head = f"| series | x | {q} (PD) |" + (" reference | rel. err |" if has_ref else "") + " dx | DOFs | s |\n"
    head += "|---" * (head.count("|") - 1) + "|\n"
    body = ""
    for r in rows:
        ref = r["reference"] not in ("nan", "")
        body += (f"| {r['series']} | {float(r['x']):g} | {float(r['value']):.4g} |" +
                 ((f" {float(r['reference']):.4g} | {float(r['rel_err']):+.2%} |" if ref else " - | - |")
                  if has_ref else "") + f" {r['spacing']} | {r['dofs']} | {float(r['total_s']):.1f} |\n")
    errs = [abs(float(r["rel_err"])) for r in rows if r["rel_err"] not in ("nan", "")]
    total = sum(float(r["total_s"]) for r in rows)
    tail = (f"\nMax |rel. err|: {max(errs):.2%} over {len(errs)} referenced points. " if errs else "\n") + \
        f"Sum of solve-and-post times: {total:.0f} s.\n"
    return head + body + tail


def _summary_reference(name: str) -> str:
    """The reference a case compares with, in a few words (the page's summary table)."""
    return ("Sosa & Eischen via seed Table 1" if name.startswith("4.1") else
            "Tada, Paris & Irwin (closed form)" if name.startswith("tension") else
            "Mindlin FE of the same plate (computed)" if name in ("4.4-F1", "4.4-conv") else
            "Navier + Mindlin (closed form)" if name in ("thin-navier", "thin-navier-patch", "navier-point") else
            "Kirsch (closed form)" if name in ("kirsch", "kirsch-rim") else
            "uniform stress along a free edge (closed form)" if name == "free-edge" else
            "FE of the same plate (computed)" if name in ("bowie", "bending-hole", "bending-hole-rim") else
            "the same plate on a fine grid, h/dx >= 1 (computed)" if name == "thin-crack" else
            "the model's energy release rate (computed)" if name == "thin-crack-G" else
            "maximum hoop stress (closed form)" if name == "growth-inclined" else
            "quadrature with Feddersen's K (handbook)" if name == "growth-paris" else
            "straight growth (exact)" if name == "growth-bowie" else NO_REFERENCE)


def summary_table(cases: dict, results: str) -> str:
    """One row per case of ``cases`` (name -> Case): its spacings, reference, largest error and checks passed,
    from ``results/<case>.csv`` (a missing CSV: "not run")."""
    lines = ["| case | section / figure | reference | max abs. rel. error | checks passed |\n|---|---|---|---|---|\n"]
    for name, case in cases.items():
        path = os.path.join(results, f"{name}.csv")
        if not os.path.exists(path):
            lines.append(f"| {name} | {case.section} {case.figure_style} | - | not run | - |\n")
            continue
        rows = read_rows(path)
        errs = [abs(r["rel_err"]) for r in rows if r["rel_err"] == r["rel_err"]]
        chk = evaluate(case, rows, False)
        dx = ", ".join(sorted({f"{r['spacing']:g}" for r in rows}, key=float))
        lines.append(f"| {name} (dx = {dx}) | {case.section} {case.figure_style} | {_summary_reference(name)} | "
                     f"{f'{max(errs):.2%} ({len(errs)} points)' if errs else '-'} | "
                     f"{sum(ok for _, ok in chk)} / {len(chk)} |\n")
    return "".join(lines)


def case_section(case, results: str, figures: str) -> str:
    """A case's part of the page: its table (:func:`md_table`), its figure (redrawn into ``figures``), its
    checks re-evaluated from ``results/<case>.csv``, its quick band and notes."""
    name = case.name
    path = os.path.join(results, f"{name}.csv")
    out = [f"\n### `{name}`: {case.title}\n"]
    if not os.path.exists(path):
        return out[0] + "Not run at full resolution yet (`pd-implicit validate " + name + "`).\n"
    out.append(f"\n![{name}](figures/validate_{name}.png)\n\n")
    out.append(md_table(path))
    rows = read_rows(path)
    figure(dict(case=case, rows=rows), os.path.join(figures, f"validate_{name}.png"))
    out.append("\nChecks (re-evaluated from the CSV):\n\n" + "".join(
        f"- {'PASS' if ok else '**FAIL**'} {text}\n" for text, ok in evaluate(case, rows, False)))
    if case.band is not None:
        out.append(f"\nQuick-mode band: |rel. err| <= {case.band:.0%} ({case.band_reason}).\n")
    if case.notes:
        out.append(f"\n{case.notes}\n")
    return "".join(out)


def validation_page(template: str, cases: dict, results: str, figures: str) -> str:
    """docs/validation.md from its ``template`` (Markdown prose): a line ``{{summary}}`` becomes
    :func:`summary_table`, a line ``{{case NAME}}`` the case's :func:`case_section`; every other line is kept."""
    out = []
    for line in template.splitlines(keepends=True):
        m = re.fullmatch(r"\{\{(summary|case (\S+))\}\}\n?", line)
        if m is None:
            out.append(line)
        elif m.group(1) == "summary":
            out.append(summary_table(cases, results))
        else:
            out.append(case_section(cases[m.group(2)], results, figures))
    return "".join(out)
