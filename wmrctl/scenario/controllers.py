"""Controller blocks: DSC (50), NNDSC (49), the observer (19)-(22) and their parts, and
the registry of controllers (:func:`register`): each id with its parameter model, its
states by name with their initial values and its compiled law (docs/controllers.md)."""
from __future__ import annotations

import hashlib
import inspect
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal, Optional, Union
from collections.abc import Callable

from pydantic import Field, model_validator

from .strict import NonNeg, Pos, PresetOr, Strict


EXP_RANGE = 708.0  # -ln of the smallest normal double (2.2e-308), rounded down

# --- controllers ------------------------------------------------------------------


class Observer(Strict):
    """Nonlinear disturbance observer (19) and compensation (20)-(22)."""

    c1: Pos = Field(20.0, le=1e6, description="Observer gain c1 (the paper: 20); at most 1e6.")
    c2: Pos = Field(20.0, le=1e6, description=(
        "Observer gain c2 (the paper: 20); the estimation error decays at rate c2; at most 1e6 1/s: "
        "faster than any drive, RK4 would need dt below 2.8e-6 s."))
    d_hat0: float = Field(0.0, description="Initial estimate d_hat(0); Z(0) = d_hat0 - c1 x2(0) - c2 x3(0).")
    compensation_k: Literal["nominal", "k_hat"] = Field(
        "nominal", description="k used in u_D = -d_hat/(2 b2 k) (21): the nominal k, or k_hat (NNDSC only).")


class Rbf(Strict):
    """RBF networks (7), (8); centres uniform over [centre_min, centre_max]."""

    nodes: Annotated[int, Field(ge=1, le=201)] = Field(11, description="Number of nodes l per network (the paper does not say; 11).")
    centre_min: float = Field(-5.0, ge=-1e6, le=1e6, description="Lowest centre (the paper: -5); within +-1e6.")
    centre_max: float = Field(5.0, ge=-1e6, le=1e6, description="Highest centre (the paper: 5); within +-1e6.")
    sigma: Pos = Field(1.5, le=1e6, description=(
        "Width sigma (the paper: 1.5); at least (centre_max - centre_min)/sqrt(708), so that exp(-(z "
        "- mu)^2/sigma^2) of (8) stays a representable (normal) number over the whole centre range, "
        "and at most 1e6."))

    @model_validator(mode="after")
    def _range(self):
        if self.centre_max < self.centre_min:
            raise ValueError("centre_max must not be below centre_min")
        if self.nodes > 1 and self.centre_max == self.centre_min:
            raise ValueError(f"centre_max must be above centre_min for {self.nodes} nodes (their spacing would be 0)")
        low = max((self.centre_max - self.centre_min) / math.sqrt(EXP_RANGE), 1e-150)
        if self.sigma < low:
            raise ValueError(f"sigma ({self.sigma:g}) must be at least {low:.3g} = (centre_max - centre_min)/sqrt({EXP_RANGE:g}): "
                             "a narrower Gaussian of (8) underflows to 0 across the centre range")
        return self


K_MIN_DIVISOR = 20.0    # default k_min = nominal k / 20 (0.1 on lab-10kg, k = 2)
K_MAX_FACTOR = 50.0     # default k_max = 50 x nominal k (100 on lab-10kg)


class KProjection(Strict):
    r"""Project's safeguard, not in the paper: keep k_hat in [k_min, k_max] ((P1) the rate is
    projected at the bounds, (P2) the state is clamped after every step).  On by default:
    under the printed law (26) every 600-s run collapses or diverges (docs/paper.md).

    The default bounds follow the plant's nominal k, which is all the controller knows of
    the drive gain: :math:`k_{\min} = k/20`, :math:`k_{\max} = 50\,k` (0.1 and 100 on
    lab-10kg, 0.078 and 78 on pioneer-3dx, 0.0063 and 6.3 on turtlebot3-burger)."""

    enabled: bool = Field(True, description="Project k_hat onto [k_min, k_max] (on by default; false: the printed law (26), "
                                            "as configs/paper/ pins it).")
    k_min: Optional[Pos] = Field(None, description="Lower bound for k_hat (N m/V); below k_max. null: the plant's nominal "
                                                   "k / 20 (0.1 on lab-10kg, k = 2).")
    k_max: Optional[Pos] = Field(None, description="Upper bound for k_hat (N m/V). null: 50 x the plant's nominal k "
                                                   "(100 on lab-10kg).")

    @model_validator(mode="after")
    def _bounds(self):
        if self.k_min is not None and self.k_max is not None and self.k_max <= self.k_min:
            raise ValueError(f"k_max ({self.k_max}) must be above k_min ({self.k_min})")
        return self

    def bounds(self, k_nominal: float) -> tuple[float, float]:
        """``(k_min, k_max)``: the given bounds, or the defaults of the plant's nominal k."""
        lo = k_nominal / K_MIN_DIVISOR if self.k_min is None else self.k_min
        hi = k_nominal * K_MAX_FACTOR if self.k_max is None else self.k_max
        return lo, hi


RateHz = PresetOr[Pos, None]
RATE_DESCRIPTION = ("Controller rate (Hz) of sampled-data control (project's addition): the controller, its filter, "
                    "the RBF adaptation and the observer run every 1/rate_hz s, their outputs held between samples "
                    "(zero-order hold), the plant stays RK4 at dt, which must divide the period; 'preset': the "
                    "robot preset's typical rate; null: continuous control, as in the paper.")
DELAY_DESCRIPTION = ("Input delay in whole controller samples (project's addition): the command computed at sample k "
                     "reaches the motors at sample k + delay_samples (0 V before the first arrives); needs rate_hz.")


class DSC(Strict):
    """Conventional DSC (34), (28), (29), (35); gains (50)."""

    type: Literal["dsc"] = "dsc"
    k1: Pos = Field(4.0, le=1e6, description="Velocity gain k1 (50); at most 1e6 1/s: faster than any drive, RK4 would need dt below 2.8e-6 s.")
    k2: Pos = Field(4.0, le=1e6, description="Heading gain k2 (50); at most 1e6 1/s: faster than any drive, RK4 would need dt below 2.8e-6 s.")
    k3: Pos = Field(12.0, le=1e6, description="Heading-rate gain k3 (50); at most 1e6 1/s: faster than any drive, RK4 would need dt below 2.8e-6 s.")
    tau: Pos = Field(0.01, ge=1e-6, le=1e3, description="Filter time constant tau (s) (50); 1e-6 to 1e3 (the filter (29) is a rate 1/tau).")
    rate_hz: RateHz = Field(None, description=RATE_DESCRIPTION)
    delay_samples: Annotated[int, Field(ge=0, le=1000)] = Field(0, description=DELAY_DESCRIPTION)


class DSCObs(DSC):
    """Conventional DSC plus the observer (19) and compensation (20)-(22) (project's addition)."""

    type: Literal["dsc-obs"] = "dsc-obs"
    observer: Observer = Field(default_factory=Observer, description="Disturbance observer.")


class NNDSC(Strict):
    """RBF neural-network DSC (25), (26), (28), (29), (32), (33); gains (49)."""

    type: Literal["nndsc"] = "nndsc"
    k1: Pos = Field(20.0, le=1e6, description="Velocity gain k1 (49); at most 1e6 1/s: faster than any drive, RK4 would need dt below 2.8e-6 s.")
    k2: Pos = Field(20.0, le=1e6, description="Heading gain k2 (49); at most 1e6 1/s: faster than any drive, RK4 would need dt below 2.8e-6 s.")
    k3: Pos = Field(20.0, le=1e6, description="Heading-rate gain k3 (49); at most 1e6 1/s: faster than any drive, RK4 would need dt below 2.8e-6 s.")
    tau: Pos = Field(0.01, ge=1e-6, le=1e3, description="Filter time constant tau (s) (49); 1e-6 to 1e3 (the filter (29) is a rate 1/tau).")
    rate_hz: RateHz = Field(None, description=RATE_DESCRIPTION)
    delay_samples: Annotated[int, Field(ge=0, le=1000)] = Field(0, description=DELAY_DESCRIPTION)
    m1: NonNeg = Field(0.06, le=1e3, description="sigma-modification m1 of theta1_hat (49); at most 1e3.")
    m2: NonNeg = Field(0.06, le=1e3, description="sigma-modification m2 of theta2_hat (49); at most 1e3.")
    m3: NonNeg = Field(0.05, le=1e3, description="sigma-modification m3 of k_hat (49); at most 1e3.")
    eta1: Pos = Field(1.8, le=1e6, description="Adaptation rate eta1 (49); at most 1e6.")
    eta2: Pos = Field(1.8, le=1e6, description="Adaptation rate eta2 (49); at most 1e6.")
    eta3: Pos = Field(1.2, le=1e6, description="Adaptation rate eta3 (49); at most 1e6.")
    eps: Pos = Field(0.01, ge=1e-12, le=1e6, description=(
        "epsilon in k_hat/(k_hat^2 + eps) (49); at least 1e-12, which bounds that factor by 1/(2 "
        "sqrt(eps)) = 5e5 when k_hat crosses 0."))
    rbf: Rbf = Field(default_factory=Rbf, description="RBF networks.")
    theta1_hat0: float = Field(0.0, description="Initial value of every entry of theta1_hat.")
    theta2_hat0: float = Field(0.0, description="Initial value of every entry of theta2_hat.")
    k_hat0: Optional[float] = Field(None, description="Initial k_hat; null means the nominal k (k_hat(0) = 0 would make u1 = 0 for ever).")
    k_projection: KProjection = Field(default_factory=KProjection, description="Project's k_hat safeguard.")


class NNDSCObs(NNDSC):
    """NNDSC plus the observer (19) and compensation (20)-(22): the paper's proposal."""

    type: Literal["nndsc-obs"] = "nndsc-obs"
    observer: Observer = Field(default_factory=Observer, description="Disturbance observer.")


# --- the registry -------------------------------------------------------------------

# fields of every controller model that the engine reads, not the law
ENGINE_FIELDS = ("type", "rate_hz", "delay_samples", "observer")


def _field_params(ct, sc) -> list[float]:
    """The law's ``p`` by default: the model's fields in order, without ENGINE_FIELDS."""
    return [float(getattr(ct, f)) for f in type(ct).model_fields if f not in ENGINE_FIELDS]


@dataclass(frozen=True)
class ControllerSpec:
    """One registered controller (docs/controllers.md).

    ``states(ct, sc)`` gives the initial value of each state by name, a float or a list of
    floats (a vector state, recorded as its norm ``<name>_norm`` where the time series has
    one); ``params(ct, sc)`` the law's ``p``.  ``init(x, r, m, s, p)`` (compiled, optional)
    completes the initial states at t = 0; ``project(s, p)`` (compiled, optional) is applied
    to the states after every step; ``filter`` names a state and the parameter of its time
    constant, a first-order filter the sampled-data loop steps exactly; ``adaptive`` the
    states the actuator's freeze_adaptation holds (contiguous in ``states``); ``rates(ct, sc)``
    the rates (1/s) its gains set, by the field that sets each (``controller.`` first),
    for the step-size and controller-rate warnings (none: DSC's and NNDSC's own)."""

    id: str
    model: type
    law: Any
    states: Callable[[Any, Any], dict]
    params: Callable[[Any, Any], list] = _field_params
    init: Any = None
    project: Any = None
    filter: Optional[tuple[str, str]] = None
    adaptive: tuple[str, ...] = ()
    observer: bool = False
    rates: Optional[Callable[[Any, Any], dict]] = None
    source: str = ""
    code: int = field(default=0, compare=False)

    def state_sizes(self, ct, sc) -> dict[str, int]:
        return {k: (len(v) if isinstance(v, (list, tuple)) else 1) for k, v in self.states(ct, sc).items()}


REGISTRY: dict[str, ControllerSpec] = {}
BY_CODE: dict[int, ControllerSpec] = {}
LAWS: dict[int, Any] = {}       # code -> law, read when a kernel is compiled
PROJECTS: dict[int, Any] = {}   # code -> project(s, p)


def load(ref):
    """A law given as ``"module:name"`` (imported now), or the object itself."""
    if not isinstance(ref, str):
        return ref
    import importlib

    module, _, name = ref.partition(":")
    return getattr(importlib.import_module(module), name)


def _source(ref) -> bytes:
    """The source of the file that defines ``ref`` (found without importing a module named)."""
    if isinstance(ref, str):
        import importlib.util

        return Path(importlib.util.find_spec(ref.partition(":")[0]).origin).read_bytes()
    return Path(inspect.getsourcefile(getattr(ref, "py_func", ref))).read_bytes()


def _where(ref) -> str:
    """The module and name of a law (a cached kernel refers to it by them); a built-in's
    without the package's own name, which its plain-Python copy renames."""
    if isinstance(ref, str):
        return ref.partition(".")[2]
    f = getattr(ref, "py_func", ref)
    return f"{f.__module__}:{f.__qualname__}"


def _code(law, base: str) -> tuple[int, str]:
    """A controller's code: 48 bits of the sha256 of its id, the module and name of its
    law and the source of the law's file, so that a kernel compiled for one is never
    taken for another's."""
    h = hashlib.sha256(base.encode() + b"\0" + _where(law).encode() + b"\0" + _source(law)).hexdigest()
    return int(h[:12], 16), h[:16]


def register(spec: ControllerSpec) -> ControllerSpec:
    """Add ``spec`` to the registry (its code computed here); an id given twice is refused.
    Its law, ``init`` and ``project`` may be ``"module:name"`` strings, imported when a
    kernel is first built (:func:`compiled`), so that reading a scenario imports no numba."""
    if spec.id in REGISTRY:
        raise ValueError(f"controller id {spec.id!r} is registered twice")
    base = spec.id[:-4] if spec.observer else spec.id
    code, src = _code(spec.law, base)
    spec = ControllerSpec(**{**spec.__dict__, "code": code, "source": src})
    REGISTRY[spec.id] = spec
    BY_CODE.setdefault(code, spec)
    CONTROLLER_MODELS[spec.id] = spec.model
    if "Controller" in globals():  # a plug-in, after the built-ins
        _refresh()
    return spec


def _refresh() -> None:
    """The controller union and the tuple of ids, where every module holds them, and the
    scenario model, after a controller was registered."""
    import sys

    types = tuple(CONTROLLER_MODELS)
    union = Annotated[Union[tuple(CONTROLLER_MODELS.values())], Field(discriminator="type")]
    pkg = __name__.split(".")[0] + "."
    for name, module in list(sys.modules.items()):
        if name.startswith(pkg) and getattr(module, "CONTROLLER_TYPES", None) is not None:
            module.CONTROLLER_TYPES = types
        if name.startswith(pkg) and getattr(module, "Controller", None) is not None:
            module.Controller = union
    schema = sys.modules.get(pkg + "scenario.schema")
    if getattr(schema, "Scenario", None) is not None:  # not while schema itself is imported
        schema.Scenario.model_fields["controller"].annotation = union
        schema.Scenario.model_rebuild(force=True)


def compiled(ctrl) -> ControllerSpec:
    """The spec of ``ctrl`` with its law, ``init`` and ``project`` imported, and the law
    (and projection) entered in LAWS (PROJECTS) for the kernels to find by code."""
    spec = spec_of(ctrl)
    if spec.code not in LAWS:
        LAWS[spec.code] = load(spec.law)
        if spec.project is not None:
            PROJECTS[spec.code] = load(spec.project)
    return ControllerSpec(**{**spec.__dict__, "law": LAWS[spec.code], "project": PROJECTS.get(spec.code),
                             "init": load(spec.init)})


def spec_of(ctrl) -> ControllerSpec:
    """The spec of a controller id, code or model instance."""
    if isinstance(ctrl, str):
        return REGISTRY[ctrl]
    if isinstance(ctrl, (int, float)):
        return BY_CODE[int(ctrl)]
    return REGISTRY[ctrl.type]


def _dsc_states(ct, sc) -> dict:
    return {"alpha_f": 0.0}


def _nndsc_states(ct, sc) -> dict:
    k_hat0 = sc.plant.k_nominal if ct.k_hat0 is None else ct.k_hat0
    if ct.k_projection.enabled:  # (P2) the state starts inside [k_min, k_max]
        lo, hi = sc.k_bounds
        k_hat0 = min(max(k_hat0, lo), hi)
    n = ct.rbf.nodes
    return {"alpha_f": 0.0, "k_hat": k_hat0, "theta1_hat": [ct.theta1_hat0] * n, "theta2_hat": [ct.theta2_hat0] * n}


def rbf_constants(r) -> tuple[float, float, float, float]:
    """First centre, spacing, 1/sigma^2 and the recurrence factor exp(-2 h^2/sigma^2)."""
    mu0 = r.centre_min if r.nodes > 1 else 0.5 * (r.centre_min + r.centre_max)
    h = (r.centre_max - r.centre_min) / (r.nodes - 1) if r.nodes > 1 else 0.0
    inv = 1.0 / (r.sigma * r.sigma)
    return mu0, h, inv, math.exp(-2.0 * h * h * inv)


def _nndsc_params(ct, sc) -> list[float]:
    lo, hi = sc.k_bounds if ct.k_projection.enabled else (0.0, 0.0)
    return [ct.k1, ct.k2, ct.k3, ct.tau, ct.m1, ct.m2, ct.m3, ct.eta1, ct.eta2, ct.eta3, ct.eps,
            *rbf_constants(ct.rbf), 1.0 if ct.k_projection.enabled else 0.0, lo, hi]


CONTROLLER_MODELS: dict[str, type] = {}


def _builtins() -> None:
    law = (__name__.split(".")[0] + ".physics.controllers.{}:{}").format  # this copy's package
    for model, obs in ((DSC, False), (DSCObs, True)):
        register(ControllerSpec(id=model.model_fields["type"].default, model=model, law=law("dsc", "law"),
                                states=_dsc_states, init=law("common", "init_filter"), filter=("alpha_f", "tau"),
                                observer=obs))
    for model, obs in ((NNDSC, False), (NNDSCObs, True)):
        register(ControllerSpec(id=model.model_fields["type"].default, model=model, law=law("nndsc", "law"),
                                states=_nndsc_states, params=_nndsc_params, init=law("common", "init_filter"),
                                project=law("nndsc", "project"), filter=("alpha_f", "tau"),
                                adaptive=("k_hat", "theta1_hat", "theta2_hat"), observer=obs))


_builtins()
CONTROLLER_TYPES = tuple(CONTROLLER_MODELS)
Controller = Annotated[Union[tuple(CONTROLLER_MODELS.values())], Field(discriminator="type")]
