"""The paper's own plant: eq. model_longitudinal and model_lateral, integrated with RK4.

    m v'       = T cos(alpha) - D - m g sin(gamma)
    m v gamma' = T sin(alpha) + L - m g cos(gamma)
    theta'     = q            (the paper prints "m theta' = q": a typo)
    I_y q'     = tau
    x' = v cos(psi),  y' = v sin(psi),  psi' = omega (+ the paper's disturbance d(t))
    h' = v sin(gamma)         (not in the paper; kept so altitude can be reported)

alpha = theta - gamma. L and D come from the same aircraft XML that JSBSim flies (fwjsb.airframe.model).
The disturbance of Sec. IV ("on the psi state, a sinusoid of amplitude 20 and frequency 0.5 rad/s") is
read as an additive heading-rate disturbance d(t) = A sin(w t): that is why the paper's k_omega = 20.25
is just above 20, so that k_omega sign(.) dominates it.
It takes the same Command as the JSBSim plant: thrust_n, tau_n_m and omega_rad_s are applied directly.
Of the scenario's airframe uncertainty it flies the three factors it has: mass, lift and drag (m, L and D above are
the nominal ones times mass_scale, lift_scale and drag_scale); the law keeps the nominal airframe.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from fwjsb.airframe.model import G0, RHO_SL, Airframe
from fwjsb.core.errors import InputError
from fwjsb.core.states import Command, ReducedState
from fwjsb.plants.uncertainty import NOMINAL, AirframeUncertainty


@dataclass(frozen=True)
class HeadingDisturbance:
    amplitude_rad_s: float = 0.0
    frequency_rad_s: float = 0.5

    def __call__(self, t: float) -> float:
        return self.amplitude_rad_s * math.sin(self.frequency_rad_s * t)


@dataclass(frozen=True)
class ReducedInitial:
    x_m: float = 10.0
    y_m: float = -5.0
    h_m: float = 100.0
    v_mps: float = 1.0
    gamma_rad: float = math.radians(8.0)
    theta_rad: float = math.radians(8.0)
    q_rad_s: float = 0.0
    psi_rad: float = 0.0


def _plus(x: tuple[float, ...], a: float, k: tuple[float, ...]) -> tuple[float, ...]:
    """x + a k, element by element."""
    return tuple(xi + a * ki for xi, ki in zip(x, k, strict=True))


class ReducedPlant:
    """State: (v, gamma, theta, q, x, y, psi, h), a tuple of floats.

    Eight floats are cheaper as a Python tuple than as a numpy array (the arithmetic per element is the same,
    in the same order, so the results are too): the paper's Sec. IV runs 60,000 RK4 steps.
    """

    def __init__(self, airframe: Airframe, rate_hz: float, disturbance: HeadingDisturbance = HeadingDisturbance(),
                 g: float = G0, rho: float = RHO_SL, iyy_kg_m2: float | None = None,
                 uncertainty: AirframeUncertainty = NOMINAL):
        u = uncertainty
        if (u.cm_offset, u.propeller_efficiency, u.motor_efficiency) != (0.0, 1.0, 1.0):
            raise InputError("uncertainty", "the point-mass plant has no pitching moment, propeller or motor to make "
                             "uncertain (cm_offset, propeller_efficiency, motor_efficiency)")
        self.airframe = airframe
        self.dt = 1.0 / rate_hz
        self.g = g
        self.rho = rho
        self.m = airframe.mass_kg * u.mass_scale  # x 1.0 (nominal) is the same number
        self.lift_scale, self.drag_scale = u.lift_scale, u.drag_scale
        self.iyy = airframe.iyy_kg_m2 if iyy_kg_m2 is None else iyy_kg_m2
        self.disturbance = disturbance
        self.x = (0.0,) * 8
        self._forces_at, self._forces = None, (0.0, 0.0)  # _lift_drag's: the state they belong to, and they
        self.t_s = 0.0
        self._cmd = Command(0.0, 0.0, 0.0, 0.0)
        self.actuators = None  # the point-mass model takes T, tau and omega directly

    def reset(self, initial: ReducedInitial) -> None:
        i = initial
        self.x = tuple(map(float, (i.v_mps, i.gamma_rad, i.theta_rad, i.q_rad_s, i.x_m, i.y_m, i.psi_rad, i.h_m)))
        self.t_s = 0.0

    def derivatives(self, t: float, x, cmd: Command) -> tuple[float, ...]:
        v, gamma, theta, q, _, _, psi, _ = x
        alpha = theta - gamma
        lift, drag = self.airframe.lift_drag_n(alpha, v, self.rho)
        lift, drag = lift * self.lift_scale, drag * self.drag_scale
        m, g, thrust = self.m, self.g, cmd.thrust_n
        v_dot = (thrust * math.cos(alpha) - drag - m * g * math.sin(gamma)) / m  # eq. model_longitudinal
        gamma_dot = (thrust * math.sin(alpha) + lift - m * g * math.cos(gamma)) / (m * max(v, 1e-3))
        return (v_dot, gamma_dot, q, cmd.tau_n_m / self.iyy,
                v * math.cos(psi), v * math.sin(psi),  # eq. model_lateral
                cmd.omega_rad_s + self.disturbance(t), v * math.sin(gamma))

    def _lift_drag(self) -> tuple[float, float]:
        """The aerodynamic lift and drag (N, unscaled) at the present state, computed once per state: observe() and
        power_state() both need them at each guidance step."""
        if self._forces_at is not self.x:
            v, gamma, theta = self.x[0], self.x[1], self.x[2]
            self._forces = self.airframe.lift_drag_n(theta - gamma, v, self.rho)
            self._forces_at = self.x
        return self._forces

    def observe(self) -> ReducedState:
        v, gamma, theta, q, x, y, psi, h = self.x
        alpha = theta - gamma
        # the specific force along the body x axis (thrust along it; drag and lift along and across the velocity,
        # which is alpha below it): what an accelerometer would read
        lift, drag = self._lift_drag()
        accel_x = (self._cmd.thrust_n - drag * self.drag_scale * math.cos(alpha)
                   + lift * self.lift_scale * math.sin(alpha)) / self.m
        return ReducedState(t_s=self.t_s, v_mps=v, gamma_rad=gamma, theta_rad=theta, q_rad_s=q,
                            alpha_rad=alpha, x_m=x, y_m=y, h_m=h, psi_rad=psi, course_rad=psi,
                            ground_speed_mps=v * math.cos(gamma), thrust_n=self._cmd.thrust_n, accel_x_mps2=accel_x)

    def apply(self, cmd: Command) -> None:
        self._cmd = cmd

    def power_state(self) -> tuple[float, float, float, float]:
        """(nan, nan, nan, load factor): the point-mass model has no motor; its load factor is lift over weight,
        L / (m g), as JSBSim's forces/load-factor on the 6-DOF plant (the thrust's normal part is not in it)."""
        lift, _ = self._lift_drag()
        return (math.nan, math.nan, math.nan, lift * self.lift_scale / (self.m * self.g))

    def ground_contact(self) -> str:
        return "the point mass" if self.x[7] <= 0.0 else ""

    def wind_ned_mps(self) -> tuple[float, float, float]:
        return (0.0, 0.0, 0.0)  # no air mass (eq. model_lateral)

    def set_sensor_errors(self, phi: float, theta: float, p: float, q: float, r: float) -> None:
        """No inner loops: the law's command is applied directly, so nothing here reads a sensor."""

    def step(self) -> bool:
        """One RK4 step of dt with the command held. Returns False if the state stopped being finite."""
        f, t, x, h, c = self.derivatives, self.t_s, self.x, self.dt, self._cmd
        half, sixth = 0.5 * h, h / 6.0
        k1 = f(t, x, c)
        k2 = f(t + half, _plus(x, half, k1), c)
        k3 = f(t + half, _plus(x, half, k2), c)
        k4 = f(t + h, _plus(x, h, k3), c)
        self.x = tuple(xi + sixth * (a + 2.0 * b + 2.0 * c_ + d)
                       for xi, a, b, c_, d in zip(x, k1, k2, k3, k4, strict=True))
        self.t_s = t + h
        return math.isfinite(sum(self.x)) or all(map(math.isfinite, self.x))

    def advance(self, steps: int) -> bool:
        """`steps` RK4 steps with the command held; False as soon as the state stops being finite."""
        return all(self.step() for _ in range(steps))
