"""The bindings against the C++ programs and their own contract: load_map against
`planemapc inspect --json`, compile against compile_files, sampling against scalar sampling,
every bad input raising a planemap.Error with its status and message, the GIL released."""
import json
import subprocess
import threading
import time

import numpy as np
import pytest

import planemap

PLATFORM_QUERY = ((27, 10, 0, 3.14159), (14, 4, 1.6, 1.5708))  # the platform scene's onto_platform


@pytest.fixture(scope="module")
def platform(compiled_scene):
    cloud, path = compiled_scene("platform")
    return cloud, path, planemap.load_map(path)


@pytest.fixture(scope="module")
def platform_plan(platform):
    _, _, m = platform
    return planemap.Planner(m).plan(*PLATFORM_QUERY)


def test_version_and_format():
    assert planemap.__version__.count(".") == 2
    assert planemap.FORMAT_VERSION[0] == 1


def test_load_map_matches_inspect(platform, planemapc_bin):
    _, path, m = platform
    inspect = json.loads(subprocess.run([planemapc_bin, "inspect", str(path), "--json"], check=True,
                                        capture_output=True, text=True).stdout)
    assert len(m.planes) == len(inspect["planes"]) > 0
    for p, jp in zip(m.planes, inspect["planes"]):
        assert p.id == jp["id"] and p.kind == jp["kind"]
        assert p.shape == (jp["grid"]["rows"], jp["grid"]["cols"])
        assert p.resolution_m == pytest.approx(jp["grid"]["resolution_m"])
        np.testing.assert_allclose(p.normal, jp["normal"], atol=1e-12)
        assert p.offset == pytest.approx(jp["offset"], abs=1e-9)
        np.testing.assert_allclose(p.polygon_world, jp["polygon_world"], atol=1e-9)
        # The polygon in the plane frame, taken to the world by world_from_plane.
        h = np.c_[p.polygon, np.zeros(len(p.polygon)), np.ones(len(p.polygon))]
        np.testing.assert_allclose((p.world_from_plane @ h.T).T[:, :3], jp["polygon_world"], atol=1e-9)
        assert p.states.shape == p.shape and p.states.dtype == np.uint8
        assert p.esdf.shape == p.shape and p.esdf.dtype == np.float32
        assert set(np.unique(p.states)) <= set(planemap.CELL_STATES)
        safe = np.count_nonzero(p.states == 1) * p.resolution_m ** 2
        assert safe == pytest.approx(jp["area_m2"])
        # Obstacle cells (unknown, boundary, occupied) are never farther than 0 from one.
        assert (p.esdf[np.isin(p.states, (0, 4, 5))] <= 1e-6).all()
    c = m.connections
    assert c["planes"].shape == (len(inspect["connections"]), 2)
    for i, jc in enumerate(inspect["connections"]):
        assert list(c["planes"][i]) == jc["planes"] and c["status"][i] == jc["status"]
        np.testing.assert_allclose(c["endpoints"][i], jc["endpoints"], atol=1e-12)
    g = m.graph
    jv, je = inspect["graph"]["vertices"], inspect["graph"]["edges"]
    assert g["vertices"].shape == (len(jv), 3) and g["edges"].shape == (len(je), 2)
    np.testing.assert_allclose(g["vertices"], [v["position"] for v in jv], atol=1e-12)
    assert list(g["vertex_connection"]) == [v["connection"] for v in jv]
    assert g["edges"].tolist() == [e["vertices"] for e in je]
    np.testing.assert_allclose(g["edge_cost_m"], [e["cost_m"] for e in je])
    assert list(g["edge_plane"]) == [e["plane"] for e in je]
    assert m.meta["input_sha256"] == inspect["input_sha256"]


def test_arrays_are_read_only_views_that_keep_the_map_alive(platform):
    _, path, _ = platform
    m = planemap.load_map(path)
    states = m.planes[0].states
    esdf = m.planes[0].esdf
    expected = esdf.copy()
    with pytest.raises(ValueError):
        states[0, 0] = 7
    del m  # the views hold the map
    import gc
    gc.collect()
    np.testing.assert_array_equal(esdf, expected)


def test_compile_points_equals_compile_files(platform):
    cloud, _, from_file = platform
    points = planemap.read_cloud(cloud)
    assert points.ndim == 2 and points.shape[1] == 3 and len(points) > 1000
    from_points = planemap.compile(points.astype(np.float64))
    assert len(from_points.planes) == len(from_file.planes)
    for a, b in zip(from_points.planes, from_file.planes):
        assert a.kind == b.kind
        np.testing.assert_array_equal(a.states, b.states)
        np.testing.assert_array_equal(a.esdf, b.esdf)
    np.testing.assert_array_equal(from_points.graph["edges"], from_file.graph["edges"])
    # A row of NaN is dropped, as the cloud readers drop non-finite points.
    with_nan = np.vstack([points, [[np.nan, 0, 0]]])
    m, report = planemap.compile_report(with_nan)
    assert report["non_finite_dropped"] == 1 and report["input_points"] == len(points) + 1
    assert [s["name"] for s in report["stages"]][0] and report["total_ms"] > 0


def test_compile_config_dict_applies(platform):
    cloud, _, default = platform
    coarse = planemap.compile_files([cloud], config={"grid": {"resolution_m": 0.2}})
    dotted = planemap.compile_files(cloud, config={"grid.resolution_m": 0.2})
    assert coarse.planes[0].resolution_m == pytest.approx(0.2) != default.planes[0].resolution_m
    np.testing.assert_array_equal(coarse.planes[0].states, dotted.planes[0].states)
    assert "resolution_m: 0.2" in coarse.meta["config_yaml"]


def test_plan_result(platform_plan):
    r = platform_plan
    assert r.ok and r.status == "ok"
    assert set(r.timings) == {"locate_ms", "search_ms", "optimize_ms"}
    assert r.iterations > 0 and r.segments > 0 and r.length_m > 10
    assert r.duration_s == pytest.approx(r.trajectory.duration)
    assert r.search_path.shape[1] == 3 and len(r.planes) >= 2
    end = r.trajectory.sample(r.trajectory.duration)
    assert abs(end["x"] - 14) < 0.01 and abs(end["y"] - 4) < 0.01


def test_vector_sampling_matches_scalar(platform_plan):
    traj = platform_plan.trajectory
    rng = np.random.default_rng(1)
    times = np.concatenate([rng.uniform(-1, traj.duration + 1, 500), [0, traj.duration]])
    vec = traj.sample(times)
    assert vec["plane"].dtype == np.int32 and vec["x"].shape == times.shape
    for i, t in enumerate(times):
        one = traj.sample(float(t))
        for k, v in one.items():
            assert vec[k][i] == v, (k, t)  # the same C++ call: equal to the bit
    grid = traj.sample(times[:12].reshape(3, 4))
    assert grid["v"].shape == (3, 4)
    np.testing.assert_array_equal(grid["v"].ravel(), vec["v"][:12])
    assert traj.sample(np.array([], dtype=float))["t"].shape == (0,)
    # Integer times are converted, the clamp holds (infinities too); NaN is refused.
    assert traj.sample(np.array([-5, 10**6]))["t"].tolist() == [0.0, traj.duration]
    assert traj.sample(np.array([-np.inf, np.inf]))["t"].tolist() == [0.0, traj.duration]
    with pytest.raises(planemap.InputError) as e:
        traj.sample(np.array([1.0, np.nan]))
    assert "times[1] is NaN" in e.value.message
    with pytest.raises(planemap.InputError):
        traj.sample(float("nan"))


def test_bad_map_files_raise(tmp_path, platform):
    with pytest.raises(planemap.MapError) as e:
        planemap.load_map(tmp_path / "missing.pmap")
    assert e.value.status == "not_found" and "missing.pmap" in e.value.message
    assert isinstance(e.value, planemap.Error) and str(e.value) == e.value.message
    junk = tmp_path / "junk.pmap"
    junk.write_bytes(b"not a map at all")
    with pytest.raises(planemap.MapError) as e:
        planemap.load_map(junk)
    assert e.value.status == "bad_format" and "junk.pmap" in e.value.message
    _, path, m = platform
    with pytest.raises(planemap.MapError) as e:
        m.save(tmp_path / "no_such_dir" / "x.pmap")
    assert "no_such_dir" in e.value.message


def test_load_map_with_a_trusted_key(tmp_path, platform, planemapc_bin):
    """load_map(trusted_key=): only maps signed by that key load (docs/signing.md)."""
    _, path, unsigned = platform
    for name in ("ci", "other"):
        subprocess.run([planemapc_bin, "keygen", str(tmp_path / name)], check=True, capture_output=True)
    signed = tmp_path / "signed.pmap"
    signed.write_bytes(open(path, "rb").read())
    subprocess.run([planemapc_bin, "sign", str(signed), "--key", str(tmp_path / "ci")], check=True, capture_output=True)
    m = planemap.load_map(signed, trusted_key=tmp_path / "ci.pub")
    assert len(m.planes) == len(unsigned.planes) > 0
    np.testing.assert_array_equal(m.planes[0].esdf, unsigned.planes[0].esdf)
    planemap.load_map(signed)  # no key: loads
    planemap.load_map(path)    # unsigned, no key: loads

    def refused(p, key, status, text):
        with pytest.raises(planemap.MapError) as e:
            planemap.load_map(p, trusted_key=key)
        assert e.value.status == status, e.value.message
        assert text in e.value.message and "\n" not in e.value.message

    refused(path, tmp_path / "ci.pub", "not_signed", "refused: not signed")
    refused(signed, tmp_path / "other.pub", "untrusted_key", "not by the trusted key")
    tampered = tmp_path / "tampered.pmap"
    data = bytearray(signed.read_bytes())
    data[len(data) // 2] ^= 1
    tampered.write_bytes(bytes(data))
    refused(tampered, tmp_path / "ci.pub", "signature_mismatch", "changed after signing")
    refused(signed, tmp_path / "ci", "invalid_argument", "this is a secret key")


def test_bad_compile_inputs_raise(platform):
    with pytest.raises(planemap.InputError) as e:
        planemap.compile(np.zeros((10, 2)))
    assert e.value.status == "invalid_argument" and "shape (N, 3)" in e.value.message
    assert "(10, 2)" in e.value.message
    with pytest.raises(planemap.InputError):
        planemap.compile(np.array([["a", "b", "c"]]))
    with pytest.raises(planemap.CompileError) as e:
        planemap.compile(np.zeros((0, 3)))
    assert e.value.message
    with pytest.raises(planemap.ConfigError) as e:
        planemap.compile(np.zeros((5, 3)), config={"grid": {"bogus_m": 1}})
    assert e.value.status == "invalid_argument" and "grid.bogus_m" in e.value.message
    with pytest.raises(planemap.ConfigError) as e:
        planemap.compile(np.zeros((5, 3)), config={"grid.resolution": 0.2})
    assert "did you mean 'grid.resolution_m'? e.g. config={'grid.resolution_m': 0.1}" in e.value.message
    with pytest.raises(planemap.ConfigError) as e:
        planemap.compile(np.zeros((5, 3)), config={"grid.resolution_m": -1})
    assert "grid.resolution_m" in e.value.message and "outside" in e.value.message
    assert e.value.message.endswith("try config={'grid.resolution_m': 0.1} (the default)")
    with pytest.raises(planemap.ConfigError) as e:
        planemap.compile(np.zeros((5, 3)), config={"gravity.up": "sideways"})
    assert "try config={'gravity.up': 'auto'} (the default)" in e.value.message
    with pytest.raises(planemap.CompileError) as e:
        planemap.compile_files(["/nonexistent/cloud.pcd"])
    assert "/nonexistent/cloud.pcd" in e.value.message
    with pytest.raises(planemap.InputError):
        planemap.compile_files([])


def test_bad_plan_inputs_raise(platform):
    _, _, m = platform
    with pytest.raises(planemap.ConfigError) as e:
        planemap.Planner(m, {"robot": {"v_max_mps": -1}})
    assert "robot.v_max_mps" in e.value.message and "config={'robot.v_max_mps': 1}" in e.value.message
    with pytest.raises(planemap.ConfigError) as e:
        planemap.Planner(m, {"robot.nonsense": 1})
    assert "robot.nonsense" in e.value.message and "list every key" in e.value.message
    with pytest.raises(planemap.InputError):
        planemap.Planner("not a map")
    planner = planemap.Planner(m)
    with pytest.raises(planemap.InputError) as e:
        planner.plan((1, 2, 3), PLATFORM_QUERY[1])
    assert "start must be 4 numbers" in e.value.message
    with pytest.raises(planemap.InputError):
        planner.plan("abcd", PLATFORM_QUERY[1])
    with pytest.raises(planemap.PlanError) as e:
        planner.plan((500, 500, 0, 0), PLATFORM_QUERY[1])
    assert e.value.status == "start_outside_map" and e.value.message
    assert e.value.result.status == "start_outside_map"
    with pytest.raises(planemap.PlanError) as e:
        planner.plan((np.nan, 0, 0, 0), PLATFORM_QUERY[1])
    assert e.value.status == "invalid_input"
    r = planner.plan(PLATFORM_QUERY[0], (500, 500, 0, 0), check=False)
    assert r.status == "goal_outside_map" and not r.ok and r.trajectory.empty


def test_planner_config_dict_applies(platform):
    _, _, m = platform
    slow = planemap.Planner(m, {"robot": {"v_max_mps": 0.5}}).plan(*PLATFORM_QUERY)
    fast = planemap.Planner(m).plan(*PLATFORM_QUERY)
    assert slow.duration_s > fast.duration_s * 1.2
    assert np.abs(slow.trajectory.sample(np.linspace(0, slow.duration_s, 200))["v"]).max() <= 0.5 * 1.01


def _max_gap_while(work):
    """Runs work() in a thread; returns (the longest the main thread waited between two steps
    of a busy loop meanwhile [s], how long work took [s])."""
    done = threading.Event()
    t0 = time.perf_counter()
    th = threading.Thread(target=lambda: (work(), done.set()))
    th.start()
    last, gap = time.perf_counter(), 0.0
    while not done.is_set():
        now = time.perf_counter()
        gap = max(gap, now - last)
        last = now
    th.join()
    return gap, time.perf_counter() - t0


def test_gil_released_during_plan_and_compile(platform):
    cloud, _, m = platform
    planner = planemap.Planner(m)
    gap, took = _max_gap_while(lambda: planner.plan(*PLATFORM_QUERY))
    assert gap < 0.5 * took, f"the main thread waited {gap:.3f} s of the plan's {took:.3f} s"
    points = planemap.read_cloud(cloud)
    gap, took = _max_gap_while(lambda: planemap.compile(points))
    assert gap < 0.5 * took, f"the main thread waited {gap:.3f} s of the compile's {took:.3f} s"


def test_compiler_unavailable_is_clear():
    if planemap.HAS_COMPILER:
        pytest.skip("this module has the compiler (tested by hand in a PLANEMAP_BUILD_COMPILER=OFF build)")
    with pytest.raises(planemap.CompilerUnavailable) as e:
        planemap.compile(np.zeros((5, 3)))
    assert "PLANEMAP_BUILD_COMPILER" in e.value.message


def test_replan_from_the_way_warm_starts(platform, platform_plan):
    _, _, m = platform
    planner = planemap.Planner(m)
    first = platform_plan
    t = 0.3 * first.duration_s
    s = first.trajectory.sample(t)
    r = planner.replan((s["x"], s["y"], s["z"], s["yaw"]), first, start_v=s["v"], start_omega=s["omega"])
    assert r.ok and r.warm_started and r.iterations < first.iterations
    assert r.duration_s == pytest.approx(first.duration_s - t, rel=0.05)
    start = r.trajectory.sample(0.0)
    assert start["v"] == pytest.approx(s["v"], abs=1e-6) and start["omega"] == pytest.approx(s["omega"], abs=1e-6)
    end = r.trajectory.sample(r.duration_s)
    assert abs(end["x"] - 14) < 0.01 and abs(end["y"] - 4) < 0.01
    # From a pose far off the previous trajectory: planned afresh, to the same goal.
    fresh = planner.replan((26, 11, 0, 0.0), first)
    assert fresh.ok and not fresh.warm_started
    with pytest.raises(planemap.InputError):
        planner.replan((1, 2, 0, 0), "not a result")


def test_threads_plan_on_one_map_as_serially(platform, platform_plan):
    _, _, m = platform
    planner = planemap.Planner(m)
    goals = [PLATFORM_QUERY[1], (28, 5, 0, 0), (2, 5, 0, 0), (14, 6, 1.6, 0)]
    serial = [planner.plan(PLATFORM_QUERY[0], g, check=False) for g in goals]
    results = [None] * len(goals)

    def work(i):
        results[i] = planner.plan(PLATFORM_QUERY[0], goals[i], check=False)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(goals))]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    times = np.linspace(0, 100, 501)
    for a, b in zip(serial, results):
        assert a.status == b.status and a.iterations == b.iterations
        if a.ok:
            sa, sb = a.trajectory.sample(times), b.trajectory.sample(times)
            for k in sa:
                np.testing.assert_array_equal(sa[k], sb[k])
    assert sum(r.ok for r in serial) >= 3
