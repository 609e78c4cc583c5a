"""`cmake --install build --prefix P` gives a package that imports with the documented
PYTHONPATH=P/lib/python3/dist-packages, from anywhere, without the build tree, and plans."""
import os
import subprocess
import sys

import pytest

SCRIPT = r"""
import sys, planemap, numpy as np
prefix = sys.argv[1]
assert planemap.__file__.startswith(prefix), planemap.__file__
m = planemap.load_map(sys.argv[2])
r = planemap.Planner(m).plan((27, 10, 0, 3.14159), (14, 4, 1.6, 1.5708))
s = r.trajectory.sample(np.linspace(0, r.duration_s, 5))
print(planemap.__version__, r.status, len(m.planes), round(float(s["x"][-1]), 2))
"""


def test_installed_package_imports_and_plans(tmp_path, compiled_scene):
    build = os.environ.get("PLANEMAP_BUILD_DIR")
    rel = os.environ.get("PLANEMAP_PYTHON_INSTALL_DIR")
    if not build or not rel:
        pytest.skip("PLANEMAP_BUILD_DIR and PLANEMAP_PYTHON_INSTALL_DIR come from ctest")
    _, map_path = compiled_scene("platform")
    prefix = tmp_path / "prefix"
    subprocess.run(["cmake", "--install", build, "--prefix", str(prefix)], check=True, capture_output=True)
    site = prefix / rel
    assert (site / "planemap" / "__init__.py").exists()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "LD_LIBRARY_PATH")}
    env["PYTHONPATH"] = str(site)
    out = subprocess.run([sys.executable, "-c", SCRIPT, str(prefix), str(map_path)], env=env, cwd=tmp_path,
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    version, status, planes, x = out.stdout.split()
    assert status == "ok" and int(planes) > 1 and abs(float(x) - 14.0) < 0.02
    # The installed module finds the installed libraries, not the build tree's.
    module = next((site / "planemap").glob("_planemap*.so"))
    ldd = subprocess.run(["ldd", str(module)], capture_output=True, text=True).stdout
    found = [line.split("=>")[1].split("(")[0].strip() for line in ldd.splitlines() if "libplanemap" in line]
    assert found, ldd
    for lib in found:
        assert os.path.realpath(lib).startswith(os.path.realpath(prefix) + os.sep), lib
