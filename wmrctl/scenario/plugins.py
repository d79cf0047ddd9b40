"""Controller plug-ins: a Python file named on the command line (``--plugin my_law.py``) or
an installed package's entry point of the group ``wmrctl.controllers``; a scenario file
never loads code.  A plug-in module declares (docs/controllers.md):

- ``ID``: the controller's id, the ``controller.type`` of a scenario;
- ``Params``: a pydantic model of its parameters (the law's ``p``, in field order);
- ``STATES``: its states by name with their initial values (a dict, or a function of the
  parameters returning one; a list value is a vector state);
- ``law(t, x, r, m, s, p, ds) -> (u1, u2)``: a numba-compiled function.

:func:`load` checks each and registers the controller; anything wrong raises
:class:`PluginError` with one line that names the plug-in.
"""
from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

from ..physics.slots import PLANT_SIGNALS

GROUP = "wmrctl.controllers"


class PluginError(Exception):
    """A plug-in that cannot be used; the message is one line naming it."""


def _module_of_file(path: Path):
    if not path.is_file():
        raise PluginError(f"plug-in {path}: no such file")
    name = f"wmrctl_plugin_{path.stem}"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except Exception as e:  # the plug-in's own code failed to import
        del sys.modules[name]
        raise PluginError(f"plug-in {path}: import failed: {type(e).__name__}: {e}") from None
    return module


def _states_of(module, where: str):
    states = getattr(module, "STATES", {})
    fn = states if callable(states) else (lambda ct, sc, st=dict(states): dict(st))
    return fn


def _check_law(module, where: str, n_states: int, n_params: int):
    import numpy as np

    law = getattr(module, "law", None)
    if law is None or not callable(law):
        found = [n for n in dir(module) if not n.startswith("_") and callable(getattr(module, n))
                 and getattr(getattr(module, n), "py_func", None) is not None]
        hint = f" (found {', '.join(found)})" if found else ""
        raise PluginError(f"{where}: no function 'law(t, x, r, m, s, p, ds)'{hint}")
    if getattr(law, "py_func", None) is None:
        raise PluginError(f"{where}: law is not compiled with numba (decorate it with numba.njit)")
    args = (0.0, np.array([0.2, 0.2, 0.2]), np.zeros(6), np.array([-0.5, 2.9, -0.2, 3.6, -57.0, 1.4, -18.0, 1.8,
                                                                    2.0, 0.01]),
            np.zeros(n_states), np.ones(n_params), np.zeros(n_states))
    try:
        out = law(*args)
    except Exception as e:
        msg = " ".join(str(e).split())
        short = msg[:300] + (" ..." if len(msg) > 300 else "")
        kind = "numba cannot compile it" if "numba" in type(e).__module__ else f"it raised {type(e).__name__}"
        raise PluginError(f"{where}: law: {kind}: {short}") from None
    if not (isinstance(out, tuple) and len(out) == 2):
        n = len(out) if isinstance(out, tuple) else 1
        raise PluginError(f"{where}: law returns {n} value{'s' if n != 1 else ''}; it must return 2, (u1, u2)")
    return law


def register_module(module, where: str):
    """Check the declarations of a plug-in module and register its controller; returns
    its :class:`~wmrctl.scenario.controllers.ControllerSpec`."""
    from typing import Annotated, Literal

    from pydantic import BaseModel, ConfigDict, Field, create_model

    from . import baselines  # noqa: F401 - every built-in is registered before a plug-in
    from .controllers import (DELAY_DESCRIPTION, ENGINE_FIELDS, RATE_DESCRIPTION, REGISTRY, ControllerSpec, RateHz,
                              register)

    cid = getattr(module, "ID", None)
    if not isinstance(cid, str) or not cid:
        raise PluginError(f"{where}: no ID (a string: the controller's id)")
    if cid in REGISTRY:
        raise PluginError(f"{where}: controller id {cid!r} is already registered")
    params = getattr(module, "Params", None)
    if not (isinstance(params, type) and issubclass(params, BaseModel)):
        raise PluginError(f"{where}: Params must be a pydantic model (a subclass of pydantic.BaseModel), "
                          f"not {type(params).__name__ if not isinstance(params, type) else params.__name__}")
    clash = [f for f in params.model_fields if f in ENGINE_FIELDS]
    if clash:
        raise PluginError(f"{where}: Params field {clash[0]!r} is the engine's; rename it")
    model = create_model(f"{params.__name__}_{cid}", __base__=params,
                         type=(Literal[cid], cid),
                         rate_hz=(RateHz, Field(None, description=RATE_DESCRIPTION)),
                         delay_samples=(Annotated[int, Field(ge=0, le=1000)], Field(0, description=DELAY_DESCRIPTION)))
    model.model_config = ConfigDict(**{**params.model_config, "extra": "forbid"})
    model.model_rebuild(force=True)
    try:
        defaults = model()
    except Exception as e:
        raise PluginError(f"{where}: Params needs a default for every field ({' '.join(str(e).split())[:200]})") from None
    states = _states_of(module, where)
    try:
        initial = states(defaults, None)
    except Exception as e:
        raise PluginError(f"{where}: STATES: {type(e).__name__}: {e}") from None
    bad = [n for n in initial if n in PLANT_SIGNALS]
    if bad:
        raise PluginError(f"{where}: state {bad[0]!r} is named like a plant signal ({', '.join(PLANT_SIGNALS)}); "
                          "rename it")
    n_states = sum(len(v) if isinstance(v, (list, tuple)) else 1 for v in initial.values())
    n_params = len([f for f in model.model_fields if f not in ENGINE_FIELDS])
    law = _check_law(module, where, n_states, n_params)
    return register(ControllerSpec(id=cid, model=model, law=law, states=states))


LOADED: dict = {}  # plug-in files by absolute path


def load_file(path):
    """Load and register the plug-in file ``path`` (once; again: the same spec).  Its path
    goes into WMRCTL_PLUGINS, so that the worker processes of a sweep load it too."""
    import os

    key = str(Path(path).resolve())
    if key not in LOADED:
        LOADED[key] = register_module(_module_of_file(Path(path)), f"plug-in {path}")
        known = [p for p in os.environ.get("WMRCTL_PLUGINS", "").split(os.pathsep) if p]
        if key not in known:
            os.environ["WMRCTL_PLUGINS"] = os.pathsep.join(known + [key])
    return LOADED[key]


def load_entry_points() -> list:
    """Load and register every installed plug-in (entry points of the group ``wmrctl.controllers``)."""
    from importlib.metadata import entry_points

    out = []
    for ep in entry_points(group=GROUP):
        where = f"plug-in {ep.value} (entry point {ep.name!r} of {GROUP})"
        try:
            module = ep.load()
        except Exception as e:
            raise PluginError(f"{where}: import failed: {type(e).__name__}: {e}") from None
        out.append(register_module(module, where))
    return out


def load_installed() -> None:
    """The installed plug-ins (entry points of the group wmrctl.controllers), and the files
    of ``--plugin`` in a worker process (WMRCTL_PLUGINS, which the parent set)."""
    import os

    load_entry_points()
    for path in filter(None, os.environ.get("WMRCTL_PLUGINS", "").split(os.pathsep)):
        load_file(path)
