"""
A study on Dask: many solves of one scene
=========================================

A study names a base scene and the values to vary; each case is the base with its values set exactly as
``--set`` sets them, and the cases run as Dask tasks on a local cluster (or an existing one,
``scheduler="tcp://host:8786"``). Here two thicknesses of a small cracked plate, on a local cluster of one
worker process. From the command line: ``pd-implicit sweep study.toml --workers 1``.
"""
import pathlib
import tempfile

import matplotlib.pyplot as plt

import pd_implicit as pdi
from pd_implicit.gallery import central_crack

work = pathlib.Path(tempfile.mkdtemp(prefix="pd-study-"))
(work / "scene.toml").write_text(central_crack(spacing=0.1, domains=[(2, 4), (2, 5)]))
(work / "study.toml").write_text('''
base = "scene.toml"
[[vary]]
key = "plate.thickness"
values = [0.25, 0.5]
''')

table = pdi.sweep(work / "study.toml", workers=1, out=str(work / "out"), progress=False)
table

# %%
# The table is ``DIR/results.csv`` too (one row per case), and each case has its SUMMARY.json:

print((work / "out" / "results.csv").read_text())
print(sorted(p.name for p in (work / "out" / "cases").iterdir()))

# %%
rows = table.to_dict("records") if hasattr(table, "to_dict") else table
fig, ax = plt.subplots(figsize=(5, 3.5), constrained_layout=True)
ax.plot([r["plate.thickness"] for r in rows], [r["tip0_K1_mean"] for r in rows], "o-")
ax.set_xlabel("thickness h")
ax.set_ylabel("K1 (tip 0)")
