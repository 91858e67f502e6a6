"""Faults in flight: detected at the guidance rate, named, and ending the flight (exit code 3).

Every check reads the reduced state (SI); thresholds come from the scenario's `faults:` block.
"""

from __future__ import annotations

import math

from fwjsb.core.errors import FlightFault
from fwjsb.core.states import ReducedState

FAULT_NAMES = ("non_finite", "ground_contact", "stall", "overspeed", "loss_of_control", "path_divergence",
               "jsbsim_run_failed", "trim_failure", "internal_error")


class FaultMonitor:
    def __init__(self, faults, stall_alpha_rad: float, dt: float):
        self.spec = faults
        self.stall_alpha = stall_alpha_rad
        self.dt = dt
        self.stalled_for = 0.0
        self.max_bank = math.radians(faults.max_bank_deg)
        self.max_pitch = math.radians(faults.max_pitch_deg)

    def check(self, st: ReducedState, command_values: tuple[float, ...], e_d_m: float,
              ground_contact: str) -> None:
        t = st.t_s
        # One sum over the whole state and the command: NaN or infinity anywhere makes it non-finite. Only
        # then (or if huge finite values overflow it) is each value looked at.
        if not math.isfinite(sum(st) + sum(command_values)) and not all(map(math.isfinite, (*st, *command_values))):
            raise FlightFault("non_finite", "a state or command is NaN or infinite", t)
        if ground_contact:
            raise FlightFault("ground_contact", f"touched the ground ({ground_contact}) at {st.v_mps:.1f} m/s", t)
        if abs(st.alpha_rad) > self.stall_alpha:
            self.stalled_for += self.dt
            if self.stalled_for >= self.spec.stall_time_s:
                raise FlightFault("stall", f"alpha {math.degrees(st.alpha_rad):.1f} deg past the stall angle "
                                  f"{math.degrees(self.stall_alpha):.1f} deg for {self.stalled_for:.2f} s", t)
        else:
            self.stalled_for = 0.0
        if st.v_mps > self.spec.overspeed_mps:
            raise FlightFault("overspeed", f"airspeed {st.v_mps:.1f} m/s > {self.spec.overspeed_mps:g} m/s", t)
        if abs(st.phi_rad) > self.max_bank or abs(st.theta_rad) > self.max_pitch:
            raise FlightFault("loss_of_control", f"attitude bank {math.degrees(st.phi_rad):.0f} deg, pitch "
                              f"{math.degrees(st.theta_rad):.0f} deg past the bounds", t)
        lim = self.spec.max_body_rate_rad_s
        if abs(st.p_rad_s) > lim or abs(st.q_rad_s) > lim or abs(st.r_rad_s) > lim:
            rate = max(abs(st.p_rad_s), abs(st.q_rad_s), abs(st.r_rad_s))
            raise FlightFault("loss_of_control", f"body rate {rate:.1f} rad/s > "
                              f"{lim:g} rad/s", t)
        if abs(e_d_m) > self.spec.max_cross_track_m:
            raise FlightFault("path_divergence", f"cross-track error {e_d_m:.0f} m > "
                              f"{self.spec.max_cross_track_m:g} m", t)
