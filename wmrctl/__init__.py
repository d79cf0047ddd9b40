"""wmrctl: run, compare and sweep the controllers of Luo, Wu, Liu, Guan (2014),
"Wheeled Mobile Robot RBFNN Dynamic Surface Control Based on Disturbance Observer",
ISRN Applied Mathematics, doi:10.1155/2014/634936.

Importing the package is light: numba, scipy and matplotlib load only when a
simulation or a plot needs them.
"""
from ._version import __version__

# The Python API (see docs/api.md), loaded on first use so that `import wmrctl` stays light.
_API = ("load_plugin", "load_scenario", "simulate", "compare", "sweep", "open_run", "find_runs", "Result", "Results")
__all__ = ["__version__", *_API]


def __getattr__(name):
    if name in _API:
        from . import api

        return getattr(api, name)
    raise AttributeError(f"module 'wmrctl' has no attribute {name!r}")


def __dir__():
    return sorted(__all__)
