"""Throttle from a thrust command: invert the motor/propeller model, then correct on measured thrust.

The feed-forward is the steady-state inverse of the airplane's own thrust model (fwjsb.airframe.model reads the
motor and propeller from the XML JSBSim flies), tabulated once over airspeed and throttle. The integral
on (commanded - measured thrust) removes what the model misses; the rotor's lag stays (~0.3 s).
"""

from __future__ import annotations

import numpy as np

from fwjsb.airframe.model import RHO_SL, Airframe, interp_scalar
from fwjsb.core.memo import BoundedCache
from fwjsb.inner.pi import Integrator, clip

V_GRID_MPS = np.arange(0.0, 36.0)  # airspeed rows, 1 m/s apart (feed_forward relies on the spacing)
THROTTLE_GRID = np.linspace(0.0, 1.0, 41)
_ROWS: dict[tuple, list[tuple[float, ...]]] = BoundedCache(64)  # steady thrust per airspeed row, by (aircraft, density)


def _thrust_rows(airframe: Airframe, rho: float) -> list[tuple[float, ...]]:
    """Steady thrust over THROTTLE_GRID for each airspeed of V_GRID_MPS; computed once per aircraft (a memo)."""
    key = (str(airframe.xml_path), rho)
    if key not in _ROWS:
        table = airframe.steady_thrust_n(THROTTLE_GRID[np.newaxis, :], V_GRID_MPS[:, np.newaxis], rho)
        _ROWS[key] = [tuple(map(float, row)) for row in table]
    return _ROWS[key]


class ThrottleFromThrust:
    __slots__ = ("_rows", "_throttles", "integral", "ff")

    def __init__(self, airframe: Airframe, dt: float, k_i: float = 0.05, integral_limit: float = 0.2,
                 rho: float = RHO_SL):
        self._rows = _thrust_rows(airframe, rho)  # thrust rises with throttle along each row
        self._throttles = tuple(map(float, THROTTLE_GRID))
        self.integral = Integrator(k_i, integral_limit, dt)  # throttle per (N s)
        self.ff = 0.0  # the current feed-forward throttle

    def reset(self, correction: float = 0.0) -> None:
        self.integral.reset(correction)

    def feed_forward(self, thrust_n: float, v_mps: float) -> float:
        """Throttle whose steady-state thrust at this airspeed is thrust_n (clipped to [0, 1])."""
        v = clip(v_mps, 0.0, V_GRID_MPS[-1] - 1e-3)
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
