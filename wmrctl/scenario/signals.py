"""References v_d, phi_d and disturbances d."""
from __future__ import annotations

from typing import Annotated, Literal, Union

from pydantic import Field

from .strict import NonNeg, Strict


# --- references -------------------------------------------------------------------

class ConstantRef(Strict):
    type: Literal["constant"] = "constant"
    value: float = Field(description="Constant value.")


class StepRef(Strict):
    type: Literal["step"] = "step"
    initial: float = Field(0.0, description="Value before the step.")
    final: float = Field(description="Value after the step.")
    time: NonNeg = Field(0.0, description="Time of the step (s).")


class RampRef(Strict):
    type: Literal["ramp"] = "ramp"
    initial: float = Field(0.0, description="Value before the ramp starts.")
    slope: float = Field(description="Slope (unit/s).")
    start: NonNeg = Field(0.0, description="Time the ramp starts (s).")


class SineRef(Strict):
    type: Literal["sine"] = "sine"
    amplitude: float = Field(1.0, description="Amplitude.")
    omega: NonNeg = Field(1.0, description="Angular frequency (rad/s).")
    phase: float = Field(0.0, description="Phase (rad).")
    offset: float = Field(0.0, description="Offset added to the sine.")


Reference = Annotated[Union[ConstantRef, StepRef, RampRef, SineRef], Field(discriminator="type")]


class References(Strict):
    """Reference signals; the paper: v_d = 1 m/s, phi_d = sin t."""

    v: Reference = Field(default_factory=lambda: ConstantRef(value=1.0),
                         description="Velocity reference v_d (m/s).")
    phi: Reference = Field(default_factory=lambda: SineRef(),
                           description="Heading reference phi_d (rad).")


# --- disturbances -----------------------------------------------------------------

class Friction(Strict):
    """(51) F = Fc sgn(w) + B w, entering the heading channel of (3) as d = -F."""

    type: Literal["friction"] = "friction"
    Fc: float = Field(1.5, ge=0, le=1e6, description=(
        "Coulomb friction Fc (the paper: 1.5 'N'; used as it is in the x3 equation of (3), so in rad/s^2), "
        "not negative: friction opposes the motion, a negative Fc would feed energy in.  For the other sign of d see `enters_as`.  At most 1e6."))
    B: float = Field(0.8, ge=0, le=1e6, description=(
        "Viscous friction coefficient B (the paper: 0.8; rad/s^2 per unit of w), not negative for the same reason as Fc.  At most 1e6."))
    velocity: Literal["heading_rate", "linear"] = Field(
        "heading_rate", description="Velocity w the friction acts on: heading rate x3 (default; d lives in the heading channel, Remark 1) or linear velocity x1.")
    start: NonNeg = Field(0.0, description="Time the disturbance starts (s).")
    enters_as: Literal["-F", "+F"] = Field(
        "-F", description="How F enters the heading channel of (3): d = -F (default, the project's reading: friction "
                          "opposes the motion) or d = +F (the sign experiment of docs/paper.md, 'Sign of the friction').")


class StepDist(Strict):
    type: Literal["step"] = "step"
    amplitude: float = Field(description="Value of d after the start time (rad/s^2).")
    start: NonNeg = Field(0.0, description="Time the disturbance starts (s).")


class SineDist(Strict):
    type: Literal["sine"] = "sine"
    amplitude: float = Field(description="Amplitude (rad/s^2).")
    omega: NonNeg = Field(1.0, description="Angular frequency (rad/s).")
    phase: float = Field(0.0, description="Phase (rad).")
    offset: float = Field(0.0, description="Offset (rad/s^2).")
    start: NonNeg = Field(0.0, description="Time the disturbance starts (s).")


Disturbance = Annotated[Union[Friction, StepDist, SineDist], Field(discriminator="type")]
