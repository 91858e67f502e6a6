"""Throttle from a thrust command: invert the motor/propeller model, then correct on measured thrust.

The feed-forward is the steady-state inverse of the airplane's own thrust model (fwjsb.airframe reads the
motor and propeller from the XML JSBSim flies), tabulated once over airspeed and throttle. The integral
on (commanded - measured thrust) removes what the model misses; the rotor's lag stays (~0.3 s).
"""

from __future__ import annotations

import numpy as np

from fwjsb.airframe import RHO_SL, Airframe, interp_scalar
from fwjsb.inner.pi import Integrator, clip

_TABLES: dict[tuple, np.ndarray] = {}  # steady thrust tables, by (aircraft file, density): a pure memo


def _thrust_table(airframe: Airframe, rho: float, v_grid: np.ndarray, thr_grid: np.ndarray) -> np.ndarray:
    key = (str(airframe.xml_path), rho)
    if key not in _TABLES:
        _TABLES[key] = np.array([[airframe.steady_thrust_n(t, v, rho) for t in thr_grid] for v in v_grid])
    return _TABLES[key]


class ThrottleFromThrust:
    __slots__ = ("_v_grid", "_thr_grid", "_thrust", "_rows", "_throttles", "integral", "ff")

    def __init__(self, airframe: Airframe, dt: float, k_i: float = 0.05, integral_limit: float = 0.2,
                 rho: float = RHO_SL):
        self._v_grid = np.linspace(0.0, 35.0, 36)
        self._thr_grid = np.linspace(0.0, 1.0, 41)
        self._thrust = _thrust_table(airframe, rho, self._v_grid, self._thr_grid)  # [airspeed, throttle]
        self._rows = [tuple(map(float, row)) for row in self._thrust]  # for interp_scalar
        self._throttles = tuple(map(float, self._thr_grid))
        self.integral = Integrator(k_i, integral_limit, dt)  # throttle per (N s)
        self.ff = 0.0  # the current feed-forward throttle

    def reset(self, correction: float = 0.0) -> None:
        self.integral.reset(correction)

    def feed_forward(self, thrust_n: float, v_mps: float) -> float:
        """Throttle whose steady-state thrust at this airspeed is thrust_n (clipped to [0, 1])."""
        v = clip(v_mps, 0.0, 34.999)
        i = int(v)  # 1 m/s grid: invert the two neighbouring airspeed rows, blend the throttles
        w = v - i
        thr = self._throttles
        return ((1.0 - w) * interp_scalar(thrust_n, self._rows[i], thr)
                + w * interp_scalar(thrust_n, self._rows[i + 1], thr))

    def set_command(self, thrust_n: float, v_mps: float) -> None:
        """Called when a new thrust command arrives (the guidance rate): recompute the feed-forward."""
        self.ff = self.feed_forward(thrust_n, v_mps)

    def update(self, thrust_cmd_n: float, thrust_measured_n: float) -> float:
        return clip(self.ff + self.integral.update(thrust_cmd_n - thrust_measured_n), 0.0, 1.0)
