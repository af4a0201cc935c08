"""The validation suite's figures (one paper-style plot per case) and Markdown tables (docs/validation.md)."""
from __future__ import annotations

import csv
import os

from .case import INFINITE_PLATE, by_series, ref_table


def figure(summary: dict, path: str) -> str:
    """Paper-style plot: value against the abscissa, one line per series, references as open markers."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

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
        return _save(fig, path)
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
    import re

    ax.set_title(f"{case.section}: {re.sub(r' [(](Fig|Table)[^)]*[)]$', '', case.title)}\n(dx = {', '.join(f'{d:g}' for d in dxs)})",
                 fontsize=8)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return _save(fig, path)


def _save(fig, path: str) -> str:
    import matplotlib.pyplot as plt

    fig.tight_layout()
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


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

