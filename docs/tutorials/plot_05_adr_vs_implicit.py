"""
ADR against the implicit solve, on the same model
=================================================

Adaptive dynamic relaxation (ADR) is how peridynamic plates are usually solved: thousands of explicit
pseudo-time steps, each applying the bond forces. ``pd_implicit`` solves the same discrete model in one
sparse solve, and keeps ADR as a cross-check (``pd-implicit crosscheck``, :doc:`/adr`): both must reach the
same displacements, to within the tolerance their residuals allow. A small cracked plate (20 x 20 points):
"""
import matplotlib.pyplot as plt
import numpy as np

import pd_implicit as pdi
from pd_implicit.verification.crosscheck import compare, format_report

scene = pdi.make_scene(
    plate=dict(width=2.0, length=2.0, thickness=0.5), material=dict(E=1.0e6, nu=0.3),
    discretization=dict(spacing=0.1, symmetry=False),
    crack=[dict(start=(-0.3, 0.0), end=(0.3, 0.0))],
    support=[dict(edge=e, kind="simply_supported") for e in ("bottom", "top")],
    load=[dict(kind="pressure", value=1.0)], solver=dict(rtol=1e-8),
    fracture=dict(domains=[[2, 4], [2, 5]]),
)
report = compare(scene)                      # solves it both ways and checks the agreement
print(format_report(report))

# %%
# On a plate this small ADR needs only a few hundred steps and costs no more than the direct solve. Its step
# count grows with the points per side and with the slenderness W/2h, the implicit solve's cost does not
# in the same way: :doc:`/adr` measures both up to 320 x 320 points (there ADR took 1.1 to 5.4 times the
# implicit solve's time to reach the same rtol, and longer than its wall-time cap on the largest plates).
#
# The two solutions, side by side, and ADR's relative residual over its steps:

implicit = pdi.solve_scene(scene, method="direct")
adr = pdi.solve_scene(scene, method="adr")
print(implicit)
print(adr)
diff = np.abs(adr.u[:, 2] - implicit.u[:, 2]).max() / np.abs(implicit.u[:, 2]).max()
print(f"max |w_adr - w_implicit| / max |w| = {diff:.2e}")

hist = adr.blocks["out_of_plane"].result.residual_history
fig, ax = plt.subplots(figsize=(6.5, 4), constrained_layout=True)
ax.semilogy(np.arange(len(hist)), hist)
ax.axhline(scene.solver.rtol, color="k", ls="--", label="rtol")
ax.set_xlabel("ADR step")
ax.set_ylabel("relative residual")
ax.legend()
