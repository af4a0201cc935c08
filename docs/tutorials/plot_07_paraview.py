"""
ParaView: the exported files
============================

``res.write_vtu(path)`` (``pd-implicit solve --vtu``) writes the plate as a VTU unstructured grid for
ParaView: the PD points with every field as point data, cells that never cross a crack, and the cracks and
holes' rims as separate files beside it (:doc:`/paraview` says how to look at them). We write one and read
it back with meshio, as ParaView would read it.
"""
import pathlib
import tempfile

import matplotlib.pyplot as plt
import meshio
import numpy as np
from matplotlib.tri import Triangulation

import pd_implicit as pdi

scene = pdi.make_scene(
    plate=dict(width=2.0, length=1.0, thickness=0.05), material=dict(E=7.0e4, nu=0.33),
    discretization=dict(spacing=0.025),
    crack=[dict(start=(0.1, 0.0), end=(0.5, 0.0))],
    hole=[dict(shape="circle", center=(-0.4, 0.0), radius=0.15)],
    support=[dict(edge="left", kind="clamped")],
    load=[dict(kind="edge_force", edge="right", value=1.0)],
)
res = pdi.solve_scene(scene)
out = pathlib.Path(tempfile.mkdtemp(prefix="pd-vtu-"))
paths = res.write_vtu(out / "panel.vtu")
print("\n".join(pathlib.Path(p).name for p in paths))

# %%
# What ParaView will find in the file: points, cells and the point data arrays.

mesh = meshio.read(out / "panel.vtu")
print(mesh)
print(sorted(mesh.point_data))

# %%
# The deflection w on the file's own cells (what ParaView's "Surface" view of ``w`` shows). The crack is a
# cut: no cell joins its faces.

tri = [c.data for c in mesh.cells if c.type == "triangle"]
quad = [c.data for c in mesh.cells if c.type == "quad"]
cells = np.vstack(tri + [q[:, [0, 1, 2]] for q in quad] + [q[:, [0, 2, 3]] for q in quad])
T = Triangulation(mesh.points[:, 0], mesh.points[:, 1], cells)
fig, ax = plt.subplots(figsize=(7, 3.8), constrained_layout=True)
pc = ax.tripcolor(T, mesh.point_data["w"], shading="gouraud", cmap="viridis")
cracks = meshio.read(out / "panel_cracks.vtu")          # the crack segments, a file of their own
for c in cracks.cells:
    for a, b in c.data:
        ax.plot(cracks.points[[a, b], 0], cracks.points[[a, b], 1], "k-", lw=2)
fig.colorbar(pc, ax=ax, label="w")
ax.set_aspect("equal")
ax.set_title("panel.vtu: w on its cells (crack in black)")
