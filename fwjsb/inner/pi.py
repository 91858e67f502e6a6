"""A PI integrator with clamping anti-windup, shared by the inner loops."""

from __future__ import annotations


class Integrator:
    """Integral of an error, clamped to +-limit so that a saturated actuator cannot wind it up.

    With `active_band`, it integrates only while |error| is inside the band: the integral is there to
    trim out steady offsets (propeller torque, a slightly wrong model), not to act on large transients,
    where it would wind up and overshoot.
    """

    __slots__ = ("gain", "limit", "dt", "value", "band")

    def __init__(self, gain: float, limit: float, dt: float, active_band: float = float("inf")):
        self.gain = gain
        self.limit = limit
        self.dt = dt
        self.band = active_band
        self.value = 0.0

    def reset(self, value: float = 0.0) -> None:
        self.value = value

    def update(self, error: float) -> float:
        if error > self.band or error < -self.band:
            return self.value
        v = self.value + self.gain * error * self.dt
        lim = self.limit
        self.value = lim if v > lim else (-lim if v < -lim else v)
        return self.value


def clip(x: float, lo: float, hi: float) -> float:
    return lo if x < lo else (hi if x > hi else x)
