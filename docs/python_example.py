"""planemap from Python, end to end (docs/python.md walks through it).

    PYTHONPATH=build/python python3 docs/python_example.py [OUT_DIR] [--scenes build/maps/planemap-scenes]

Generates the Multi-layer scene, compiles its cloud from a numpy array, saves the map and peeks
into the file with h5py, plans the scene's first named query, samples the trajectory and plots
the planes, the ESDF of the start plane, the trajectory and its speed with matplotlib.
Writes OUT_DIR/multilayer.pmap and OUT_DIR/python_example.png (default OUT_DIR: out/python).
"""
import argparse
import os
import subprocess
import sys

import h5py
import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import planemap  # noqa: E402

# %% Arguments: where to write, where planemap-scenes is.
here = os.path.dirname(os.path.abspath(__file__))
parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("out", nargs="?", default="out/python")
parser.add_argument("--scenes", default=os.path.join(here, "..", "build", "maps", "planemap-scenes"))
args = parser.parse_args()
os.makedirs(args.out, exist_ok=True)

# %% 1. A point cloud: the Multi-layer scene, read into an (N, 3) array.
subprocess.run([args.scenes, "multilayer", "-o", args.out, "-q"], check=True)
points = planemap.read_cloud(os.path.join(args.out, "multilayer.pcd"))
print(f"cloud: {points.shape[0]} points, z from {points[:, 2].min():.2f} to {points[:, 2].max():.2f} m")

# %% 2. Compile it (the GIL is released meanwhile); config keys as in docs/parameters.md.
m, report = planemap.compile_report(points, config={"grid": {"resolution_m": 0.1}})
print(f"compiled in {report['total_ms']:.0f} ms: {m}")
for p in m.planes:
    print(f"  plane {p.id}: {p.kind:5s} {np.degrees(p.inclination_rad):4.1f} deg, grid {p.shape}, "
          f"{np.count_nonzero(p.states == 1) * p.resolution_m ** 2:.0f} m^2 safe")
path = os.path.join(args.out, "multilayer.pmap")
m.save(path)

# %% 3. The map file is plain HDF5 (schemas/pmap_v1.md): any HDF5 reader opens it.
m = planemap.load_map(path)  # what a robot does: read and validate
with h5py.File(path, "r") as f:
    tag = f.attrs["format"]  # a fixed-length string: h5py gives bytes
    first = f["planes"][sorted(f["planes"])[0]]
    print(f"{path}: format {tag.decode() if isinstance(tag, bytes) else tag} "
          f"{'.'.join(str(int(v)) for v in f.attrs['format_version'])}, groups {sorted(f)}; plane 0's ESDF "
          f"{first['esdf'].shape}, the same as planemap's: {np.array_equal(first['esdf'][()], m.planes[0].esdf)}")

# %% 4. Plan the scene's first named query and sample the trajectory at 100 Hz.
line = subprocess.run([args.scenes, "multilayer", "--queries"], check=True, capture_output=True,
                      text=True).stdout.splitlines()[0]
name, start, goal = line.split()
start, goal = [tuple(float(v) for v in s.split(",")) for s in (start, goal)]
planner = planemap.Planner(m, {"robot": {"v_max_mps": 1.0}})
try:
    r = planner.plan(start, goal)
except planemap.PlanError as e:
    sys.exit(f"{name}: {e.status}: {e.message}")
print(f"{name}: {r.status} ({r.message}); {r.length_m:.1f} m in {r.duration_s:.1f} s over planes {r.planes}; "
      f"search {r.timings['search_ms']:.1f} ms, optimise {r.timings['optimize_ms']:.0f} ms, "
      f"{r.iterations} Ipopt iterations")
s = r.trajectory.sample(np.arange(0.0, r.duration_s, 0.01))

# %% 5. Plot: the planes from above with the trajectory coloured by height, the start plane's
# ESDF, and the speed over time.
fig, (top, esdf, speed) = plt.subplots(1, 3, figsize=(16, 5), gridspec_kw={"width_ratios": [1.2, 1, 1.2]})
colours = {"floor": "#c8d6e5", "ramp": "#f6b93b", "stair": "#e55039"}
for p in m.planes:
    poly = p.polygon_world
    top.fill(poly[:, 0], poly[:, 1], color=colours[p.kind], alpha=0.35, lw=0.8, ec="k")
ends = m.connections["endpoints"]
for a, b in ends:
    top.plot([a[0], b[0]], [a[1], b[1]], color="#8e44ad", lw=2)
sc = top.scatter(s["x"], s["y"], c=s["z"], s=2, cmap="viridis")
top.plot(*start[:2], "go")
top.plot(*goal[:2], "r*", ms=12)
fig.colorbar(sc, ax=top, label="z [m]")
top.set(title=f"multilayer/{name}: planes and trajectory", xlabel="x [m]", ylabel="y [m]", aspect="equal")

first = m.planes[r.planes[0]]
ox, oy = first.grid_origin
rows, cols = first.shape
im = esdf.imshow(np.clip(first.esdf, -0.5, 3), origin="lower", cmap="magma",
                 extent=[ox, ox + cols * first.resolution_m, oy, oy + rows * first.resolution_m])
on_first = s["plane"] == first.id
# The trajectory's part on that plane, in its frame.
frame = np.linalg.inv(first.world_from_plane)
xy = (frame @ np.c_[s["x"], s["y"], s["z"], np.ones_like(s["x"])].T)[:2].T[on_first]
esdf.plot(xy[:, 0], xy[:, 1], "c-", lw=1.5)
fig.colorbar(im, ax=esdf, label="ESDF [m]")
esdf.set(title=f"plane {first.id} ({first.kind}): ESDF, plane frame", xlabel="x [m]", ylabel="y [m]")

speed.plot(s["t"], s["v"], label="v [m/s]")
speed.plot(s["t"], s["omega"], label="omega [rad/s]")
speed.set(title="speed, turn rate and plane", xlabel="t [s]")
speed.legend(loc="upper left")
plane_axis = speed.twinx()
plane_axis.step(s["t"], s["plane"], where="post", color="grey", lw=0.8)
plane_axis.set_ylabel("plane", color="grey")
fig.tight_layout()
png = os.path.join(args.out, "python_example.png")
fig.savefig(png, dpi=90)
print(f"wrote {png}")
