"""Crack growth validation runs (docs/growth.md): each case grows the scene of the suite's growth case
(pd_implicit/verification/cases/growth.py) with ``pd_implicit.growth.grow`` and prints its measured figures, step
by step, against the reference named beside them.

    python3 validation/growth_cases.py inclined [--spacing-per-a 24] [--steps-per-a 5]
    python3 validation/growth_cases.py paris [--a0-spacings 10] [--steps-per-a0 4]
    python3 validation/growth_cases.py bowie
    python3 validation/growth_cases.py bending

``paris`` below 10 spacings per a0 uses the suite's quick domains (2-3, 2-4). Outputs go to
validation/results/growth/<case>[...]/ (growth.csv, steps/, path.png).
"""
from __future__ import annotations

import argparse
import os
import shutil

import numpy as np

from pd_implicit.growth import grow
from pd_implicit.io.growth_output import CSV_NAME
from pd_implicit.scene import load_scene_text
from pd_implicit.study import read_csv, timed
from pd_implicit.verification.cases import growth as G

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results", "growth")


def _run(name, text):
    out = os.path.join(OUT, name)
    if os.path.exists(os.path.join(out, "state.json")):
        shutil.rmtree(out)
    run, seconds, _ = timed(grow, load_scene_text(text), out, progress=False,
                            path_picture=os.path.join(out, "path.png"))
    print(f"{name}: {run.step} steps in {seconds:.1f} s; {run.stopped}")
    return read_csv(os.path.join(out, CSV_NAME))


def inclined(args):
    """45-degree centre crack in tension (plate 10 a wide): the first kink against the maximum hoop stress value for
    K_II / K_I = 1 (Erdogan & Sih 1963), the newest segments after a growth of a per tip against perpendicular to
    the load, the two paths' half-turn images."""
    dx = G.INCLINED_A / args.spacing_per_a
    rows = _run(f"inclined_a{args.spacing_per_a}_n{args.steps_per_a}",
                G._inclined(spacing=dx, domains=None, steps_per_a=args.steps_per_a))
    for r in rows:
        print(f"  step {r['step']} tip {r['tip']}: at ({float(r['x']):+.4f}, {float(r['y']):+.4f}) kink "
              f"{float(r['kink_angle_deg']):+7.2f} deg, newest segment {G._dir_deg(r):+6.2f} deg from the crack-normal "
              f"to the load (x axis), K_II/K_I {float(r['K_II']) / float(r['K_I']):+.3f}, {r['status']}")
    first = [float(r["kink_angle_deg"]) for r in rows if r["step"] == "1"]
    dev = [min(abs(G._dir_deg(r)), 180 - abs(G._dir_deg(r))) for r in G._last(rows)]
    print(f"first kink {first} (closed form {G.KINK_45:.2f}); newest segments {dev} deg off perpendicular to the load; "
          f"half-turn image distance {G._image_distance(rows) / dx:.3g} spacings; dx = a/{args.spacing_per_a}, "
          f"increment a/{args.steps_per_a}")


def paris(args):
    """Centre crack (mode I), W = 20 a0, length 2 W, grown from a0 to 4 a0 with da/dN = C dK^m: the cycles against
    the quadrature with Feddersen's finite-width K (Tada, Paris & Irwin), and the PD K_I against it step by step."""
    a0, W = G.PARIS_A0, 20 * G.PARIS_A0
    inc = a0 / args.steps_per_a0
    rows = _run(f"paris_a{args.a0_spacings}_n{args.steps_per_a0}",
                G._paris(spacing=a0 / args.a0_spacings, domains=None, steps_per_a0=args.steps_per_a0))
    ref = G.paris_quadrature()
    # the same trapezoid on Feddersen's K at the same crack lengths: the rule's own error, apart from K's
    a = np.arange(a0, 4 * a0 + 1e-12, inc)
    f = np.array([1.0 / (G.PARIS_C * G._feddersen_k(x, W) ** G.PARIS_M) for x in a])
    trap = float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(a)))
    for r in rows[::2]:
        a_before = float(r["length"]) / 2 - inc
        print(f"  step {r['step']}: a = {float(r['length']) / 2:.4f}, K_I(a = {a_before:.4f}) / Feddersen "
              f"{float(r['K_I']) / G._feddersen_k(a_before, W):.4f}, cycles {float(r['cycles']):.6g}")
    N = float(rows[-1]["cycles"])
    print(f"cycles {N:.6g}; quadrature with Feddersen {ref:.6g} (ratio {N / ref:.4f}); the trapezoid on Feddersen's K "
          f"at these steps {trap:.6g} ({trap / ref:.4f}); a0 = {args.a0_spacings} spacings, increment a0/{args.steps_per_a0}")


def bowie(args):
    """One crack from a hole's rim (Bowie's geometry, plate 10 R wide, tension across the crack): it grows straight
    across the load (the tip's y within one spacing of the crack's line)."""
    dx = G.BOWIE_R / 20
    rows = _run("bowie", G._bowie(spacing=dx, domains=None, steps=G.BOWIE_STEPS))
    for r in rows:
        print(f"  step {r['step']}: tip ({float(r['x']):.4f}, {float(r['y']):+.2e}), kink {float(r['kink_angle_deg']):+.3f} "
              f"deg, K_I {float(r['K_I']):.4f}, K_II {float(r['K_II']):+.2e}, {r['status']}")
    print(f"largest |y| of the tip: {max(abs(float(r['y'])) for r in rows) / dx:.3g} spacings")


def bending(args):
    """Seed section 4.4's plate with the crack at 45 degrees under edge moments: the plate criterion (K1, K2) turns
    it; its path over the last field is docs/figures/growth_bending.png."""
    for r in _run("bending", G._bending(spacing=0.05, domains=None, steps=5, increment_spacings=4)):
        print(f"  step {r['step']} tip {r['tip']}: at ({float(r['x']):+.4f}, {float(r['y']):+.4f}) kink "
              f"{float(r['kink_angle_deg']):+7.2f}, newest {G._dir_deg(r):+6.2f} deg from x, K1 {float(r['K1']):.4f}, "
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
