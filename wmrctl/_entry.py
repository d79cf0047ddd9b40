"""The ``wmrctl`` console script: start the figure-drawing workers (when the command
draws) before importing the command line, then run it."""
from __future__ import annotations

import sys


def main() -> None:
    from ._process import reopen_closed_fds

    reopen_closed_fds()          # before any pipe is opened: a closed fd 1 must not become one
    from .outputs.figures.pool import prestart

    prestart(sys.argv[1:])
    from .cli import main as cli_main

    cli_main()
