import os

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")
# The tests read what the commands print at rich's width for a pipe (80 columns): the
# terminal they are started from must not narrow it (COLUMNS=50 wrapped 8 tests' lines).
for _var in ("COLUMNS", "LINES"):
    os.environ.pop(_var, None)


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import sys

    if "matplotlib.pyplot" in sys.modules:
        sys.modules["matplotlib.pyplot"].close("all")


@pytest.fixture
def runner():
    from typer.testing import CliRunner

    return CliRunner()


@pytest.fixture
def paper_configs():
    from pathlib import Path

    return Path(__file__).resolve().parent.parent / "configs"


# hypothesis: a small default profile keeps `python3 -m pytest` within its two minutes;
# HYPOTHESIS_PROFILE=thorough (what .ci/run sets) draws ten times as many examples.
try:
    from hypothesis import HealthCheck, settings

    settings.register_profile("default", max_examples=30, deadline=None,
                              suppress_health_check=[HealthCheck.too_slow])
    settings.register_profile("thorough", max_examples=300, deadline=None,
                              suppress_health_check=[HealthCheck.too_slow])
    settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))
except ImportError:  # hypothesis is a test extra
    pass
