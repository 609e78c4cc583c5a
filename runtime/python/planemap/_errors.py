"""The exceptions planemap raises. Every one is a planemap.Error with .status and .message."""


class Error(Exception):
    """A planemap failure: `status` is the stable name of its cause ("checksum_failed",
    "invalid_argument", "start_outside_map", ...), `message` the one line that names it."""

    def __init__(self, status, message):
        super().__init__(message)
        self.status = status
        self.message = message


class MapError(Error):
    """A map file that cannot be read, is invalid, or cannot be written."""


class ConfigError(Error, ValueError):
    """A config dict with an unknown key or a value outside its range."""


class InputError(Error, ValueError):
    """A bad argument: a points array of the wrong shape, a pose that is not 4 numbers."""


class CompileError(Error):
    """The compiler failed on the cloud (bad file, empty cloud, nothing traversable)."""


class CompilerUnavailable(Error, NotImplementedError):
    """This module was built without the compiler (PLANEMAP_BUILD_COMPILER=OFF)."""


class PlanError(Error):
    """The planner returned a failure status; `result` holds the PlanResult (timings, message)."""

    def __init__(self, status, message, result=None):
        super().__init__(status, message)
        self.result = result
