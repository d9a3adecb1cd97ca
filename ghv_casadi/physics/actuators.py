"""Control-surface actuators: position limits, rate limits and a first-order lag.

An actuator's position ``d`` is a state of the simulation, driven by its command ``c``::

    d_dot = clip((clip(c, lower, upper) - d) / time_constant, -rate_limit, +rate_limit)

so the surface follows a first-order lag towards the position-limited command and never moves
faster than its rate limit.  A vehicle names its actuators (``Vehicle.actuators``); the simulation
puts one in each control channel it lists.
"""
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import GHVInputError


@dataclass(frozen=True)
class Actuator:
    """One actuator.

    Attributes
    ----------
    control : str
        The model control it moves.
    lower, upper : float
        Position limits, in the control's unit (rad for a surface).
    rate_limit : float
        Rate limit [unit/s] (rad/s for a surface); ``inf`` for none.
    time_constant_s : float
        First-order lag time constant [s]; > 0.
    source : str
        Where the values come from.
    """

    control: str
    lower: float
    upper: float
    rate_limit: float
    time_constant_s: float
    source: str = ""

    def __post_init__(self):
        if not (np.isfinite(self.lower) and np.isfinite(self.upper) and self.lower < self.upper):
            raise GHVInputError(f"actuator {self.control}: limits must be finite with lower < upper, "
                                f"got {self.lower}, {self.upper}")
        if not (self.rate_limit > 0):
            raise GHVInputError(f"actuator {self.control}: rate_limit must be > 0, got {self.rate_limit}")
        if not (np.isfinite(self.time_constant_s) and self.time_constant_s > 0):
            raise GHVInputError(f"actuator {self.control}: time_constant_s must be > 0, got {self.time_constant_s}")

    def derivative(self, position, command):
        """d_dot as a CasADi expression of the position and the command."""
        target = ca.fmin(ca.fmax(command, self.lower), self.upper)
        rate = (target - position) / self.time_constant_s
        if np.isfinite(self.rate_limit):
            rate = ca.fmin(ca.fmax(rate, -self.rate_limit), self.rate_limit)
        return rate

    def as_dict(self):
        return {"control": self.control, "lower": self.lower, "upper": self.upper, "rate_limit": self.rate_limit,
                "time_constant_s": self.time_constant_s, "source": self.source}
