"""Engine: RK4 order, batch equals single, solve_ivp cross-check, divergence."""
import os

import numpy as np
import pytest
from helpers import scenario

from wmrctl.engine import crosscheck
from wmrctl.engine import pack as assemble
from wmrctl.engine import rk4 as engine
from wmrctl.physics.slots import OUT_COLUMNS


def _final(sc):
    b = assemble.batch([sc])
    return engine.run_rk4(b).out[0]


def test_rk4_is_fourth_order_on_the_closed_loop():
    """NNDSC with observer, smooth case: the error of the final state falls ~16x per halving of dt."""
    base = dict(controller={"type": "nndsc-obs"}, disturbances=[{"type": "sine", "amplitude": 0.5, "omega": 2.0}],
                simulation={"duration": 2.0, "dt": 0.004}, output={"sample_interval": 0.008})
    dts = [0.004, 0.002, 0.001]
    ref = _final(scenario(**{**base, "simulation": {"duration": 2.0, "dt": 0.000125}}))
    errs = []
    for dt in dts:
        out = _final(scenario(**{**base, "simulation": {"duration": 2.0, "dt": dt}}))
        errs.append(np.max(np.abs(out[:, 1:6] - ref[:, 1:6])))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders > 3.6) and np.all(orders < 4.4), (errs, orders)


def _mixed():
    return [
        scenario(name="a", controller={"type": "nndsc-obs"}, disturbances=[{"type": "friction"}]),
        scenario(name="b", controller={"type": "nndsc"}, plant={"k_scale": 2.0, "c_scale": 2.0}),
        scenario(name="c", controller={"type": "nndsc"}, references={"v": {"type": "ramp", "slope": 0.1}}),
        scenario(name="d", controller={"type": "nndsc-obs"}, disturbances=[{"type": "step", "amplitude": 1.0},
                                                                          {"type": "sine", "amplitude": 0.3}]),
    ]


def test_batched_and_single_runs_agree_exactly():
    scs = _mixed()
    together = engine.run_rk4(assemble.batch(scs))
    for i, sc in enumerate(scs):
        alone = engine.run_rk4(assemble.batch([sc]))
        np.testing.assert_array_equal(together.out[i], alone.out[0])
        assert together.status[i] == alone.status[0]


@pytest.mark.slow
def test_solve_ivp_cross_check_agrees_without_friction():
    sc = scenario(controller={"type": "nndsc-obs"}, disturbances=[{"type": "sine", "amplitude": 0.5}],
                  simulation={"duration": 3.0})
    b = assemble.batch([sc])
    a = engine.run_rk4(b).out[0]
    c = crosscheck.run_solve_ivp(b, method="DOP853", rtol=1e-10, atol=1e-12).out[0]
    for col in ("v", "phi", "omega", "d_hat", "k_hat"):
        k = OUT_COLUMNS.index(col)
        np.testing.assert_allclose(a[:, k], c[:, k], atol=1e-7, err_msg=col)


def test_divergence_is_recorded_and_others_go_on():
    good = scenario(name="good", controller={"type": "nndsc"})
    bad = scenario(name="bad", controller={"type": "nndsc", "k_projection": {"enabled": False}}, plant={"preset": "pioneer-3dx"},
                   disturbances=[{"type": "friction"}])
    res = engine.run_rk4(assemble.batch([good, bad]))
    assert list(res.status) == [0, 1]
    assert 0.5 < res.t_end[1] < 20.0
    assert np.all(np.isfinite(res.out[0][:, :11]))
    k = np.searchsorted(res.out[1][:, 0], res.t_end[1])
    assert np.all(np.isnan(res.out[1][k + 1:, 1]))


@pytest.mark.slow
def test_kernel_cache_is_keyed_by_source_even_if_numba_was_imported_first():
    import subprocess
    import sys

    code = ("import os; os.environ.pop('NUMBA_CACHE_DIR', None)\n"
            "import numba\nfrom wmrctl.physics import jit as _jit\n"
            "print(numba.config.CACHE_DIR); print(_jit.source_hash())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    cache, digest = out.stdout.split()
    assert cache.endswith(f"numba-{digest}")


def test_compiled_kernel_equals_the_same_laws_run_as_plain_python():
    """The compiled RK4 over the closed loop and the same source run by the interpreter
    (njit as the identity) give the same trajectory: compilation, the inlining of the
    right-hand side into the kernel, and the reference cache change no law.

    Tolerance: LLVM may fuse a*b + c into one FMA instruction on CPUs that have it, and
    the compiled exp/sin/cos may come from a different libm than the interpreter's, each
    a difference in the last bit (about 1.1e-16 relative).  Over 300 RK4 steps of a
    stable loop such differences stay within a few hundred ulps, so 1e-12 relative to
    each signal's own scale bounds them with room to spare, while a change of any law,
    even a gain changed by 1e-9, is far outside it (checked below)."""
    from wmrctl.engine.interpreted import plain_python_engine
    from wmrctl.physics.slots import P_K1

    py = plain_python_engine()
    assert not hasattr(py.closed_loop, "signatures")  # really the interpreted copy

    def close(a, b):
        scale = np.max(np.where(np.isnan(b), 0.0, np.abs(b)), axis=0, keepdims=True)
        both_nan = np.isnan(a) & np.isnan(b)
        return bool(np.all(both_nan | (np.abs(a - b) <= 1e-12 * scale + 1e-300)))

    for sc in _mixed():
        sc = sc.model_copy(update={"simulation": sc.simulation.model_copy(update={"duration": 0.3})})
        b = assemble.batch([sc])
        compiled = engine.run_rk4(b).out[0]
        out = np.empty_like(compiled)
        py.rk4_one(b.x0[0].copy(), b.P[0], b.D[0], b.dt, b.n_steps, b.sample_every, out)
        assert close(out, compiled), sc.name
        # the tolerance is not blind: a gain changed by one part in 1e9 is seen
        p = b.P[0].copy()
        p[P_K1] *= 1 + 1e-9
        other = np.empty_like(compiled)
        py.rk4_one(b.x0[0].copy(), p, b.D[0], b.dt, b.n_steps, b.sample_every, other)
        assert not close(other, compiled), sc.name


def _fresh_cache_env(cache) -> dict:
    """The environment with an empty kernel cache at ``cache`` (this process's own
    NUMBA_CACHE_DIR, which wmrctl sets for its workers, left out)."""
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "WMRCTL_NO_CACHE")}
    return {**env, "WMRCTL_CACHE_DIR": str(cache)}


COUNT_COMPILES = """
import collections, sys
from numba.core import event
compiled = []
class Listener(event.Listener):
    def on_start(self, ev):
        d = ev.data["dispatcher"]    # two overloads' impl closures can share a qualname
        f = d.py_func
        compiled.append((f.__module__ + "." + f.__qualname__ + "#" + str(id(d)), str(ev.data.get("args"))))
    def on_end(self, ev):
        pass
event.register("numba:compile", Listener())
from helpers import scenario
from wmrctl.engine import pack, rk4
rk4.run_rk4(pack.batch([scenario(controller={"type": sys.argv[1]}, simulation={"duration": 0.01},
                                 output={"sample_interval": 0.01}, metrics={"steady_state_start": 0.0})]))
signatures = collections.defaultdict(set)   # numba compiles a builtin overload again for each
for name, sig in compiled:                   # calling module, with the same types: not a duplicate
    signatures[name].add(sig)
for name, sigs in signatures.items():
    print(len(sigs), name)
"""


@pytest.mark.slow
def test_a_kernel_compiles_its_own_controller_law_once_and_no_other(tmp_path):
    """One kernel per controller: a DSC run compiles the DSC law and not NNDSC's, an
    NNDSC run the reverse, and no function is compiled for two argument types (a constant
    argument typed as a literal, a loop counter typed as the constant 0)."""
    import subprocess
    import sys
    from pathlib import Path

    env = {**_fresh_cache_env(tmp_path), "PYTHONPATH": str(Path(__file__).parent)}
    for ctrl, own, other in (("dsc", "controllers.dsc.law", "controllers.nndsc.law"),
                             ("nndsc", "controllers.nndsc.law", "controllers.dsc.law")):
        out = subprocess.run([sys.executable, "-c", COUNT_COMPILES, ctrl], capture_output=True, text=True,
                             check=True, env=env).stdout.splitlines()
        counts = {line.split(" ", 1)[1].split("#")[0] + "#" + str(i): int(line.split(" ", 1)[0]) for i, line in enumerate(out)}
        assert any(name.split("#")[0].endswith(own) for name in counts), counts
        assert not any(name.split("#")[0].endswith(other) for name in counts), counts
        assert max(counts.values()) == 1, counts


@pytest.mark.slow
def test_the_first_run_says_it_compiles_before_its_result_and_a_warm_run_says_nothing(tmp_path):
    import subprocess
    import sys

    from helpers import short_example

    cfg = short_example(tmp_path / "short.yaml")
    env = _fresh_cache_env(tmp_path / "cache")
    args = [sys.executable, "-m", "wmrctl", "simulate", str(cfg), "--no-plots", "-o", str(tmp_path / "results")]
    for first in (True, False):
        run = subprocess.run(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
        assert run.returncode == 0, run.stdout
        lines = run.stdout.splitlines()
        said = [i for i, ln in enumerate(lines) if "compiling the simulation kernels once for this machine" in ln]
        result = [i for i, ln in enumerate(lines) if ln.startswith("engine ")]
        if first:
            assert len(said) == 1 and said[0] < result[0], run.stdout
            assert str(tmp_path / "cache") in lines[said[0]]
        else:
            assert said == [] and "compiling" not in run.stdout, run.stdout
