"""Results folders edited or damaged by hand, read back by ``wmrctl runs``, ``show``,
``diff``, ``plot``, :func:`wmrctl.open_run` and :func:`wmrctl.find_runs`
(``wmrctl/outputs/storage/saved.py``): a clear error naming the file, the line and the field or
column, exit 2, no traceback and no folder made; never a NaN, a made-up label or an
outcome ``'?'`` where the file was damaged.  Reliability rows 185-192 and 201."""
import json
import os
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import wmrctl
from wmrctl.cli import app
from wmrctl.outputs.storage.readers import MAX_JSON_BYTES, MAX_JSON_DEPTH, BadFile, NotARun
from wmrctl.outputs.storage.saved import RESULTS_FORMAT

ROOT = Path(__file__).resolve().parent.parent
DSC = str(ROOT / "configs" / "paper" / "nominal-dsc.yaml")
SHORT = ["--set", "simulation.duration=2", "--set", "metrics.steady_state_start=1"]
runner = CliRunner()


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args], catch_exceptions=False)


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """One simulate and one compare folder, written by wmrctl."""
    d = tmp_path_factory.mktemp("made")
    for cmd in (["simulate", DSC], ["compare", "dsc", "nndsc"]):
        res = invoke(*cmd, *SHORT, "-o", d, "--no-plots")
        assert res.exit_code == 0, res.output
    sim = next(p for p in d.iterdir() if "nominal-dsc" in p.name)
    cmp_ = next(p for p in d.iterdir() if "compare" in p.name)
    return sim, cmp_


def _copy(src: Path, tmp_path: Path, name: str = "run") -> Path:
    dst = tmp_path / "results" / name
    shutil.copytree(src, dst)
    return dst


def _edit(path: Path, fn) -> None:
    path.write_bytes(fn(path.read_bytes()))


def _line(path: Path, n: int, fn) -> None:
    lines = path.read_text(encoding="utf-8").split("\n")
    lines[n - 1] = fn(lines[n - 1])
    path.write_text("\n".join(lines), encoding="utf-8")


def _manifest(folder: Path, fn) -> None:
    p = folder / "manifest.json"
    p.write_text(json.dumps(fn(json.loads(p.read_text())), indent=2) + "\n")


# (case id, damage done to a copy of the simulate folder, the message expected, as a regex)
CASES = [
    ("ts-header-renamed", lambda f: _line(f / "timeseries.csv", 1, lambda s: s.replace("t,", "time,", 1)),
     r"timeseries\.csv:1: no column 't' \(the sample times\) in the header \(time, v,"),
    ("ts-row-missing-a-field", lambda f: _line(f / "timeseries.csv", 5, lambda s: s.rsplit(",", 1)[0]),
     r"timeseries\.csv:5: 19 field\(s\), the header \(line 1\) has 20 \(the file may be cut off\)"),
    ("ts-cut-off", lambda f: _edit(f / "timeseries.csv", lambda b: b[:3000]),
     r"timeseries\.csv:\d+: \d+ field\(s\), the header \(line 1\) has 20 \(the file may be cut off\)"),
    ("ts-not-a-number", lambda f: _line(f / "timeseries.csv", 7, lambda s: re.sub(r"^([^,]*),[^,]*,", r"\1,abc,", s)),
     r"timeseries\.csv:7: column 'v': 'abc' is not a number"),
    ("ts-times-not-increasing", lambda f: _line(f / "timeseries.csv", 9, lambda s: "0.05" + s[s.index(","):]),
     r"timeseries\.csv:9: column 't': 0\.05 is not after the previous sample \(0\.06\); the sample times must increase"),
    ("ts-not-utf8", lambda f: _edit(f / "timeseries.csv", lambda b: b + b"\xff\xfe"),
     r"timeseries\.csv:\d+: not UTF-8 text \(byte \d+\)"),
    ("ts-a-folder", lambda f: ((f / "timeseries.csv").unlink(), (f / "timeseries.csv").mkdir()),
     r"timeseries\.csv: is a directory, expected a file"),
    ("ts-link-loop", lambda f: ((f / "timeseries.csv").unlink(), os.symlink("timeseries.csv", f / "timeseries.csv")),
     r"timeseries\.csv: a symbolic link loop"),
    ("ts-missing", lambda f: (f / "timeseries.csv").unlink(), r"timeseries\.csv: missing \(the results table lists its run\)"),
    ("metrics-label-renamed", lambda f: _line(f / "metrics.csv", 1, lambda s: s.replace("run,", "label,", 1)),
     r"metrics\.csv:1: no column 'run' in the header \(label, controller,"),
    ("metrics-not-a-number", lambda f: _line(f / "metrics.csv", 2, lambda s: s.replace(",0.93,", ",fast,")),
     r"metrics\.csv:2: column 'settling_time_v': 'fast' is not a number"),
    ("metrics-extra-fields", lambda f: _line(f / "metrics.csv", 2, lambda s: s + ",x,y"),
     r"metrics\.csv:2: 20 field\(s\), the header \(line 1\) has 18"),
    ("metrics-missing", lambda f: (f / "metrics.csv").unlink(),
     r"metrics\.csv: missing or without rows \(every simulate folder has one\)"),
    ("metrics-header-repeated", lambda f: _line(f / "metrics.csv", 1, lambda s: s.replace("reason", "outcome")),
     r"metrics\.csv:1: column 'outcome' is given twice in the header \(columns 3 and 5\)"),
    ("metrics-a-folder", lambda f: ((f / "metrics.csv").unlink(), (f / "metrics.csv").mkdir()),
     r"metrics\.csv: is a directory, expected a file"),
    ("config-invalid-yaml", lambda f: (f / "config.yaml").write_text("name: [unclosed\n"),
     r"config\.yaml:2:1: invalid YAML"),
    ("config-a-list", lambda f: (f / "config.yaml").write_text("- a\n"),
     r"config\.yaml:1: expected a mapping of settings at the top level, found list"),
    ("config-not-utf8", lambda f: (f / "config.yaml").write_bytes(b"name: caf\xe9\n"),
     r"config\.yaml: not UTF-8 text \(byte 9\)"),
    ("manifest-kind-a-number", lambda f: _manifest(f, lambda m: {**m, "kind": 5}),
     r"manifest\.json:\d+: kind: expected text, got 5"),
    ("manifest-command-text", lambda f: _manifest(f, lambda m: {**{k: v for k, v in m.items() if k != "kind"},
                                                                 "command": "wmrctl simulate"}),
     r"manifest\.json:\d+: command: expected a list of text, got \"wmrctl simulate\""),
    ("manifest-overrides-a-number", lambda f: _manifest(f, lambda m: {**m, "overrides": 5}),
     r"manifest\.json:\d+: overrides: expected a list of text, got 5"),
    ("manifest-total-text", lambda f: _manifest(f, lambda m: {**m, "timings": {**m["timings"], "total_s": "abc"}}),
     r"manifest\.json:\d+: timings\.total_s: expected a number \(seconds\), got \"abc\""),
    ("manifest-timings-null", lambda f: _manifest(f, lambda m: {**m, "timings": None}),
     r"manifest\.json:\d+: timings: expected an object, got null"),
    ("manifest-a-list", lambda f: _manifest(f, lambda m: [m]), r"manifest\.json: expected a JSON object, found list"),
    ("manifest-bad-json", lambda f: _edit(f / "manifest.json", lambda b: b[:40]),
     r"manifest\.json:\d+:\d+: not valid JSON"),
    ("manifest-a-folder", lambda f: ((f / "manifest.json").unlink(), (f / "manifest.json").mkdir()),
     r"manifest\.json: is a directory, expected a file"),
    ("manifest-newer-format", lambda f: _manifest(f, lambda m: {**m, "format": RESULTS_FORMAT + 1, "wmrctl_version": "9.0"}),
     rf"manifest\.json: written in results format {RESULTS_FORMAT + 1} by wmrctl 9\.0; this wmrctl \(.*\) reads formats up "
     rf"to {RESULTS_FORMAT}: read it with a newer wmrctl"),
    ("manifest-unknown-kind", lambda f: _manifest(f, lambda m: {**m, "kind": "simulate2", "wmrctl_version": "9.0"}),
     r"manifest\.json:\d+: kind: 'simulate2' is not a command this wmrctl \(.*\) writes \(simulate, .*\); the folder "
     r"was written by wmrctl 9\.0"),
    # three more of the class, found after the fix (row 192)
    ("metrics-nul-byte", lambda f: _edit(f / "metrics.csv", lambda b: b.replace(b"dsc,ok", b"dsc\x00,ok")),
     r"metrics\.csv:2:16: control character '\\x00' \(the file is not text wmrctl wrote\)"),
    ("ts-time-inf", lambda f: _line(f / "timeseries.csv", 202, lambda s: "inf" + s[s.index(","):]),
     r"timeseries\.csv:202: column 't': inf is not a finite number; the sample times must increase"),
    ("manifest-key-twice", lambda f: _edit(f / "manifest.json", lambda b: b.replace(b'"kind": "simulate"',
                                                                                   b'"kind": "simulate", "kind": "sweep"')),
     r"manifest\.json:\d+: key 'kind' is given twice in one object"),
    ("manifest-kind-of-other-files", lambda f: _manifest(f, lambda m: {**m, "kind": "sweep"}),
     r"summary\.csv: missing or without rows \(every sweep folder has one\)"),
    # not a regular file, or too large (issue 30): a FIFO must not hang any reader
    ("manifest-fifo", lambda f: _replace(f / "manifest.json", os.mkfifo), r"manifest\.json: is a FIFO \(named pipe\), expected a file"),
    ("metrics-fifo", lambda f: _replace(f / "metrics.csv", os.mkfifo), r"metrics\.csv: is a FIFO \(named pipe\), expected a file"),
    ("config-fifo", lambda f: _replace(f / "config.yaml", os.mkfifo), r"config\.yaml: is a FIFO \(named pipe\), expected a file"),
    ("ts-fifo", lambda f: _replace(f / "timeseries.csv", os.mkfifo), r"timeseries\.csv: is a FIFO \(named pipe\), expected a file"),
    ("metrics-a-device", lambda f: _replace(f / "metrics.csv", lambda p: os.symlink("/dev/zero", p)),
     r"metrics\.csv: is a character device, expected a file"),
    ("manifest-too-large", lambda f: os.truncate(f / "manifest.json", MAX_JSON_BYTES + 1),
     rf"manifest\.json: {MAX_JSON_BYTES + 1:,} bytes, more than the {MAX_JSON_BYTES:,} a reader takes"),
    # JSON nested too deep or integers too long: was exit 70 (RecursionError, ValueError)
    ("manifest-100000-deep", lambda f: _manifest_text(f, lambda t: t.replace('"kind"', '"x": ' + "[" * 100_000 + "]" * 100_000
                                                                              + ', "kind"', 1)),
     rf"manifest\.json:\d+: nested more than {MAX_JSON_DEPTH} deep \(wmrctl writes 3\)"),
    ("manifest-objects-too-deep", lambda f: _manifest(f, lambda m: {**m, "x": _nest(MAX_JSON_DEPTH)}),
     rf"manifest\.json:\d+: nested more than {MAX_JSON_DEPTH} deep"),
    ("manifest-huge-integer", lambda f: _manifest_text(f, lambda t: t.replace('"kind"', '"seed": ' + "7" * 5000 + ', "kind"', 1)),
     r"manifest\.json:\d+: an integer of 5,000 digits \(more than 30\)"),
    ("manifest-huge-negative-integer", lambda f: _manifest_text(f, lambda t: re.sub(r'"total_s": [^,\n]+', '"total_s": -'
                                                                                     + "1" * 40, t)),
     r"manifest\.json:\d+: an integer of 40 digits \(more than 30\)"),
]


def _replace(path: Path, make) -> None:
    path.unlink()
    make(path)


def _manifest_text(folder: Path, fn) -> None:
    p = folder / "manifest.json"
    p.write_text(fn(p.read_text()))


def _nest(depth: int):
    return {"a": _nest(depth - 1)} if depth else 1


STRUCTURE = {"ts-a-folder", "ts-link-loop", "ts-missing", "ts-fifo"}
"""Damage to a member file's place (every reader checks it); the other ``ts-`` cases damage
its content, which only the readers of time series read."""


def _listing(d: Path) -> list[str]:
    return sorted(p.name for p in d.iterdir()) if d.exists() else []


@pytest.mark.parametrize("case, damage, expected", CASES, ids=[c[0] for c in CASES])
def test_a_damaged_folder_is_named_by_every_reader(made, tmp_path, case, damage, expected):
    folder = _copy(made[0], tmp_path)
    damage(folder)
    before = {p: p.read_bytes() if p.is_file() and not p.is_symlink() else None for p in folder.rglob("*")}
    with pytest.raises(BadFile, match=expected):
        wmrctl.open_run(folder)
    out = tmp_path / "out"
    res = invoke("plot", folder, "-o", out)
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output and re.search(expected, res.output), res.output
    assert _listing(out) == []                      # no results folder, nothing half-written
    content = case.startswith("ts-") and case not in STRUCTURE
    for cmd in (["show", folder], ["diff", made[0], folder]):
        res = invoke(*cmd)
        if content:                                 # they do not read time series
            assert res.exit_code == 0, res.output
            continue
        assert res.exit_code == 2, res.output
        assert "Traceback" not in res.output and re.search(expected, res.output), res.output
    res = invoke("runs", folder.parent, "--json")   # the folder is skipped, named; the others listed
    assert res.exit_code == 0, res.output
    assert len(json.loads(res.stdout)) == (1 if content else 0)
    if not content:
        assert re.search(expected, res.output.replace("\n", "")), res.output
    after = {p: p.read_bytes() if p.is_file() and not p.is_symlink() else None for p in folder.rglob("*")}
    assert after == before                          # the user's files are left as they were


def test_a_folder_saved_by_a_spreadsheet_reads_back_the_same(made, tmp_path):
    """A byte-order mark and CRLF line ends (what a spreadsheet writes) are read as the
    same data, bit for bit."""
    folder = _copy(made[0], tmp_path)
    for name in ("timeseries.csv", "metrics.csv"):
        _edit(folder / name, lambda b: b"\xef\xbb\xbf" + b.replace(b"\n", b"\r\n"))
    a, b = wmrctl.open_run(made[0]), wmrctl.open_run(folder)
    assert (a.label, a.outcome, sorted(a.signals)) == (b.label, b.outcome, sorted(b.signals))
    assert all(np.array_equal(a.signals[k], b.signals[k], equal_nan=True) for k in a.signals)
    assert a.metrics == pytest.approx(b.metrics, nan_ok=True, rel=0, abs=0)


def test_a_folder_without_a_format_number_is_read_as_format_1(made, tmp_path):
    folder = _copy(made[0], tmp_path)
    _manifest(folder, lambda m: {k: v for k, v in m.items() if k != "format"})
    assert wmrctl.open_run(folder).outcome == "ok"
    assert json.loads((made[0] / "manifest.json").read_text())["format"] == RESULTS_FORMAT


def test_compare_folder_with_a_missing_run_is_an_error(made, tmp_path):
    """A run the table lists whose time series is gone is named (was: left out without a word)."""
    folder = _copy(made[1], tmp_path)
    (folder / "timeseries-nndsc.csv").unlink()
    with pytest.raises(BadFile, match=r"timeseries-nndsc\.csv: missing \(the results table lists its run\)"):
        wmrctl.open_run(folder)


@pytest.mark.parametrize("what, make, expected", [
    ("a file", lambda p: p.write_text("x"), r": is a file, not a results folder"),
    ("missing", lambda p: None, r": no such folder|: no results folder of that name"),
    ("a link loop", lambda p: os.symlink(p.name, p), r": a symbolic link loop"),
    ("a directory of results folders", None,
     r": not a results folder \(no manifest\.json\); it holds 1 results folder\(s\): list them with wmrctl runs"),
])
def test_a_path_that_is_not_a_results_folder(made, tmp_path, what, make, expected):
    p = tmp_path / "thing"
    if make is None:
        p.mkdir()
        shutil.copytree(made[0], p / "inner")
    else:
        make(p)
    with pytest.raises(NotARun, match=expected):
        wmrctl.open_run(p)
    res = invoke("show", p)
    assert res.exit_code == 2 and re.search(expected, res.output), res.output


def test_find_runs_names_a_results_directory_that_is_a_link_loop(tmp_path):
    os.symlink("loop", tmp_path / "loop")
    with pytest.raises(NotARun, match=r"loop: a symbolic link loop"):
        wmrctl.find_runs(tmp_path / "loop")


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    """A sweep of two jobs with their time series."""
    d = tmp_path_factory.mktemp("swept")
    cfg = d / "sw.yaml"
    cfg.write_text("name: sw\nbase:\n  controller: {type: dsc}\n  simulation: {duration: 1}\n"
                   "  metrics: {steady_state_start: 0.5}\naxes:\n  grid:\n    controller.k1: [5, 10]\n")
    res = invoke("sweep", cfg, "-o", d / "r", "--jobs", "1", "--no-plots", "--save-timeseries")
    assert res.exit_code == 0, res.output
    return next((d / "r").iterdir())


@pytest.mark.parametrize("damage, expected", [
    (lambda f: (f / "timeseries" / "job-00001.csv").unlink(), r"timeseries/job-00001\.csv: missing \(the results table lists its run\)"),
    (lambda f: (shutil.rmtree(f / "timeseries"), (f / "timeseries").write_text("x")),
     r"timeseries: is a file, expected the folder of the jobs' time series"),
    (lambda f: _line(f / "summary.csv", 1, lambda s: s.replace("job,", "jobs,", 1)), r"summary\.csv:1: no column 'job' in the header"),
], ids=["a-job-series-missing", "series-folder-a-file", "job-column-renamed"])
def test_a_damaged_sweep_folder_is_named(swept, tmp_path, damage, expected):
    """A sweep saved with its time series that lost one, or whose ``timeseries`` is a file,
    was read with fewer runs (or none) without a word.  Reliability row 201."""
    folder = _copy(swept, tmp_path)
    assert len(wmrctl.open_run(folder).runs) == 2
    damage(folder)
    with pytest.raises(BadFile, match=expected):
        wmrctl.open_run(folder)
    res = invoke("plot", folder, "-o", tmp_path / "out")
    assert res.exit_code == 2 and re.search(expected, res.output), res.output
    assert _listing(tmp_path / "out") == []


def test_an_older_sweep_with_a_status_column_is_still_read(swept, tmp_path):
    """Folders of before the outcomes named the column ``status``; they are read as before."""
    folder = _copy(swept, tmp_path)
    _line(folder / "summary.csv", 1, lambda s: s.replace(",outcome,", ",status,", 1))
    got = wmrctl.open_run(folder)
    assert [r["status"] for r in got.rows] == ["ok", "ok"] and [r.outcome for r in got.runs] == ["ok", "ok"]
    _line(folder / "summary.csv", 1, lambda s: s.replace(",status,", ",result,", 1))
    with pytest.raises(BadFile, match=r"summary\.csv:1: no column 'outcome' or 'status' in the header"):
        wmrctl.open_run(folder)


# (case id, damage done to a copy of the simulate folder, the message expected): three
# more cases of a damaged CSV file (issue 30)
CSV_CASES = [
    ("metrics-quote-never-closed", lambda f: _line(f / "metrics.csv", 2, lambda s: '"' + s),
     r"metrics\.csv:\d+: not valid CSV \(unexpected end of data\)"),
    ("metrics-empty", lambda f: (f / "metrics.csv").write_bytes(b""), r"metrics\.csv: empty \(no header line\)"),
    ("ts-header-only", lambda f: _edit(f / "timeseries.csv", lambda b: b.split(b"\n")[0] + b"\n"),
     r"timeseries\.csv: no samples \(a header line only\)"),
    ("metrics-column-without-name", lambda f: _line(f / "metrics.csv", 1, lambda s: s.replace("reason", "")),
     r"metrics\.csv:1: column 5 of the header has no name"),
]


@pytest.mark.parametrize("case, damage, expected", CSV_CASES, ids=[c[0] for c in CSV_CASES])
def test_a_damaged_csv_file_is_named_with_its_line(made, tmp_path, case, damage, expected):
    folder = _copy(made[0], tmp_path)
    damage(folder)
    with pytest.raises(BadFile, match=expected):
        wmrctl.open_run(folder)
    res = invoke("plot", folder, "-o", tmp_path / "out")
    assert res.exit_code == 2 and re.search(expected, res.output) and "Traceback" not in res.output, res.output


def test_brackets_inside_manifest_strings_are_not_nesting(made, tmp_path):
    """The depth limit counts JSON's own brackets, not those inside a string (an override
    ``controller.k1=[[[...]]]`` is text)."""
    folder = _copy(made[0], tmp_path)
    _manifest(folder, lambda m: {**m, "name": "[" * 1000 + '\\"{' * 50})
    assert wmrctl.open_run(folder).outcome == "ok"
    assert json.loads(invoke("runs", folder.parent, "--json").stdout)[0]["name"].startswith("[[[")


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory):
    """A short reproduce folder (8 runs in 3 experiments)."""
    d = tmp_path_factory.mktemp("reproduced")
    res = invoke("reproduce", "-o", d, "--no-plots", "--set", "simulation.duration=2", "--set", "metrics.steady_state_start=1")
    assert res.exit_code == 0, res.output
    return next(d.iterdir())


def _drop_row(path: Path, n: int) -> None:
    lines = path.read_text().splitlines(keepends=True)
    path.write_text("".join(lines[:n] + lines[n + 1:]))


# a file a folder declares, missing: never a silent gap (was: 7 of 8 runs, without a word)
MEMBER_CASES = [
    ("reproduce-a-series-removed", "reproduced", lambda f: (f / "5.2-robustness" / "timeseries-nndsc_k_c_x2.csv").unlink(),
     r"5\.2-robustness/timeseries-nndsc_k_c_x2\.csv: missing \(the results table lists its run\)"),
    ("reproduce-an-experiment-table-removed", "reproduced", lambda f: (f / "5.3-friction" / "metrics.csv").unlink(),
     r"5\.3-friction/metrics\.csv: missing or without rows \(every reproduce folder has one\)"),
    ("reproduce-a-row-of-an-experiment-removed", "reproduced", lambda f: _drop_row(f / "5.1-tracking" / "metrics.csv", 1),
     r"5\.1-tracking/metrics\.csv: runs \w+; .*metrics\.csv lists \w+, \w+ for 5\.1-tracking"),
    ("compare-a-scenario-removed", "compare", lambda f: (f / "scenario-dsc.yaml").unlink(),
     r"scenario-dsc\.yaml: missing \(the results table lists its run\)"),
    ("compare-a-row-removed", "compare", lambda f: _drop_row(f / "metrics.csv", 2),
     r"metrics\.csv: 1 row\(s\), the manifest declares 2 runs \(noise_seed\) \(the file may be cut off\)"),
]


@pytest.mark.parametrize("case, which, damage, expected", MEMBER_CASES, ids=[c[0] for c in MEMBER_CASES])
def test_a_missing_member_file_is_the_folders_error_in_every_reader(made, reproduced, tmp_path, case, which, damage,
                                                                     expected):
    src = {"reproduced": reproduced, "compare": made[1]}[which]
    folder = _copy(src, tmp_path)
    assert len(wmrctl.open_run(folder).runs) == (8 if which == "reproduced" else 2)
    damage(folder)
    with pytest.raises(BadFile, match=expected):
        wmrctl.open_run(folder)
    for cmd in (["plot", folder, "-o", tmp_path / "out"], ["show", folder], ["diff", src, folder]):
        res = invoke(*cmd)
        assert res.exit_code == 2 and re.search(expected, res.output) and "Traceback" not in res.output, res.output
        assert len(res.output.strip().splitlines()) == 1 or "error:" in res.output.splitlines()[0]
    shutil.copytree(made[0], folder.parent / "other")
    res = invoke("runs", folder.parent, "--json")
    assert [Path(r["folder"]).name for r in json.loads(res.stdout)] == ["other"]
    assert re.search("skipped: .*" + expected, res.output.replace("\n", "")), res.output


def test_a_sweep_summary_cut_at_a_line_end_is_named(swept, tmp_path):
    folder = _copy(swept, tmp_path)
    _drop_row(folder / "summary.csv", 2)
    with pytest.raises(BadFile, match=r"summary\.csv: 1 row\(s\), the manifest declares 2 jobs \(job_count\)"):
        wmrctl.open_run(folder)
