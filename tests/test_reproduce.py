"""The paper's experiments, shortened to 10 s: every ordering the paper claims holds.
On the shipped 20-s configs: the window table and claims.csv, and the numbers
docs/paper.md states."""
import csv
import math
import re
from pathlib import Path

import pytest

from wmrctl.cli import app
from wmrctl.scenario.formats import load_compare
from wmrctl.experiments.compare import run_compare
from wmrctl.experiments.reproduce import (
    CLAIMS, claims_table, k_hat_drift, orderings, reproduce_to_folder, run_all, window_table,
)
from wmrctl.outputs.analysis import metrics

ROOT = Path(__file__).resolve().parent.parent
SHORT = ["simulation.duration=10"]


@pytest.fixture(scope="module")
def done():
    return run_all(ROOT / "configs" / "paper", SHORT)


def test_every_claim_has_a_measured_value(done):
    rows = claims_table(done)
    assert len(rows) == len(CLAIMS) == 10
    for row in rows:
        assert row["measured"] == row["measured"], row["claim"]  # not NaN


def test_orderings_claimed_by_the_paper_hold(done):
    for what, ok, evidence in orderings(done):
        assert ok, f"{what}: {evidence}"


def test_dsc_numbers_follow_closed_forms(done):
    by = {(r["claim"].experiment, r["claim"].run, r["claim"].metric): r["measured"] for r in claims_table(done)}
    # 0.8 e^{-4t} leaves the 0.02 band at ln(40)/4 = 0.922 s -> first sample after: 0.93 s
    assert by[("5.1-tracking", "dsc", "settling_time_v")] == pytest.approx(0.93, abs=0.011)
    # tau / sqrt((k2 - tau)^2 + 1) with tau = 0.01, k2 = 4
    assert by[("5.1-tracking", "dsc", "ss_max_abs_error_phi")] == pytest.approx(0.01 / ((4 - 0.01) ** 2 + 1) ** 0.5, rel=5e-3)


def test_robustness_variants_stay_small(done):
    for r in done["5.2-robustness"][3]:
        assert r.outcome == "ok"
        assert r.metrics["ss_max_abs_error_v"] < 0.05


@pytest.mark.slow
def test_reproduce_command_writes_report(runner, tmp_path):
    res = runner.invoke(app, ["reproduce", "--configs", str(ROOT / "configs" / "paper"), "-o", str(tmp_path),
                              "--set", "simulation.duration=8", "--set", "metrics.steady_state_start=4"])
    assert res.exit_code == 0, res.output
    (folder,) = [p for p in tmp_path.iterdir() if p.is_dir()]
    report = (folder / "report.md").read_text()
    assert "| 5.3 | heading error under friction, NNDSC + observer (+-) | 0.0023 rad |" in report
    assert "![5.3-friction/fig9_disturbance_observer.png]" in report
    assert (folder / "5.2-robustness" / "fig8_velocity_error_variants.png").exists()
    html = (folder / "report.html").read_text()
    for n in range(4, 11):   # every paper figure under its number, with a caption
        assert f'id="fig{n}"' in html and f"Figure {n} (" in html
    assert html.count("data:image/png;base64,") == len(list(folder.rglob("*.png")))
    assert "http://" not in html and "https://" not in html
    assert (folder / "metrics.csv").read_text().count("\n") == 1 + 2 + 3 + 3


# --- the shipped configs as they are (20 s), as `wmrctl reproduce` runs them ----------

PAPER = ROOT / "configs" / "paper"
DOCS = re.sub(r"\s+", " ", (ROOT / "docs" / "paper.md").read_text(encoding="utf-8"))
CSV_COLUMNS = ["kind", "claim", "paper", "ours", "unit", "ratio", "verdict", "section", "experiment", "run",
               "metric", "window_start_s", "window_end_s"]
SS_CLAIMS = [c for c in CLAIMS if c.metric.startswith("ss_")]


def printed(text: str, unit: float | None = None):
    """``text`` as docs/paper.md prints it, to within half a unit of its last digit.

    Same machine and versions give the same bytes; another CPU or libm moves results by
    about 1e-12 relative (the compiled-vs-interpreted tolerance), far below the rounding
    of a printed number, so that rounding is the tolerance.  Settling times are sample
    times: ``unit`` = one sample interval there (a sample could in principle flip).
    """
    assert text in DOCS, f"docs/paper.md no longer states {text!r}"
    digits = len(text.split(".")[1]) if "." in text else 0
    return pytest.approx(float(text), abs=unit if unit is not None else 0.5 * 10.0**-digits)


@pytest.fixture(scope="module")
def shipped(tmp_path_factory):
    folder, done, _ = reproduce_to_folder(PAPER, tmp_path_factory.mktemp("reproduce"), plots=False)
    return folder, done


@pytest.mark.slow
def test_claims_csv_has_the_columns_and_a_row_per_claim_and_window(shipped):
    folder, done = shipped
    with open(folder / "claims.csv", newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
        f.seek(0)
        assert next(csv.reader(f)) == CSV_COLUMNS
    head = [r for r in rows if r["kind"] == "headline"]
    win = [r for r in rows if r["kind"] == "window"]
    assert len(head) == len(CLAIMS) and len(win) == 3 * len(SS_CLAIMS)  # [5,10), [10,15), [15,20]
    assert {(r["window_start_s"], r["window_end_s"]) for r in win} == {("5", "10"), ("10", "15"), ("15", "20")}
    for r in rows:
        ratio = float(r["ours"]) / float(r["paper"])
        assert float(r["ratio"]) == pytest.approx(ratio, rel=1e-15)
        assert r["verdict"] == ("within_x3" if 1 / 3 <= ratio <= 3 else "outside_x3")
    by_metric = {(r["experiment"], r["run"], r["metric"]): float(r["ours"]) for r in head}
    for row in claims_table(done):
        c = row["claim"]
        assert by_metric[(c.experiment, c.run, c.metric)] == row["measured"]
    # the windows split the steady state t >= 5 s: their largest value is the headline number
    for c in SS_CLAIMS:
        parts = [float(r["ours"]) for r in win if (r["experiment"], r["run"], r["metric"]) == (c.experiment, c.run, c.metric)]
        assert max(parts) == by_metric[(c.experiment, c.run, c.metric)]


def test_report_shows_the_window_table(shipped):
    folder, _ = shipped
    report = (folder / "report.md").read_text(encoding="utf-8")
    assert "## Steady-state numbers by window" in report
    assert "| claim | paper | [5, 10) s | [10, 15) s | [15, 20] s |" in report
    assert "| 5.1 heading steady-state error, NNDSC (+-) | 0.0003 rad | 0.0006692 (2.231x) |" in report
    assert "last time" not in report  # (d): settling is the first sample after the last exit


def test_nndsc_heading_error_grows_window_by_window_as_k_hat_drifts_down(shipped):
    # (26) as printed: once S1 ~ 0, k_hat' = -eta3 m3 k_hat, so k_hat falls through the run
    # and the NNDSC heading maxima grow with it; DSC has no adaptation, and its steady
    # amplitude is the closed form tau / sqrt((k2 - tau)^2 + 1) in every window.
    _, done = shipped
    drift = [k for _, k in k_hat_drift(done)]
    assert all(a > b for a, b in zip(drift, drift[1:])), drift
    assert drift[-1] / drift[0] == pytest.approx(math.exp(-1.2 * 0.05 * 15), rel=0.2)
    rows = {(r["claim"].experiment, r["claim"].run): [v for _, _, v, _ in r["cells"]] for r in window_table(done)}
    nndsc = rows[("5.1-tracking", "nndsc")]
    assert nndsc[0] < nndsc[1] < nndsc[2], nndsc
    closed = 0.01 / math.sqrt((4 - 0.01) ** 2 + 1)
    assert rows[("5.1-tracking", "dsc")] == pytest.approx([closed] * 3, rel=5e-3)


def test_documented_nndsc_window_numbers(shipped):
    # (c) in docs/paper.md: 0.00067 on [5, 10) s, 0.00098 on [10, 15) s, 0.00122 on [15, 20] s;
    # ratio to the paper's 0.0003 from 2.2 to 4.1
    _, done = shipped
    (row,) = [r for r in window_table(done) if (r["claim"].experiment, r["claim"].run, r["claim"].metric)
              == ("5.1-tracking", "nndsc", "ss_max_abs_error_phi")]
    (_, _, a, ra), (_, _, b, _), (_, _, c, rc) = row["cells"]
    assert "| 5.1 heading, NNDSC | ±0.0003 | 0.00067 (2.2×) | 0.00098 (3.3×) | 0.00122 (4.1×) |" in DOCS
    assert (a, b, c) == (printed("0.00067"), printed("0.00098"), printed("0.00122"))
    assert (ra, rc) == (printed("2.2"), printed("4.1"))


def test_documented_nndsc_velocity_error_keeps_falling(shipped):
    # (a) in docs/paper.md: |v - v_d| = 0.0080 m/s at 5 s, 0.0041 at 10 s, 0.0019 at 20 s,
    # and the bands 0.01 ... 0.002 are entered one after the other, the 0.005 band at 8.31 s
    _, done = shipped
    r = {x.label: x for x in done["5.1-tracking"][3]}["nndsc"]
    t, e = r.ts["t"], r.ts["v"] - r.ts["v_ref"]
    assert "|v − v_d| = 0.0080 m/s at 5 s, 0.0041 at 10 s, 0.0019 at 20 s" in DOCS
    assert [abs(metrics.sample_at(t, e, w)) for w in (5, 10, 20)] == [printed("0.0080"), printed("0.0041"), printed("0.0019")]
    times = {band: metrics.settling_time(t, e, band) for band in (0.01, 0.005, 0.003, 0.002, 1e-3)}
    assert "3.64 s for 0.01, 8.31 s for 0.005, 13.37 s for 0.003, 19.09 s for 0.002" in DOCS
    assert times[0.005] == printed("8.31", unit=0.01)
    assert [times[b] for b in (0.01, 0.003, 0.002)] == [printed("3.64", 0.01), printed("13.37", 0.01), printed("19.09", 0.01)]
    assert math.isnan(times[1e-3])


FLIP = "disturbances=[{type: friction, Fc: 1.5, B: 0.8, enters_as: +F}]"  # d = +F


def test_documented_friction_sign_dependence(shipped):
    # (b) in docs/paper.md: the sign of (51) changes the NN controllers' errors
    _, done = shipped
    path = PAPER / "5.3-friction.yaml"
    _, _, flipped = run_compare(load_compare(path, [FLIP]), path)
    minus = {r.label: r.metrics["ss_max_abs_error_phi"] for r in done["5.3-friction"][3]}
    plus = {r.label: r.metrics["ss_max_abs_error_phi"] for r in flipped}
    # the flip really gives d = +F: at t = 0, x3 = 0.2, so F = 1.5 sgn(0.2) + 0.8 * 0.2 = 1.66
    d0 = {r.label: r.ts["d"][0] for r in flipped}, {r.label: r.ts["d"][0] for r in done["5.3-friction"][3]}
    assert d0[0]["nndsc-obs"] == pytest.approx(1.66) and d0[1]["nndsc-obs"] == pytest.approx(-1.66)
    assert "| DSC | ±0.0472 | ±0.0478 | +1.4 % |" in DOCS
    assert "| NNDSC | ±0.00424 | ±0.00363 | −14 % |" in DOCS
    assert "| NNDSC + observer | ±0.00119 | ±0.00187 | +57 % |" in DOCS
    assert [minus[k] for k in ("dsc", "nndsc", "nndsc-obs")] == [printed("0.0472"), printed("0.00424"), printed("0.00119")]
    assert [plus[k] for k in ("dsc", "nndsc", "nndsc-obs")] == [printed("0.0478"), printed("0.00363"), printed("0.00187")]
    assert plus["dsc"] > plus["nndsc"] > plus["nndsc-obs"]  # the paper's ordering holds with either sign
    assert [round(100 * (plus[k] / minus[k] - 1), 1) for k in ("dsc", "nndsc", "nndsc-obs")] == \
        pytest.approx([1.4, -14, 57], abs=0.5)


def test_a_set_that_an_experiments_variants_set_themselves_is_refused(runner, tmp_path):
    """5.2's variants set plant.k_scale: a --set of it would run 5.2 unchanged (its numbers
    were those of the nominal reproduce, to the bit) while 5.1 and 5.3 took it."""
    res = runner.invoke(app, ["reproduce", "--configs", str(ROOT / "configs" / "paper"), "-o", str(tmp_path / "r"),
                              "--no-plots", "--set", "plant.k_scale=2"])
    assert res.exit_code == 2, res.output
    assert "5.2-robustness" in res.output and "--set plant.k_scale" in res.output and "k,c x2" in res.output
    assert not (tmp_path / "r").exists() or not any((tmp_path / "r").iterdir())


@pytest.mark.slow
def test_the_terminal_table_says_the_verdict_in_words(runner, tmp_path):
    """Off a terminal the ratio's colour is lost: each claim's row says ``yes`` or ``no``
    for 1/3 <= measured/paper <= 3, recomputed here from the row's own two numbers."""
    res = runner.invoke(app, ["reproduce", "--configs", str(PAPER), "-o", str(tmp_path), "--no-plots"])
    assert res.exit_code == 0, res.output
    rows = [ln for ln in res.output.splitlines() if re.match(r"^│ 5\.[123] ", ln)]
    assert len(rows) == len(CLAIMS)
    for ln in rows:
        paper, measured, _, verdict = (c.strip() for c in ln.strip("│ ").split("│")[1:])
        ratio = float(measured) / float(paper)     # 4 digits: the shipped ratios are far from 1/3 and 3
        assert verdict == ("yes" if 1 / 3 <= ratio <= 3 else "no"), ln
    assert {ln.strip("│ ").split("│")[-1].strip() for ln in rows} == {"yes", "no"}   # the shipped set has both
