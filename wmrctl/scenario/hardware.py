"""Robot hardware between controller and plant (project's addition, not in the paper):
actuator saturation and the sensors of sampled-data control."""
from __future__ import annotations

from typing import Annotated, Optional

from pydantic import Field, model_validator

from .strict import NonNeg, Pos, PresetOr, Strict

SEED_LIMIT = 2**53  # the seed travels in the float64 parameter vector


class WheelLimit(Strict):
    """Voltage range of one wheel (asymmetric limits)."""

    u_min: float = Field(description="Lowest voltage the wheel's driver applies (V).")
    u_max: float = Field(description="Highest voltage the wheel's driver applies (V).")

    @model_validator(mode="after")
    def _order(self):
        if not self.u_min < self.u_max:
            raise ValueError(f"u_min ({self.u_min}) must be below u_max ({self.u_max})")
        return self


class Actuator(Strict):
    """Saturation (A1) of the wheel voltages at the plant input; the controller computes
    the unsaturated values, the time series shows both (u_r_cmd, u_l_cmd and u_r, u_l)."""

    u_max: PresetOr[Pos, None] = Field(
        None, description="Voltage limit of both wheels (V), |u| <= u_max; 'preset': the robot preset's motor "
                          "voltage; null: no limit (the paper).")
    u_min: Optional[float] = Field(None, description="Lower limit of both wheels (V); null: -u_max (symmetric).")
    right: Optional[WheelLimit] = Field(None, description="Limits of the right wheel, overriding u_max/u_min.")
    left: Optional[WheelLimit] = Field(None, description="Limits of the left wheel, overriding u_max/u_min.")
    freeze_adaptation: bool = Field(
        False, description="Hold theta1_hat, theta2_hat and k_hat while a wheel saturates (anti-windup (A2)).")

    @model_validator(mode="after")
    def _consistent(self):
        if self.u_min is not None and self.u_max is None:
            raise ValueError("u_min needs u_max")
        if self.u_min is not None and isinstance(self.u_max, float) and not self.u_min < self.u_max:
            raise ValueError(f"u_min ({self.u_min}) must be below u_max ({self.u_max})")
        if self.freeze_adaptation and self.u_max is None and self.right is None and self.left is None:
            raise ValueError("freeze_adaptation needs a voltage limit (u_max, right or left)")
        return self

    def limits(self, preset_u_max: Optional[float]) -> Optional[tuple[float, float, float, float]]:
        """(u_r_min, u_r_max, u_l_min, u_l_max), or None without any limit."""
        if self.u_max is None and self.right is None and self.left is None:
            return None
        inf = float("inf")
        hi = preset_u_max if self.u_max == "preset" else self.u_max
        lo = self.u_min if self.u_min is not None else (-hi if hi is not None else None)
        both = (-inf if lo is None else lo, inf if hi is None else hi)
        r = (self.right.u_min, self.right.u_max) if self.right else both
        left = (self.left.u_min, self.left.u_max) if self.left else both
        return r[0], r[1], left[0], left[1]


class Noise(Strict):
    """Gaussian noise (S1) on the measured signals, drawn at the controller rate."""

    v: NonNeg = Field(0.0, description="Standard deviation of the noise on the measured v (m/s).")
    phi: NonNeg = Field(0.0, description="Standard deviation of the noise on the measured phi (rad).")
    omega: NonNeg = Field(0.0, description="Standard deviation of the noise on the measured omega (rad/s).")
    seed: Annotated[int, Field(ge=0, lt=SEED_LIMIT)] = Field(
        0, description="Seed of the counter-based generator: the same seed gives the same noise in any batch or worker.")

    @property
    def on(self) -> bool:
        return self.v > 0 or self.phi > 0 or self.omega > 0


class Encoders(Strict):
    """Wheel encoders (S3): v and omega from quantised wheel angles by backward differences."""

    ticks_per_rev: PresetOr[Annotated[int, Field(ge=1, le=10**9)]] = Field(
        "preset", description="Encoder counts per wheel revolution; 'preset': the robot preset's encoders.")


class Sensors(Strict):
    """What the sampled-data controller measures (needs controller.rate_hz)."""

    noise: Noise = Field(default_factory=Noise, description="Gaussian measurement noise (S1).")
    encoders: Optional[Encoders] = Field(None, description="Wheel encoders (S3) for v and omega; null: v, omega measured directly.")
