"""Crack growth validation runs (docs/growth.md): each case grows a crack with ``pd_implicit.growth.grow`` and prints
its measured figures against the reference named beside it.

    python3 validation/growth_cases.py inclined [--spacing-per-a 24] [--steps-per-a 5]
    python3 validation/growth_cases.py paris [--a0-spacings 10] [--steps-per-a0 4]
    python3 validation/growth_cases.py bowie
    python3 validation/growth_cases.py bending

Outputs go to validation/results/growth/<case>[...]/ (growth.csv, steps/, path.png).
"""
from __future__ import annotations

import argparse
import csv
import math
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

from pd_implicit import gallery  # noqa: E402
from pd_implicit.growth import grow  # noqa: E402
from pd_implicit.scene import load_scene_text  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "results", "growth")


def _growth(increment, steps=None, final_length=None, extra=""):
    stop = f"steps = {steps}" if steps is not None else f"final_length = {final_length!r}"
    return f"\n[growth]\nincrement = {increment!r}\n{stop}\ncriterion = \"max_hoop\"\n{extra}\n"


def _run(name, text, **kw):
    out = os.path.join(OUT, name)
    if os.path.exists(os.path.join(out, "state.json")):
        import shutil

        shutil.rmtree(out)
    t = time.perf_counter()
    run = grow(load_scene_text(text), out, progress=False, path_picture=os.path.join(out, "path.png"), **kw)
    with open(os.path.join(out, "growth.csv"), newline="") as fh:
        rows = list(csv.DictReader(fh))
    print(f"{name}: {run.step} steps in {time.perf_counter() - t:.1f} s; {run.stopped}")
    return run, rows, out


def _deg(r):
    return math.degrees(math.atan2(float(r["dir_y"]), float(r["dir_x"])))


def inclined(args):
    """45-degree centre crack in tension, plate 10 a wide: the first kink against the maximum hoop stress value for
    K_II / K_I = 1, 2 atan((1 - 3) / 4) = -53.13 degrees (Erdogan & Sih 1963); the newest segments after a growth of
    a per tip against perpendicular to the load (the branches turn perpendicular to the load); the two paths'
    half-turn images."""
    a = 0.25
    dx = a / args.spacing_per_a
    inc = a / args.steps_per_a
    r_out = min(4.0, 0.999 * inc / dx)
    doms = [(2, r_out), (2.5, r_out)] if r_out > 3.0 else [(1.0, r_out), (1.5, r_out)]      # inside the increment
    text = gallery.inclined_tension_crack(spacing=dx, half_crack=a, width=10 * a, domains=doms)
    run, rows, out = _run(f"inclined_a{args.spacing_per_a}_n{args.steps_per_a}", text + _growth(inc, args.steps_per_a))
    ref = math.degrees(2 * math.atan((1 - 3) / 4))
    for r in rows:
        print(f"  step {r['step']} tip {r['tip']}: at ({float(r['x']):+.4f}, {float(r['y']):+.4f}) kink "
              f"{float(r['kink_angle_deg']):+7.2f} deg, newest segment {_deg(r):+6.2f} deg from the crack-normal "
              f"to the load (x axis), K_II/K_I {float(r['K_II']) / float(r['K_I']):+.3f}, {r['status']}")
    first = [float(r["kink_angle_deg"]) for r in rows if r["step"] == "1"]
    last = [r for r in rows if r["step"] == rows[-1]["step"]]
    dev = [min(abs(_deg(r)), 180 - abs(_deg(r))) for r in last]
    pairs = {}
    for r in rows:
        pairs.setdefault(r["step"], []).append((float(r["x"]), float(r["y"])))
    img = max(math.hypot(p[0][0] + p[1][0], p[0][1] + p[1][1]) for p in pairs.values())
    print(f"first kink {first} (closed form {ref:.2f}); newest segments {dev} deg off perpendicular to the load; "
          f"half-turn image distance {img / dx:.3g} spacings; dx = a/{args.spacing_per_a}, increment a/{args.steps_per_a}")


def _feddersen_k(a, W, s=1.0):
    return s * math.sqrt(math.pi * a) * math.sqrt(1.0 / math.cos(math.pi * a / W))


def paris(args):
    """Centre crack (mode I) in a plate W = 20 a0 wide and 2 W long, pulled on its ends, grown from a0 to 4 a0 with
    da/dN = C dK^m: the cycles against the quadrature of da / (C dK^m) with Feddersen's finite-width K = s sqrt(pi a)
    sqrt(sec(pi a / W)) (Tada, Paris & Irwin handbook), and the PD K_I against it step by step."""
    from scipy.integrate import quad

    a0, W = 0.1, 2.0
    dx = a0 / args.a0_spacings
    inc = a0 / args.steps_per_a0
    C, m = 1e-10, 3.0
    text = gallery.tension_crack(spacing=dx, kind="centre", crack_ratio=2 * a0 / W, width=W, length=2 * W,
                                 domains=[(4, 8), (4, 10)])
    name = f"paris_a{args.a0_spacings}_n{args.steps_per_a0}"
    run, rows, out = _run(name, text + _growth(inc, final_length=8 * a0,
                                               extra=f"paris = {{ C = {C!r}, m = {m!r}, delta = 1.0 }}"))
    ref, _ = quad(lambda a: 1.0 / (C * _feddersen_k(a, W) ** m), a0, 4 * a0)
    # the same trapezoid on Feddersen's K at the same crack lengths: the rule's own error, apart from K's
    grid = np.arange(a0, 4 * a0 + 1e-12, inc)
    f = np.array([1.0 / (C * _feddersen_k(a, W) ** m) for a in grid])
    trap = float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(grid)))
    for r in rows[::2]:
        a_before = float(r["length"]) / 2 - inc
        print(f"  step {r['step']}: a = {float(r['length']) / 2:.4f}, K_I(a = {a_before:.4f}) / Feddersen "
              f"{float(r['K_I']) / _feddersen_k(a_before, W):.4f}, cycles {float(r['cycles']):.6g}")
    N = float(rows[-1]["cycles"])
    print(f"cycles {N:.6g}; quadrature with Feddersen {ref:.6g} (ratio {N / ref:.4f}); the trapezoid on Feddersen's K "
          f"at these steps {trap:.6g} ({trap / ref:.4f}); a0 = {args.a0_spacings} spacings, increment a0/{args.steps_per_a0}")


def bowie(args):
    """A crack from the rim of a hole (Bowie's geometry, one crack, plate 10 R wide, tension across the crack): it
    grows straight across the load (the tip's y stays within one spacing of the crack's line)."""
    dx = 0.05
    text = gallery.bowie_plate(spacing=dx, crack_length=0.5, radius=1.0, width=10.0, cracks=1, domains=[(2, 4), (3, 5)])
    run, rows, out = _run("bowie", text + _growth(0.25, 6))
    for r in rows:
        print(f"  step {r['step']}: tip ({float(r['x']):.4f}, {float(r['y']):+.2e}), kink {float(r['kink_angle_deg']):+.3f} "
              f"deg, K_I {float(r['K_I']):.4f}, K_II {float(r['K_II']):+.2e}, {r['status']}")
    print(f"largest |y| of the tip: {max(abs(float(r['y'])) for r in rows) / dx:.3g} spacings")


def bending(args):
    """Seed section 4.4's plate (10 x 10, h = 1, simply supported top and bottom, edge moments) with the crack at 45
    degrees: the plate criterion (K1, K2) turns it; its path over the last field is docs/figures/growth_bending.png."""
    dx = 0.05
    text = gallery.inclined_crack_bending(spacing=dx, thickness=1.0, angle_deg=45.0, half_crack=0.5, width=10.0,
                                          domains=[(2, 4), (3, 4)])
    run, rows, out = _run("bending", text + _growth(0.2, 5))
    for r in rows:
        print(f"  step {r['step']} tip {r['tip']}: at ({float(r['x']):+.4f}, {float(r['y']):+.4f}) kink "
              f"{float(r['kink_angle_deg']):+7.2f}, newest {_deg(r):+6.2f} deg from x, K1 {float(r['K1']):.4f}, "
              f"K2 {float(r['K2']):+.4f}, {r['status']}")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("case", choices=("inclined", "paris", "bowie", "bending"))
    p.add_argument("--spacing-per-a", type=int, default=24)
    p.add_argument("--steps-per-a", type=int, default=5)
    p.add_argument("--a0-spacings", type=int, default=10)
    p.add_argument("--steps-per-a0", type=int, default=4)
    args = p.parse_args()
    globals()[args.case](args)


if __name__ == "__main__":
    main()
