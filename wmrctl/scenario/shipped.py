"""The configs shipped with wmrctl (the example, the paper's experiments, the sweeps): the
source tree's ``configs/``, in a wheel ``wmrctl/configs/`` (package data, mapped by
``pyproject.toml``); :func:`init_configs` copies them for the user to edit.
"""
from __future__ import annotations

import errno
from importlib import resources
from pathlib import Path

from .._fs import blocked_by, write_bytes
from .document import ConfigError

MARKER = ("paper", "5.1-tracking.yaml")  # a file every copy of the shipped configs has
SUFFIXES = (".yaml", ".yml")


def _is_configs(p: Path) -> bool:
    return p.is_dir() and p.joinpath(*MARKER).is_file()


def shipped_dir() -> Path:
    """The folder of the shipped configs: ``wmrctl/configs`` in an installed wheel,
    the top-level ``configs/`` in a source tree (or an editable install)."""
    packaged = resources.files("wmrctl").joinpath("configs")
    if isinstance(packaged, Path) and _is_configs(packaged):
        return packaged
    source = Path(str(resources.files("wmrctl"))).parent / "configs"
    if _is_configs(source):
        return source
    raise ConfigError(None, [f"the configs shipped with wmrctl are missing (looked in {packaged} and {source}); "
                                    "reinstall wmrctl, or give the folder explicitly"])


def shipped_files() -> list[Path]:
    """Every shipped config file, relative to :func:`shipped_dir`, sorted."""
    root = shipped_dir()
    return sorted(p.relative_to(root) for p in root.rglob("*") if p.is_file() and p.suffix in SUFFIXES)


def init_configs(dest: Path) -> list[Path]:
    r"""Copy the shipped configs into ``dest``; return the written paths.  Refused before
    anything is written when any of the files exists; a failed copy removes the files
    copied so far."""
    dest = Path(dest)
    if dest.exists() and not dest.is_dir():
        raise ConfigError(dest, [f"{dest}: exists and is not a folder"])
    root = shipped_dir()
    rel = shipped_files()
    existing = [dest / r for r in rel if (dest / r).exists() or (dest / r).is_symlink()]
    if existing:
        lines = [f"{p}: exists (wmrctl init never overwrites; move it away or choose another folder)" for p in existing]
        raise ConfigError(dest, lines)
    made_dirs: list[Path] = []
    written: list[Path] = []
    try:
        for r in rel:
            target = dest / r
            for parent in reversed(target.parents):
                if not parent.exists():
                    try:
                        parent.mkdir()
                    except OSError as exc:   # name the part at fault (a dangling link said "File exists")
                        raise OSError(exc.errno, blocked_by(target) or exc.strerror, str(parent)) from None
                    made_dirs.append(parent)
            try:
                write_bytes(target, (root / r).read_bytes(), new=True)   # never overwrites
            except OSError as exc:
                if exc.errno == errno.EEXIST:
                    raise ConfigError(dest, [f"{target}: appeared while copying; it was left alone"]) from None
                raise
            written.append(target)
    except BaseException:
        for p in written:
            p.unlink(missing_ok=True)
        for d in reversed(made_dirs):
            try:
                d.rmdir()
            except OSError:
                pass
        raise
    return written
