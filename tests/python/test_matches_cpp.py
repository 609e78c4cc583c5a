"""A Python plan is the C++ plan: on every named query of every built-in scene, the bindings'
Planner gives planemap-plan's status, figures and trajectory (its CSV at 20 Hz, 9 digits)."""
import csv
import json
import subprocess

import numpy as np
import pytest

import planemap
from conftest import scene_names, scene_queries

RATE_HZ = 20.0  # planemap-plan's default --rate
COLUMNS = ["t", "plane", "x", "y", "z", "yaw", "pitch", "roll", "v", "omega", "accel"]


def _pose(p):
    return ",".join(repr(x) for x in p)


def test_every_named_query_matches_planemap_plan(scenes_bin, plan_bin, compiled_scene, tmp_path):
    names = scene_names(scenes_bin)
    assert len(names) >= 5
    compared = 0
    for name in names:
        _, path = compiled_scene(name)
        m = planemap.load_map(path)
        planner = planemap.Planner(m)
        for qname, start, goal in scene_queries(scenes_bin, name):
            where = f"{name}/{qname}"
            csv_path = tmp_path / f"{name}_{qname}.csv"
            run = subprocess.run([plan_bin, str(path), "--start", _pose(start), "--goal", _pose(goal), "--json",
                                  "-o", str(csv_path)], capture_output=True, text=True)
            assert run.returncode in (0, 2), f"{where}: {run.stderr}"
            cpp = json.loads(run.stdout)
            py = planner.plan(start, goal, check=False)
            assert py.status == cpp["status"], where
            assert py.message == cpp["message"], where
            assert py.iterations == cpp["iterations"] and py.segments == cpp["segments"], where
            assert py.planes == cpp["planes"], where
            assert py.length_m == pytest.approx(cpp["length_m"], rel=1e-12), where
            assert py.duration_s == pytest.approx(cpp["duration_s"], rel=1e-12), where
            if run.returncode != 0:
                continue
            with open(csv_path) as f:
                rows = list(csv.DictReader(f))
            assert len(rows) > 10, where
            ref = {k: np.array([float(r[k]) for r in rows]) for k in COLUMNS}
            # planemap-plan samples at min(duration, i / rate); the CSV rounds those times to 9
            # digits, so sample at the exact ones (the state near the end moves within 1e-9 s).
            times = np.minimum(py.trajectory.duration, np.arange(len(rows)) / RATE_HZ)
            np.testing.assert_allclose(times, ref["t"], rtol=1e-8, atol=1e-9, err_msg=where)
            got = py.trajectory.sample(times)
            np.testing.assert_array_equal(got["plane"], ref["plane"].astype(np.int32), err_msg=where)
            for k in COLUMNS[2:]:
                # The CSV carries 9 significant digits.
                np.testing.assert_allclose(got[k], ref[k], rtol=2e-8, atol=1e-8, err_msg=f"{where} {k}")
            compared += 1
    assert compared >= 10
