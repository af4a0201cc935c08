"""
A crack under pressure: K1 and its convergence
==============================================

The paper's section 4.1 plate: a 2 x 2 plate, thickness 0.5 (W/2h = 2), with a central crack 2a/W = 0.3,
simply supported on its bottom and top edges, under a uniform pressure p0 = 1. Its moment intensity K1,
normalised as F1 = K1 / (p0 (W/2)^2 sqrt(a)), is tabulated by Sosa & Eischen (1986) as 0.426 (the seed's
Table 1, column Ref. [12]; ``pd_implicit/verification/references/table1_sosa_eischen.csv``). We solve it at
three coarse spacings and watch F1 approach it.
"""
import math

import matplotlib.pyplot as plt

import pd_implicit as pdi
from pd_implicit.gallery import central_crack

W, a, p0 = 2.0, 0.3, 1.0
F1_REF = 0.426                    # Sosa & Eischen 1986 via the seed's Table 1, 2a/W = 0.3

rows = []
for dx in (0.05, 0.025, 0.0125):
    # the gallery writes the scene's TOML text; the domains 2-4 ... 4-8 spacings fit the short crack at dx = 0.05
    scene = pdi.load_scene_text(central_crack(spacing=dx, domains=[(2, 4), (3, 6), (4, 8)]))
    res = pdi.solve_scene(scene)
    k1 = sum(t["K1_mean"] for t in res.fracture) / len(res.fracture)       # both tips (equal by symmetry)
    f1 = k1 / (p0 * (W / 2) ** 2 * math.sqrt(a))
    rows.append((dx, res.grid.n_real, f1))
    print(f"dx = {dx:<7g} points {res.grid.n_real:>6,}  F1 = {f1:.4f}  error {100 * (f1 / F1_REF - 1):+.2f} %")

# %%
# The last solve's summary and its tips:

print(res)
res.fracture_table()

# %%
# F1 against the spacing. The error falls with dx; the converged values and their rate over five
# refinements are in :doc:`/validation` (case 4.1-conv).

fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
ax.plot([r[0] for r in rows], [r[2] for r in rows], "o-", label="PD (this run)")
ax.axhline(F1_REF, color="k", ls="--", label="Sosa & Eischen 1986 (Table 1)")
ax.set_xscale("log")
ax.invert_xaxis()
ax.set_xlabel("spacing dx")
ax.set_ylabel("F1 = K1 / (p0 (W/2)^2 sqrt(a))")
ax.legend()

# %%
# The moment M_yy that the crack concentrates at its tips, at the finest spacing:

res.plot("M_yy")
