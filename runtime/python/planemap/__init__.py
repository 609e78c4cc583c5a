"""planemap from Python: compile building clouds into plane maps, load them, plan trajectories.

    import numpy as np, planemap
    m = planemap.load_map("building.pmap")             # or planemap.compile(points) / compile_files([...])
    planner = planemap.Planner(m, {"robot": {"v_max_mps": 0.8}})
    r = planner.plan((10, 5, 0, 1.57), (22, 23.5, 6, 0))  # raises planemap.PlanError unless ok
    s = r.trajectory.sample(np.linspace(0, r.trajectory.duration, 1000))   # dict of arrays

Compile and plan release the GIL. Every failure is a planemap.Error (status, message).
See docs/python.md.
"""

import json as _json

import numpy as _np

from ._errors import (CompileError, CompilerUnavailable, ConfigError, Error, InputError, MapError,
                      PlanError)
from . import _planemap
from ._planemap import FORMAT_VERSION, HAS_COMPILER, Map, Plane, PlanResult, Trajectory, __version__

# Not "compile": `from planemap import *` would hide Python's built-in compile().
__all__ = [
    "load_map", "compile_report", "compile_files", "read_cloud", "Planner", "Map", "Plane", "PlanResult",
    "Trajectory", "Error", "MapError", "ConfigError", "InputError", "CompileError",
    "CompilerUnavailable", "PlanError", "CELL_STATES", "FORMAT_VERSION", "HAS_COMPILER",
    "__version__",
]

#: Names of the uint8 values in Plane.states (schemas/pmap_v1.md).
CELL_STATES = {0: "unknown", 1: "safe", 2: "interline", 3: "overlap", 4: "boundary", 5: "occupied"}


def _config_json(config):
    """A config dict (nested, or with dotted keys like "grid.resolution_m") as the JSON text the
    YAML adapters read (JSON is YAML). Sequences become "x,y,z" (e.g. gravity.up)."""
    if config is None:
        return ""
    if not isinstance(config, dict):
        raise InputError("invalid_argument", f"config must be a dict, got {type(config).__name__}")
    nested = {}

    def put(target, key, value):
        parts = str(key).split(".")
        for p in parts[:-1]:
            target = target.setdefault(p, {})
            if not isinstance(target, dict):
                raise InputError("invalid_argument", f"config key '{key}' is both a value and a section")
        if isinstance(value, dict):
            sub = target.setdefault(parts[-1], {})
            for k, v in value.items():
                put(sub, k, v)
        else:
            if isinstance(value, bool):
                value = "true" if value else "false"
            elif isinstance(value, (list, tuple, _np.ndarray)):
                value = ",".join(repr(float(x)) for x in value)
            elif isinstance(value, (_np.integer, _np.floating)):
                value = value.item()
            target[parts[-1]] = value

    for k, v in config.items():
        put(nested, k, v)
    return _json.dumps(nested)


def load_map(path, trusted_key=None):
    """Reads and validates a .pmap file. Raises planemap.MapError naming the dataset and rule.

    trusted_key: a public key file (planemapc keygen's .pub): the map then loads only if that
    key signed it; an unsigned map, one signed by another key and one whose bytes changed
    after signing raise planemap.MapError with status "not_signed", "untrusted_key" or
    "signature_mismatch" (docs/signing.md)."""
    return _planemap._load_map(str(path), "" if trusted_key is None else str(trusted_key))


def compile(points, config=None):
    """Compiles an (N, 3) array of world points [m] into a Map (non-finite rows are dropped).

    config: the compiler's parameters (docs/parameters.md), nested or dotted, e.g.
    {"grid": {"resolution_m": 0.05}} or {"gravity.up": (0, 0, 1)}. Raises planemap.ConfigError
    for a bad key or value, planemap.CompileError when the compiler fails."""
    m, _ = compile_report(points, config)
    return m


def compile_report(points, config=None):
    """compile(), also returning the per-stage report (dict: stages, input_points, total_ms, ...)."""
    arr = _np.asarray(points)
    if arr.dtype.kind not in "fiu":
        raise InputError("invalid_argument", f"points must be numbers, got dtype {arr.dtype}")
    return _planemap._compile(arr, _config_json(config))


def compile_files(paths, config=None):
    """Reads the clouds (.pcd .ply .xyz .txt .csv, merged into one) and compiles them into a Map;
    the map records each file's SHA-256. Raises planemap.CompileError naming the file and cause."""
    if isinstance(paths, (str, bytes)) or hasattr(paths, "__fspath__"):
        paths = [paths]
    m, _ = _planemap._compile_files([str(p) for p in paths], _config_json(config))
    return m


def read_cloud(path):
    """The finite points of one cloud file as an (N, 3) float32 array (the compiler's reader)."""
    return _planemap._read_cloud(str(path))


def _sample(self, times):
    """The state at `times` [s] (clamped to [0, duration]): for a number, a dict of numbers; for
    an array, a dict of arrays of its shape: t, plane (int32), x, y, z [m], yaw, pitch, roll,
    heading_in_plane [rad], v [m/s], omega [rad/s], accel [m/s^2]."""
    if _np.ndim(times) == 0:
        return self._sample_one(float(times))
    return self._sample_array(times)


Trajectory.sample = _sample


class Planner:
    """Plans on a map. config: the planner's parameters (docs/parameters-runtime.md), nested or
    dotted, e.g. {"robot": {"v_max_mps": 0.8}}; a bad key or value raises planemap.ConfigError."""

    def __init__(self, map, config=None):
        if not isinstance(map, Map):
            raise InputError("invalid_argument", f"Planner needs a planemap.Map, got {type(map).__name__}")
        self._impl = _planemap._Planner(map, _config_json(config))
        self.map = map

    def plan(self, start, goal, start_v=0.0, start_omega=0.0, deadline_ms=0.0, check=True):
        """Plans from start to goal, each (x, y, z, yaw) in world metres and radians.

        start_v [m/s], start_omega [rad/s]: the robot's motion when replanning on the way;
        deadline_ms: give up (status timed_out) after this long, 0 for none. Returns a
        PlanResult; unless check=False, a status other than ok raises planemap.PlanError
        carrying the status, the message and the result."""
        r = self._impl._plan(_pose(start, "start"), _pose(goal, "goal"), float(start_v), float(start_omega),
                             float(deadline_ms))
        return _checked(r, check)

    def replan(self, start, previous, start_v=0.0, start_omega=0.0, deadline_ms=0.0, check=True):
        """Replans from `start` (the robot's pose on the way, with its start_v and start_omega)
        towards the goal of `previous`, an ok PlanResult of this planner: Ipopt starts from the
        previous solution shifted to the start, with no new search (a few iterations when the
        start is on the previous trajectory). Plans afresh when the start is too far off it;
        result.warm_started says which. Raises as plan() does."""
        if not isinstance(previous, PlanResult):
            raise InputError("invalid_argument", f"replan needs a PlanResult, got {type(previous).__name__}")
        r = self._impl._replan(_pose(start, "start"), previous, float(start_v), float(start_omega),
                               float(deadline_ms))
        return _checked(r, check)


def _pose(p, what):
    try:
        return [float(x) for x in p]
    except (TypeError, ValueError):
        raise InputError("invalid_argument", f"{what} must be a sequence of 4 numbers x, y, z, yaw") from None


def _checked(r, check):
    if check and not r.ok:
        raise PlanError(r.status, r.message, r)
    return r
