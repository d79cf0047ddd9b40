"""Checks on a valid scenario that the schema cannot express: a step too large for the
fastest dynamics (a warning) and output that would fill a disk (an error).
"""
from __future__ import annotations

from ..physics.coefficients import coefficients
from ..physics.slots import N_OUT
from .controllers import DSC, NNDSC, spec_of
from .schema import Scenario

RK4_REAL_AXIS_LIMIT = 2.785  # |lambda * dt| at which classical RK4 becomes unstable on the real axis
ACCURACY = 0.5               # warn when dt exceeds 0.5 / lambda_max
BYTES_PER_CELL = 23          # repr(float) (at most 24 characters) plus the comma: a generous average
MAX_OUTPUT_BYTES = 1 << 30   # 1 GiB


def loop_gain(sc: Scenario) -> float:
    r"""The factor :math:`\kappa` by which the plant's true drive gain multiplies the loops
    the laws design.  DSC divides by the nominal :math:`k` ((34), (35)), so
    :math:`\kappa = k_{true}/k` = ``plant.k_scale``; NNDSC multiplies by
    :math:`\hat k/(\hat k^2+\varepsilon)` ((25), (32)), so
    :math:`\kappa = k_{true}\,\hat k(0)/(\hat k(0)^2+\varepsilon)` at the start.  The loops'
    rates are then :math:`\kappa k_1` and :math:`\kappa k_3`."""
    pl, ct = sc.plant, sc.controller
    k_true = pl.k_nominal * pl.k_scale
    if not isinstance(ct, NNDSC):
        return k_true / pl.k_nominal
    k0 = pl.k_nominal if ct.k_hat0 is None else ct.k_hat0
    if ct.k_projection.enabled:           # (P2) the state starts inside [k_min, k_max], as the engine packs it
        lo, hi = sc.k_bounds
        k0 = min(max(k0, lo), hi)
    return k_true * k0 / (k0 * k0 + ct.eps)


def _via(sc: Scenario) -> str:
    """What makes the loop gain, when it is not 1 (within 5 %)."""
    kappa, pl = loop_gain(sc), sc.plant
    if abs(kappa - 1.0) <= 0.05:
        return ""
    if not isinstance(sc.controller, NNDSC):
        return f", through the true drive gain: plant.k_scale = {pl.k_scale:g}"
    return (f", times the loop gain k_true k_hat(0)/(k_hat(0)^2 + eps) = {kappa:.3g}: plant.k_scale = {pl.k_scale:g}, "
            f"controller.k_hat0 and controller.eps")


def controller_rates(sc: Scenario) -> dict[str, float]:
    r"""The rates (1/s) the controller's own gains set: the filter (29), the velocity and
    heading-rate loops :math:`\kappa k_1`, :math:`\kappa k_3` (:func:`loop_gain`), the
    virtual control :math:`k_2`, the observer (19) and the network's update."""
    ct = sc.controller
    if not isinstance(ct, (DSC, NNDSC)):  # another law: the rates it states, if any
        rates = spec_of(ct).rates
        return rates(ct, sc) if rates is not None else {}
    kappa = loop_gain(sc)
    out = {
        "1/controller.tau (filter (29))": 1.0 / ct.tau,
        f"controller.k1 (velocity loop{_via(sc)})": kappa * ct.k1,
        "controller.k2": ct.k2,
        f"controller.k3 (heading-rate loop{_via(sc)})": kappa * ct.k3,
    }
    obs = getattr(ct, "observer", None)
    if obs is not None:
        out["controller.observer.c2 (observer (19))"] = obs.c2
    if isinstance(ct, NNDSC):
        out["controller.eta1*(1+m1)"] = ct.eta1 * (1 + ct.m1)
    return out


def rates(sc: Scenario) -> dict[str, float]:
    r"""The fastest rates (1/s) of the continuous closed loop, by the field that sets each.

    The velocity and heading-rate loops run through the plant's true drive gain and
    damping.  With :math:`a_i c` nominal and :math:`a_i c_{true}` true ((2),
    :math:`a_i < 0`), DSC's (34) and (35) cancel the nominal term:
    :math:`\lambda_1 = \kappa(k_1 + a_1 c) - a_1 c_{true}`,
    :math:`\lambda_3 = \kappa(k_3 + a_2 c) - a_2 c_{true}` (:math:`k_1`, :math:`k_3` on the
    nominal plant); NNDSC's (25) and (32) leave the plant's term to the network:
    :math:`\lambda_1 = \kappa k_1 - a_1 c_{true}`, :math:`\lambda_3 = \kappa k_3 - a_2 c_{true}`
    (the network's own slope left out)."""
    pl = sc.plant
    co = coefficients(pl.M, pl.r, pl.Iw, pl.Iv, pl.L)
    c_true = pl.c * pl.c_scale
    kappa = loop_gain(sc)
    if not isinstance(sc.controller, (DSC, NNDSC)):
        return {**controller_rates(sc), "|a1*c| of the plant (3)": abs(co.a1 * c_true),
                "|a2*c| of the plant (3)": abs(co.a2 * c_true)}
    cancel1, cancel2 = (0.0, 0.0) if isinstance(sc.controller, NNDSC) else (co.a1 * pl.c, co.a2 * pl.c)
    out = controller_rates(sc)
    out[f"controller.k1 (velocity loop{_via(sc)})"] = kappa * (sc.controller.k1 + cancel1) - co.a1 * c_true
    out[f"controller.k3 (heading-rate loop{_via(sc)})"] = kappa * (sc.controller.k3 + cancel2) - co.a2 * c_true
    out["|a1*c| of the plant (3)"] = abs(co.a1 * c_true)
    out["|a2*c| of the plant (3)"] = abs(co.a2 * c_true)
    return out


def step_warnings(sc: Scenario) -> list[str]:
    """A warning naming the bound if ``simulation.dt`` is large for the fastest rate."""
    name, lam = max(rates(sc).items(), key=lambda kv: kv[1])
    dt = sc.simulation.dt
    if sc.simulation.integrator != "rk4" or lam * dt <= ACCURACY:
        return []
    msg = (f"simulation.dt = {dt:g} s is large for the fastest dynamics of '{sc.name}': {name} = {lam:g} 1/s; "
           f"keep dt below {ACCURACY / lam:.3g} s for accuracy")
    if lam * dt > RK4_REAL_AXIS_LIMIT:
        msg += f"; above {RK4_REAL_AXIS_LIMIT / lam:.3g} s RK4 is unstable and the run will diverge"
    return [msg]


SAMPLED_ACCURACY = 1.0  # warn when a controller rate times the controller period exceeds 1


def sampling_warnings(sc: Scenario) -> list[str]:
    """Sampled-data control (project's addition): a warning if the controller period T is long
    for a rate of the controller's own laws, updated by forward Euler at T ((D1) in
    engine/sampled.py; unstable near lambda T = 2); the filter (29) and the plant are not judged."""
    if sc.rate_hz is None:
        return []
    T = 1.0 / sc.rate_hz
    ctrl = {k: v for k, v in controller_rates(sc).items() if k.startswith("controller.")}   # not the filter (29)
    if not ctrl:
        return []
    name, lam = max(ctrl.items(), key=lambda kv: kv[1])
    if lam * T <= SAMPLED_ACCURACY:
        return []
    return [f"controller.rate_hz = {sc.rate_hz:g} Hz is slow for the controller of '{sc.name}': {name} = {lam:g} 1/s "
            f"gives {name.split(' ')[0]} x T = {lam * T:.3g}; above {2.0 / lam:.3g} s (below {lam / 2.0:.3g} Hz) the "
            f"forward-Euler update of the controller is unstable"]


def gain_warnings(sc: Scenario) -> list[str]:
    r"""NNDSC only: a warning when :math:`\varepsilon` caps the gain
    :math:`\hat k/(\hat k^2+\varepsilon)` of (25)/(32) below the inverse of the plant's true
    drive gain.  Its largest value over :math:`\hat k > 0` is :math:`1/(2\sqrt\varepsilon)`,
    so the loop gain that (25) and (32) presume to be 1 is at most :math:`k/(2\sqrt\varepsilon) < 1`."""
    ct = sc.controller
    if not isinstance(ct, NNDSC):
        return []
    cap = 0.5 / ct.eps ** 0.5
    k = sc.plant.k_nominal * sc.plant.k_scale
    if k * cap >= 1.0:
        return []
    return [f"controller.eps = {ct.eps:g} caps the NNDSC gain k_hat/(k_hat^2 + eps) of '{sc.name}': "
            f"1/(2 sqrt(eps)) = {cap:.3g} is below 1/k = {1.0 / k:.3g} of the true drive gain k = {k:.4g}, so u1 and "
            f"u_ND of (25)/(32) reach at most {k * cap:.0%} of what the laws ask, whatever k_hat does; an eps below "
            f"{k * k / 4:.3g} lifts the cap (docs/robots.md, 'A design for the Burger')"]


SCALE_AS_PERCENT = 10.0   # a k_scale or c_scale this large reads like the paper's per cent


def scale_warnings(sc: Scenario) -> list[str]:
    """A warning when ``plant.k_scale`` or ``plant.c_scale`` is 10 or more: the paper's 5.2
    gives its variants in per cent (200 %), which is a scale of 2, not 200."""
    pl = sc.plant
    return [f"plant.{f} = {v:g} makes the true {sym} of '{sc.name}' {v:g} times the nominal one; the paper's 5.2 "
            f"gives its variants in per cent (200 % is plant.{f}: 2)"
            for f, sym, v in (("k_scale", "k", pl.k_scale), ("c_scale", "c", pl.c_scale)) if v >= SCALE_AS_PERCENT]


def timeseries_bytes(sc: Scenario) -> int:
    rows = sc.simulation.n_steps // sc.sample_every + 1
    return rows * N_OUT * BYTES_PER_CELL


def output_errors(sc: Scenario, copies: int = 1, what: str = "timeseries.csv") -> list[str]:
    """An error if the time series to write would exceed 1 GiB."""
    n = timeseries_bytes(sc) * copies
    if n <= MAX_OUTPUT_BYTES:
        return []
    return [f"output.sample_interval = {sc.output.sample_interval:g} s would write about {n / 2**30:.1f} GiB of {what} "
            f"({sc.simulation.n_steps // sc.sample_every + 1:,} rows x {copies:,}); raise output.sample_interval "
            f"or shorten simulation.duration"]


def advise(scenarios: list[Scenario], path, ts_copies: int = 1) -> list[str]:
    """The warnings of ``scenarios``, each message once whatever run it names; a
    :class:`ConfigError` naming ``path`` if the time series to write would be too large."""
    from .document import ConfigError

    seen, out = set(), []
    for sc in scenarios:
        for w in scale_warnings(sc) + step_warnings(sc) + sampling_warnings(sc) + gain_warnings(sc):
            key = w.split(" of '")[0] + w.split("':")[-1]
            if key not in seen:
                seen.add(key)
                out.append(w)
    errors = output_errors(scenarios[0], ts_copies) if (scenarios and ts_copies) else []
    if errors:
        raise ConfigError(path, [f"{path}: {e}" for e in errors])
    return out
