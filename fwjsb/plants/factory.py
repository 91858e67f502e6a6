"""Plants from a scenario: the one place that turns scenario words into a plant (turbulence names into JSBSim's
Milspec severity and wind, the gust and the uncertainty into the plant's records), and that knows what each plant
has (PLANTS: the scenario's validation and the loop ask here, not `sc.plant == "..."`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from fwjsb.airframe.model import Airframe
from fwjsb.plants.uncertainty import AirframeUncertainty


@dataclass(frozen=True)
class PlantKind:
    """What a plant has: the scenario's rules and the loop read these."""

    name: str  # as messages say it
    description: str
    has_motor: bool  # a throttle, a motor and a propeller (throttle saturation, power, the autopilots' laws)
    has_air_mass: bool  # wind, turbulence and gusts
    has_inner_loops: bool  # attitude loops between the law and the surfaces (the law runs slower than the plant)
    flies_all_uncertainty: bool  # False: only mass_scale, lift_scale, drag_scale (no pitching moment, propeller)
    heading_disturbance: bool  # the paper's additive heading-rate disturbance d(t) (Sec. IV)
    max_rate_hz: float  # above it only the cost grows (JSBSim) or nothing (the RK4 point mass)
    default_variant: str  # the airframe's inertias unless the scenario says
    step_fault: str  # the fault a refused step is named


PLANTS = {
    "jsbsim": PlantKind(
        "JSBSim", "JSBSim 6-DOF airplane with its motor, propeller and inner loops", has_motor=True,
        has_air_mass=True, has_inner_loops=True, flies_all_uncertainty=True, heading_disturbance=False,
        max_rate_hz=2000.0, default_variant="realistic", step_fault="jsbsim_run_failed"),
    "reduced": PlantKind(
        "the point-mass plant", "the paper's point-mass model (eq. model_longitudinal, model_lateral)",
        has_motor=False, has_air_mass=False, has_inner_loops=False, flies_all_uncertainty=False,
        heading_disturbance=True, max_rate_hz=10000.0, default_variant="paper_inertia", step_fault="non_finite"),
}

TURBULENCE = {  # name -> (JSBSim Milspec probability-of-exceedance index, wind at 20 ft in m/s: 15/30/45 kt)
    "none": (0, 0.0), "light": (3, 7.7), "moderate": (4, 15.4), "severe": (6, 23.1)}


def make_plant(sc, airframe: Airframe, throttle_direct: bool = False):
    """The scenario's plant, at its initial state: (plant, trim result or None). `airframe` is the nominal model (the
    scenario's uncertainty is the truth the plant flies); throttle_direct: the law commands the throttle itself."""
    ini = sc.initial
    unc = sc.uncertainty  # the truth; the law and the inner loops keep `airframe`, the nominal model
    uncertainty = AirframeUncertainty(unc.mass_scale, unc.lift_scale, unc.drag_scale, unc.cm_offset,
                                      unc.propeller_efficiency, unc.motor_efficiency)
    # untrimmed starts: the scenario's pitch, or alpha 6 deg (the best L/D) above the flight path
    pitch = math.radians(ini.pitch_deg if ini.pitch_deg is not None else 6.0 + ini.gamma_deg)
    if sc.plant == "reduced":
        from fwjsb.plants.reduced import HeadingDisturbance, ReducedInitial, ReducedPlant

        env = sc.environment
        plant = ReducedPlant(airframe, sc.rate_hz,
                             HeadingDisturbance(env.psi_disturbance_amplitude, env.psi_disturbance_frequency_rad_s),
                             uncertainty=uncertainty)
        plant.reset(ReducedInitial(ini.x_m, ini.y_m, ini.altitude_m, ini.airspeed_mps, math.radians(ini.gamma_deg),
                                   pitch, 0.0, math.radians(ini.heading_deg)))
        return plant, None
    from fwjsb.plants.jsbsim.plant import CosineGust, Environment6DOF, InitialState, InnerLoopSettings, JSBSimPlant

    lim = sc.limits
    inner = InnerLoopSettings(bank_limit_rad=math.radians(lim.bank_deg), elevator_mode=sc.controller.elevator_mode,
                              throttle_min=lim.throttle_min, throttle_max=lim.throttle_max,
                              pitch_limit_rad=math.radians(lim.pitch_deg), where=sc.inner_loops,
                              throttle_direct=throttle_direct,
                              roll_time_constant_s=sc.controller.roll_time_constant_s,
                              attitude=sc.controller.attitude)
    env = sc.environment
    severity, wind20 = TURBULENCE[env.turbulence]
    gust = None if env.gust is None else CosineGust(env.gust.amplitude_mps, env.gust.to_ned, env.gust.start_s,
                                                    env.gust.length_s)
    plant = JSBSimPlant(str(sc.airframe_xml()), sc.rate_hz, inner,
                        environment=Environment6DOF(env.wind_vector_ned_mps, severity, wind20, env.seed, gust),
                        uncertainty=uncertainty)
    trim = plant.reset(InitialState(ini.x_m, ini.y_m, ini.altitude_m, ini.airspeed_mps, math.radians(ini.heading_deg),
                                    math.radians(ini.gamma_deg), pitch, ini.trimmed, ini.throttle))
    return plant, trim
