"""The console script: nothing a command prints or writes is lost on its way out, its
exit code is kept, and numpy starts one BLAS thread unless the user chose a count."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

from wmrctl.cli import app

ROOT = Path(__file__).resolve().parent.parent


def _script(*args, code=None):
    cmd = [sys.executable, "-m", "wmrctl", *args] if code is None else [sys.executable, "-c", code, *args]
    return subprocess.run(cmd, capture_output=True, cwd=ROOT, timeout=120)


@pytest.mark.slow
def test_a_long_output_through_a_pipe_is_complete(runner):
    """50 kB of JSON schema through a pipe (block-buffered, flushed only at exit) equals
    what the same command prints in this process."""
    out = _script("schema")
    assert out.returncode == 0, out.stderr
    want = runner.invoke(app, ["schema"])
    assert want.exit_code == 0
    assert len(out.stdout) > 20_000
    assert out.stdout.decode() == want.stdout


@pytest.mark.slow
def test_exit_codes_are_kept(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("plant: {M: -1}\n")
    assert _script("validate", str(ROOT / "configs" / "example.yaml")).returncode == 0
    res = _script("validate", str(bad))
    assert res.returncode == 2 and b"plant.M" in res.stderr


@pytest.mark.parametrize("given", [{}, {"OPENBLAS_NUM_THREADS": "3"}, {"GOTO_NUM_THREADS": "2"},
                                   {"OMP_NUM_THREADS": "4"}])
def test_one_blas_thread_unless_the_user_set_a_count(monkeypatch, given):
    """Unset: OpenBLAS gets one thread.  Any of the variables OpenBLAS reads set: the
    environment is left exactly as the user gave it."""
    from wmrctl import _entry

    for v in _entry.BLAS_THREAD_VARS:
        monkeypatch.delenv(v, raising=False)
    for k, v in given.items():
        monkeypatch.setenv(k, v)
    _entry._one_blas_thread()
    want = given or {"OPENBLAS_NUM_THREADS": "1"}
    assert {v: os.environ[v] for v in _entry.BLAS_THREAD_VARS if v in os.environ} == want


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="counts threads through /proc (Linux)")
def test_numpy_starts_no_blas_thread_under_the_console_script():
    """Through the console script's start (numpy imported after it), the process has one
    thread: OpenBLAS started none of its own.  Imported the same way without that start
    and with 2 threads asked, it has more (so the count does see OpenBLAS's threads)."""
    import numpy  # noqa: F401 - only to know numpy's BLAS is OpenBLAS
    count = "import numpy, os; print(len(os.listdir('/proc/self/task')))"
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS",
                                                           "OMP_NUM_THREADS")}
    ours = subprocess.run([sys.executable, "-c", "import wmrctl._entry as e; e._one_blas_thread(); " + count],
                          capture_output=True, text=True, env=env, timeout=60)
    assert ours.returncode == 0, ours.stderr
    assert int(ours.stdout) == 1
    two = subprocess.run([sys.executable, "-c", count], capture_output=True, text=True,
                         env={**env, "OPENBLAS_NUM_THREADS": "2"}, timeout=60)
    if int(two.stdout) == 1:
        pytest.skip("this numpy's BLAS starts no threads of its own")
    assert int(two.stdout) == 2
