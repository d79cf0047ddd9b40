"""The git state a manifest records (outputs/storage/folders.py ``git_state``).

A rerun folder made while the package's source was modified recorded only the commit,
whose code may refuse the very config the folder holds; and a wheel installed in a
``site-packages`` inside someone else's repository recorded that repository's commit.
"""
from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

from wmrctl.outputs.storage.folders import git_state, manifest

pytestmark = pytest.mark.skipif(shutil.which("git") is None, reason="needs git")


def _git(repo: Path, *args) -> str:
    return subprocess.run(["git", "-C", str(repo), *args], check=True, capture_output=True, text=True,
                          env={"GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@t", "GIT_COMMITTER_NAME": "t",
                               "GIT_COMMITTER_EMAIL": "t@t", "HOME": str(repo), "PATH": "/usr/bin:/bin"}).stdout


@pytest.fixture()
def checkout(tmp_path) -> Path:
    repo = tmp_path / "checkout"
    (repo / "wmrctl").mkdir(parents=True)
    (repo / "wmrctl" / "laws.py").write_text("K1 = 20\n")
    (repo / "README.md").write_text("readme\n")
    _git(repo, "init", "-q")
    _git(repo, "add", ".")
    _git(repo, "commit", "-qm", "one")
    return repo


def test_a_clean_checkout_records_its_commit_and_not_dirty(checkout):
    assert git_state(checkout) == (_git(checkout, "rev-parse", "HEAD").strip(), False)


@pytest.mark.parametrize("change", ["edit", "untracked module", "staged"])
def test_a_change_to_the_package_source_is_dirty(checkout, change):
    if change == "edit":
        (checkout / "wmrctl" / "laws.py").write_text("K1 = 8\n")
    elif change == "untracked module":
        (checkout / "wmrctl" / "extra.py").write_text("x = 1\n")
    else:
        (checkout / "wmrctl" / "laws.py").write_text("K1 = 8\n")
        _git(checkout, "add", "wmrctl/laws.py")
    commit, dirty = git_state(checkout)
    assert commit == _git(checkout, "rev-parse", "HEAD").strip() and dirty is True


def test_a_change_outside_the_package_is_not_dirty(checkout):
    (checkout / "README.md").write_text("edited\n")
    (checkout / "notes.txt").write_text("untracked\n")
    assert git_state(checkout)[1] is False


def test_a_package_inside_someone_elses_repository_records_no_commit(checkout):
    """An install in a virtual environment kept inside a user's project: git would answer
    with the project's commit, which says nothing of the package that ran."""
    site = checkout / ".venv" / "lib" / "site-packages"
    (site / "wmrctl").mkdir(parents=True)
    assert git_state(site) == (None, None)


def test_outside_any_repository_records_nothing(tmp_path):
    assert git_state(tmp_path) == (None, None)


def test_the_manifest_carries_both_keys():
    from datetime import datetime

    m = manifest(["wmrctl"], datetime.now(), {})
    assert "git_commit" in m and "git_dirty" in m
    assert (m["git_commit"] is None) == (m["git_dirty"] is None)
