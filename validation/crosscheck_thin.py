"""The ADR-vs-implicit cross-check on thin plates (issue 33): its verdict, its measured ``omega_min^2`` against an
independent eigenvalue solve of the same pencil, and the speed ratio.

The seed's scene at the given spacing and thickness, quarter plate (docs/adr.md, "The thin plates of issue 33"): per
case ``pd-implicit crosscheck`` itself (exit status, JSON), and ARPACK shift-invert about 0 with SuperLU
(``lowest_eigenvalue(method="eigsh")``) on the pencil ``K x = omega^2 Lam x``, ``Lam = (1/4) sum_j |K_ij|``, with the
ratio crosscheck / independent (the issue's criterion: within a factor 2).

    python -m validation.crosscheck_thin [--cases 0.025:0.005 0.0125:0.0025] [--out validation/results/crosscheck_thin.jsonl]

One line of JSON per case is appended to ``--out``; a table is printed.  The 0.0125 case runs ADR for
~100,000 steps (about 7 minutes on the 2-core machine of docs/performance.md).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def one(dx: float, h: float, tmp: str) -> dict:
    from pd_implicit.core.system import block_system, discretize
    from pd_implicit.gallery import DEMO_SCENE
    from pd_implicit.linalg.spectrum import lowest_eigenvalue
    from pd_implicit.scene import load_scene
    from pd_implicit.study import timed

    path = os.path.join(tmp, "seed.toml")
    with open(path, "w") as fh:
        fh.write(DEMO_SCENE.strip() + "\n")      # what ``pd-implicit demo --print-scene`` prints
    js = os.path.join(tmp, f"cc_{dx}_{h}.json")
    cmd = [sys.executable, "-m", "pd_implicit.cli", "crosscheck", path, "-q", "--json", js,
           "--set", f"discretization.spacing={dx}", "--set", f"plate.thickness={h}"]
    proc, wall, _ = timed(subprocess.run, cmd, capture_output=True, text=True)
    with open(js) as fh:
        rep = json.load(fh)
    b = rep["blocks_check"]["out_of_plane"]
    # the independent eigenvalue of the same pencil (same scene, same discretization)
    s = block_system(discretize(load_scene(path, [f"discretization.spacing={dx}", f"plate.thickness={h}"])),
                     "out_of_plane")
    ind = lowest_eigenvalue(s.K, method="eigsh")
    frac = max((max(v for v in row[k] if v is not None) for row in rep["fracture"] for k in ("K1", "J")),
               default=None)
    return {"spacing": dx, "thickness": h, "h_over_dx": h / dx, "dofs": rep["dofs"], "exit": proc.returncode,
            "stderr": proc.stderr.strip()[-400:], "verdict": rep["verdict"], "wall_s": wall,
            "omega_min2": b["omega_min2"], "omega_min2_method": b["omega_min2_method"],
            "omega_min2_iterations": b["omega_min2_iterations"], "omega_min2_seconds": b["omega_min2_seconds"],
            "omega_min2_adr_damping": b["omega_min2_adr_damping"],
            "omega_min2_independent": ind["omega_min2"], "independent_seconds": ind["seconds"],
            "ratio_to_independent": b["omega_min2"] / ind["omega_min2"],
            "lam_weighted_difference": b["lam_weighted_difference"], "bound": b["bound"],
            "tolerance": b["tolerance"], "residual_adr": b["residual_adr"], "residual_limit_adr": b["residual_limit_adr"],
            "rounding_floor_adr": b["rounding_floor_adr"], "worst_K1_J_difference": frac,
            "adr_iterations": rep["adr"]["iterations"], "adr_solve_s": rep["adr"]["solve_s"],
            "implicit_method": rep["implicit"]["method"], "implicit_iterations": rep["implicit"]["iterations"],
            "implicit_solve_s": rep["implicit"]["solve_s"], "speed_ratio_solve": rep["speed_ratio_solve"],
            "speed_ratio_total": rep["speed_ratio_total"], "eigenvalue_s": rep["eigenvalue_s"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", nargs="+", default=["0.025:0.005"], metavar="DX:H")
    ap.add_argument("--out", default=os.path.join(HERE, "results", "crosscheck_thin.jsonl"))
    args = ap.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for c in args.cases:
            dx, h = (float(x) for x in c.split(":"))
            row = one(dx, h, tmp)
            row["date"] = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
            rows.append(row)
            with open(args.out, "a") as fh:
                fh.write(json.dumps(row) + "\n")
            print(json.dumps(row), flush=True)
    print("| dx | h/dx | DOFs | exit | verdict | omega_min^2 (method, s) | independent (eigsh, s) | ratio | ADR damping "
          "| difference | tolerance | ADR steps, s | implicit, s | speed ratio solve (total) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['spacing']:g} | {r['h_over_dx']:g} | {r['dofs']:,} | {r['exit']} | {r['verdict']} | "
              f"{r['omega_min2']:.3e} ({r['omega_min2_method']}, {r['omega_min2_seconds']:.2f}) | "
              f"{r['omega_min2_independent']:.3e} ({r['independent_seconds']:.1f}) | {r['ratio_to_independent']:.6f} | "
              f"{r['omega_min2_adr_damping']:.2e} | {r['lam_weighted_difference']:.2e} | {r['tolerance']:.2e} | "
              f"{r['adr_iterations']:,}, {r['adr_solve_s']:.1f} | {r['implicit_method']}, {r['implicit_solve_s']:.2f} | "
              f"{r['speed_ratio_solve']:.0f} ({r['speed_ratio_total']:.1f}) |")
    return 0 if all(r["exit"] == 0 for r in rows) else 1


if __name__ == "__main__":
    raise SystemExit(main())
