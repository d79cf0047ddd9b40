"""Command line of wmrctl (typer): one module per group of commands, all registered on the
one ``app`` (exit codes: :mod:`wmrctl.cli.app`); numba, scipy and matplotlib load inside the commands.
"""
from __future__ import annotations

import os
import sys

from . import run, sweep, search, check, runs, configs, warmup  # noqa: F401 - registers the commands, in this order
from .app import EXIT_HUP, EXIT_INT, EXIT_TERM, app

__all__ = ["app", "main"]


def installed_plugins() -> None:
    """Load the installed controller plug-ins (entry points of the group
    ``wmrctl.controllers``), if any, before the command: a bad one is exit 2, one line."""
    from importlib.metadata import entry_points

    if entry_points(group="wmrctl.controllers"):
        from ..scenario.plugins import PluginError

        try:
            from ..scenario import schema  # noqa: F401 - its import loads them
        except PluginError as e:
            sys.stderr.write(f"error: {e}\n")
            raise SystemExit(2) from None


def main():  # console-script entry point and `python -m wmrctl`
    from .streams import protect_streams, sane_mplbackend

    from .._process import sane_mplconfigdir

    protect_streams()
    for note in (sane_mplbackend(), sane_mplconfigdir()):   # (the console script has checked the folder already)
        if note:
            sys.stderr.write(note + "\n")
    try:
        installed_plugins()
        app()
    except SystemExit as exc:
        if exc.code in (EXIT_INT, EXIT_TERM, EXIT_HUP):
            # Interrupted: the results folder is already cleaned up and the workers are
            # killed.  Leave now, without the interpreter's exit handlers, which would
            # wait on the stopped worker pool (and could be interrupted in turn).
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(exc.code)
        raise
    except Exception as exc:
        from .._process import free_frames, memory_limit, out_of_memory

        if not out_of_memory(exc):
            raise
        # out of memory where the command's guard could not say so (its own message found
        # no memory): free what the run held, one line, exit 3
        free_frames(exc)
        from .. import _fs
        from .app import EXIT_WRITE, _stopped

        try:
            _fs.remove_staging()
            sys.stderr.write(f"error: cannot write results: out of memory{memory_limit()}\n")
            _stopped("stopped by it", 0)
            sys.stderr.flush()
        except BaseException:  # noqa: BLE001, S110 - still no memory, or a closed stderr: the exit code says it
            pass
        os._exit(EXIT_WRITE)
