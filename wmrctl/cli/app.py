"""The one typer ``app`` and its exit codes (the README's table): 0 success; 1 a run not ok
(a sweep: ``--fail-on``/``--fail-fast``; check: a drift); 2 usage or configuration error;
3 results not written; 70 a bug in wmrctl; 130/143/129 Ctrl-C, SIGTERM, SIGHUP.
"""
from __future__ import annotations

import errno
import os
import sys
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.console import Console

from .. import _fs
from .._process import Stopped, free_frames, kept_line, memory_limit, stop_of
from .._version import __version__

EXIT_OK, EXIT_FAILED, EXIT_CONFIG, EXIT_WRITE, EXIT_INT, EXIT_TERM = 0, 1, 2, 3, 130, 143
EXIT_HUP = 129  # hung up (SIGHUP): 128 + its number, as a shell reports it
EXIT_BUG = 70   # sysexits' EX_SOFTWARE: an internal error, a bug in wmrctl (never 1, which means a run that is not ok)

app = typer.Typer(
    name="wmrctl",
    help="Run, compare and sweep the adaptive controllers (DSC, NNDSC, NNDSC with disturbance "
         "observer) of Luo et al. (2014) for a differential-drive robot.",
    no_args_is_help=True,
    add_completion=True,
    context_settings={"help_option_names": ["-h", "--help"]},
    pretty_exceptions_enable=False,
)
def _sane_terminal_size() -> None:
    """``COLUMNS``/``LINES`` that are not positive integers (``COLUMNS=0`` makes rich print
    nothing at all) are ignored: the terminal's size, or 80 columns, is used instead."""
    for var in ("COLUMNS", "LINES"):
        v = os.environ.get(var)
        if v is not None and not (v.strip().isdigit() and int(v) > 0):
            del os.environ[var]


def _width(stream) -> Optional[int]:
    """The width to print at: the terminal's (or ``COLUMNS``) on a terminal; off one (a
    file, a pipe, a CI log) with no ``COLUMNS``, no limit, so that a table keeps each row
    on one line and a sentence is not cut, where rich would wrap both at 80 columns."""
    if os.environ.get("COLUMNS"):
        return None
    try:
        if stream is not None and stream.isatty():
            return None
    except (OSError, ValueError):          # a closed stream
        pass
    return UNLIMITED


UNLIMITED = 10_000   # columns: wider than any table or line wmrctl prints

_sane_terminal_size()
console = Console(highlight=False, width=_width(sys.stdout))
err = Console(stderr=True, highlight=False, soft_wrap=True, width=_width(sys.stderr))


def _fd_limit() -> str:
    try:
        import resource

        return f"the limit, ulimit -n, is {resource.getrlimit(resource.RLIMIT_NOFILE)[0]}"
    except (ImportError, OSError, ValueError):
        return "a limit of this process"


def _stopped(what: str, mark: int) -> None:
    err.print(kept_line(what, mark), markup=False)


def _internal(exc: BaseException, mark: int) -> None:
    """One line for an error that is a bug in wmrctl (no input or system error explains
    it): the exception, where it was raised, what was kept; the traceback with
    ``WMRCTL_DEBUG=1``."""
    import os
    import traceback

    from .._process import raised_at

    drawing = getattr(exc, "wmrctl_drawing", None)     # raised while drawing a figure (see figures.pool.draw_one)
    at = raised_at(exc.__traceback__)
    where = f" (at {at})" if at else ""
    if isinstance(drawing, dict):
        where = f" (at {drawing.get('where')}, drawing {drawing.get('figure')})"
    err.print("[bold red]error:[/] ", end="")
    err.print(f"internal error, a bug in wmrctl: {type(exc).__name__}: {exc}{where}", markup=False)
    _stopped("stopped by it", mark)
    if isinstance(drawing, dict):
        err.print("the figures could not be drawn; --no-plots writes the results without them", markup=False)
    if os.environ.get("WMRCTL_DEBUG") == "1":
        err.print(drawing.get("traceback", "") if isinstance(drawing, dict) else "", end="", markup=False)
        err.print("".join(traceback.format_exception(exc)), markup=False)
    else:
        err.print("set WMRCTL_DEBUG=1 to see the traceback (please include it in a bug report)", markup=False)


def out_of_memory_exit(exc: BaseException, mark: int):
    """Out of memory: free what the failed run held, say so in one line, exit 3."""
    free_frames(exc)
    _fs.remove_staging()
    err.print("[bold red]error:[/] ", end="")
    err.print(f"cannot write results: out of memory{memory_limit()}", markup=False)
    _stopped("stopped by it", mark)
    raise typer.Exit(EXIT_WRITE)


@contextmanager
def guarded():
    """Map errors to one message and an exit code, never a traceback: a stop exits 130/143/129
    saying what was kept; an exception with ``usage_error = True`` exits 2; any other
    unexpected exception is a bug in wmrctl (70), named with where it was raised.
    """
    from ..scenario.loader import ConfigError

    mark = len(_fs.PUBLISHED)
    try:
        yield
    except ConfigError as exc:
        err.print("[bold red]error:[/] invalid configuration")
        for line in exc.lines:
            err.print(f"  - {line}", markup=False)
        raise typer.Exit(EXIT_CONFIG)
    except (KeyboardInterrupt, Stopped) as exc:
        code, word = stop_of(exc)
        _stopped(word, mark)
        raise typer.Exit(code)
    except MemoryError as exc:
        out_of_memory_exit(exc, mark)
    except Exception as exc:
        if isinstance(exc, (typer.Exit, typer.Abort)) or any(   # the command's own exit and usage errors
                c.__name__ in ("ClickException", "TyperException") for c in type(exc).__mro__):
            raise
        if not isinstance(exc, OSError):
            if getattr(exc, "usage_error", False) is not True:
                _internal(exc, mark)
                raise typer.Exit(EXIT_BUG) from None
            err.print("[bold red]error:[/] ", end="")
            err.print(str(exc), markup=False)
            raise typer.Exit(EXIT_CONFIG)
        if isinstance(exc, _fs.WriteError):  # already "cannot write <file>: <reason>"
            msg = str(exc)
        elif exc.errno == errno.EMFILE:  # opening anything (a font, a kernel) fails alike: say which limit
            msg = f"cannot write results: too many open files ({_fd_limit()}){f' when opening {exc.filename}' if exc.filename else ''}"
        elif exc.filename:
            msg = f"cannot write {exc.filename}: {exc.strerror or exc}"
        elif exc.errno is None:          # a library that could not load (dlopen fails alike when memory is short)
            msg = f"cannot write results: {exc}{memory_limit()}"
        else:
            msg = f"cannot write results: {exc}"
        err.print("[bold red]error:[/] ", end="")
        err.print(msg, markup=False)
        raise typer.Exit(EXIT_WRITE)


def _version(value: bool):
    if value:
        console.print(f"wmrctl {__version__}")
        raise typer.Exit()


@app.callback()
def main_callback(
    version: Annotated[Optional[bool], typer.Option("--version", callback=_version, is_eager=True,
                                                    help="Print the version and exit.")] = None,
):
    """wmrctl: scenarios in YAML, results in timestamped folders."""


def out_path(text) -> Path:
    """A path where wmrctl writes (``-o``, ``--junit``, ...): ``~`` expanded as the shell would
    (also from ``WMRCTL_RESULTS_DIR``); an empty path is a usage error."""
    if isinstance(text, Path):       # the default
        return text
    if text == "":
        raise typer.BadParameter("an empty path (is a variable unset?); give a folder, or . for this one")
    return Path(os.path.expanduser(text))


ResultsDir = Annotated[Path, typer.Option("--results-dir", "-o", envvar="WMRCTL_RESULTS_DIR", parser=out_path,
                                          metavar="<path>",
                                          help="Where results folders go (environment: WMRCTL_RESULTS_DIR).")]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print the outcome and metrics as JSON on stdout (for scripts and CI).")]
SetOpt = Annotated[Optional[list[str]], typer.Option("--set", "-s", help="Override a field: dotted.key=value (repeatable).")]


def _load_plugins(files: Optional[list[str]]):
    """Load each --plugin file before the command starts: a bad one is exit 2, one line."""
    if files:
        from ..scenario.plugins import PluginError, load_file

        try:
            for f in files:
                load_file(f)
        except PluginError as e:
            sys.stderr.write(f"error: {e}\n")
            raise typer.Exit(2) from None
    return files


PluginOpt = Annotated[Optional[list[str]], typer.Option(
    "--plugin", metavar="<file>", is_eager=True, callback=_load_plugins,
    help="Load a controller plug-in file (repeatable); its ID becomes a controller.type (docs/controllers.md).")]




def _advise(scenarios, path, ts_copies: int = 1) -> None:
    """Print step-size warnings once each; raise a config error for huge output."""
    from ..scenario.prerun import advise

    for w in advise(scenarios, path, ts_copies):
        err.print(f"[yellow]warning:[/] {path}: {w}")


def print_json(data) -> None:
    """JSON on stdout for scripts: NaN and inf become null, paths and the rest text."""
    import json
    import math

    def clean(o):
        if isinstance(o, float) and not math.isfinite(o):
            return None
        if isinstance(o, dict):
            return {str(k): clean(v) for k, v in o.items()}
        if isinstance(o, (list, tuple)):
            return [clean(v) for v in o]
        return o

    from ..outputs.storage.names import json_ready   # a file name that is not UTF-8: readable, and exact under "undecodable"

    typer.echo(json.dumps(json_ready(clean(data)), indent=2, default=str))


def positional_overrides(words) -> list[str]:
    """``KEY=VALUE`` words given after the config (Hydra style), checked for the ``=``."""
    from ..scenario.loader import ConfigError

    out = []
    for w in words or []:
        if "=" not in w:
            flag = "; a flag such as --no-plots or --json takes no value" if w.lower() in ("true", "false", "yes", "no") else ""
            raise ConfigError(None, [f"{w!r}: expected an override KEY=VALUE after the config file{flag}"])
        out.append(w)
    return out


def quiet_status(quiet: bool, text: str):
    """A spinner on the terminal, or nothing when stdout carries JSON."""
    from contextlib import nullcontext

    from ..physics.compiling import showing

    return nullcontext() if quiet else showing(console.status(text), text)
