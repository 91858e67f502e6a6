"""The catalogue of every JSBSim property of the airplane that fwjsb touches: name, unit, meaning.

Nothing else in fwjsb spells a property string. `PropertyNodes` resolves the whole catalogue to cached
property nodes once per flight (a misspelt name written through `fdm[...]` would silently create a new
property; resolving and checking every entry here turns that into an error), and the adapter reads and
writes those nodes directly, which is ~4x cheaper than `fdm[name]`.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Property:
    name: str
    unit: str
    meaning: str
    writable: bool = False
    uncertainty: bool = False  # an entry of the uncertainty's machinery: only in the XML of an uncertain airplane


# --- state ---------------------------------------------------------------------------------------------
AIRSPEED = Property("velocities/vt-fps", "ft/s", "true airspeed")
GROUND_SPEED = Property("velocities/vg-fps", "ft/s", "ground speed (horizontal)")
V_NORTH = Property("velocities/v-north-fps", "ft/s", "inertial velocity, north")
V_EAST = Property("velocities/v-east-fps", "ft/s", "inertial velocity, east")
V_DOWN = Property("velocities/v-down-fps", "ft/s", "inertial velocity, down")
ALPHA = Property("aero/alpha-rad", "rad", "angle of attack")
BETA = Property("aero/beta-rad", "rad", "sideslip angle")
GAMMA = Property("flight-path/gamma-rad", "rad", "flight-path angle (inertial velocity)")
COURSE = Property("flight-path/psi-gt-rad", "rad", "course over ground, from north clockwise")
PHI = Property("attitude/phi-rad", "rad", "bank (roll) angle")
THETA = Property("attitude/theta-rad", "rad", "pitch angle")
PSI = Property("attitude/psi-rad", "rad", "true heading, from north clockwise")
P = Property("velocities/p-rad_sec", "rad/s", "body roll rate")
Q = Property("velocities/q-rad_sec", "rad/s", "body pitch rate")
R = Property("velocities/r-rad_sec", "rad/s", "body yaw rate")
LATITUDE = Property("position/lat-geod-rad", "rad", "geodetic latitude")
LONGITUDE = Property("position/long-gc-rad", "rad", "longitude")
ALTITUDE = Property("position/h-sl-ft", "ft", "altitude above sea level")
ALTITUDE_AGL = Property("position/h-agl-ft", "ft", "altitude above ground level")
QBAR = Property("aero/qbar-psf", "lbf/ft^2", "dynamic pressure")
RHO = Property("atmosphere/rho-slugs_ft3", "slug/ft^3", "air density")
WOW = Property("gear/wow", "0/1", "weight on wheels (any gear contact)")
SIM_TIME = Property("simulation/sim-time-sec", "s", "simulation time")

# --- propulsion ----------------------------------------------------------------------------------------
THRUST = Property("propulsion/engine/thrust-lbs", "lbf", "propeller thrust")
PROP_RPM = Property("propulsion/engine/propeller-rpm", "rpm", "propeller speed")
MOTOR_CURRENT = Property("propulsion/engine/current-amperes", "A", "motor current (JSBSim's brushless DC motor)")
LOAD_FACTOR = Property("forces/load-factor", "-", "load factor: lift over weight")
SPECIFIC_FORCE_X = Property("accelerations/Nx", "g",
                            "specific force along body x at the CG (fbx-total over the mass): an accelerometer there")
SET_RUNNING = Property("propulsion/set-running", "-", "start engines (-1 = all)", writable=True)

# --- aerodynamics (read by tests that check fwjsb's own aero model against JSBSim) ---------------------
CL_TOTAL = Property("aero/coefficient/CL_total", "-", "total lift coefficient")
LIFT_FORCE = Property("aero/force/lift", "lbf", "lift (the model's own function)")
DRAG_FORCE = Property("forces/fwx-aero-lbs", "lbf", "drag (wind-axis aero force, reported positive aft)")

# --- controls ------------------------------------------------------------------------------------------
THROTTLE_CMD = Property("fcs/throttle-cmd-norm", "0..1", "throttle command", writable=True)
ELEVATOR_CMD = Property("fcs/elevator-cmd-norm", "-1..1", "elevator command (+ = nose down)", writable=True)
AILERON_CMD = Property("fcs/aileron-cmd-norm", "-1..1", "aileron command (+ = roll right)", writable=True)
RUDDER_CMD = Property("fcs/rudder-cmd-norm", "-1..1", "rudder command (+ = nose left)", writable=True)
PITCH_TRIM = Property("fcs/pitch-trim-cmd-norm", "-1..1", "pitch trim, set by JSBSim's trim", writable=True)
ROLL_TRIM = Property("fcs/roll-trim-cmd-norm", "-1..1", "roll trim", writable=True)
YAW_TRIM = Property("fcs/yaw-trim-cmd-norm", "-1..1", "yaw trim", writable=True)
THROTTLE_POS = Property("fcs/throttle-pos-norm", "0..1", "throttle position")
ELEVATOR_POS = Property("fcs/elevator-pos-rad", "rad", "elevator angle after the servo")
AILERON_POS = Property("fcs/aileron-pos-rad", "rad", "aileron angle after the servo")
RUDDER_POS = Property("fcs/rudder-pos-rad", "rad", "rudder angle after the servo")

# --- environment ---------------------------------------------------------------------------------------
WIND_NORTH = Property("atmosphere/wind-north-fps", "ft/s", "air-mass velocity north (blows to)", True)
WIND_EAST = Property("atmosphere/wind-east-fps", "ft/s", "air-mass velocity east (blows to)", True)
WIND_DOWN = Property("atmosphere/wind-down-fps", "ft/s", "air-mass velocity down", True)
WIND_HEADING = Property("atmosphere/psiw-rad", "rad", "the steady wind's heading (the turbulence's axis)", True)
TURB_TYPE = Property("atmosphere/turb-type", "-", "turbulence model (3 = Milspec/Dryden)", True)
TURB_WIND_20FT = Property("atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps", "ft/s",
                          "Milspec reference wind at 20 ft", True)
TURB_SEVERITY = Property("atmosphere/turbulence/milspec/severity", "-",
                         "Milspec severity (3 light, 4 moderate, 6 severe)", True)
RANDOM_SEED = Property("simulation/randomseed", "-", "seed of JSBSim's random numbers", True)
# JSBSim's integrators of the airframe's state (FGPropagate: 0 = none, the state held; the value a model loads with
# is its own choice): held while the rotor alone spins up at the initial state (plants/jsbsim/plant.py)
INTEGRATOR_ROTATION_RATE = Property("simulation/integrator/rate/rotational", "-", "integrator of p, q, r", True)
INTEGRATOR_TRANSLATION_RATE = Property("simulation/integrator/rate/translational", "-", "integrator of u, v, w", True)
INTEGRATOR_ATTITUDE = Property("simulation/integrator/position/rotational", "-", "integrator of the attitude", True)
INTEGRATOR_POSITION = Property("simulation/integrator/position/translational", "-", "integrator of the position",
                               True)
TOTAL_WIND_NORTH = Property("atmosphere/total-wind-north-fps", "ft/s", "wind + gusts + turbulence, north (blows to)")
TOTAL_WIND_EAST = Property("atmosphere/total-wind-east-fps", "ft/s", "wind + gusts + turbulence, east (blows to)")
TOTAL_WIND_DOWN = Property("atmosphere/total-wind-down-fps", "ft/s", "wind + gusts + turbulence, down")
# JSBSim's 1 - cos gust (FGWinds): the direction vector (normalised by JSBSim) is where the gust blows TO, in the frame
# of GUST_FRAME; setting GUST_START to 1 starts it at the current time. Write-only in JSBSim.
GUST_STARTUP = Property("atmosphere/cosine-gust/startup-duration-sec", "s", "1 - cos gust: rise time", True)
GUST_STEADY = Property("atmosphere/cosine-gust/steady-duration-sec", "s", "1 - cos gust: time at its peak", True)
GUST_END = Property("atmosphere/cosine-gust/end-duration-sec", "s", "1 - cos gust: fall time", True)
GUST_MAGNITUDE = Property("atmosphere/cosine-gust/magnitude-ft_sec", "ft/s", "1 - cos gust: peak speed", True)
GUST_FRAME = Property("atmosphere/cosine-gust/frame", "-", "1 - cos gust: frame of the direction (3 = local NED)", True)
GUST_X = Property("atmosphere/cosine-gust/X-velocity-ft_sec", "-", "1 - cos gust: direction, x (north in NED)", True)
GUST_Y = Property("atmosphere/cosine-gust/Y-velocity-ft_sec", "-", "1 - cos gust: direction, y (east in NED)", True)
GUST_Z = Property("atmosphere/cosine-gust/Z-velocity-ft_sec", "-", "1 - cos gust: direction, z (down in NED)", True)
GUST_START = Property("atmosphere/cosine-gust/start", "0/1", "1 starts the 1 - cos gust now", True)

# --- airframe uncertainty (docs/aircraft.md, "Uncertainty for sweeps"): entries that only the XML of an uncertain
# airplane carries (fwjsb/airframe/uncertainty_xml.py writes them into a copy) ---
EMPTY_WEIGHT = Property("inertia/empty-weight-lbs", "lbf", "empty weight (the XML's emptywt)")
WEIGHT = Property("inertia/weight-lbs", "lbf", "total weight")
UNC_MASS = Property("inertia/pointmass-weight-lbs", "lbf", "the point mass at the CG: (mass_scale - 1) x empty weight",
                    True, uncertainty=True)
UNC_LIFT_SCALE = Property("fwjsb/uncertainty/lift-scale", "-", "true lift / nominal", True, uncertainty=True)
UNC_DRAG_SCALE = Property("fwjsb/uncertainty/drag-scale", "-", "true drag / nominal", True, uncertainty=True)
UNC_CM_OFFSET = Property("fwjsb/uncertainty/cm-offset", "-", "pitching-moment coefficient added (+ nose up)", True,
                         uncertainty=True)
UNC_PROPELLER_EFFICIENCY = Property("fwjsb/uncertainty/propeller-efficiency", "-",
                                    "thrust / the propeller model's, at the same rotor state", True, uncertainty=True)
UNC_MOTOR_EFFICIENCY = Property("fwjsb/uncertainty/motor-efficiency", "-",
                                "throttle position (the motor's voltage fraction) / throttle command", True,
                                uncertainty=True)
UNC_LIFT = Property("aero/force/lift_uncertainty", "lbf", "(lift-scale - 1) x the lift", uncertainty=True)
UNC_DRAG = Property("aero/force/drag_uncertainty", "lbf", "(drag-scale - 1) x the drag functions' sum",
                    uncertainty=True)
UNC_PITCH = Property("aero/moment/pitch_uncertainty", "lbf ft", "cm-offset x qbar S cbar", uncertainty=True)
EXTERNAL_FORCE_X = Property("forces/fbx-external-lbs", "lbf", "external force along body x: (propeller-efficiency - 1) "
                            "x thrust")

# --- initial conditions --------------------------------------------------------------------------------
IC_LATITUDE = Property("ic/lat-geod-rad", "rad", "initial latitude", True)
IC_LONGITUDE = Property("ic/long-gc-rad", "rad", "initial longitude", True)
IC_ALTITUDE = Property("ic/h-sl-ft", "ft", "initial altitude", True)
IC_TERRAIN = Property("ic/terrain-elevation-ft", "ft", "terrain elevation", True)
IC_AIRSPEED = Property("ic/vt-fps", "ft/s", "initial true airspeed", True)
IC_WIND_SPEED = Property("ic/vw-mag-fps", "ft/s", "initial horizontal wind speed (run_ic copies it to the air)", True)
IC_WIND_DIRECTION = Property("ic/vw-dir-deg", "deg", "initial wind direction: where it blows to, from north", True)
IC_GAMMA = Property("ic/gamma-rad", "rad", "initial flight-path angle", True)
IC_ALPHA = Property("ic/alpha-rad", "rad", "initial angle of attack", True)
IC_BETA = Property("ic/beta-rad", "rad", "initial sideslip", True)
IC_PHI = Property("ic/phi-rad", "rad", "initial bank", True)
IC_PSI = Property("ic/psi-true-rad", "rad", "initial heading", True)
IC_THETA = Property("ic/theta-rad", "rad", "initial pitch", True)
IC_V_NORTH = Property("ic/vn-fps", "ft/s", "initial inertial velocity, north", True)
IC_V_EAST = Property("ic/ve-fps", "ft/s", "initial inertial velocity, east", True)
IC_V_DOWN = Property("ic/vd-fps", "ft/s", "initial inertial velocity, down", True)
IC_P = Property("ic/p-rad_sec", "rad/s", "initial roll rate", True)
IC_Q = Property("ic/q-rad_sec", "rad/s", "initial pitch rate", True)
IC_R = Property("ic/r-rad_sec", "rad/s", "initial yaw rate", True)
TRIM = Property("simulation/do_simple_trim", "-", "run JSBSim's trim (0 longitudinal, 1 full)", True)

class PropertyNodes:
    """Every catalogue entry resolved to a JSBSim property node, once per FGFDMExec.

    Attribute names are the catalogue's names in lower case: `nodes.airspeed.get_double_value()`. The uncertainty's
    entries are None unless `uncertainty` (the XML carries its machinery).
    """

    def __init__(self, fdm, uncertainty: bool = False):
        pm = fdm.get_property_manager()
        missing = []
        for attr, prop in _ATTRIBUTES:
            wanted = uncertainty or not prop.uncertainty
            node = pm.get_node(prop.name) if wanted else None
            if wanted and node is None:
                missing.append(prop.name)
            setattr(self, attr, node)
        if missing:
            raise KeyError(f"JSBSim model lacks properties fwjsb needs: {', '.join(missing)}")


# --- the inner loops as JSBSim components (aircraft XML, system "fwjsb inner loops") -----------------------
AP_ENABLED = Property("fwjsb/ap/enabled", "0/1", "run the inner loops inside JSBSim", True)
AP_PHI_CMD = Property("fwjsb/ap/phi-cmd-rad", "rad", "bank set-point", True)
AP_THETA_CMD = Property("fwjsb/ap/theta-cmd-rad", "rad", "pitch set-point", True)
AP_Q_CMD = Property("fwjsb/ap/q-cmd-rad_sec", "rad/s", "pitch-rate set-point", True)
AP_THROTTLE_FF = Property("fwjsb/ap/throttle-ff", "0..1", "throttle feed-forward from the thrust inversion", True)
AP_THRUST_CMD = Property("fwjsb/ap/thrust-cmd-n", "N", "thrust set-point", True)
AP_THROTTLE_MIN = Property("fwjsb/ap/throttle-min", "0..1", "throttle limit", True)
AP_THROTTLE_MAX = Property("fwjsb/ap/throttle-max", "0..1", "throttle limit", True)
AP_QBAR_REF = Property("fwjsb/ap/qbar-ref-pa", "Pa", "dynamic pressure the gains are tuned at", True)
AP_AILERON_K_PHI = Property("fwjsb/ap/aileron/k-phi", "1/rad", "aileron per bank error", True)
AP_AILERON_K_P = Property("fwjsb/ap/aileron/k-p", "s/rad", "aileron per roll rate", True)
AP_AILERON_K_I = Property("fwjsb/ap/aileron/k-i", "1/(rad s)", "bank integral gain", True)
AP_AILERON_LIMIT = Property("fwjsb/ap/aileron/limit", "-", "bank integral clamp", True)
AP_AILERON_BAND = Property("fwjsb/ap/aileron/band", "rad", "bank integral runs inside this error", True)
AP_AILERON_I = Property("fwjsb/ap/aileron/integral-state", "-", "bank integral", True)
AP_RUDDER_K_BETA = Property("fwjsb/ap/rudder/k-beta", "1/rad", "rudder per sideslip", True)
AP_RUDDER_K_R = Property("fwjsb/ap/rudder/k-r", "s/rad", "rudder per yaw-rate excess", True)
AP_RUDDER_K_P = Property("fwjsb/ap/rudder/k-p", "s/rad", "rudder per roll rate", True)
AP_RUDDER_K_I = Property("fwjsb/ap/rudder/k-i", "1/(rad s)", "sideslip integral gain", True)
AP_RUDDER_LIMIT = Property("fwjsb/ap/rudder/limit", "-", "sideslip integral clamp", True)
AP_RUDDER_I = Property("fwjsb/ap/rudder/integral-state", "-", "sideslip integral", True)
AP_ELEVATOR_K_THETA = Property("fwjsb/ap/elevator/k-theta", "1/rad", "elevator per pitch error", True)
AP_ELEVATOR_K_Q = Property("fwjsb/ap/elevator/k-q", "s/rad", "elevator per pitch-rate error", True)
AP_ELEVATOR_K_I = Property("fwjsb/ap/elevator/k-i", "1/(rad s)", "pitch integral gain", True)
AP_ELEVATOR_LIMIT = Property("fwjsb/ap/elevator/limit", "-", "pitch integral clamp", True)
AP_ELEVATOR_I = Property("fwjsb/ap/elevator/integral-state", "-", "pitch integral", True)
AP_THROTTLE_K_I = Property("fwjsb/ap/throttle/k-i", "1/(N s)", "thrust integral gain", True)
AP_THROTTLE_LIMIT = Property("fwjsb/ap/throttle/limit", "-", "thrust integral clamp", True)
AP_THROTTLE_I = Property("fwjsb/ap/throttle/integral-state", "-", "thrust integral", True)
AP_SAMPLED_PHI = Property("fwjsb/ap/sampled/phi-rad", "rad", "bank at the end of the last run()", True)
AP_SAMPLED_THETA = Property("fwjsb/ap/sampled/theta-rad", "rad", "pitch at the end of the last run()", True)
AP_SAMPLED_P = Property("fwjsb/ap/sampled/p-rad_sec", "rad/s", "roll rate at the end of the last run()", True)
AP_SAMPLED_Q = Property("fwjsb/ap/sampled/q-rad_sec", "rad/s", "pitch rate at the end of the last run()", True)
AP_SAMPLED_R = Property("fwjsb/ap/sampled/r-rad_sec", "rad/s", "yaw rate at the end of the last run()", True)
AP_SENSOR_ERROR_PHI = Property("fwjsb/ap/sensor-error/phi-rad", "rad", "the estimate's bank error the loops read", True)
AP_SENSOR_ERROR_THETA = Property("fwjsb/ap/sensor-error/theta-rad", "rad", "the estimate's pitch error", True)
AP_SENSOR_ERROR_P = Property("fwjsb/ap/sensor-error/p-rad_sec", "rad/s", "the gyro's roll-rate error", True)
AP_SENSOR_ERROR_Q = Property("fwjsb/ap/sensor-error/q-rad_sec", "rad/s", "the gyro's pitch-rate error", True)
AP_SENSOR_ERROR_R = Property("fwjsb/ap/sensor-error/r-rad_sec", "rad/s", "the gyro's yaw-rate error", True)


# --- functions of the aircraft XML that fwjsb.airframe.model reads its coefficients from ------------------------
# (they are properties of the loaded model as well; the test above checks they exist)
XML_CL_TABLE = Property("aero/coefficient/CL_alpha_table", "-", "C_L(alpha) table with stall")
XML_CL_TOTAL = Property("aero/coefficient/CL_total", "-", "C_L sum: table + CL_q + CL_de terms")
XML_CD_SEPARATION = Property("aero/coefficient/CD_separation", "-", "post-stall drag table")
XML_CD0 = Property("aero/force/drag_basic", "lbf", "zero-lift drag (gain C_D0)")
XML_CD_LIFT = Property("aero/force/drag_lift", "lbf", "lift-dependent drag (gain k)")
XML_CD_ELEVATOR = Property("aero/force/drag_elevator", "lbf", "drag due to elevator (gain C_D_de)")
XML_CM0 = Property("aero/moment/pitch_zero", "lbf ft", "pitching moment at zero alpha (gain C_m0)")
XML_CM_ALPHA = Property("aero/moment/pitch_alpha", "lbf ft", "pitch stiffness (gain C_m_alpha)")
XML_CM_Q = Property("aero/moment/pitch_q", "lbf ft", "pitch damping (gain C_m_q)")
XML_CM_DE = Property("aero/moment/pitch_elevator", "lbf ft", "elevator power (gain C_m_de)")
XML_CL_P = Property("aero/moment/roll_p", "lbf ft", "roll damping (gain C_l_p)")
XML_CL_DA = Property("aero/moment/roll_aileron", "lbf ft", "aileron power (gain C_l_da)")
XML_CN_DR = Property("aero/moment/yaw_rudder", "lbf ft", "rudder power (gain C_n_dr)")
XML_ELEVATOR_SCALE = Property("fcs/elevator-demand-rad", "rad", "elevator command -> angle scale")
XML_AILERON_SCALE = Property("fcs/aileron-demand-rad", "rad", "aileron command -> angle scale")
XML_RUDDER_SCALE = Property("fcs/rudder-demand-rad", "rad", "rudder command -> angle scale")

CATALOGUE = tuple(v for v in globals().values() if isinstance(v, Property))
_ATTRIBUTES = tuple((k.lower(), v) for k, v in globals().items() if isinstance(v, Property))  # PropertyNodes' names


def writable_entries() -> tuple[tuple[str, Property], ...]:
    """(PropertyNodes attribute, entry) of every property fwjsb writes."""
    return tuple((attr, prop) for attr, prop in _ATTRIBUTES if prop.writable)
