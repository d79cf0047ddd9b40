"""The command line, driven through typer's CliRunner into tmp_path."""
import hashlib
import json
from pathlib import Path

import pytest
import yaml

from wmrctl.cli import app

ROOT = Path(__file__).resolve().parent.parent
NOMINAL = sorted((ROOT / "configs" / "paper").glob("nominal-*.yaml"))


def _folders(d: Path):
    return sorted(p for p in d.iterdir() if p.is_dir()) if d.exists() else []


def _short(tmp_path, src: Path, duration=6.0) -> Path:
    data = yaml.safe_load(src.read_text())
    data.setdefault("simulation", {})["duration"] = duration
    out = tmp_path / src.name
    out.write_text(yaml.safe_dump(data))
    return out


@pytest.mark.parametrize("cfg", NOMINAL, ids=lambda p: p.stem)
@pytest.mark.slow
def test_simulate_each_shipped_config_writes_a_complete_folder(runner, tmp_path, cfg):
    res = runner.invoke(app, ["simulate", str(cfg), "--results-dir", str(tmp_path / "r"), "--figures", "all"])
    assert res.exit_code == 0, res.output
    (folder,) = _folders(tmp_path / "r")
    assert res.output.strip().splitlines()[-1] == str(folder)
    names = {p.name for p in folder.iterdir()}
    assert {"config.yaml", "manifest.json", "timeseries.csv", "metrics.csv",
            "fig4_velocity.png", "fig5_heading.png", "fig6_velocity_error.png",
            "fig7_heading_error.png", "inputs.png", "path.png"} <= names
    # the nominal cases have no disturbance: nothing for Fig. 9 (d, d_hat) or Fig. 10 to show
    assert not any(n.startswith(("fig9", "fig10")) for n in names)
    assert ("k_hat.png" in names) == cfg.stem.startswith("nominal-nndsc")
    header = (folder / "timeseries.csv").read_text().splitlines()[0].split(",")
    for col in "t v v_ref phi phi_ref omega u1 u2 u_r u_l d d_hat k_hat x y".split():
        assert col in header
    m = (folder / "metrics.csv").read_text().splitlines()
    for col in ("controller", "outcome", "outcome_t", "settling_time_v", "ss_max_abs_error_phi", "rms_error_d", "control_energy"):
        assert col in m[0].split(",")
    man = json.loads((folder / "manifest.json").read_text())
    assert {"wmrctl_version", "python", "packages", "command", "started", "timings"} <= set(man)
    assert {"engine_s", "metrics_s", "write_s", "plot_s", "total_s", "n_scenarios", "n_steps"} <= set(man["timings"])


def test_same_config_twice_gives_identical_csv_and_resolved_config_reruns(runner, tmp_path):
    cfg = _short(tmp_path, ROOT / "configs" / "example.yaml")
    out = tmp_path / "r"
    for _ in range(2):
        assert runner.invoke(app, ["simulate", str(cfg), "-o", str(out), "--no-plots"]).exit_code == 0
    a, b = _folders(out)
    assert a.name != b.name
    for name in ("timeseries.csv", "metrics.csv"):
        assert hashlib.sha256((a / name).read_bytes()).hexdigest() == hashlib.sha256((b / name).read_bytes()).hexdigest()
    # the resolved config reproduces the run
    res = runner.invoke(app, ["simulate", str(a / "config.yaml"), "-o", str(tmp_path / "again"), "--no-plots"])
    assert res.exit_code == 0, res.output
    (c,) = _folders(tmp_path / "again")
    assert (c / "timeseries.csv").read_bytes() == (a / "timeseries.csv").read_bytes()


def test_set_overrides_and_are_recorded(runner, tmp_path):
    cfg = ROOT / "configs" / "paper" / "nominal-dsc.yaml"
    res = runner.invoke(app, ["simulate", str(cfg), "-o", str(tmp_path), "--no-plots",
                              "--set", "simulation.duration=2", "--set", "controller.k1=8",
                              "--set", "metrics.steady_state_start=1"])
    assert res.exit_code == 0, res.output
    (folder,) = _folders(tmp_path)
    resolved = yaml.safe_load((folder / "config.yaml").read_text())
    assert resolved["simulation"]["duration"] == 2
    assert resolved["controller"]["k1"] == 8
    assert resolved["plant"]["M"] == 10.0


@pytest.mark.parametrize("text,needle", [
    ("controller:\n  type: nndsc\n  k1: -3\n", "controller.k1"),
    ("controller:\n  type: nndsc\n  kk1: 3\n", "did you mean 'k1'"),
    ("plant:\n  M: 0\n", "plant.M"),
    ("simulation:\n  dt: 0.5\n  duration: 0.1\n", "longer than the duration"),
    ("controller:\n  type: lqr\n", "unknown type 'lqr'"),
    ("name: ../escape\n", "name"),
    ("plant:\n  M: .nan\n", "not a finite number"),
    ("plant: [1, 2\n", "invalid YAML"),
    ("plant:\n\tM: 3\n", "tab"),
    ("", "empty"),
    ("a: !!python/object/apply:os.system ['echo hi']\n", "tag refused"),
])
def test_bad_config_exits_2_names_field_and_line_and_writes_nothing(runner, tmp_path, text, needle):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(text)
    out = tmp_path / "r"
    res = runner.invoke(app, ["simulate", str(cfg), "-o", str(out)])
    assert res.exit_code == 2, res.output
    assert needle in res.output
    assert str(cfg) in res.output
    assert not _folders(out)


def test_error_names_the_line(runner, tmp_path):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text("name: x\ncontroller:\n  type: nndsc\n  k3: zero\n")
    res = runner.invoke(app, ["simulate", str(cfg), "-o", str(tmp_path / "r")])
    assert res.exit_code == 2
    assert f"{cfg}:4: controller.k3" in res.output


def test_missing_file_and_directory(runner, tmp_path):
    res = runner.invoke(app, ["simulate", str(tmp_path / "nope.yaml"), "-o", str(tmp_path / "r")])
    assert res.exit_code == 2 and "no such file" in res.output
    res = runner.invoke(app, ["simulate", str(tmp_path), "-o", str(tmp_path / "r")])
    assert res.exit_code == 2 and "is a directory" in res.output
    assert not (tmp_path / "r").exists()


def test_diverged_run_exits_1_and_is_recorded(runner, tmp_path):
    cfg = tmp_path / "div.yaml"
    cfg.write_text("name: div\nplant: {preset: pioneer-3dx}\ndisturbances: [{type: friction}]\n"
                   "controller: {type: nndsc, k_projection: {enabled: false}}\nsimulation: {duration: 8}\n")
    res = runner.invoke(app, ["simulate", str(cfg), "-o", str(tmp_path / "r"), "--no-plots"])
    assert res.exit_code == 1, res.output
    (folder,) = _folders(tmp_path / "r")
    row = (folder / "metrics.csv").read_text().splitlines()[1].split(",")
    assert row[2] == "diverged"


@pytest.mark.slow
def test_compare_default_is_the_papers_nominal_case(runner, tmp_path):
    res = runner.invoke(app, ["compare", "dsc", "nndsc", "nndsc-obs", "-o", str(tmp_path),
                              "--set", "simulation.duration=6"])
    assert res.exit_code == 0, res.output
    (folder,) = _folders(tmp_path)
    rows = (folder / "metrics.csv").read_text().splitlines()
    assert [r.split(",")[0] for r in rows[1:]] == ["dsc", "nndsc", "nndsc-obs"]
    for lab in ("dsc", "nndsc", "nndsc-obs"):
        assert (folder / f"timeseries-{lab}.csv").exists()
    assert (folder / "fig4_velocity.png").exists()


def test_validate_prints_the_warnings_the_run_would_print(runner, tmp_path):
    """validate gives the pre-run warnings of a valid file (exit 0): the paper's gains on
    the Burger (eps caps the NNDSC gain) and a step too large, in a scenario and a compare."""
    sc = tmp_path / "s.yaml"
    sc.write_text("plant: {preset: turtlebot3-burger}\ncontroller: {type: nndsc}\nsimulation: {dt: 0.002}\n")
    cmp_ = tmp_path / "c.yaml"
    cmp_.write_text("controllers: [dsc, nndsc]\nscenario: {plant: {preset: turtlebot3-burger}}\n")
    res = runner.invoke(app, ["validate", str(sc), str(cmp_)])
    assert res.exit_code == 0, res.output
    assert res.output.count("caps the NNDSC gain") == 2
    assert "simulation.dt = 0.002 s is large" in res.output


def test_validate_and_schema(runner, paper_configs):
    files = [str(p) for p in sorted(paper_configs.rglob("*.yaml"))]
    res = runner.invoke(app, ["validate", *files])
    assert res.exit_code == 0, res.output
    res = runner.invoke(app, ["schema", "scenario"])
    assert res.exit_code == 0
    schema = json.loads(res.output)
    assert "controller" in schema["properties"]


def test_version(runner):
    res = runner.invoke(app, ["--version"])
    assert res.exit_code == 0 and "wmrctl" in res.output


@pytest.mark.parametrize("argv", [["--help"], ["validate", "configs/paper/5.3-friction.yaml", "configs/sweeps/gain-tuning.yaml"], ["schema", "sweep"]])
def test_light_commands_import_nothing_heavy(argv):
    import subprocess
    import sys

    code = ("import sys; from wmrctl.cli import app\n"
            f"try:\n    app({argv!r})\nexcept SystemExit:\n    pass\n"
            "print('HEAVY:' + ','.join(m for m in ('numba', 'matplotlib', 'scipy') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    line = [ln for ln in out.stdout.splitlines() if ln.startswith("HEAVY:")][-1]
    assert line == "HEAVY:", line


@pytest.mark.parametrize("debug", [False, True])
@pytest.mark.slow
def test_an_internal_error_is_exit_70_with_one_line_and_nothing_kept(runner, tmp_path, monkeypatch, debug):
    """A bug (here: a drawing function that raises) is not a run that is not ok (1): exit
    70, one line naming it, nothing half-written kept; the traceback only on request."""
    import wmrctl.outputs.report.figures.extra as extra
    from wmrctl.outputs.report.figures import pool

    def boom(*a, **k):
        raise ValueError("boom from a figure")

    monkeypatch.setattr(extra, "path", boom)    # drawn here: forkserver workers would not see the patch
    monkeypatch.setattr(pool, "drawer", lambda workers, formats=None, figures="paper": pool.Drawer(0, formats, "all"))
    if debug:
        monkeypatch.setenv("WMRCTL_DEBUG", "1")
    res = runner.invoke(app, ["simulate", str(ROOT / "configs" / "example.yaml"), "-o", str(tmp_path / "r"),
                              "--set", "simulation.duration=6"])
    assert res.exit_code == 70, res.output
    assert "internal error, a bug in wmrctl: ValueError: boom from a figure" in res.output
    assert "nothing was kept" in res.output
    assert ("Traceback" in res.output) == debug
    assert not (tmp_path / "r").exists() or not any((tmp_path / "r").iterdir())
    # the figure it was drawing is named, and the way to the results without figures
    assert "drawing path)" in res.output
    assert "the figures could not be drawn; --no-plots writes the results without them" in res.output
    if debug:                      # the drawing's own traceback, down to the function that raised
        assert 'in boom\n    raise ValueError("boom from a figure")' in res.output


def _sweep_through_a_pipe(tmp_path, **env):
    import os
    import subprocess
    import sys

    e = {k: v for k, v in os.environ.items() if k not in ("COLUMNS", "LINES")}
    # one worker: the tables and the progress line are the parent's, whatever the workers
    # (two would cost each of the two tests below two more Pythons importing numba)
    cmd = [sys.executable, "-m", "wmrctl", "sweep", str(ROOT / "configs" / "sweeps" / "check-robustness-small.yaml"),
           "-o", str(tmp_path), "--no-plots", "--jobs", "1"]
    res = subprocess.run(cmd, capture_output=True, text=True, env={**e, **env}, cwd=ROOT, timeout=300)
    assert res.returncode == 0, res.stderr
    return res.stdout.splitlines()


ROW = "controller.type=nndsc-obs, plant.k_scale=0.5, plant.c_scale=0.5"


@pytest.mark.slow
def test_off_a_terminal_tables_keep_their_rows_whole(tmp_path):
    """Through a pipe (a file, a CI log) with no COLUMNS, a table row is one line: the
    job's values, 66 characters, and the progress line's last column are not cut (rich
    would wrap both at 80 columns)."""
    lines = _sweep_through_a_pipe(tmp_path)
    assert any(ROW in ln and "job-00008" in ln for ln in lines)
    assert any(ln.startswith("check-robustness-small") and ln.rstrip().endswith("left 0:00:00") for ln in lines)
    assert max(map(len, lines)) > 80


@pytest.mark.slow
def test_columns_given_is_the_width(tmp_path):
    """COLUMNS=70 is obeyed off a terminal too: no line is longer (but the folder's path,
    printed whole on the last line to be copied), and the row wraps."""
    lines = _sweep_through_a_pipe(tmp_path, COLUMNS="70")
    assert lines[-1].startswith(str(tmp_path))
    assert max(map(len, lines[:-1])) <= 70
    assert not any(ROW in ln for ln in lines)


class _Stream:
    def __init__(self, tty=False, closed=False):
        self.tty, self.closed = tty, closed

    def isatty(self):
        if self.closed:
            raise ValueError("I/O operation on closed file")
        return self.tty


@pytest.mark.parametrize("stream, columns, want", [
    (_Stream(tty=True), None, None),            # a terminal: its own size
    (_Stream(), None, "unlimited"),             # a pipe or a file
    (_Stream(), "120", None),                   # COLUMNS given: rich reads it
    (_Stream(closed=True), None, "unlimited"),  # a closed stream: no error here
    (None, None, "unlimited"),                  # no stream at all (pythonw)
])
def test_width_rule(monkeypatch, stream, columns, want):
    import importlib

    app_mod = importlib.import_module("wmrctl.cli.app")

    monkeypatch.delenv("COLUMNS", raising=False)
    if columns:
        monkeypatch.setenv("COLUMNS", columns)
    assert app_mod._width(stream) == (app_mod.UNLIMITED if want == "unlimited" else None)


DSC = str(ROOT / "configs" / "paper" / "nominal-dsc.yaml")
SHORT_SET = ["--set", "simulation.duration=1", "--set", "metrics.steady_state_start=0.5"]


@pytest.mark.parametrize("args, message", [
    (["simulate", DSC, "-o", ""], "Invalid value for '--results-dir' / '-o' (env var: 'WMRCTL_RESULTS_DIR'): an empty path"),
    (["simulate", DSC, "--format", ""], "Invalid value for '--format': no format given ('')"),
    (["simulate", DSC, "--format", ","], "Invalid value for '--format': no format given (',')"),
    (["compare", "dsc", "--format", " , "], "Invalid value for '--format': no format given"),
    (["runs", ""], "Invalid value for 'results_dir': an empty path"),
    (["init", ""], "Invalid value for 'folder': an empty path"),
    (["check", DSC, "--junit", ""], "Invalid value for '--junit': an empty path"),
])
def test_an_empty_path_or_list_option_is_a_usage_error(runner, tmp_path, monkeypatch, args, message):
    """``-o "$UNSET"`` wrote the results into the current folder, ``--format ""`` drew PNGs
    (the default) as if nothing had been given.  Reliability row 198."""
    monkeypatch.chdir(tmp_path)
    res = runner.invoke(app, args + (SHORT_SET if args[0] == "simulate" else []))
    assert res.exit_code == 2, res.output
    assert message in " ".join(res.output.replace("│", " ").split()), res.output
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("how", ["option", "environment"])
def test_a_tilde_in_a_results_path_is_the_home(runner, tmp_path, monkeypatch, how):
    """``-o "~/results"`` (quoted) or ``WMRCTL_RESULTS_DIR="~/results"`` made a folder
    named ``~`` in the current folder.  Reliability row 198."""
    home, work = tmp_path / "home", tmp_path / "work"
    home.mkdir()
    work.mkdir()
    monkeypatch.setenv("HOME", str(home))
    monkeypatch.chdir(work)
    extra = ["-o", "~/results"] if how == "option" else []
    env = {"WMRCTL_RESULTS_DIR": "~/results"} if how == "environment" else {}
    res = runner.invoke(app, ["simulate", DSC, *SHORT_SET, "--no-plots", *extra], env=env)
    assert res.exit_code == 0, res.output
    assert list(work.iterdir()) == []
    assert len(_folders(home / "results")) == 1


def test_plot_out_onto_a_file_says_what_it_is(runner, tmp_path):
    res = runner.invoke(app, ["simulate", DSC, *SHORT_SET, "--no-plots", "-o", str(tmp_path / "r")])
    assert res.exit_code == 0, res.output
    target = tmp_path / "afile"
    target.write_text("keep")
    res = runner.invoke(app, ["plot", str(_folders(tmp_path / "r")[0]), "--out", str(target)])
    assert res.exit_code == 3, res.output
    assert f"cannot write folder {target}: it exists and is not a directory" in res.output
    assert target.read_text() == "keep"
    res = runner.invoke(app, ["plot", str(_folders(tmp_path / "r")[0]), "--signals", ",", "-o", str(tmp_path / "p")])
    assert res.exit_code == 2 and "--signals: no signal given (',')" in res.output, res.output
    assert not (tmp_path / "p").exists()
