"""Command line of wmrctl (typer).  Each command is a few lines calling the library;
one module per group of commands, all registered on the one ``app``.

Exit codes: see :mod:`wmrctl.cli.app`.  Nothing heavy is imported here: numba, scipy
and matplotlib load inside the commands.
"""
from __future__ import annotations

import os
import sys

from . import run, sweep, search, check, runs, configs  # noqa: F401 - registers the commands, in this order
from .app import EXIT_HUP, EXIT_INT, EXIT_TERM, app

__all__ = ["app", "main"]


def load_plugins(argv: list[str]) -> list[str]:
    """Load the controller plug-ins: each ``--plugin FILE`` (or ``--plugin=FILE``) of the
    command line, which is returned without them, and the installed ones (entry points
    of the group ``wmrctl.controllers``).  A bad plug-in is exit 2 with one line naming
    it, before any command starts (so no results folder)."""
    rest, files, words = [], [], iter(argv)
    for word in words:
        if word == "--plugin":
            files.append(next(words, ""))
        elif word.startswith("--plugin="):
            files.append(word.split("=", 1)[1])
        else:
            rest.append(word)
    from importlib.metadata import entry_points

    if files or entry_points(group="wmrctl.controllers"):
        from ..scenario.plugins import PluginError, load_file

        try:
            from ..scenario import controllers  # noqa: F401 - its import loads the installed ones

            for f in files:
                if not f:
                    raise PluginError("--plugin needs a file: --plugin my_law.py")
                load_file(f)
        except PluginError as e:
            sys.stderr.write(f"error: {e}\n")
            raise SystemExit(2) from None
    return rest


def main():  # console-script entry point and `python -m wmrctl`
    from .streams import protect_streams, sane_mplbackend

    from .._process import sane_mplconfigdir

    protect_streams()
    for note in (sane_mplbackend(), sane_mplconfigdir()):   # (the console script has checked the folder already)
        if note:
            sys.stderr.write(note + "\n")
    try:
        sys.argv[1:] = load_plugins(sys.argv[1:])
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
