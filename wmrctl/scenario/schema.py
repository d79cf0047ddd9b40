"""Scenario schema (pydantic v2).  Defaults are the paper's values (Luo et al. 2014,
Section 5: gains (49), (50), observer c1 = c2 = 20, friction (51)) where the paper gives
them, and the project's documented choices where it does not (physical values, RBF node
count, initial estimates; see README and docs/paper.md).

Every model forbids unknown keys and documents each field, so ``wmrctl schema`` is a
complete reference of the format.
"""
from __future__ import annotations

from typing import Annotated, Literal, Optional

from pydantic import Field, model_validator

from .strict import NAME_RE, CrossFieldError, NonNeg, Pos, PresetOr, Strict
from .controllers import (
    CONTROLLER_MODELS, CONTROLLER_TYPES, DSC, NNDSC, Controller, DSCObs, KProjection, NNDSCObs, Observer, Rbf,
)
from .hardware import Actuator, Encoders, Noise, Sensors, WheelLimit
from .plant import DEFAULT_PRESET, HARDWARE, PRESETS, InitialState, Motor, Plant
from .signals import ConstantRef, Disturbance, Friction, RampRef, References, SineDist, SineRef, StepDist, StepRef
from . import baselines  # noqa: F401 - registers pid, smc, backstepping (Controller, CONTROLLER_TYPES then hold them)
from .plugins import load_installed

load_installed()  # the installed plug-ins, and a sweep worker's --plugin files

__all__ = [
    "NAME_RE", "Strict", "Pos", "NonNeg", "PresetOr", "PRESETS", "DEFAULT_PRESET", "Motor", "Plant", "InitialState",
    "ConstantRef", "StepRef", "RampRef", "SineRef", "References", "Friction", "StepDist", "SineDist",
    "Disturbance", "Observer", "Rbf", "KProjection", "DSC", "DSCObs", "NNDSC", "NNDSCObs", "Controller",
    "CONTROLLER_TYPES", "CONTROLLER_MODELS", "HARDWARE", "Actuator", "WheelLimit", "Noise", "Encoders",
    "Sensors", "Simulation", "Output", "Metrics", "Expect", "Scenario",
]


# --- run settings -------------------------------------------------------------------


class Simulation(Strict):
    """Integration settings."""

    dt: Pos = Field(1e-3, description="RK4 step (s).")
    duration: Pos = Field(20.0, description="Simulated time (s).")
    integrator: Literal["rk4", "solve_ivp"] = Field("rk4", description="Fixed-step compiled RK4, or scipy solve_ivp as a cross-check.")
    method: Literal["RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA"] = Field("RK45", description="solve_ivp method.")
    rtol: Pos = Field(1e-6, description="solve_ivp relative tolerance.")
    atol: Pos = Field(1e-9, description="solve_ivp absolute tolerance.")
    divergence_limit: Pos = Field(1e6, description="A run whose |state| exceeds this stops there with outcome diverged.")

    @model_validator(mode="after")
    def _grid(self):
        if self.dt > self.duration:
            raise CrossFieldError(self, "{dt} is longer than the duration ({duration})", {"dt": self.dt, "duration": self.duration})
        n = self.duration / self.dt
        if not n <= 50_000_000:   # also inf (a subnormal dt) and NaN
            raise ValueError(f"{n:.3g} steps is more than 5e7; use a larger dt or a shorter duration")
        if abs(n - round(n)) > 1e-6 * max(1.0, n):
            raise CrossFieldError(self, "{duration} must be a whole number of steps ({dt})", {"duration": self.duration, "dt": self.dt})
        if round(n) > 50_000_000:
            raise ValueError(f"{round(n)} steps is more than 5e7; use a larger dt or a shorter duration")
        return self

    @property
    def n_steps(self) -> int:
        return int(round(self.duration / self.dt))


class Output(Strict):
    """What goes into the results folder."""

    sample_interval: Pos = Field(0.01, description="Interval of timeseries.csv and of the metrics (s); a whole multiple of dt.")
    plots: bool = Field(True, description="Write PNG plots.")


class Metrics(Strict):
    """How the metrics and the run's outcome are measured.

    Outcome rules (wmrctl.outputs.analysis.outcomes), in order of precedence: diverged >
    adaptation_collapsed > lost_tracking > ok.  The default bounds separate, with a
    margin, every run of the shipped configs that tracks (largest steady errors:
    0.42 m/s, DSC at k x0.5, c x3 in robustness-kc; 0.10 rad, DSC at k, c x0.5 under
    friction) from the Monte Carlo robots whose k_hat reached 0 (they stop:
    |e_v| >= 0.81 m/s, |e_phi| > 1 rad).
    """

    settling_band_v: Pos = Field(0.02, description="Velocity settling band (m/s): settling_time_v is the first sample time from which "
                                 "|v - v_d| stays within it to the end of the run (the sample after the last one outside it).")
    steady_state_start: NonNeg = Field(5.0, description="Start of the steady-state window (s); the window runs to the end.")
    tracking_bound_v: Pos = Field(
        0.5, description="Outcome lost_tracking when |v - v_d| exceeds this (or tracking_bound_v_fraction of max |v_d|, "
                         "whichever is smaller) at a sample with t >= steady_state_start (m/s). Default 0.5, half the "
                         "paper's v_d = 1 m/s: above DSC's largest steady offset in the "
                         "shipped configs (0.42 m/s at k x0.5, c x3), below a robot whose k_hat reached 0 (>= 0.81).")
    tracking_bound_v_fraction: Annotated[float, Field(ge=0, le=10)] = Field(
        0.5, description="Outcome lost_tracking also when |v - v_d| exceeds this fraction of the largest |v_d| of the "
                         "steady-state window (when that is above 0); the smaller of the two velocity bounds applies. "
                         "Default 0.5: the same 0.5 m/s at the paper's v_d = 1 m/s, and half the speed of a slower "
                         "robot (0.075 m/s at v_d = 0.15 m/s), which a robot standing still would otherwise pass. "
                         "0: the absolute bound alone.")
    tracking_bound_phi: Pos = Field(
        0.5, description="Outcome lost_tracking when |phi - phi_d| exceeds this at a sample with t >= steady_state_start "
                         "(rad). Default 0.5: 7x the paper's largest error (0.0695, DSC under friction), 5x the largest "
                         "of the shipped configs (0.10), below a robot whose k_hat reached 0 (> 1 rad).")
    k_hat_collapse_fraction: Annotated[float, Field(ge=0, lt=1)] = Field(
        0.01, description="Outcome adaptation_collapsed (NNDSC, NNDSC-obs) when k_hat <= this fraction of the nominal k "
                          "at a sample; 0 flags only k_hat <= 0. Default 0.01, 50x below the paper's smallest true k "
                          "(x0.5): the shipped runs that track keep k_hat >= 0.017 k; the 80-s nominal NNDSC run "
                          "reaches it at 70.02 s and stops (k_hat = 0) at 78.5 s.")


class Expect(Strict):
    """Expected metrics of a config for `wmrctl check`: per run label, metric: value."""

    rtol: Annotated[float, Field(ge=0)] = Field(1e-6, description="Relative tolerance of every expected value.")
    atol: Annotated[float, Field(ge=0)] = Field(1e-9, description="Absolute tolerance of every expected value.")
    values: dict[str, dict[str, Optional[float]]] = Field(
        default_factory=dict, description="run label -> {metric name: expected value}; null expects NaN (undefined).")

    @model_validator(mode="after")
    def _known_metrics(self):
        from .metric_names import METRIC_COLUMNS

        for run, vals in self.values.items():
            bad = [m for m in vals if m not in METRIC_COLUMNS]
            if bad:
                raise ValueError(f"values.{run}: unknown metric(s) {', '.join(bad)}; choose from {', '.join(METRIC_COLUMNS)}")
        return self


class Scenario(Strict):
    """One closed-loop simulation."""

    name: str = Field("scenario", description="Name, used in the results folder name: letters, digits, '.', '_', '-'.")
    description: str = Field("", description="Free text.")
    plant: Plant = Field(default_factory=Plant, description="Physical parameters of (1).")
    initial_state: InitialState = Field(default_factory=InitialState, description="Initial plant state.")
    references: References = Field(default_factory=References, description="Reference signals.")
    disturbances: list[Disturbance] = Field(default_factory=list, description="Disturbances d, summed.")
    controller: Controller = Field(default_factory=NNDSC, description="Controller and its gains.")
    actuator: Actuator = Field(default_factory=Actuator, description="Wheel voltage limits (project's addition; none by default).")
    sensors: Sensors = Field(default_factory=Sensors, description="Measurement noise and encoders of sampled-data control (project's addition; ideal by default).")
    simulation: Simulation = Field(default_factory=Simulation, description="Integration settings.")
    output: Output = Field(default_factory=Output, description="Output settings.")
    metrics: Metrics = Field(default_factory=Metrics, description="Metric settings.")
    expect: Optional[Expect] = Field(None, description="Expected metrics for `wmrctl check` (run label: the scenario name).")

    @model_validator(mode="after")
    def _checks(self):
        if not NAME_RE.match(self.name) or self.name in {".", ".."}:
            raise ValueError(
                f"name {self.name!r} must be 1-80 letters, digits, '.', '_' or '-' and start with a letter or digit (it names the results folder)")
        ratio = self.output.sample_interval / self.simulation.dt
        if ratio < 1 - 1e-9 or abs(ratio - round(ratio)) > 1e-6 * ratio:
            raise CrossFieldError(self, "{output.sample_interval} must be a whole multiple of {simulation.dt}",
                                  {"output.sample_interval": self.output.sample_interval, "simulation.dt": self.simulation.dt})
        self._hardware_checks()
        self._k_bound_checks()
        if self.metrics.steady_state_start >= self.simulation.duration:
            raise CrossFieldError(self, "{metrics.steady_state_start} must be before the end of the run ({simulation.duration}); "
                                  "lower metrics.steady_state_start or lengthen simulation.duration",
                                  {"metrics.steady_state_start": self.metrics.steady_state_start,
                                   "simulation.duration": self.simulation.duration})
        last = (self.simulation.n_steps // self.sample_every) * self.sample_every * self.simulation.dt  # the last sample
        if self.output.sample_interval > self.simulation.duration:
            raise CrossFieldError(self, "{output.sample_interval} is longer than the run ({simulation.duration}): there would "
                                  "be one sample only; shorten output.sample_interval or lengthen simulation.duration",
                                  {"output.sample_interval": self.output.sample_interval, "simulation.duration": self.simulation.duration})
        if last < self.metrics.steady_state_start - 1e-12:
            raise CrossFieldError(self, f"{{metrics.steady_state_start}} is after the last sample (t = {last:g} s, every "
                                  "{output.sample_interval} s to the end of the run at {simulation.duration} s): the steady-state "
                                  "window would hold no sample; lower metrics.steady_state_start or output.sample_interval",
                                  {"metrics.steady_state_start": self.metrics.steady_state_start,
                                   "output.sample_interval": self.output.sample_interval, "simulation.duration": self.simulation.duration})
        return self

    def _preset_value(self, key: str, field: str):
        hw = HARDWARE.get(self.plant.preset)
        if hw is None:
            raise ValueError(f"{field} is 'preset', but preset {self.plant.preset} has no {key} (presets with hardware "
                             f"data: {', '.join(sorted(HARDWARE))})")
        return hw[key]

    def _hardware_checks(self):
        rate = self.rate_hz
        if rate is not None:
            n = 1.0 / (rate * self.simulation.dt)
            if n < 1 - 1e-9 or abs(n - round(n)) > 1e-6 * n:
                raise CrossFieldError(self, "{controller.rate_hz} Hz: its period 1/rate_hz must be a whole number of "
                                      "steps ({simulation.dt} s)", {"controller.rate_hz": rate, "simulation.dt": self.simulation.dt})
            if self.simulation.integrator != "rk4":
                raise ValueError("controller.rate_hz (sampled-data control) needs simulation.integrator: rk4")
        else:
            needs = []
            if self.sensors.noise.on:
                needs.append("sensors.noise")
            if self.sensors.encoders is not None:
                needs.append("sensors.encoders")
            if self.controller.delay_samples:
                needs.append("controller.delay_samples")
            if needs:
                raise ValueError(f"{needs[0]} needs controller.rate_hz: it acts at controller samples "
                                 f"(sampled-data control)")
        if self.actuator.u_max == "preset":
            self._preset_value("u_max", "actuator.u_max")
        if self.sensors.encoders is not None and self.sensors.encoders.ticks_per_rev == "preset":
            self._preset_value("ticks_per_rev", "sensors.encoders.ticks_per_rev")
        lim = self.u_limits
        if lim is not None and not (lim[0] < lim[1] and lim[2] < lim[3]):
            raise ValueError(f"actuator: empty voltage range {lim}")

    def _k_bound_checks(self):
        kp = getattr(self.controller, "k_projection", None)
        if kp is None:
            return
        lo, hi = self.k_bounds
        k = self.plant.k_nominal
        if hi > lo:
            return
        if kp.k_max is None:
            raise ValueError(f"controller.k_projection.k_max defaults to {hi:g} (50 x the nominal k {k:g}), not above "
                             f"k_min ({lo:g}); give k_max too")
        raise ValueError(f"controller.k_projection.k_min defaults to {lo:g} (the nominal k {k:g} / 20), not below "
                         f"k_max ({hi:g}); give k_min too")

    @property
    def k_bounds(self) -> tuple[float, float]:
        """``(k_min, k_max)`` of the k_hat safeguard, defaults resolved from the plant's
        nominal k (NNDSC controllers only)."""
        return self.controller.k_projection.bounds(self.plant.k_nominal)

    @property
    def rate_hz(self) -> Optional[float]:
        """Controller rate (Hz), 'preset' resolved; None: continuous control."""
        r = self.controller.rate_hz
        return float(self._preset_value("rate_hz", "controller.rate_hz")) if r == "preset" else r

    @property
    def ctrl_every(self) -> int:
        """RK4 steps per controller period; 0: continuous control."""
        r = self.rate_hz
        return 0 if r is None else int(round(1.0 / (r * self.simulation.dt)))

    @property
    def u_limits(self) -> Optional[tuple[float, float, float, float]]:
        """(u_r_min, u_r_max, u_l_min, u_l_max) at the plant input, or None."""
        hw = HARDWARE.get(self.plant.preset, {})
        return self.actuator.limits(hw.get("u_max"))

    @property
    def u_max(self) -> Optional[float]:
        """The voltage limit ``actuator.u_max`` (V), 'preset' resolved; None: no limit."""
        u = self.actuator.u_max
        return float(self._preset_value("u_max", "actuator.u_max")) if u == "preset" else u

    @property
    def encoder_ticks(self) -> int:
        """Encoder ticks per wheel revolution; 0: no encoders."""
        e = self.sensors.encoders
        if e is None:
            return 0
        return int(self._preset_value("ticks_per_rev", "sensors.encoders.ticks_per_rev")) if e.ticks_per_rev == "preset" \
            else e.ticks_per_rev

    @property
    def sample_every(self) -> int:
        return int(round(self.output.sample_interval / self.simulation.dt))

    @property
    def has_observer(self) -> bool:
        return self.controller.type.endswith("-obs")
