"""
A thin shell: thinner than the spacing
======================================

A simply supported 1 x 1 square, thickness h = 0.01 (W/h = 100), under a uniform pressure. On a grid of
spacing dx = 0.05 the plate is five times thinner than the spacing (h/dx = 0.2). Its centre deflection is
known in closed form (Navier's series with Mindlin's shear term: Timoshenko & Woinowsky-Krieger sec. 28;
Wang, Reddy & Lee 2000; ``pd_implicit.verification.closed_form.navier_mindlin``).

A Mindlin discretization this coarse locks in shear: the shear stiffness k_s G h dwarfs the bending
stiffness E h^3 / 12 at the scale of the spacing. The scene's default ``shear_stabilization`` (alpha = 1)
caps it at k_s G h min(1, h^2 / (alpha dx^2)) (:doc:`/model`, :doc:`/stability`); ``0`` switches the cap off.
"""
import matplotlib.pyplot as plt
import numpy as np

import pd_implicit as pdi
from pd_implicit.gallery import simply_supported_square
from pd_implicit.verification.closed_form import navier_mindlin

W, h, E, nu = 1.0, 0.01, 1.0, 0.3
w_ref = float(navier_mindlin(0.0, 0.0, W, W, h, E=E, nu=nu, p=1.0)[0])
print(f"Navier-Mindlin centre deflection: {w_ref:.6g}")

results = {}
for alpha in (1.0, 0.0):
    scene = pdi.load_scene_text(simply_supported_square(spacing=0.05, thickness=h, width=W, E=E, nu=nu),
                                overrides=[f"discretization.shear_stabilization={alpha}"])
    res = pdi.solve_scene(scene)
    results[alpha] = res
    w0 = res.u[np.argmin(np.hypot(*res.grid.points.T)), 2]
    print(f"alpha = {alpha:g}: centre w = {w0:.6g}  ({100 * (w0 / w_ref - 1):+.1f} % against Navier)")

# %%
# With the cap the deflection is close to Navier's; without it the plate locks and is far too stiff. The
# result carries a note when the plate is thinner than half a spacing:

print(results[1.0])
for note in results[1.0].notes:
    print("note:", note)

# %%
# The deflection along y = 0, both ways, against the series:

fig, ax = plt.subplots(figsize=(6.5, 4), constrained_layout=True)
for alpha, res in results.items():
    p = res.grid.points
    row = np.abs(p[:, 1]) < 1e-9 + 0.5 * 0.05
    o = np.argsort(p[row, 0])
    ax.plot(p[row, 0][o], res.u[row, 2][o], "o-", ms=3, label=f"PD, shear_stabilization = {alpha:g}")
x = np.linspace(-W / 2, W / 2, 101)
ax.plot(x, navier_mindlin(x, np.full_like(x, 0.025), W, W, h, E=E, nu=nu, p=1.0), "k--", label="Navier-Mindlin")
ax.set_xlabel("x")
ax.set_ylabel("w")
ax.legend()

# %%
results[1.0].plot("w")
