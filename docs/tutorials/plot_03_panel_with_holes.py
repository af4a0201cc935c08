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
scene = pdi.load_scene_text(kirsch_plate(spacing=0.2, radius=R, width=40.0, thickness=h, stress=sigma))
res = pdi.solve_scene(scene)
print(res)

# %%
# The membrane force N_yy near the hole (the whole 40 x 40 plate is solved; we look at its centre):

fig = res.plot("N_yy")
ax = fig.axes[0]
ax.set_xlim(-5, 5)
ax.set_ylim(-5, 5)

# %%
# The rim values: for each hole, the largest hoop resultant on the rim itself, its angle (at the hole's
# centre, from +x) and, since the scene has one uniform far-field load, its ratio to the nominal value
# sigma h, the stress concentration factor (Kirsch: 3 at theta = 0 and 180 degrees). The same entry is
# SUMMARY.json's ``holes`` (:mod:`pd_implicit.post.rim` says how it is evaluated on the rim):

hole = res.holes[0]
print({k: hole[k] for k in ("center", "N_tt_max", "N_tt_angle_deg", "scf_membrane")})

# %%
# Along the whole rim, the hoop force of every rim sample against Kirsch's sigma (1 + 2 cos 2 theta). For
# comparison, the resultant N_tt at the PD points next to the rim (the points lie up to a spacing off it,
# where Kirsch's field is already lower) is drawn too.

from pd_implicit.post.rim import rim_samples  # noqa: E402

xb, yb, n_tt, _ = rim_samples(res, 0, "in_plane")
theta = np.arctan2(yb, xb)
o = np.argsort(theta)

pts = res.grid.points
r = np.hypot(pts[:, 0], pts[:, 1])
ring = (r > R) & (r < R + scene.discretization.spacing)
th = np.arctan2(pts[ring, 1], pts[ring, 0])
Nxx, Nyy, Nxy = (res.field(k)[ring] for k in ("N_xx", "N_yy", "N_xy"))     # per point, as in RESULT.npz
N_pt = Nxx * np.sin(th) ** 2 + Nyy * np.cos(th) ** 2 - 2 * Nxy * np.sin(th) * np.cos(th)

fig, ax = plt.subplots(figsize=(6.5, 4), constrained_layout=True)
t = np.linspace(-np.pi, np.pi, 361)
ax.plot(np.degrees(t), 1 + 2 * np.cos(2 * t), "k--", lw=1, label="Kirsch on the rim")
ax.plot(np.degrees(theta[o]), n_tt[o] / (sigma * h), "o-", ms=3, label="PD on the rim (rim samples)")
ax.plot(np.degrees(th), N_pt / (sigma * h), "x", ms=3, color="0.5", label="PD at the points next to the rim")
ax.set_xlabel("theta [deg] from +x")
ax.set_ylabel("hoop force / (sigma h)")
ax.legend()
print(f"SCF {hole['scf_membrane']:.3f} (Kirsch: 3), "
      f"R / dx = {R / scene.discretization.spacing:g}")

# %%
# The PD concentration comes out above Kirsch's 3 at this coarse spacing (R / dx = 5). That is the model's,
# not the rim recovery's: on Kirsch's exact displacements the same recovery gives 3 to within 1 % from
# R / dx = 10, while the PD rows next to a free rim are too compliant (:doc:`/validation`, the ``kirsch``
# case: the hole's diameter along the load is 5 % too large at R / dx = 5, 1.4 % at 20). The rim value of a
# model this coarse is an estimate above the continuum's, not a converged concentration.
#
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
