"""Parameters of the baseline laws of ``wmrctl/physics/controllers/`` (pid.py, smc.py,
backstepping.py), each packed into the law's ``p`` in field order (without ``type``,
``rate_hz``, ``delay_samples``), and their registration.  Defaults: the design for the
lab-10kg robot of docs/baselines.md."""
from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from .controllers import DELAY_DESCRIPTION, RATE_DESCRIPTION, ControllerSpec, RateHz, register
from .strict import Pos, Strict

RATE = "at most 1e6 1/s: faster than any drive, RK4 would need dt below 2.8e-6 s"


class PID(Strict):
    """PI on v, PID on phi with the decoupling (4), back-calculation anti-windup (Åström & Murray, ch. 11)."""

    type: Literal["pid"] = "pid"

    kp_v: Pos = Field(1.78, le=1e6, description=(
        "Proportional gain of the velocity PI (V per m/s); the default places the nominal loop at wn = 4 rad/s, "
        "zeta = 0.707 (docs/baselines.md).  At most 1e6."))
    ki_v: Pos = Field(5.6, le=1e6, description="Integral gain of the velocity PI (V per m); the same design.  At most 1e6.")
    kp_phi: Pos = Field(34.6, le=1e6, description=(
        "Proportional gain of the heading PID (V per rad); the defaults of kp_phi, ki_phi, kd_phi and tf place the "
        "nominal loop's four poles at -8, -8 (0.707 +- 0.707j) and -80 rad/s (docs/baselines.md).  At most 1e6."))
    ki_phi: Pos = Field(114.0, le=1e6, description="Integral gain of the heading PID (V per rad s); the same design.  At most 1e6.")
    kd_phi: Pos = Field(4.32, le=1e6, description="Derivative gain of the heading PID (V per rad/s); the same design.  At most 1e6.")
    tf: Pos = Field(0.0101, ge=1e-6, le=1e3, description=(
        "Time constant of the first-order filter of the derivative term (s) (Åström & Murray, ch. 11); the same design.  "
        "1e-6 to 1e3."))
    u_max: Pos = Field(12.0, le=1e6, description=(
        "Wheel voltage limit the law clips to and its anti-windup tracks (V); 12 V, the Pioneer-3DX driver's "
        "(the lab-10kg preset gives none).  Set it to the robot loop's limit.  At most 1e6."))
    rate_hz: RateHz = Field(None, description=RATE_DESCRIPTION)
    delay_samples: Annotated[int, Field(ge=0, le=1000)] = Field(0, description=DELAY_DESCRIPTION)


class SMC(Strict):
    """Boundary-layer sliding-mode control on the nominal model (Slotine & Li, ch. 7)."""

    type: Literal["smc"] = "smc"

    K1: Pos = Field(2.0, le=1e6, description=(
        "Switching gain of the velocity surface s1 = v - v_d (m/s^2); above the model error of a c three times "
        "nominal at 1 m/s (docs/baselines.md).  At most 1e6."))
    Phi1: Pos = Field(0.05, le=1e6, description=(
        "Boundary-layer width of s1 (m/s); K1/Phi1 = 40 1/s, the linear rate inside the layer.  At most 1e6."))
    lam: Pos = Field(10.0, le=1e6, description=(
        f"Slope lambda of the heading surface s2 = (omega - phi_d') + lambda (phi - phi_d) (1/s); {RATE}."))
    K2: Pos = Field(4.6, le=1e6, description=(
        "Switching gain of s2 (rad/s^2): twice the bound 2.3 of the friction (51) at |omega| <= 1 rad/s "
        "(docs/baselines.md).  At most 1e6."))
    Phi2: Pos = Field(0.115, le=1e6, description=(
        "Boundary-layer width of s2 (rad/s); K2/Phi2 = 40 1/s, the linear rate inside the layer.  At most 1e6."))
    rate_hz: RateHz = Field(None, description=RATE_DESCRIPTION)
    delay_samples: Annotated[int, Field(ge=0, le=1000)] = Field(0, description=DELAY_DESCRIPTION)


class Backstepping(Strict):
    """Integrator backstepping without the filter (29) (Krstić, Kanellakopoulos & Kokotović, ch. 2; Khalil, 14.3)."""

    type: Literal["backstepping"] = "backstepping"

    k1: Pos = Field(4.0, le=1e6, description=f"Velocity gain k1, DSC's (50); {RATE}.")
    k2: Pos = Field(4.0, le=1e6, description=f"Heading gain k2, DSC's (50); {RATE}.")
    k3: Pos = Field(12.0, le=1e6, description=f"Heading-rate gain k3, DSC's (50); {RATE}.")
    rate_hz: RateHz = Field(None, description=RATE_DESCRIPTION)
    delay_samples: Annotated[int, Field(ge=0, le=1000)] = Field(0, description=DELAY_DESCRIPTION)


def _pid_rates(ct: PID, sc) -> dict[str, float]:
    return {"controller.tf (its inverse: the derivative filter)": 1.0 / ct.tf,
            "controller.ki_phi/kp_phi (the heading integral)": ct.ki_phi / ct.kp_phi}


def _smc_rates(ct: SMC, sc) -> dict[str, float]:
    return {"controller.K1/Phi1 (inside the velocity layer)": ct.K1 / ct.Phi1,
            "controller.K2/Phi2 (inside the heading layer)": ct.K2 / ct.Phi2, "controller.lam": ct.lam}


def _backstepping_rates(ct: Backstepping, sc) -> dict[str, float]:
    return {"controller.k1": ct.k1, "controller.k2": ct.k2, "controller.k3": ct.k3}


PACKAGE = __name__.split(".")[0]


def _states(module: str):
    """The module's STATES (read when a run is packed, which imports the law anyway)."""
    def states(ct, sc) -> dict:
        import importlib

        return dict(importlib.import_module(f"{PACKAGE}.physics.controllers.{module}").STATES)
    return states


def _register() -> None:
    for model, rates in ((PID, _pid_rates), (SMC, _smc_rates), (Backstepping, _backstepping_rates)):
        cid = model.model_fields["type"].default
        register(ControllerSpec(id=cid, model=model, law=f"{PACKAGE}.physics.controllers.{cid}:law",
                                states=_states(cid), rates=rates))


_register()
