"""The runner of the validation suite: solve every point of the cases (:func:`run_cases`, one task list for all
of them, here or on Dask), write ``<out>/<case>[_quick].csv`` row by row, and check each case (:func:`evaluate`)."""
from __future__ import annotations

import csv
import os
import time

import numpy as np

from ..pipeline import run
from ..post.resultants import resultant_fields
from ..scene import load_scene_text
from .case import NO_REFERENCE, Case, Point


FIELDS = ["case", "series", "x", "quantity", "value", "reference", "rel_err", "source", "spacing", "dofs",
          "symmetry", "solve_s", "total_s", "converged"]


def solve_record(text: str) -> dict:
    """Solve one scene text and keep what a suite row needs (runs in this process or on a Dask worker): the
    tips' fracture parameters, the work of the loads ``f . u`` and the deflection at the point nearest the
    plate's centre."""
    t0 = time.perf_counter()
    res = run(load_scene_text(text))
    pts = res.grid.points
    k = int(np.argmin(np.hypot(pts[:, 0], pts[:, 1])))
    # the grid row and column nearest the axes (the lower / left one when two are equally near; a hole may
    # have taken the centre itself)
    y0, x0 = pts[np.argmin(np.abs(pts[:, 1])), 1], pts[np.argmin(np.abs(pts[:, 0])), 0]
    row = np.flatnonzero(np.abs(pts[:, 1] - y0) <= 1e-9 * res.grid.dx)
    col = np.flatnonzero(np.abs(pts[:, 0] - x0) <= 1e-9 * res.grid.dx)
    return {"tips": [t.to_json() for t in res.fracture], "dofs": res.dofs, "symmetry": "".join(res.symmetry),
            "solve_s": res.timings["solve"], "converged": bool(res.converged), "seconds": time.perf_counter() - t0,
            "work": res.external_work(), "centre": [float(pts[k, 0]), float(pts[k, 1]), float(res.u[k, 2])],
            "row": [[float(pts[i, 0]), float(pts[i, 1]), *map(float, res.u[i, :3])] for i in row],
            # the moments and membrane forces along that row, for the hole cases (computed only there)
            "row_resultants": _row_resultants(res, row) if res.scene.holes or not res.scene.cracks else None,
            "holes": res.holes,
            "column": [[float(pts[i, 0]), float(pts[i, 1]), *map(float, res.u[i, :3])] for i in col]}


def _row_resultants(res, row) -> list:
    """``[M_xx, M_yy, N_xx, N_yy]`` at the points ``row`` (post.resultants.resultant_fields)."""
    f = resultant_fields(res)
    return [[float(f[k][i]) for k in ("M_xx", "M_yy", "N_xx", "N_yy")] for i in row]


def _csv_row(row: dict) -> dict:
    return {k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()}


def _plan(case: Case, quick: bool, spacing: float | None) -> list:
    """``(index, point, spacing, scene texts)`` per point (a point may need several solves, e.g. two crack
    lengths for an energy release rate); the series of a mixed-mode case share solves."""
    plan = []
    for p in case.points(quick):
        dx = case.spacing(quick, p) if (spacing is None or case.name.endswith("-conv")) else spacing
        texts = case.builder(spacing=dx, domains=case.domains, **p.params)
        plan.append((len(plan) + 1, p, dx, (texts,) if isinstance(texts, str) else tuple(texts)))
    return plan


def _row(case: Case, p: Point, dx: float, recs: list, scene) -> dict:
    rec = recs[0]
    val = case.value(p, recs, scene)
    ref = case.reference(p) if case.reference else None
    return dict(case=case.name, series=p.series, x=p.x, quantity=case.quantity, value=val,
                reference=ref[0] if ref else float("nan"), rel_err=(val - ref[0]) / ref[0] if ref else float("nan"),
                source=ref[1] if ref else NO_REFERENCE, spacing=dx, dofs=rec["dofs"], symmetry=rec["symmetry"],
                solve_s=sum(r["solve_s"] for r in recs), total_s=sum(r["seconds"] for r in recs),
                converged=int(all(r["converged"] for r in recs)))


def _write_csv(path: str, rows: list, mode: str = "w") -> None:
    with open(path, mode, newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=FIELDS)
        if mode == "w":
            w.writeheader()
        w.writerows(_csv_row(row) for row in rows)


def run_cases(cases: list, *, quick: bool, out_dir: str, say=print, spacing: float | None = None, client=None,
              workers: int | None = None, scheduler: str | None = None):
    """Solve every point of every case and yield each case's summary when its last solve is in.

    The distinct scenes of all the cases are one list of tasks (:func:`pd_implicit.study.run_tasks`): here one
    after the other, case by case, or all at once on a Dask ``client`` / ``workers`` / ``scheduler``, so no
    worker waits for a case's last solve. ``out_dir/<case>[_quick].csv`` gets each row as its solve finishes
    (nothing is lost if the run stops) and is rewritten in the points' order when the case is complete."""
    from ..study import run_tasks

    os.makedirs(out_dir, exist_ok=True)
    plans = {c.name: _plan(c, quick, spacing) for c in cases}
    texts = list(dict.fromkeys(t for plan in plans.values() for *_, ts in plan for t in ts))
    waiting = {c.name: {(i, t) for i, *_, ts in plans[c.name] for t in ts} for c in cases}
    records, rows = {}, {c.name: [] for c in cases}
    seconds = {c.name: 0.0 for c in cases}
    paths = {c.name: os.path.join(out_dir, f"{c.name}{'_quick' if quick else ''}.csv") for c in cases}
    for c in cases:
        _write_csv(paths[c.name], [])
    for k, rec in run_tasks(solve_record, texts, client=client, workers=workers, scheduler=scheduler):
        text = texts[k]
        records[text] = rec
        scene = None          # parsed once, when a point that starts with this text is complete
        for case in cases:
            plan = plans[case.name]
            hit = {(i, t) for i, t in waiting[case.name] if t == text}
            if not hit:
                continue
            waiting[case.name] -= hit
            seconds[case.name] += rec["seconds"]
            for i, p, dx, ts in plan:
                if (i, text) not in hit or any((i, t) in waiting[case.name] for t in ts):
                    continue          # not this point's solve, or the point still waits for another
                recs = [records[t] for t in ts]
                first = scene if ts[0] == text and scene is not None else load_scene_text(ts[0])
                if ts[0] == text:
                    scene = first
                row = _row(case, p, dx, recs, first)
                rows[case.name].append((i, row))
                _write_csv(paths[case.name], [row], mode="a")
                msg = (f"[{case.name} {i}/{len(plan)}] {p.series} {case.xlabel.split(' ')[0]}={p.x:g} dx={dx:g}: "
                       f"{case.quantity} = {row['value']:.4g}")
                if row["reference"] == row["reference"]:
                    msg += f" (ref {row['reference']:.4g}, {row['rel_err']:+.2%})"
                say(msg + f", {rec['dofs']} DOFs, {row['total_s']:.1f} s")
            if not waiting[case.name]:
                done = [r for _, r in sorted(rows[case.name], key=lambda t: t[0])]
                _write_csv(paths[case.name], done)
                errs = [abs(r["rel_err"]) for r in done if r["rel_err"] == r["rel_err"]]
                yield dict(case=case, rows=done, checks=evaluate(case, done, quick), csv=paths[case.name],
                           runtime_s=seconds[case.name], max_err=max(errs) if errs else None)


def run_case(case: Case, *, quick: bool, out_dir: str, say=print, spacing: float | None = None,
             client=None) -> dict:
    """One case's summary (:func:`run_cases`)."""
    return next(run_cases([case], quick=quick, out_dir=out_dir, say=say, spacing=spacing, client=client))


def evaluate(case: Case, rows: list, quick: bool) -> list:
    """The checks of ``case`` on its rows: the reference band (if any), the case's trend checks, convergence."""
    checks = []
    errs = [abs(r["rel_err"]) for r in rows if r["rel_err"] == r["rel_err"]]
    if case.band is not None and errs:
        checks.append((f"{case.name}: max |rel err| {max(errs):.2%} <= {case.band:.0%} ({case.band_reason})",
                       max(errs) <= case.band))
    if case.checks:
        checks += case.checks(rows, quick)
    checks.append((f"{case.name}: every solve converged", all(r["converged"] for r in rows)))
    return checks


def read_rows(path: str) -> list:
    """Rows of a suite CSV with the numbers as floats (what :func:`run_case` builds)."""
    with open(path) as fh:
        rows = list(csv.DictReader(fh))
    for r in rows:
        for k in ("x", "value", "reference", "rel_err", "spacing", "solve_s", "total_s"):
            r[k] = float(r[k])
        r["dofs"], r["converged"] = int(r["dofs"]), int(r["converged"])
    return rows
