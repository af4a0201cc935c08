"""
Your first scene: build, solve, read the output
===============================================

A 2 x 2 plate (thickness 0.5) with a central crack of length 0.6, simply supported on its bottom and top
edges, under a uniform pressure: the README's scene at a coarser spacing. We build it from Python (the
keywords are the scene file's tables), solve it, and read what comes out.
"""
import pathlib
import tempfile

import pd_implicit as pdi

scene = pdi.make_scene(
    plate=dict(width=2.0, length=2.0, thickness=0.5),
    material=dict(E=1.0e6, nu=0.3),
    discretization=dict(spacing=0.05),
    crack=[dict(start=(-0.3, 0.0), end=(0.3, 0.0))],
    support=[dict(edge=e, kind="simply_supported") for e in ("bottom", "top")],
    load=[dict(kind="pressure", value=1.0)],
)
res = pdi.solve_scene(scene)
print(res)

# %%
# ``print(res)`` says what was solved: the plate, its grid (here a quarter of it: the scene is mirror
# symmetric about both axes, and every output is for the whole plate), each DOF block's solver and the
# relative residual it reached, and the mean K1 of each crack tip.
#
# A mistake in a scene is an error naming the field, the same one the scene file would give:

try:
    pdi.make_scene(plate=dict(width=2.0, length=2.0, thicknes=0.5))
except pdi.SceneError as err:
    print("SceneError:", err)

# %%
# The fracture parameters, one row per tip
# ----------------------------------------
# The means over the EDI domains; ``K1_spread`` is (max - min) / abs(mean) over the domains, a check that
# the result does not depend on the domain.

res.fracture_table()

# %%
# Per domain, every value is in the tip's ``TipResult`` (the ``fracture`` block of SUMMARY.json):

tip = res.fracture[0]
for (r_in, r_out), k1 in zip(tip["domains"], tip["K1"]):
    print(f"domain {r_in:g}-{r_out:g} spacings: K1 = {k1:.5f}")

# %%
# Fields
# ------
# ``res.u`` holds u, v, w, theta_x, theta_y at ``res.grid.points``; ``res.plot`` draws any field with the
# crack as a gap (no contour crosses it).

print("points", res.grid.points.shape, "solution", res.u.shape, "max w", res.u[:, 2].max())
res.plot("w")

# %%
# The bending moment M_yy concentrates at the crack tips:

res.plot("M_yy")

# %%
# Files
# -----
# The same files as ``pd-implicit solve --out --json --vtu``:

out = pathlib.Path(tempfile.mkdtemp(prefix="pd-first-"))
res.write_npz(out / "result.npz")
res.write_json(out / "summary.json")
print(res.write_vtu(out / "result.vtu"))
print(sorted(p.name for p in out.iterdir()))

# %%
# ``RESULT.npz`` reads back with NumPy (or ``pd_implicit.io.results.read_npz``, which checks it):

import numpy as np  # noqa: E402

with np.load(out / "result.npz") as z:
    print(sorted(z.files))
