"""
A panel with holes: the stresses on a hole's rim
================================================

A hole in a large plate pulled by a uniform stress sigma along y (Kirsch's problem): on the rim the hoop
stress is sigma (1 + 2 cos 2 theta) (theta from +x), three times the applied stress at theta = 0 and
-sigma at theta = 90 degrees; off the rim, at radius r, Kirsch's solution is
sigma / 2 (1 + R^2 / r^2) + sigma / 2 (1 + 3 R^4 / r^4) cos 2 theta (Timoshenko & Goodier, sec. 35).
The plate here is 40 R wide, free, and loaded by equal tractions on its top and bottom edges (a
self-equilibrated load: the rigid motions are removed).
"""
import matplotlib.pyplot as plt
import numpy as np

import pd_implicit as pdi
from pd_implicit.gallery import kirsch_plate

R, sigma, h = 1.0, 1.0, 0.1
scene = pdi.load_scene_text(kirsch_plate(spacing=0.25, radius=R, width=40.0, thickness=h, stress=sigma))
res = pdi.solve_scene(scene)
print(res)

# %%
# The membrane force N_yy near the hole (the whole 40 x 40 plate is solved; we look at its centre):

fig = res.plot("N_yy")
ax = fig.axes[0]
ax.set_xlim(-5, 5)
ax.set_ylim(-5, 5)

# %%
# The hoop force at the PD points next to the rim, in the polar frame of the hole, against Kirsch's solution
# at each point's own radius. The points nearest the rim lie half a spacing or more outside it, and
# the nonlocal gradient there reaches over the rim, so the peak is lower than on the rim itself.

pts = res.grid.points
r = np.hypot(pts[:, 0], pts[:, 1])
ring = (r > R) & (r < R + 1.5 * scene.discretization.spacing)
th = np.arctan2(pts[ring, 1], pts[ring, 0])
Nxx, Nyy, Nxy = (res.field(k)[ring] for k in ("N_xx", "N_yy", "N_xy"))     # per point, as in RESULT.npz
N_tt = Nxx * np.sin(th) ** 2 + Nyy * np.cos(th) ** 2 - 2 * Nxy * np.sin(th) * np.cos(th)
rr = r[ring]
kirsch = sigma / 2 * (1 + R**2 / rr**2) + sigma / 2 * (1 + 3 * R**4 / rr**4) * np.cos(2 * th)

order = np.argsort(th)
fig, ax = plt.subplots(figsize=(6.5, 4), constrained_layout=True)
ax.plot(np.degrees(th[order]), N_tt[order] / (sigma * h), "o", ms=3, label="PD, points next to the rim")
ax.plot(np.degrees(th[order]), kirsch[order], "-", label="Kirsch at the same points")
t = np.linspace(-np.pi, np.pi, 361)
ax.plot(np.degrees(t), 1 + 2 * np.cos(2 * t), "k--", lw=0.8, label="Kirsch on the rim")
ax.set_xlabel("theta [deg] from +x")
ax.set_ylabel("hoop force / (sigma h)")
ax.legend()
k = int(np.argmax(N_tt))
print(f"largest hoop force / (sigma h) next to the rim: {N_tt[k] / (sigma * h):.3f} at r = {rr[k]:.3f}, "
      f"theta = {np.degrees(th[k]):.1f} deg; Kirsch there {kirsch[k]:.3f}, on the rim 3")

# %%
# A panel a user might bring
# --------------------------
# ``pd-implicit demo --scene holes``: two rivet holes and an elliptical cut-out, a crack grown from the right
# rivet hole, a patch load, supported on part of the bottom edge, the top edge and one point. Here at twice
# its spacing (``overrides`` apply exactly as ``--set`` does):

from pd_implicit.gallery import DEMOS  # noqa: E402

panel = pdi.load_scene_text(DEMOS["holes"], overrides=["discretization.spacing=0.025"])
res = pdi.solve_scene(panel)
print(res)
res.plot("w")
