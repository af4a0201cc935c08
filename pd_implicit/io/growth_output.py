"""The files of a crack growth run (:mod:`pd_implicit.growth`) in its folder DIR.

``growth.csv``
    One row per step and tip (:data:`CSV_COLUMNS`, ``shared/interface.md``): the tip after the
    step, the direction of its newest segment, the kink angle and factors of the solve before the step that moved
    it, the crack's total length, the cumulative cycles (empty without ``paris``), the status.  Rows are
    appended only after the step's solve (a step whose geometry cuts a piece loose is written with status
    ``separated`` and is not solved: growth.json says so).
``steps/<n>/SUMMARY.json``, ``RESULT.npz``, ``RESULT.vtu`` (with ``RESULT_cracks.vtu``)
    Each solved step (0: the scene as given): the solve's summary with a ``growth`` block, its fields, its mesh.
``growth.pvd``, ``growth_cracks.pvd``
    ParaView collections of the steps' meshes and crack files (one frame per step, time = step).
``growth.json``
    The run: criterion, settings, steps solved, why it stopped, each tip's status and note, and per step the
    symmetry used, the method, CG iterations, times, the warm start and hierarchy reuse.
``state.json``
    What ``--resume`` reads.
"""
from __future__ import annotations

import csv
import os

from .results import json_safe, summary_dict, write_json, write_npz

CSV_NAME = "growth.csv"
#: the columns of growth.csv (``shared/interface.md``)
CSV_COLUMNS = ("step", "tip", "x", "y", "dir_x", "dir_y", "kink_angle_deg", "K_I", "K_II", "K1", "K2", "K3",
               "length", "cycles", "status")


def _csv(out: str) -> str:
    return os.path.join(out, CSV_NAME)


def start_csv(out: str) -> None:
    with open(_csv(out), "w", newline="") as fh:
        csv.writer(fh).writerow(CSV_COLUMNS)


def truncate_csv(out: str, step: int) -> None:
    """Keep the header and the rows of steps <= ``step`` (a resumed run rewrites what came after)."""
    path = _csv(out)
    if not os.path.exists(path):
        start_csv(out)
        return
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    keep = rows[:1] + [r for r in rows[1:] if r and int(r[0]) <= step]
    with open(path, "w", newline="") as fh:
        csv.writer(fh).writerows(keep)


def _fmt(v) -> str:
    return "" if v is None else (repr(float(v)) if isinstance(v, float) else str(v))


def append_rows(out: str, n: int, run, scene, tips, before: dict, cycles: float) -> None:
    """The rows of step ``n`` for the tips ``tips`` (indices; those that were growing at its start)."""
    with open(_csv(out), "a", newline="") as fh:
        w = csv.writer(fh)
        for i in tips:
            t = run.tips[i]
            x = run.vertex(t)
            d = run.direction(t)
            b = before.get(i) or {}
            w.writerow([n, i, _fmt(float(x[0])), _fmt(float(x[1])), _fmt(float(d[0])), _fmt(float(d[1])),
                        _fmt(b.get("kink_angle_deg")), *(_fmt(b.get(k)) for k in ("K_I", "K_II", "K1", "K2", "K3")),
                        _fmt(run.length(t.crack, scene)), _fmt(cycles) if scene.growth.paris is not None else "",
                        t.status])


def growth_block(run, scene, facts: dict) -> dict:
    """The ``growth`` block of a step's SUMMARY.json."""
    g = scene.growth
    return json_safe({
        "step": run.step, "criterion": g.criterion, "k_eq": g.k_eq, "increment": g.increment,
        "cycles": run.cycles if g.paris is not None else None,
        "tips": [{"tip": i, "at": [float(v) for v in run.vertex(t)], "status": t.status, "note": t.note,
                  **({k: t.last[k] for k in ("basis", "kink_angle_deg", "K_eq", "domains_used", "kink_in_domain")} if t.last else {})}
                 for i, t in enumerate(run.tips)],
        "polylines": run.polylines, **facts})


def write_step(out: str, n: int, result, run, scene, facts: dict) -> None:
    """steps/<n>/: SUMMARY.json (with the growth block), RESULT.npz, RESULT.vtu (+ cracks); the .pvd collections."""
    from .mesh import write_mesh

    d = os.path.join(out, "steps", str(n))
    os.makedirs(d, exist_ok=True)
    summary = summary_dict(result)
    summary["growth"] = growth_block(run, scene, facts or (run.history[-1] if run.history else {}))
    write_json(summary, os.path.join(d, "SUMMARY.json"))
    write_npz(result, os.path.join(d, "RESULT.npz"))
    write_mesh(result, os.path.join(d, "RESULT.vtu"), history=False)
    write_pvd(out, n)


def write_pvd(out: str, last: int) -> None:
    """growth.pvd and growth_cracks.pvd over steps 0 .. last (the files that exist)."""
    for name, file in (("growth.pvd", "RESULT.vtu"), ("growth_cracks.pvd", "RESULT_cracks.vtu")):
        items = []
        for n in range(last + 1):
            rel = os.path.join("steps", str(n), file)
            if os.path.exists(os.path.join(out, rel)):
                items.append(f'    <DataSet timestep="{n}" group="" part="0" file="{rel}"/>')
        with open(os.path.join(out, name), "w") as fh:
            fh.write('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n'
                     "  <Collection>\n" + "\n".join(items) + "\n  </Collection>\n</VTKFile>\n")


def write_growth_json(out: str, run, scene) -> None:
    g = scene.growth
    doc = {"criterion": g.criterion, "k_eq": g.k_eq, "increment": g.increment, "steps": g.steps,
           "final_length": g.final_length, "k_c": g.k_c,
           "paris": None if g.paris is None else {"C": g.paris.C, "m": g.paris.m, "delta": g.paris.delta},
           "steps_solved": max((h["step"] for h in run.history), default=-1),
           "stopped": run.stopped, "cycles": run.cycles if g.paris is not None else None,
           "tips": [{"tip": i, "at": [float(v) for v in run.vertex(t)], "status": t.status, "note": t.note}
                    for i, t in enumerate(run.tips)],
           "polylines": run.polylines, "steps_facts": run.history}
    write_json(json_safe(doc), os.path.join(out, "growth.json"))


def last_step(out: str) -> int:
    d = os.path.join(out, "steps")
    steps = [int(n) for n in os.listdir(d) if n.isdigit()] if os.path.isdir(d) else []
    return max(steps) if steps else -1


def path_field(data: dict) -> str:
    """The field drawn under the path: the deflection when the plate bends, else the in-plane resultant with the
    largest range."""
    import numpy as np

    if "w" in data.get("_blocks", ()) or float(np.abs(data["u"][:, 2]).max()) > 0.0:
        return "w"
    best, rng = "u", -1.0
    for name in ("N_xx", "N_yy", "N_xy"):
        if name in data:
            v = np.asarray(data[name], dtype=float)
            v = v[np.isfinite(v)]
            if v.size and float(v.max() - v.min()) > rng:
                best, rng = name, float(v.max() - v.min())
    return best


def path_picture(out: str, run, output: str, field: str | None = None) -> str:
    """The path of every crack over the last step's field (``pd-implicit plot`` of steps/<last>/RESULT.npz: the
    polylines are its cracks), with the tips' final positions marked."""
    from .figures import render
    from .results import read_npz

    n = last_step(out)
    data = read_npz(os.path.join(out, "steps", str(n), "RESULT.npz"))
    name = field or path_field(data)
    render(data, name, output, source=f"{os.path.basename(os.path.abspath(out))}, step {n} (crack paths in black)")
    return name
