"""A Gymnasium environment of a scenario's flight: a policy flies the airplane's attitude and throttle along the path.

Built on fwjsb.flight.loop.FlightLoop, the loop `fwjsb run` flies, so an episode is a scenario's flight in every
respect (plant, sensors, inner loops, faults, recorder, metrics); `env.flight()` is its Flight. Needs gymnasium
(`pip install fwjsb[gym]`).

- Action (Box [-1, 1]^3): throttle over [limits.throttle_min, throttle_max], pitch over +-limits.pitch_deg, bank over
  +-limits.bank_deg, for the same attitude loops and motor the autopilot baselines command (Command.attitude).
- Observation (OBSERVATION names the 12 entries): what a law reads (the measured state when the scenario has sensors)
  against the path and the references: cross-track, the heading error to the path's tangent (sin, cos), the airspeed
  and altitude errors, and the attitude, rates and alpha.
- Reward, from the scenario's expect block: minus the sum of the squared instantaneous errors, each over its bound:
  the cross-track over expect.max.cross_track_rms_m (else settle_band_m), the airspeed error over
  expect.max.airspeed_rms_mps (when bounded), the altitude error over expect.max.altitude_rms_m (when bounded);
  counted from expect.after_s on, as the metrics are. A fault ends the episode (terminated) with FAULT_PENALTY; the
  end of an open path ends it (terminated) without; the scenario's duration truncates it.
"""

from __future__ import annotations

import math
from typing import Literal, NamedTuple

import gymnasium as gym
import numpy as np
from pydantic import Field, create_model

from fwjsb.control.law import LawOutput, LawSpec
from fwjsb.control.references import altitude_demand_m
from fwjsb.control.registry import Law
from fwjsb.core.states import Command
from fwjsb.flight.loop import FlightLoop
from fwjsb.scenario.schema import Scenario

OBSERVATION = ("cross_track_m", "sin_heading_error", "cos_heading_error", "airspeed_error_mps", "altitude_error_m",
               "gamma_rad", "phi_rad", "theta_rad", "alpha_rad", "p_rad_s", "q_rad_s", "r_rad_s")
FAULT_PENALTY = -100.0


def observation(scenario, path, v_ref: float, h0: float, s: float, state) -> np.ndarray:
    """OBSERVATION of a state at the path's arc length s (the closest point)."""
    _, e, _, _ = path.frenet(s, state.x_m, state.y_m)
    heading_error = state.course_rad - path.tangent_angle(s)
    h_dem = altitude_demand_m(scenario.references, h0, v_ref, state.t_s)
    return np.array((e, math.sin(heading_error), math.cos(heading_error), state.v_mps - v_ref, state.h_m - h_dem,
                     state.gamma_rad, state.phi_rad, state.theta_rad, state.alpha_rad, state.p_rad_s, state.q_rad_s,
                     state.r_rad_s), dtype=np.float32)


def command(limits, action) -> Command:
    """The attitude command of an action in [-1, 1]^3 (throttle, pitch, bank), clipped to the box."""
    try:
        a = np.asarray(action, dtype=float)
    except (TypeError, ValueError):
        a = None
    if a is None or a.shape != (3,):
        raise ValueError(f"an action is 3 numbers (throttle, pitch, bank, each in [-1, 1]), got {action!r:.60}")
    a = np.clip(a, -1.0, 1.0)
    throttle = limits.throttle_min + 0.5 * (a[0] + 1.0) * (limits.throttle_max - limits.throttle_min)
    return Command.attitude(float(throttle), float(a[1]) * math.radians(limits.pitch_deg),
                            float(a[2]) * math.radians(limits.bank_deg))


class PathFollowingEnv(gym.Env):
    """One scenario's flight as an episode. reset(seed=...) sets the scenario's environment.seed (its turbulence and
    sensor noise) when a seed is given."""

    metadata = {"render_modes": []}

    def __init__(self, scenario):
        if not isinstance(scenario, Scenario):
            raise TypeError("PathFollowingEnv takes a Scenario (fwjsb.load makes one from a file, a name or a dict), "
                            f"got {'None' if scenario is None else type(scenario).__name__}")
        if scenario.plant != "jsbsim":
            raise ValueError("PathFollowingEnv flies the 6-DOF plant (plant: jsbsim): the point-mass model has no "
                             "throttle or bank to command")
        self.scenario = scenario
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(3,), dtype=np.float32)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(len(OBSERVATION),), dtype=np.float32)
        bounds = scenario.expect.max or {}
        self._scales = (bounds.get("cross_track_rms_m", scenario.expect.settle_band_m),
                        bounds.get("airspeed_rms_mps"), bounds.get("altitude_rms_m"))
        self._loop = None

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        sc = self.scenario
        if seed is not None:
            sc = sc.model_copy(update={"environment": sc.environment.model_copy(update={"seed": int(seed) % 2**31})})
        self._loop = FlightLoop(sc, commands="attitude")
        if self._loop.reset() is None:
            raise RuntimeError(f"the flight could not start: {self._loop.fault}")
        state, measured = self._loop.observe()
        self._h0, self._s = state.h_m, self._loop.path.closest_s(state.x_m, state.y_m)
        return self._observe(measured), self._info()

    def _started(self, what: str) -> FlightLoop:
        if self._loop is None:
            raise RuntimeError(f"{what} before reset(): reset() the environment first")
        return self._loop

    def _observe(self, state) -> np.ndarray:
        loop = self._loop
        self._s = loop.path.closest_s(state.x_m, state.y_m, s_hint=self._s)
        return observation(loop.scenario, loop.path, loop.v_ref, self._h0, self._s, state)

    def _info(self) -> dict:
        loop = self._loop
        return {"t_s": loop.t_s, "status": loop.status, "fault": loop.fault.name if loop.fault else None}

    def step(self, action):
        loop = self._started("step()")
        if loop.done:
            raise RuntimeError(f"the episode has ended ({loop.status}): reset() the environment for another")
        loop.step(command(loop.scenario.limits, action))
        # what the policy reads next: the coming step's observation (the loop reuses it, so nothing is measured twice)
        state, measured = (loop.state, loop.measured) if loop.done else loop.observe()
        obs = self._observe(measured)
        # the reward judges the truth (the measured state is the truth when the scenario has no sensors)
        truth = obs if measured is state else observation(
            loop.scenario, loop.path, loop.v_ref, self._h0, loop.path.closest_s(state.x_m, state.y_m, s_hint=self._s),
            state)
        reward = 0.0
        if state.t_s >= loop.scenario.expect.after_s:
            for value, scale in zip((truth[0], truth[3], truth[4]), self._scales, strict=True):
                if scale:
                    reward -= float(value / scale) ** 2
        terminated = loop.status in ("fault", "path_complete")
        if loop.status == "fault":
            reward += FAULT_PENALTY
        truncated = loop.done and not terminated
        return obs, reward, terminated, truncated, self._info()

    def flight(self):
        """The episode's Flight (frame, metrics), as `fwjsb run` records it."""
        return self._started("flight()").finish()


class _NoDiagnostics(NamedTuple):
    pass


class _PolicyController:
    """A policy (observation -> action, as in the environment) behind the Controller protocol (control/law.py)."""

    diagnostics = _NoDiagnostics

    def __init__(self, setup, policy):
        self.setup, self.policy = setup, policy

    def reset(self, state) -> None:
        self.h0, self.s = state.h_m, self.setup.path.closest_s(state.x_m, state.y_m)

    def step(self, state) -> LawOutput:
        setup = self.setup
        self.s = setup.path.closest_s(state.x_m, state.y_m, s_hint=self.s)
        obs = observation(setup.scenario, setup.path, setup.airspeed_ref_mps, self.h0, self.s, state)
        return LawOutput(command(setup.scenario.limits, self.policy(obs)), math.nan, float(obs[0]), self.s,
                         _NoDiagnostics())

    def flight_columns(self, frame) -> dict:
        return {}

    def flight_metrics(self, frame, common) -> dict:
        return {}


def policy_law(name: str, policy, description: str = "a learned policy") -> Law:
    """A Law flying `policy` (a callable: the environment's observation -> its action), so a trained policy is flown,
    checked and compared like any other law once registered: fwjsb.register_law(policy_law("my_policy", fn)), then
    `controller: {law: my_policy}` or `fwjsb compare ... --laws my_policy,l1_tecs`. Its controller block has the
    keys every law has (guidance_rate_hz, inner_loops, roll_time_constant_s, attitude) and no gains."""
    spec = create_model(f"{name.title().replace('_', '')}Spec", __base__=LawSpec,
                        law=(Literal[name], Field(default=name)))
    return Law(name, spec, lambda setup: _PolicyController(setup, policy), "attitude", plants=("jsbsim",),
               description=description)
