"""The package carries its configs: the top-level configs/ folder is the single source,
the wheel ships it as wmrctl/configs/, and wmrctl finds it from either place;
``wmrctl init`` copies it for the user to edit and never overwrites."""
import fnmatch
import os
import shutil
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest

from wmrctl.cli import app
from wmrctl.scenario.shipped import shipped_dir, shipped_files

ROOT = Path(__file__).resolve().parent.parent
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())


def _yaml_under(root: Path) -> list[Path]:
    return sorted(p.relative_to(root) for p in root.rglob("*.yaml"))


def test_source_tree_uses_the_top_level_configs_folder():
    assert shipped_dir() == ROOT / "configs"
    assert shipped_files() == _yaml_under(ROOT / "configs")
    assert len(shipped_files()) >= 11


def test_wheel_configuration_names_every_package_and_every_config():
    st = PYPROJECT["tool"]["setuptools"]
    packages = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "wmrctl").rglob("__init__.py")}
    assert set(st["packages"]) == packages | {"wmrctl.configs"}
    assert st["package-dir"] == {"wmrctl.configs": "configs"}
    globs = st["package-data"]["wmrctl.configs"]
    for rel in shipped_files():
        assert any(fnmatch.fnmatch(rel.as_posix(), g) and rel.as_posix().count("/") == g.count("/") for g in globs), rel


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    """A wheel built from a copy of the source (the tree itself stays clean)."""
    pytest.importorskip("wheel")  # the build backend's bdist_wheel (setuptools < 70.1)
    tmp = tmp_path_factory.mktemp("wheel")
    src = tmp / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        if (ROOT / name).exists():
            shutil.copy(ROOT / name, src / name)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    shutil.copytree(ROOT / "wmrctl", src / "wmrctl", ignore=ignore)
    shutil.copytree(ROOT / "configs", src / "configs", ignore=ignore)
    out = tmp / "dist"
    res = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(out), str(src)],
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr
    (whl,) = out.glob("wmrctl-*.whl")
    return whl


@pytest.mark.slow
def test_wheel_carries_every_shipped_config_byte_for_byte(wheel):
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
        for rel in shipped_files():
            assert z.read(f"wmrctl/configs/{rel.as_posix()}") == (ROOT / "configs" / rel).read_bytes()
    assert not any(n.startswith("configs/") for n in names)  # inside the package, not a top-level folder


def test_installed_wheel_finds_its_configs_from_an_empty_directory(wheel, tmp_path):
    site = tmp_path / "site"
    with zipfile.ZipFile(wheel) as z:
        z.extractall(site)  # a pure-Python wheel installs by unpacking
    empty = tmp_path / "empty"
    empty.mkdir()
    env = {**os.environ, "PYTHONPATH": str(site), "WMRCTL_CACHE_DIR": str(tmp_path / "cache")}
    code = ("import wmrctl; from wmrctl.experiments.reproduce import default_config_dir, load_all; "
            "d = default_config_dir(); print(wmrctl.__file__); print(d); print(len(load_all(d)))")
    res = subprocess.run([sys.executable, "-c", code], cwd=empty, env=env, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    pkg, cfg_dir, n = res.stdout.split("\n")[:3]
    assert Path(pkg).parent == site / "wmrctl"
    assert Path(cfg_dir) == site / "wmrctl" / "configs" / "paper" and n == "3"
    res = subprocess.run([sys.executable, "-m", "wmrctl", "init", "mine"], cwd=empty, env=env, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert _yaml_under(empty / "mine") == shipped_files()


@pytest.mark.slow
def test_init_copies_every_config_and_the_copies_validate(runner, tmp_path):
    dest = tmp_path / "mine"
    res = runner.invoke(app, ["init", str(dest)])
    assert res.exit_code == 0, res.output
    assert _yaml_under(dest) == shipped_files()
    for rel in shipped_files():
        assert (dest / rel).read_bytes() == (shipped_dir() / rel).read_bytes()
    res = runner.invoke(app, ["validate", *map(str, sorted(dest.rglob("*.yaml")))])
    assert res.exit_code == 0, res.output  # relative bases such as ../paper/nominal-nndsc.yaml still resolve
    assert not [p for p in dest.rglob("*") if p.name.startswith(".")]  # no temporary file left


def test_init_help_names_every_top_level_entry_it_copies():
    """``wmrctl init --help`` lists what it copies: every file and folder at the top of the
    shipped configs (its first version listed three of the five)."""
    import typer

    doc = typer.main.get_command(app).commands["init"].help
    tops = {rel.parts[0] + ("/" if len(rel.parts) > 1 else "") for rel in map(Path, shipped_files())}
    assert tops == {"example.yaml", "paper/", "robot/", "search/", "sweeps/"}
    missing = [t for t in sorted(tops) if t not in doc]
    assert not missing, f"init's help does not name {missing}: {doc!r}"


def test_init_never_overwrites_and_copies_nothing_when_any_file_exists(runner, tmp_path):
    dest = tmp_path / "mine"
    (dest / "paper").mkdir(parents=True)
    mine = dest / "paper" / "nominal-dsc.yaml"
    mine.write_text("name: my-edit\n")
    res = runner.invoke(app, ["init", str(dest)])
    assert res.exit_code == 2, res.output
    assert f"{mine}: exists" in res.output and "nothing was copied" in res.output
    assert mine.read_text() == "name: my-edit\n"
    assert [p.relative_to(dest) for p in dest.rglob("*.yaml")] == [Path("paper/nominal-dsc.yaml")]


def test_init_into_a_file_is_an_error(runner, tmp_path):
    f = tmp_path / "f"
    f.write_text("x")
    res = runner.invoke(app, ["init", str(f)])
    assert res.exit_code == 2 and "not a folder" in res.output
    assert f.read_text() == "x"


def test_reproduce_prefers_configs_paper_of_the_working_directory(tmp_path, monkeypatch):
    from wmrctl.experiments.reproduce import default_config_dir

    monkeypatch.chdir(tmp_path)
    assert default_config_dir() == shipped_dir() / "paper"  # nothing here: the shipped ones
    (tmp_path / "configs" / "paper").mkdir(parents=True)
    (tmp_path / "configs" / "paper" / "5.1-tracking.yaml").write_text("name: x\n")
    assert default_config_dir() == shipped_dir() / "paper"  # an incomplete folder is not taken
    from wmrctl.scenario.shipped import init_configs

    shutil.rmtree(tmp_path / "configs")
    init_configs(tmp_path / "configs")
    assert default_config_dir() == tmp_path / "configs" / "paper"
