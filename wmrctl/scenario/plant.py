"""The robot: physical parameters of (1), named presets, the initial state."""
from __future__ import annotations

from typing import Literal, Optional

from pydantic import Field, model_validator

from .strict import Pos, Strict


# --- plant ------------------------------------------------------------------------

PRESETS: dict[str, dict[str, float]] = {
    # Used by the independent simulation of the project's reading notes of the paper (not
    # shipped); the printed NNDSC
    # works with it and lands close to the paper's numbers.  Not from the paper.
    "lab-10kg": {"M": 10.0, "r": 0.05, "Iw": 0.005, "Iv": 2.5, "L": 0.25, "k": 2.0, "c": 0.01},
    # A Pioneer-3DX-like 9 kg robot (docs/robots.md): the printed NNDSC diverges on it
    # (k_hat collapse) unless the k_hat projection is switched on.
    "pioneer-3dx": {"M": 9.0, "r": 0.0975, "Iw": 0.005, "Iv": 0.264, "L": 0.1655, "k": 1.56, "c": 1.4},
    # ROBOTIS TurtleBot3 Burger with two Dynamixel XL430-W250 (docs/robots.md: every value
    # and its source; Iw, Iv are estimates).  k = stall torque / voltage = 1.4 N*m / 11.1 V,
    # c = stall torque / no-load speed = 1.4 N*m / (57 rpm) of the XL430-W250 datasheet.
    "turtlebot3-burger": {"M": 1.0, "r": 0.033, "Iw": 2.0e-5, "Iv": 0.003, "L": 0.080,
                          "k": 0.12613, "c": 0.23454},
}
DEFAULT_PRESET = "lab-10kg"

# Hardware of the real robots (docs/robots.md): motor voltage limit (V), typical controller
# rate (Hz), encoder ticks per wheel revolution.  Used where a scenario says "preset".
HARDWARE: dict[str, dict[str, float]] = {
    "pioneer-3dx": {"u_max": 12.0, "rate_hz": 100.0, "ticks_per_rev": 76600},
    "turtlebot3-burger": {"u_max": 11.1, "rate_hz": 100.0, "ticks_per_rev": 4096},
}


class Motor(Strict):
    """Drive gain from the motor, (1): k = i * km / Ra."""

    i: Pos = Field(le=1e4, description="Transmission ratio of the reducer (-); at most 1e4 (the largest gearboxes).")
    km: Pos = Field(le=1e3, description="Electromagnetic torque constant of the motor (N*m/A); at most 1e3.")
    Ra: Pos = Field(ge=1e-6, le=1e6, description="Armature resistance of the motor (ohm); 1e-6 to 1e6 (k = i*km/Ra stays finite).")


class Plant(Strict):
    """Physical parameters of (1).  Unset values come from ``preset``."""

    preset: Literal[tuple(PRESETS)] = Field(
        DEFAULT_PRESET, description="Named parameter set that fills every value not given here.")
    M: Pos = Field(None, ge=1e-3, le=1e5, description=(
        "Mass of the robot (kg); 1e-3 to 1e5 (a gram-scale robot to a 100-tonne vehicle: outside, "
        "(2) is not a wheeled robot)."))
    r: Pos = Field(None, ge=1e-4, le=10.0, description="Wheel radius (m); 1e-4 to 10 (keeps M*r^2 + 2*Iw of (2) a representable, non-zero number).")
    Iw: Pos = Field(None, le=1e6, description="Moment of inertia of one wheel (kg*m^2); at most 1e6.")
    Iv: Pos = Field(None, le=1e8, description=(
        "Moment of inertia of the body about its centre of gravity (kg*m^2); at most 1e8 (a "
        "100-tonne vehicle 100 m long)."))
    L: Pos = Field(None, ge=1e-4, le=100.0, description="Half the distance between the wheels (m); 1e-4 to 100.")
    k: Optional[Pos] = Field(None, ge=1e-6, le=1e6, description=(
        "Nominal drive gain k (N*m/V), 1e-6 to 1e6 (the control u ~ 1/k of (25), (34) stays "
        "representable); or give `motor`."))
    motor: Optional[Motor] = Field(None, description="Motor data giving k = i*km/Ra (instead of k).")
    c: Pos = Field(None, le=1e6, description="Nominal viscous friction factor of wheel and ground c (N*m*s); at most 1e6.")
    k_scale: Pos = Field(1.0, ge=1e-3, le=1e3, description=(
        "True k = k_scale * nominal k (the paper's 5.2: 0.5 to 3); controllers know only the nominal "
        "k.  1e-3 to 1e3: a plant 1000 times off its model."))
    c_scale: Pos = Field(1.0, ge=1e-3, le=1e3, description=(
        "True c = c_scale * nominal c (the paper's 5.2: 0.5 to 3); controllers know only the nominal "
        "c.  1e-3 to 1e3."))

    @model_validator(mode="before")
    @classmethod
    def _fill_from_preset(cls, data):
        if not isinstance(data, dict):
            return data
        name = data.get("preset", DEFAULT_PRESET)
        # an unknown preset is reported on its own; fill from the default meanwhile
        base = PRESETS.get(name, PRESETS[DEFAULT_PRESET]) if isinstance(name, str) else PRESETS[DEFAULT_PRESET]
        out = dict(data)
        for key, value in base.items():
            if key == "k" and out.get("motor") is not None:
                continue
            out.setdefault(key, value)
        return out

    @model_validator(mode="after")
    def _k_once(self):
        if self.motor is not None and self.k is not None:
            raise ValueError("give either k or motor, not both")
        if self.motor is not None and not 1e-6 <= self.k_nominal <= 1e6:
            raise ValueError(f"motor gives k = i*km/Ra = {self.k_nominal:g}, outside 1e-6 to 1e6 N*m/V "
                             "(the range of plant.k)")
        import math

        from ..physics.coefficients import coefficients

        try:
            co = coefficients(self.M, self.r, self.Iw, self.Iv, self.L)       # (2)
            finite = all(math.isfinite(v) and v != 0 for v in (co.a1, co.b1, co.a2, co.b2))
        except (OverflowError, ZeroDivisionError):
            finite = False
        if not finite:
            raise ValueError("M, r, Iw, Iv and L give coefficients of (2) that are 0 or not finite")
        return self

    @property
    def k_nominal(self) -> float:
        if self.motor is not None:
            return self.motor.i * self.motor.km / self.motor.Ra
        return float(self.k)


class InitialState(Strict):
    """Initial plant state; the paper's 5: x1 = x2 = x3 = 0.2."""

    v: float = Field(0.2, description="Initial linear velocity x1 (m/s).")
    phi: float = Field(0.2, description="Initial heading x2 (rad).")
    omega: float = Field(0.2, description="Initial heading rate x3 (rad/s).")
    x: float = Field(0.0, description="Initial position x (m).")
    y: float = Field(0.0, description="Initial position y (m).")
