"""JSBSim properties <-> the paper's reduced state, in SI: the one place where ft, lbf and slug stop.

Everything JSBSim reports passes through here on its way to the controller and the recorder, and
everything the inner loops command passes through here on its way to JSBSim.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from fwjsb.airframe.model import G0
from fwjsb.airframe.properties import PropertyNodes
from fwjsb.core.states import ReducedState

FT_TO_M = 0.3048
LBF_TO_N = 4.4482216152605
PSF_TO_PA = 47.880258980335843
SLUG_FT3_TO_KG_M3 = 515.3788183931961

_WGS84_A = 6378137.0
_WGS84_E2 = 6.69437999014e-3


@dataclass(frozen=True)
class GeoOrigin:
    """Where the local NED frame sits on the Earth (x north, y east, h up from this point's ground)."""

    latitude_rad: float = 0.0
    longitude_rad: float = 0.0

    @property
    def meridian_radius_m(self) -> float:
        s2 = math.sin(self.latitude_rad) ** 2
        return _WGS84_A * (1.0 - _WGS84_E2) / (1.0 - _WGS84_E2 * s2) ** 1.5

    @property
    def parallel_radius_m(self) -> float:
        """Radius of the circle of latitude (normal radius times cos(latitude))."""
        s2 = math.sin(self.latitude_rad) ** 2
        return _WGS84_A / math.sqrt(1.0 - _WGS84_E2 * s2) * math.cos(self.latitude_rad)

    def geodetic(self, x_m: float, y_m: float) -> tuple[float, float]:
        """(latitude, longitude) of a local point. Flat-Earth, exact to millimetres within a few km."""
        return (self.latitude_rad + x_m / self.meridian_radius_m,
                self.longitude_rad + y_m / self.parallel_radius_m)


class JSBSimAdapter:
    """Reads the reduced state and the inner loops' inputs from cached nodes; writes the actuators."""

    def __init__(self, nodes: PropertyNodes, origin: GeoOrigin):
        self.nodes = nodes
        self.origin = origin
        self._m_per_rad_lat = origin.meridian_radius_m
        self._m_per_rad_lon = origin.parallel_radius_m
        n = nodes
        # Bound getters, fetched once: the step reads through these without attribute lookups.
        self._get = tuple(node.get_double_value for node in (
            n.phi, n.p, n.theta, n.q, n.beta, n.r, n.alpha, n.airspeed, n.qbar, n.thrust))
        self._set_controls = (n.throttle_cmd.set_double_value, n.elevator_cmd.set_double_value,
                              n.aileron_cmd.set_double_value, n.rudder_cmd.set_double_value)
        self._get_power = tuple(node.get_double_value for node in (  # read at the guidance rate
            n.throttle_pos, n.motor_current, n.prop_rpm, n.load_factor))
        self._get_airspeed = n.airspeed.get_double_value
        self._get_state = tuple(node.get_double_value for node in (
            n.airspeed, n.gamma, n.theta, n.q, n.alpha, n.latitude, n.longitude, n.altitude, n.psi, n.course,
            n.ground_speed, n.phi, n.beta, n.p, n.r, n.thrust, n.specific_force_x))

    # --- the hot path (every JSBSim step) ---------------------------------------------------------------
    def read_inner(self) -> tuple[float, ...]:
        """(phi, p, theta, q, beta, r, alpha [rad, rad/s], airspeed [m/s], qbar [Pa], thrust [N])."""
        g = self._get
        return (g[0](), g[1](), g[2](), g[3](), g[4](), g[5](), g[6](),
                g[7]() * FT_TO_M, g[8]() * PSF_TO_PA, g[9]() * LBF_TO_N)

    def write_controls(self, throttle: float, elevator: float, aileron: float, rudder: float) -> None:
        s = self._set_controls
        s[0](throttle)
        s[1](elevator)
        s[2](aileron)
        s[3](rudder)

    # --- the guidance rate ------------------------------------------------------------------------------
    def read_state(self, t_s: float) -> ReducedState:
        g = self._get_state
        v, gamma, theta, q, alpha, lat, lon, h_ft = g[0](), g[1](), g[2](), g[3](), g[4](), g[5](), g[6](), g[7]()
        psi, course, vg, phi, beta, p, r, thrust = g[8](), g[9](), g[10](), g[11](), g[12](), g[13](), g[14](), g[15]()
        accel_x = g[16]() * G0
        return ReducedState._make((  # in ReducedState's field order (_make: half the cost of the constructor)
            t_s, v * FT_TO_M, gamma, theta, q, alpha,
            (lat - self.origin.latitude_rad) * self._m_per_rad_lat,
            (lon - self.origin.longitude_rad) * self._m_per_rad_lon,
            h_ft * FT_TO_M, psi, course, vg * FT_TO_M, phi, beta, p, r, thrust * LBF_TO_N, accel_x))

    def read_power(self, max_volts: float) -> tuple[float, float, float, float]:
        """(electrical power [W], motor current [A], propeller speed [rpm], load factor [-]).

        JSBSim's brushless DC motor drives the coil with V = throttle position x max volts (its Calculate()),
        so the battery delivers V I: the electrical power, not the shaft power JSBSim calls power-hp. The position,
        not the command: what the motor sees (the aircraft XML makes it motor_efficiency x the command)."""
        throttle, current, rpm, load_factor = self._get_power
        i = current()
        return throttle() * max_volts * i, i, rpm(), load_factor()

    def read_airspeed_mps(self) -> float:
        return self._get_airspeed() * FT_TO_M

    def read_thrust_n(self) -> float:
        return self.nodes.thrust.get_double_value() * LBF_TO_N

    def start_cosine_gust(self, amplitude_mps: float, to_ned: tuple[float, float, float], length_s: float) -> None:
        """JSBSim's 1 - cos gust in the local frame, started now: rise over half the length, fall over the other."""
        n = self.nodes
        half = 0.5 * length_s
        for node, value in ((n.gust_startup, half), (n.gust_steady, 0.0), (n.gust_end, half),
                            (n.gust_magnitude, amplitude_mps / FT_TO_M), (n.gust_frame, 3.0),
                            (n.gust_x, to_ned[0]), (n.gust_y, to_ned[1]), (n.gust_z, to_ned[2]),
                            (n.gust_start, 1.0)):
            node.set_double_value(value)

    def read_total_wind_ned_mps(self) -> tuple[float, float, float]:
        """The air mass's velocity here and now (steady wind + gust + turbulence; where it blows TO), m/s."""
        n = self.nodes
        return (n.total_wind_north.get_double_value() * FT_TO_M, n.total_wind_east.get_double_value() * FT_TO_M,
                n.total_wind_down.get_double_value() * FT_TO_M)

    def air_density_kg_m3(self) -> float:
        return self.nodes.rho.get_double_value() * SLUG_FT3_TO_KG_M3

    def on_ground(self) -> bool:
        """JSBSim's contacts (if the aircraft has any) or the CG within 0.1 ft of the ground."""
        return self.nodes.wow.get_double_value() > 0.5 or self.nodes.altitude_agl.get_double_value() < 0.1

    def read_agl_m(self) -> float:
        return self.nodes.altitude_agl.get_double_value() * FT_TO_M

    def read_attitude(self) -> tuple[float, float]:
        """(bank, pitch), rad."""
        return self.nodes.phi.get_double_value(), self.nodes.theta.get_double_value()

    def set_wind_ned_mps(self, north: float, east: float, down: float) -> None:
        """The steady wind, exactly, and its heading, which JSBSim's turbulence is aligned with (FGWinds' psiw; 0
        without a horizontal wind). JSBSim works the heading out at each step only while the wind has a north component
        (FGWinds::Run: `if (vWindNED(eX) != 0.0) psiw = atan2(...)`), so a wind straight from the east or west, or
        none, kept the heading of the ulp noise the initial-condition writes leave in the wind: 90 deg, 180, or any
        in calm air (the turbulence's axes turned with it). Writing the heading rewrites the wind from its magnitude,
        without its down component (FGWinds::SetWindPsi), and is lost on a zero wind: so the components, then the
        heading, then the components again."""
        n = self.nodes
        components = ((n.wind_north, north / FT_TO_M), (n.wind_east, east / FT_TO_M), (n.wind_down, down / FT_TO_M))
        for node, value in components:
            node.set_double_value(value)
        n.wind_heading.set_double_value(math.atan2(east, north) % (2.0 * math.pi) if north or east else 0.0)
        for node, value in components:
            node.set_double_value(value)

    def set_milspec_turbulence(self, wind_at_20ft_mps: float, severity: int, seed: int) -> None:
        n = self.nodes
        n.random_seed.set_double_value(seed)
        n.turb_type.set_double_value(3)
        n.turb_wind_20ft.set_double_value(wind_at_20ft_mps / FT_TO_M)
        n.turb_severity.set_double_value(severity)

    def set_initial_conditions(self, x_m: float, y_m: float, h_m: float, airspeed_mps: float,
                               psi_rad: float, gamma_rad: float, alpha_rad: float, phi_rad: float = 0.0) -> None:
        """Initial state in still air (the trim is found there)."""
        n = self.nodes
        self._set_ic_wind(0.0, 0.0)
        self._set_ic_position(x_m, y_m, h_m)
        n.ic_psi.set_double_value(psi_rad)
        n.ic_phi.set_double_value(phi_rad)
        n.ic_beta.set_double_value(0.0)
        for node in (n.ic_p, n.ic_q, n.ic_r):
            node.set_double_value(0.0)
        # JSBSim's IC keeps what was set last: the air-relative velocity goes last.
        n.ic_gamma.set_double_value(gamma_rad)
        n.ic_alpha.set_double_value(alpha_rad)
        n.ic_airspeed.set_double_value(airspeed_mps / FT_TO_M)

    def set_initial_conditions_in_wind(self, x_m: float, y_m: float, h_m: float, airspeed_mps: float,
                                       psi_rad: float, gamma_rad: float, theta_rad: float, phi_rad: float,
                                       wind_ned_mps: tuple[float, float, float]) -> None:
        """The same air-relative state (zero sideslip) in a steady horizontal wind: the inertial velocity is
        the air velocity plus the wind. run_ic copies the IC wind to the atmosphere."""
        n = self.nodes
        north, east, _ = wind_ned_mps
        self._set_ic_wind(north, east)
        self._set_ic_position(x_m, y_m, h_m)
        n.ic_psi.set_double_value(psi_rad)
        n.ic_theta.set_double_value(theta_rad)
        n.ic_phi.set_double_value(phi_rad)
        v = airspeed_mps / FT_TO_M
        n.ic_v_north.set_double_value(v * math.cos(gamma_rad) * math.cos(psi_rad) + north / FT_TO_M)
        n.ic_v_east.set_double_value(v * math.cos(gamma_rad) * math.sin(psi_rad) + east / FT_TO_M)
        n.ic_v_down.set_double_value(-v * math.sin(gamma_rad))

    def _set_ic_wind(self, north_mps: float, east_mps: float) -> None:
        n = self.nodes
        n.ic_wind_speed.set_double_value(math.hypot(north_mps, east_mps) / FT_TO_M)
        n.ic_wind_direction.set_double_value(math.degrees(math.atan2(east_mps, north_mps)))

    def _set_ic_position(self, x_m: float, y_m: float, h_m: float) -> None:
        n = self.nodes
        lat, lon = self.origin.geodetic(x_m, y_m)
        n.ic_terrain.set_double_value(0.0)
        n.ic_latitude.set_double_value(lat)
        n.ic_longitude.set_double_value(lon)
        n.ic_altitude.set_double_value(h_m / FT_TO_M)
