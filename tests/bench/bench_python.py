"""Python bindings benchmark (scripts/bench python): sampling a trajectory 100 000 times from
Python, vectorised, against the target of 50 ms; the scalar loop and a plan for comparison.
Prints the markdown section of docs/benchmarks.md. Usage: bench_python.py BUILD_DIR [REPEATS]"""
import os
import statistics
import subprocess
import sys
import tempfile
import time

build = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "build")
repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 3
sys.path.insert(0, os.path.join(build, "python"))
import numpy as np  # noqa: E402

import planemap  # noqa: E402

scenes = os.path.join(build, "maps", "planemap-scenes")
with tempfile.TemporaryDirectory() as tmp:
    subprocess.run([scenes, "multilayer", "-o", tmp, "-q"], check=True)
    line = subprocess.run([scenes, "multilayer", "--queries"], check=True, capture_output=True, text=True).stdout
    name, start, goal = line.splitlines()[0].split()
    t0 = time.perf_counter()
    m = planemap.compile_files([os.path.join(tmp, "multilayer.pcd")])
    compile_s = time.perf_counter() - t0
planner = planemap.Planner(m)
plan_ms = []
for _ in range(repeats):
    t0 = time.perf_counter()
    r = planner.plan(tuple(map(float, start.split(","))), tuple(map(float, goal.split(","))))
    plan_ms.append((time.perf_counter() - t0) * 1e3)
traj = r.trajectory
n = 100_000
times = np.linspace(0.0, traj.duration, n)
traj.sample(times[:1000])  # warm up
vector_ms = []
for _ in range(max(5, repeats)):
    t0 = time.perf_counter()
    s = traj.sample(times)
    vector_ms.append((time.perf_counter() - t0) * 1e3)
assert s["x"].shape == (n,)
scalar_ms = []
for _ in range(repeats):
    t0 = time.perf_counter()
    for t in times:
        traj.sample(float(t))
    scalar_ms.append((time.perf_counter() - t0) * 1e3)
vec = statistics.median(vector_ms)
n_text = f"{n:,}".replace(",", " ")

print("## Python bindings (`scripts/bench python`)")
print()
print(f"Multi-layer `{name}` compiled and planned through `import planemap` (Debian's python3 "
      f"{sys.version.split()[0]}, numpy {np.__version__}); its trajectory ({traj.duration:.1f} s, "
      f"{traj.segments} segments) sampled at {n_text} evenly spaced times. Medians of "
      f"{max(5, repeats)} runs (vectorised) and {repeats} (the rest), one process.")
print()
print("| what | wall time [ms] | per sample | target |")
print("|---|---|---|---|")
print(f"| `trajectory.sample(times)`, {n_text} times, into a dict of 12 arrays | {vec:.1f} | "
      f"{vec * 1e6 / n:.0f} ns | < 50 ms: {'met' if vec < 50 else 'NOT met'} |")
print(f"| `trajectory.sample(t)` in a Python loop, {n_text} times | {statistics.median(scalar_ms):.0f} | "
      f"{statistics.median(scalar_ms) * 1e6 / n:.0f} ns | |")
print(f"| `Planner.plan` (status {r.status}, {r.iterations} Ipopt iterations) | {statistics.median(plan_ms):.0f} | | |")
print(f"| `compile_files` of the scene's cloud | {compile_s * 1e3:.0f} | | |")
