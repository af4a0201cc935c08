"""Seed Table 1 / Fig. 7: F1 of a central crack in a square plate under pressure, against Sosa & Eischen.

Scene: docs/validation.md, section 4.1 (W/2h = 2, 2a/W = 0.1 ... 0.7); F1 = K1 / (p0 (W/2)^2 sqrt(a)).

Usage::

    python3 validation/table1.py solve --spacing 0.00625          # seven solves, rows written as they come
    python3 validation/table1.py solve --spacing 0.05 0.025 0.0125
    python3 validation/table1.py post  --spacing 0.00625          # redo the post-processing from the cache
    python3 validation/table1.py report                           # Markdown table + convergence plot
    python3 validation/table1.py solve --spacing 0.0125 --workers 2   # the solves as Dask tasks

``solve`` caches every solution (``validation/results/cache/*.npz``, not committed) for ``post``.  Results:
``validation/results/table1_<spacing>.csv`` (a row per crack length, domain and variant),
``validation/results/table1.md``, ``docs/figures/convergence_K1.png``.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time

import numpy as np

from pd_implicit.core.grid import build_grid
from pd_implicit.gallery import central_crack
from pd_implicit.io.figures import pyplot, save
from pd_implicit.pipeline import Result, run
from pd_implicit.post.fracture import DEFAULT_Q, DEFAULT_Q_GRADIENT, crack_tips, domain_j, k_from_j
from pd_implicit.post.gradient import shape_inverse
from pd_implicit.scene import load_scene_text
from pd_implicit.study import add_dask_arguments, read_csv, run_tasks, write_csv
from pd_implicit.verification.case import PAPER_DOMAINS, reference_rows

HERE = os.path.dirname(os.path.abspath(__file__))
RESULTS = os.path.join(HERE, "results")
CACHE = os.path.join(RESULTS, "cache")
FIG = os.path.join(os.path.dirname(HERE), "docs", "figures", "convergence_K1.png")
CRACKS = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7)
EXTRA_DOMAINS = ((4, 12), (4, 16), (6, 16), (8, 20), (4, 20), (2, 16))
DOMAINS = PAPER_DOMAINS + EXTRA_DOMAINS
#: the recommended domain (docs/fracture.md)
RECOMMENDED = (4, 10)
W = L = 2.0
H = 0.5
E, NU, P0 = 1.0e6, 0.3, 1.0


FIELDS = ["spacing", "two_a_over_W", "a", "r_in", "r_out", "variant", "F1", "F1_other_tip", "J_plate",
          "ref12", "rel_err", "clipped", "dofs", "iterations", "converged", "assemble_s", "solve_s", "total_s"]
#: post-processing variants (docs/fracture.md): default = smooth q, nonlocal q gradient, tip at the crack end,
#: pressure domain term, every plate point; each other variant changes one or more of these (domain_j's keywords,
#: a shift of the tip along the crack by +-dx/2, or the cut points left out)
VARIANTS = {"default": {}, "q_analytic": dict(q_gradient="analytic"), "linear_q": dict(q_shape="linear"),
            "seed_eq38": dict(q_shape="linear", q_gradient="analytic", pressure_term=False),
            "no_pressure_term": dict(pressure_term=False), "tip_minus_half": {}, "tip_plus_half": {},
            "skip_cut_points": {}}
TIP_SHIFT = {"tip_minus_half": -0.5, "tip_plus_half": 0.5}


def read_ref():
    ref = {round(float(row["two_a_over_W"]), 3): float(row["F1"])
           for row in reference_rows("table1_sosa_eischen.csv")}
    seed = {(round(float(row["two_a_over_W"]), 3), int(row["domain"])): float(row["F1"])
            for row in reference_rows("table1_seed_pd.csv")}
    return ref, seed


def scene_for(dx: float, c: float, method: str = "amg", rtol: float = 1e-8):
    return load_scene_text(central_crack(spacing=dx, thickness=H, crack_ratio=c, width=W, E=E, nu=NU,
                                         pressure=P0, method=method, rtol=rtol))


def cache_path(dx: float, c: float) -> str:
    return os.path.join(CACHE, f"table1_dx{dx:g}_c{c:g}.npz")


def post(result, c: float, dx: float):
    """Rows of F1 for every domain and variant, from a solved result."""
    grid = result.grid
    a = c * W / 2
    kin = result.kinematics
    tips = crack_tips(grid.cracks, W, L)
    finite = np.all(np.isfinite(kin.grad.reshape(grid.n_real, -1)), axis=1)
    cut = grid.n_broken[: grid.n_real] > 0
    Kinv = shape_inverse(grid)[0]
    norm = P0 * (W / 2) ** 2 * math.sqrt(a)
    kfac = E * H**3 / (12 * math.pi)
    rows = []
    for r_in, r_out in DOMAINS:
        ri, ro = r_in * dx, r_out * dx
        clipped = ro >= min(W / 2 - a, L / 2, 2 * a)  # beyond an edge or reaching the other tip
        for var, over in VARIANTS.items():
            kw = {**dict(pressure=P0, mask=finite & ~cut if var == "skip_cut_points" else finite, q_shape=DEFAULT_Q,
                         q_gradient=DEFAULT_Q_GRADIENT, grid=grid, Kinv=Kinv), **over}
            J = [domain_j(kin, grid.points, dx * dx, tip + TIP_SHIFT[var] * dx * e1 if var in TIP_SHIFT else tip,
                          e1, ri, ro, **kw)[0] for tip, e1 in tips]
            F = [k_from_j(jp, kfac) / norm for jp in J]
            rows.append(dict(r_in=r_in, r_out=r_out, variant=var, F1=F[0], F1_other_tip=F[1], J_plate=J[0],
                             clipped=int(clipped)))
    return rows


def csv_path(dx: float) -> str:
    return os.path.join(RESULTS, f"table1_{dx:g}.csv")


def write_rows(dx, c, rows, extra, path, first):
    r12 = read_ref()[0][round(c, 3)]
    write_csv(path, [dict(spacing=dx, two_a_over_W=c, a=c * W / 2, ref12=r12, rel_err=f"{(r['F1'] - r12) / r12:.5f}",
                          **r, **extra) for r in rows], fmt=".6g", fields=FIELDS, append=not first)


def _task(task):
    """One crack length on one grid (runs here or on a Dask worker): solve (or take the cached solution),
    then every domain and variant. Returns the rows, the solve's figures and, for a new solve, what to cache."""
    dx, c, solver, rtol, cached = task
    t0 = time.perf_counter()
    scene = scene_for(dx, c, solver, rtol)
    if cached is None:
        res = run(scene, fracture=False)
        sol = res.blocks["out_of_plane"].result
        extra = dict(dofs=res.dofs, iterations=sol.iterations, solve_s=f"{res.timings['solve']:.2f}",
                     assemble_s=f"{res.timings['assemble']:.2f}", converged=int(res.converged))
        payload = dict(u=res.u, **extra,
                       timings=np.array([res.timings[k] for k in ("discretize", "assemble", "solve")]))
    else:
        res = Result(scene=scene, grid=build_grid(scene), u=cached["u"])
        extra = dict(dofs=int(cached["dofs"]), iterations=int(cached["iterations"]), solve_s=str(cached["solve_s"]),
                     assemble_s=str(cached["assemble_s"]) if "assemble_s" in cached else "",
                     converged=int(cached["converged"]) if "converged" in cached else "")
        payload = None
    t1 = time.perf_counter()
    rows = post(res, c, dx)
    extra["total_s"] = f"{time.perf_counter() - t0:.2f}"
    return rows, extra, payload, time.perf_counter() - t1


def cmd_solve(args, solve: bool):
    """Every (spacing, crack length) is an independent task (:func:`pd_implicit.study.run_tasks`): one after
    the other here, or on Dask workers (``--workers N`` / ``--scheduler ADDRESS``).  Rows are appended to the
    spacing's CSV as they come and the CSV is rewritten in crack order when the spacing is complete."""
    os.makedirs(CACHE, exist_ok=True)
    tasks = []
    for dx in args.spacing:
        for c in args.cases:
            cp = cache_path(dx, c)
            cached = None if (solve or not os.path.exists(cp)) else dict(np.load(cp))
            tasks.append((dx, c, args.solver, args.rtol, cached))
    done = {dx: {} for dx in args.spacing}
    for i, (rows, extra, payload, post_s) in run_tasks(_task, tasks, workers=args.workers, scheduler=args.scheduler):
        dx, c = tasks[i][:2]
        if payload is not None:
            if not payload["converged"]:
                print(f"  WARNING: dx={dx} 2a/W={c}: solver did not converge", flush=True)
            np.savez_compressed(cache_path(dx, c), **payload)
        write_rows(dx, c, rows, extra, csv_path(dx), first=not done[dx])
        done[dx][c] = (rows, extra)
        dflt = {(r["r_in"], r["r_out"]): r["F1"] for r in rows if r["variant"] == "default"}
        print(f"dx={dx:g} 2a/W={c:.1f}: {extra['dofs']} DOFs, solve {extra['solve_s']} s, "
              f"post {post_s:.1f} s, F1 " + " ".join(f"{k[0]}-{k[1]}:{v:.4f}" for k, v in dflt.items()), flush=True)
        if len(done[dx]) == len(args.cases):          # the spacing is complete: its CSV in crack order
            for k, c_ in enumerate(args.cases):
                write_rows(dx, c_, *done[dx][c_], csv_path(dx), first=k == 0)


def load_csv(dx):
    return read_csv(csv_path(dx)) if os.path.exists(csv_path(dx)) else []


def table(rows, variant="default"):
    """{(2a/W, (r_in, r_out)): F1}; domains that cross an edge or reach the other tip are left out."""
    return {(round(float(r["two_a_over_W"]), 3), (int(r["r_in"]), int(r["r_out"]))): float(r["F1"])
            for r in rows if r["variant"] == variant and not int(r["clipped"])}


def _cell(v):
    return f"{v:.4f}" if v == v else "-"


def _maxerr(e):
    e = [x for x in e if x == x]
    return f"{100 * max(abs(x) for x in e):.2f}%" if e else "-"


def _dom(d):
    return f"{d[0]}-{d[1]}"


HEADER = """# Seed Table 1: F1 = K1 / (p0 (W/2)^2 sqrt(a)), central crack under pressure, W/2h = 2

Generated by `validation/table1.py report` from `validation/results/table1_<spacing>.csv`.
Ref. [12] = Sosa & Eischen 1986 and the seed's own PD values are copied from the seed's Table 1
(`pd_implicit/verification/references/`). Ours (variant `default`): tip at the crack end, smooth q
(q = 1 - s^2 (3 - 2 s)), q gradient by the nonlocal gradient, pressure domain term included, every
plate point (docs/fracture.md). `linear_q`: the seed's linear q; `q_analytic`: exact gradient of q;
`seed_eq38`: linear q, exact q gradient, no pressure term (the seed's Eq. 38 as printed).
"""


def _spacing_section(dx, rows, ref, seed, fine, lines):
    t = table(rows)
    cs = sorted({k[0] for k in t})
    doms = [d for d in DOMAINS if any((c, d) in t for c in cs)]
    lines += [f"## spacing {dx:g} mm ({int(round(W / dx))} x {int(round(L / dx))} points)", "",
              "| 2a/W | Ref[12] | " + " | ".join(map(_dom, doms)) + " | mean 1-5 | seed PD 1-5 |",
              "|" + "---|" * (len(doms) + 4)]
    errs = {d: [] for d in doms + ["mean"]}
    for c in cs:
        vals = [t.get((c, d), math.nan) for d in doms]
        m5 = float(np.mean([t.get((c, d), math.nan) for d in PAPER_DOMAINS]))
        for d, v in zip(doms + ["mean"], vals + [m5]):
            errs[d].append((v - ref[c]) / ref[c])
        sd = "/".join(f"{seed[(c, i)]:.3f}" for i in range(1, 6)) if (c, 1) in seed else ""
        lines.append(f"| {c:.1f} | {ref[c]:.3f} | " + " | ".join(map(_cell, vals)) + f" | {_cell(m5)} | {sd} |")
    per = {}
    for r in rows:
        per.setdefault(float(r["two_a_over_W"]), r)
    tot = sum(float(r["total_s"]) for r in per.values())
    lines += ["| max abs err | | " + " | ".join(_maxerr(errs[d]) for d in doms) + f" | {_maxerr(errs['mean'])} | |",
              "", "'-': the domain crosses a plate edge or reaches the other tip at this spacing (left out).", "",
              f"Solves: {next(iter(per.values()))['dofs']} DOFs each (symmetry-reduced when the pipeline "
              f"finds the mirror planes), CG iterations " + ", ".join(r["iterations"] for r in per.values())
              + "; solve " + ", ".join(f"{float(r['solve_s']):.1f}" for r in per.values())
              + f" s (machine under load); the last pass over the {len(per)} cases (solve or `post`, all "
              f"{len(VARIANTS)} variants x {len(DOMAINS)} domains x 2 tips) took {tot:.0f} s.", ""]
    if dx != fine:
        return
    for label, ds in (("the paper's five domains", PAPER_DOMAINS),
                      ("domains 4-8, 4-9, 4-10, 4-12, 4-16, 6-16, 8-20, 4-20", DOMAINS[2:10])):
        spread = []
        for c in cs:
            v = [t[(c, d)] for d in ds if (c, d) in t]
            spread.append((max(v) - min(v)) / np.mean(v) if len(v) > 1 else float("nan"))
        lines += [f"Spread across {label} ((max - min) / mean), per crack length: "
                  + ", ".join(f"{100 * x:.2f}%" if x == x else "-" for x in spread) + ".", ""]
    lines += ["", "Conventions (max |F1 - Ref[12]| / Ref[12] over the crack lengths, per domain):", "",
              "| variant | " + " | ".join(map(_dom, doms)) + " |", "|" + "---|" * (len(doms) + 1)]
    for var in VARIANTS:
        tv = table(rows, var)
        if tv:
            lines.append(f"| {var} | " + " | ".join(
                _maxerr([(tv[(c, d)] - ref[c]) / ref[c] for c in cs if (c, d) in tv]) for d in doms) + " |")
    lines.append("")


def _series(args, dom):
    """{2a/W: {dx: F1}} of one domain over the spacings."""
    out = {}
    for dx in args.spacing:
        for (c, d), v in table(load_csv(dx)).items():
            if d == dom:
                out.setdefault(c, {})[dx] = v
    return out


def _convergence(args, ref, dom, lines):
    series = _series(args, dom)
    if not series:
        return
    sp_all = sorted({dx for v in series.values() for dx in v}, reverse=True)
    lines += [f"## Convergence over spacing, domain {_dom(dom)} (F1; error vs Ref[12])", "",
              "| 2a/W | Ref[12] | " + " | ".join(f"dx {d:g}" for d in sp_all)
              + " | observed order (last 3) | Richardson extrapolation |", "|" + "---|" * (len(sp_all) + 4)]
    for c in CRACKS:
        v = series.get(c, {})
        cells = [f"{v[d]:.4f} ({100 * (v[d] - ref[c]) / ref[c]:+.2f}%)" if d in v else "-" for d in sp_all]
        hs = [d for d in sp_all if d in v][-3:]
        order = extra = "-"
        if len(hs) == 3 and all(abs(hs[i] / hs[i + 1] - 2) < 1e-9 for i in range(2)):
            d1, d2 = v[hs[0]] - v[hs[1]], v[hs[1]] - v[hs[2]]
            if d1 * d2 > 0 and abs(d2) > 0:      # the observed order of three halvings and Richardson's limit
                p_ = math.log(d1 / d2, 2)
                ex = v[hs[2]] - d2 / (2**p_ - 1)
                order, extra = f"{p_:.2f}", f"{ex:.4f} ({100 * (ex - ref[c]) / ref[c]:+.2f}%)"
        lines.append(f"| {c:.1f} | {ref[c]:.3f} | " + " | ".join(cells) + f" | {order} | {extra} |")
    lines.append("")


def cmd_report(args):
    ref, seed = read_ref()
    lines = HEADER.split("\n")
    fine = 0.00625 if 0.00625 in args.spacing else min(args.spacing)
    for dx in sorted(args.spacing):
        rows = load_csv(dx)
        if rows:
            _spacing_section(dx, rows, ref, seed, fine, lines)
    for dom in (RECOMMENDED, (4, 16)):
        _convergence(args, ref, dom, lines)
    with open(os.path.join(RESULTS, "table1.md"), "w") as fh:
        fh.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    _plot(args, ref)


def _plot(args, ref):
    doms = (RECOMMENDED, (4, 16))
    data = [_series(args, d) for d in doms]
    if not any(data):
        return
    fig, axes = pyplot().subplots(1, 2, figsize=(11, 4.2))
    for ax, d, series in zip(axes, doms, data):
        for c in CRACKS:
            pts = sorted(series.get(c, {}).items())
            if pts:
                ax.semilogx([p[0] for p in pts], [(p[1] - ref[c]) / ref[c] * 100 for p in pts], "o-",
                            label=f"2a/W = {c:.1f}")
        ax.set_xlabel("particle spacing dx [mm]")
        ax.set_ylabel("(F1 - Ref[12]) / Ref[12]  [%]")
        ax.set_title(f"default conventions, domain r_in = {d[0]} dx, r_out = {d[1]} dx")
        for yv in (-1.0, 1.0):
            ax.axhline(yv, color="k", lw=0.5, ls="--")
        ax.axhline(0.0, color="k", lw=0.8)
        ax.grid(True, which="both", lw=0.3)
        if ax.lines:
            ax.legend(fontsize=7)
    fig.suptitle("K1 convergence (seed Fig. 7 study): central crack under pressure, W/2h = 2")
    print(f"wrote {save(fig, FIG)}")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("command", choices=("solve", "post", "report"))
    p.add_argument("--spacing", type=float, nargs="+", default=[0.05, 0.025, 0.0125, 0.00625])
    p.add_argument("--cases", type=float, nargs="+", default=list(CRACKS))
    p.add_argument("--solver", default="amg",
                   help="amg (default: the direct fallback of 'auto' is hopeless at 300k DOFs), auto, direct")
    p.add_argument("--rtol", type=float, default=1e-8)
    add_dask_arguments(p)
    args = p.parse_args(argv)
    if args.command == "report":
        cmd_report(args)
    else:
        cmd_solve(args, solve=args.command == "solve")
    return 0


if __name__ == "__main__":
    sys.exit(main())
