"""The console script's way out: the collector is frozen by the last exit handler, and
nothing a command prints or writes is lost for it, nor is its exit code changed."""
import subprocess
import sys
from pathlib import Path

from wmrctl.cli import app

ROOT = Path(__file__).resolve().parent.parent


def _script(*args, code=None):
    cmd = [sys.executable, "-m", "wmrctl", *args] if code is None else [sys.executable, "-c", code, *args]
    return subprocess.run(cmd, capture_output=True, cwd=ROOT, timeout=120)


def test_a_long_output_through_a_pipe_is_complete(runner):
    """50 kB of JSON schema through a pipe (block-buffered, flushed only at exit) equals
    what the same command prints in this process."""
    out = _script("schema")
    assert out.returncode == 0, out.stderr
    want = runner.invoke(app, ["schema"])
    assert want.exit_code == 0
    assert len(out.stdout) > 20_000
    assert out.stdout.decode() == want.stdout


def test_exit_codes_are_kept(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("plant: {M: -1}\n")
    assert _script("validate", str(ROOT / "configs" / "example.yaml")).returncode == 0
    res = _script("validate", str(bad))
    assert res.returncode == 2 and b"plant.M" in res.stderr


def test_the_collector_is_frozen_after_the_other_exit_handlers():
    """A handler registered before the console script's runs after its handler (exit
    handlers run last-in, first-out): it sees the objects in the permanent generation,
    so the interpreter's finalization does not walk them."""
    code = ("import atexit, gc, sys\n"
            "atexit.register(lambda: sys.stdout.write(f'frozen {gc.get_freeze_count()}\\n'))\n"
            "import wmrctl._entry as e\n"
            "sys.argv = ['wmrctl'] + sys.argv[1:]\n"
            "e.main()\n")
    out = _script("validate", str(ROOT / "configs" / "example.yaml"), code=code)
    assert out.returncode == 0, out.stderr
    (line,) = [ln for ln in out.stdout.decode().splitlines() if ln.startswith("frozen ")]
    assert int(line.split()[1]) > 10_000
