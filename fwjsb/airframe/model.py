"""The aircraft's data, read from its JSBSim XML: one source of truth for every model in fwjsb.

The reduced (point-mass) plant, the paper's controller (L and D in eq. control_T1/T2) and the inner loops
(thrust inversion, elevator from the paper's tau) all need the airplane's numbers. They read them here,
from the same files JSBSim flies, and tests/test_airframe.py checks that what this module computes
equals what JSBSim computes on the loaded model.
"""

from __future__ import annotations

import bisect
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from functools import cached_property, lru_cache
from pathlib import Path
from typing import NamedTuple

import numpy as np

from fwjsb.airframe import properties as P
from fwjsb.core.errors import InputError
from fwjsb.core.resources import AIRCRAFT_DIR

G0 = 9.80665  # m/s^2, JSBSim's standard gravity


def interp_scalar(x: float, xs: tuple[float, ...], ys: tuple[float, ...]) -> float:
    """np.interp for one float, ~5x cheaper (the controller calls it every step); clamps at the ends.
    NaN in, NaN out (so that a non-finite state reaches the fault monitor)."""
    if x != x:
        return x
    if x <= xs[0]:
        return ys[0]
    if x >= xs[-1]:
        return ys[-1]
    i = bisect.bisect_right(xs, x)
    x0, x1 = xs[i - 1], xs[i]
    if x1 == x0:
        return ys[i]
    return ys[i - 1] + (ys[i] - ys[i - 1]) * (x - x0) / (x1 - x0)


def interp_pair(x: float, xs: tuple[float, ...], ys: tuple[float, ...], zs: tuple[float, ...]) -> tuple[float, float]:
    """(interp_scalar(x, xs, ys), interp_scalar(x, xs, zs)) with one search: two tables on one grid."""
    if x != x:
        return x, x
    if x <= xs[0]:
        return ys[0], zs[0]
    if x >= xs[-1]:
        return ys[-1], zs[-1]
    i = bisect.bisect_right(xs, x)
    x0, x1 = xs[i - 1], xs[i]
    if x1 == x0:
        return ys[i], zs[i]
    dx, width = x - x0, x1 - x0  # same operations as interp_scalar (same bits)
    return ys[i - 1] + (ys[i] - ys[i - 1]) * dx / width, zs[i - 1] + (zs[i] - zs[i - 1]) * dx / width


RHO_SL = 1.225  # kg/m^3, ISA sea level
ISA_T_SL_K = 288.15  # ISA sea-level temperature
ISA_LAPSE_K_PER_M = 0.0065  # ISA troposphere lapse rate
ISA_DENSITY_EXPONENT = 4.25588  # g / (R lapse) - 1 in the troposphere's density law


def isa_density_kg_m3(h_m: float) -> float:
    """The ISA troposphere's air density at altitude h (JSBSim's standard atmosphere, below 11 km)."""
    return RHO_SL * (1.0 - ISA_LAPSE_K_PER_M * h_m / ISA_T_SL_K) ** ISA_DENSITY_EXPONENT


def eas2tas(h_m: float) -> float:
    """True over equivalent airspeed at altitude h in the ISA: sqrt(rho_SL / rho) (AP_Baro::get_EAS2TAS from the
    ISA density; 1.0048 at 100 m)."""
    return math.sqrt(RHO_SL / isa_density_kg_m3(h_m))


@dataclass(frozen=True)
class Propeller:
    diameter_m: float
    ixx_kg_m2: float  # the physical rotor, which fwjsb flies: <physical_ixx> if the file has one, else <ixx>
    jsbsim_ixx_kg_m2: float  # <ixx>, what plain JSBSim reads (the rotor its trim converges on, docs/aircraft.md)
    j_table: np.ndarray  # advance ratio J = V / (n D)
    ct_table: np.ndarray  # thrust coefficient, T = C_T rho n^2 D^4
    cp_table: np.ndarray  # power coefficient, P = C_P rho n^3 D^5

    def ct(self, j):
        return np.interp(j, self.j_table, self.ct_table)

    def cp(self, j):
        return np.interp(j, self.j_table, self.cp_table)


@dataclass(frozen=True)
class Motor:
    """JSBSim's brushless DC motor: steady state rpm = (V - I R) Kv, I = Q / Kt + I0."""

    kv_rpm_per_v: float
    resistance_ohm: float
    no_load_current_a: float
    max_volts: float

    @property
    def torque_constant_nm_per_a(self) -> float:
        return 60.0 / (2.0 * math.pi * self.kv_rpm_per_v)


class HullPoint(NamedTuple):
    """A point where the airframe meets the ground first (gear, wing tip, tail): body axes from the CG, m."""

    name: str  # "right wing tip"
    x_m: float  # forward
    y_m: float  # right
    z_m: float  # down


@dataclass(frozen=True)
class Airframe:
    name: str
    xml_path: Path
    mass_kg: float
    ixx_kg_m2: float
    iyy_kg_m2: float
    izz_kg_m2: float
    wing_area_m2: float
    span_m: float
    chord_m: float
    alpha_table_rad: np.ndarray
    cl_table: np.ndarray
    cd_sep_table: np.ndarray
    cl_q: float
    cl_de: float
    cd0: float
    k_induced: float
    cd_de: float  # drag per rad of |elevator| (not in the paper's D)
    cm0: float
    cm_alpha: float
    cm_q: float
    cm_de: float
    cl_p: float  # roll damping, per rad of p b / (2 V)
    cl_da: float  # per rad of aileron
    cn_dr: float  # per rad of rudder
    elevator_max_rad: float
    aileron_max_rad: float
    rudder_max_rad: float
    propeller: Propeller
    motor: Motor
    # the points where the airframe meets the ground first: the XML's JSBSim <contact>s and its <fwjsb_hull> points
    hull: tuple[HullPoint, ...] = ()
    # derived once (__post_init__): the tables as tuples of floats for the per-step scalar interpolation,
    # and the lift slope of the table's linear part (around alpha = 0), per rad
    _alpha_tuple: tuple[float, ...] = field(init=False, repr=False, compare=False)
    _cl_tuple: tuple[float, ...] = field(init=False, repr=False, compare=False)
    _cd_sep_tuple: tuple[float, ...] = field(init=False, repr=False, compare=False)
    cl_alpha_per_rad: float = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        derived = {"_alpha_tuple": self.alpha_table_rad, "_cl_tuple": self.cl_table,
                   "_cd_sep_tuple": self.cd_sep_table}
        for name, table in derived.items():
            object.__setattr__(self, name, tuple(map(float, table)))
        i = int(np.searchsorted(self.alpha_table_rad, 0.0))
        slope = (self.cl_table[i + 1] - self.cl_table[i]) / (self.alpha_table_rad[i + 1] - self.alpha_table_rad[i])
        object.__setattr__(self, "cl_alpha_per_rad", float(slope))

    # --- aerodynamics of the longitudinal plane (the paper's L and D) -------------------------------
    def cl_static(self, alpha_rad):
        """C_L(alpha) from the stall table, without rate or elevator terms."""
        return np.interp(alpha_rad, self.alpha_table_rad, self.cl_table)

    def cl(self, alpha_rad, q_rad_s=0.0, v_mps=1.0, elevator_rad=0.0):
        return (self.cl_static(alpha_rad) + self.cl_q * self.chord_m / (2.0 * v_mps) * q_rad_s
                + self.cl_de * elevator_rad)

    def cd(self, alpha_rad, cl):
        return self.cd0 + self.k_induced * cl * cl + np.interp(alpha_rad, self.alpha_table_rad,
                                                               self.cd_sep_table)

    def lift_drag_n(self, alpha_rad: float, v_mps: float, rho: float = RHO_SL) -> tuple[float, float]:
        """Lift and drag (N) at alpha and airspeed, rate and elevator terms left out (the paper's L, D)."""
        cl, cd_sep = interp_pair(alpha_rad, self._alpha_tuple, self._cl_tuple, self._cd_sep_tuple)
        cd = self.cd0 + self.k_induced * cl * cl + cd_sep
        qs = 0.5 * rho * v_mps * v_mps * self.wing_area_m2
        return qs * cl, qs * cd

    @property
    def stall_alpha_rad(self) -> float:
        """Angle of attack of C_L max."""
        pos = self.alpha_table_rad > 0
        return float(self.alpha_table_rad[pos][np.argmax(self.cl_table[pos])])

    @property
    def cl_max(self) -> float:
        return float(np.max(self.cl_table))

    def best_lift_to_drag_alpha_rad(self) -> float:
        return self._best_lift_to_drag_alpha_rad

    @cached_property
    def _best_lift_to_drag_alpha_rad(self) -> float:  # once per airframe: every flight asks for it twice
        a = np.linspace(0.001, self.stall_alpha_rad, 2000)
        cl = self.cl_static(a)
        return float(a[np.argmax(cl / self.cd(a, cl))])

    def level_flight_airspeed_mps(self, cl: float, rho: float = RHO_SL, g: float = G0) -> float:
        """Airspeed at which lift at coefficient cl carries the weight: sqrt(2 m g / (rho S C_L))."""
        return math.sqrt(2.0 * self.mass_kg * g / (rho * self.wing_area_m2 * cl))

    def stall_speed_mps(self, rho: float = RHO_SL) -> float:
        return self.level_flight_airspeed_mps(self.cl_max, rho)

    # --- propulsion: steady-state thrust of motor + propeller ----------------------------------------
    def steady_thrust_n(self, throttle, v_mps, rho: float = RHO_SL):
        """Thrust once the rotor has settled at this throttle (solves the motor/propeller balance).

        Scalars give a float; arrays (broadcast together) give an array, solved all at once."""
        throttle, v = np.broadcast_arrays(np.asarray(throttle, dtype=float), np.asarray(v_mps, dtype=float))
        lo = np.full(throttle.shape, 1.0)
        hi = np.full(throttle.shape, self.motor.max_volts * self.motor.kv_rpm_per_v / 60.0 * 1.05)  # rev/s
        volts = throttle * self.motor.max_volts
        for _ in range(60):  # bisection on rotor speed: motor voltage demand rises with n
            n = 0.5 * (lo + hi)
            too_fast = self._volts_for_rotor_speed(n, v, rho) > volts
            hi = np.where(too_fast, n, hi)
            lo = np.where(too_fast, lo, n)
        n = 0.5 * (lo + hi)
        d = self.propeller.diameter_m
        thrust = self.propeller.ct(v / (n * d)) * rho * n * n * d**4
        return float(thrust) if thrust.ndim == 0 else thrust

    def _volts_for_rotor_speed(self, n_rev_s, v_mps, rho: float):
        d = self.propeller.diameter_m
        j = v_mps / (n_rev_s * d)
        torque = np.abs(self.propeller.cp(j)) * rho * n_rev_s**2 * d**5 / (2.0 * math.pi)
        current = torque / self.motor.torque_constant_nm_per_a + self.motor.no_load_current_a
        return n_rev_s * 60.0 / self.motor.kv_rpm_per_v + current * self.motor.resistance_ohm


# ---------------------------------------------------------------------------------------------------
# Reading the XML
# ---------------------------------------------------------------------------------------------------
_TO_SI = {"M": 1.0, "FT": 0.3048, "IN": 0.0254, "M2": 1.0, "FT2": 0.09290304, "KG": 1.0,
          "LBS": 0.45359237, "KG*M2": 1.0, "SLUG*FT2": 1.35581795, "DEG": math.pi / 180, "RAD": 1.0}


def _number(el: ET.Element | None, where: str) -> float:
    if el is None or el.text is None:
        raise InputError(where, "missing from the aircraft XML")
    unit = el.get("unit", "")
    try:
        return float(el.text) * _TO_SI.get(unit, 1.0)
    except ValueError:
        raise InputError(where, f"not a number: {el.text.strip()!r}") from None


_LENGTHS = ("M", "FT", "IN")  # the units a JSBSim <location> takes


def _location_m(loc: ET.Element, where: str) -> tuple[float, float, float]:
    """A JSBSim <location> in metres (JSBSim's default unit is the inch), structural frame: finite numbers."""
    if loc is None:
        raise InputError(where, "missing from the aircraft XML")
    unit = loc.get("unit", "IN")
    if unit not in _LENGTHS:
        raise InputError(where, f"unit {unit!r:.20} is not a length ({', '.join(_LENGTHS)})")
    point = tuple(_number(loc.find(axis), f"{where}/{axis}") * _TO_SI[unit] for axis in "xyz")
    if not all(map(math.isfinite, point)):
        raise InputError(where, f"not a finite point: {point}")
    return point


def _hull(root: ET.Element, cg: tuple[float, float, float], where: str) -> tuple[HullPoint, ...]:
    """Every JSBSim contact and <fwjsb_hull> point, from the CG in body axes: the structural frame's x is aft and z
    up, the body's x forward and z down."""
    points = []
    for el in [*root.findall("ground_reactions/contact"), *root.findall("fwjsb_hull/point")]:
        x, y, z = _location_m(el.find("location"), f"{where}: contact {el.get('name', '')} location")
        name = el.get("name", "contact").replace("_", " ").lower()
        points.append(HullPoint(name, cg[0] - x, y - cg[1], cg[2] - z))
    return tuple(points)


def _function(root: ET.Element, name: str) -> ET.Element:
    for f in root.iter("function"):
        if f.get("name") == name:
            return f
    raise InputError(name, "function missing from the aircraft XML (fwjsb reads its coefficients)")


def _function_gain(root: ET.Element, name: str) -> float:
    """The constant <value> of a product function `coefficient * properties...`."""
    return _number(_function(root, name).find("product/value"), name)


def _function_table(root: ET.Element, name: str) -> np.ndarray:
    data = _function(root, name).find("table/tableData")
    rows = np.array([[float(x) for x in line.split()] for line in data.text.strip().splitlines()])
    return rows


def _scale_range(root: ET.Element, name: str) -> float:
    for el in root.iter("aerosurface_scale"):
        if el.get("name") == name:
            return _number(el.find("range/max"), name)
    raise InputError(name, "aerosurface_scale missing from the aircraft XML")


def _parse_xml(path: Path) -> ET.Element:
    try:
        return ET.parse(path).getroot()
    except ET.ParseError as e:
        raise InputError(str(path), f"malformed XML ({e})") from None


def aircraft_xml_path(name_or_path: str | Path) -> Path:
    """aircraft/NAME/NAME.xml for a shipped name, or an explicit path to an XML file."""
    p = Path(name_or_path)
    if p.suffix == ".xml":
        if not p.is_file():
            raise InputError("aircraft", f"no such file: {p}")
        return p.resolve()
    candidate = AIRCRAFT_DIR / str(name_or_path) / f"{name_or_path}.xml"
    if not candidate.is_file():
        from fwjsb.core.resources import aircraft_names

        raise InputError("aircraft", f"unknown aircraft {str(name_or_path)!r} "
                         f"(shipped: {', '.join(aircraft_names())})")
    return candidate


@lru_cache(maxsize=8)
def load_airframe(name_or_path: str) -> Airframe:
    path = aircraft_xml_path(name_or_path)
    root = _parse_xml(path)
    if root.tag != "fdm_config":
        raise InputError(str(path), f"not a JSBSim aircraft (root element <{root.tag}>)")
    engines = path.parent / "Engines"
    eng_el = root.find("propulsion/engine")
    thr_el = root.find("propulsion/engine/thruster")
    if eng_el is None or thr_el is None:
        raise InputError(str(path), "no <propulsion><engine><thruster> block")
    motor_root = _parse_xml(engines / f"{eng_el.get('file')}.xml")
    prop_root = _parse_xml(engines / f"{thr_el.get('file')}.xml")
    if motor_root.tag != "brushless_dc_motor":
        raise InputError(str(path), "fwjsb's thrust model expects a <brushless_dc_motor> engine")

    def prop_table(name):
        for t in prop_root.iter("table"):
            if t.get("name") == name:
                return np.array([[float(x) for x in ln.split()]
                                 for ln in t.find("tableData").text.strip().splitlines()])
        raise InputError(str(path), f"propeller table {name} missing")

    ct, cp = prop_table("C_THRUST"), prop_table("C_POWER")
    propeller = Propeller(
        diameter_m=_number(prop_root.find("diameter"), "propeller diameter"),
        ixx_kg_m2=_number(prop_root.find("physical_ixx"), "propeller physical_ixx")
        if prop_root.find("physical_ixx") is not None else _number(prop_root.find("ixx"), "propeller ixx"),
        jsbsim_ixx_kg_m2=_number(prop_root.find("ixx"), "propeller ixx"),
        j_table=ct[:, 0], ct_table=ct[:, 1], cp_table=np.interp(ct[:, 0], cp[:, 0], cp[:, 1]))
    motor = Motor(
        kv_rpm_per_v=_number(motor_root.find("velocityconstant"), "motor velocityconstant"),
        resistance_ohm=_number(motor_root.find("coilresistance"), "motor coilresistance"),
        no_load_current_a=_number(motor_root.find("noloadcurrent"), "motor noloadcurrent"),
        max_volts=_number(motor_root.find("maxvolts"), "motor maxvolts"))

    cl_rows = _function_table(root, P.XML_CL_TABLE.name)
    sep_rows = _function_table(root, P.XML_CD_SEPARATION.name)
    alpha = np.radians(cl_rows[:, 0])
    cl_total = _function(root, P.XML_CL_TOTAL.name).findall("sum/product/value")
    mb = root.find("mass_balance")
    metrics = root.find("metrics")
    return Airframe(
        name=path.stem, xml_path=path,
        mass_kg=_number(mb.find("emptywt"), "mass_balance/emptywt"),
        ixx_kg_m2=_number(mb.find("ixx"), "mass_balance/ixx"),
        iyy_kg_m2=_number(mb.find("iyy"), "mass_balance/iyy"),
        izz_kg_m2=_number(mb.find("izz"), "mass_balance/izz"),
        wing_area_m2=_number(metrics.find("wingarea"), "metrics/wingarea"),
        span_m=_number(metrics.find("wingspan"), "metrics/wingspan"),
        chord_m=_number(metrics.find("chord"), "metrics/chord"),
        alpha_table_rad=alpha, cl_table=cl_rows[:, 1],
        cd_sep_table=np.interp(alpha, np.radians(sep_rows[:, 0]), sep_rows[:, 1]),
        cl_q=_number(cl_total[0], "CL_q"), cl_de=_number(cl_total[1], "CL_de"),
        cd0=_function_gain(root, P.XML_CD0.name),
        k_induced=_function_gain(root, P.XML_CD_LIFT.name),
        cd_de=_function_gain(root, P.XML_CD_ELEVATOR.name),
        cm0=_function_gain(root, P.XML_CM0.name),
        cm_alpha=_function_gain(root, P.XML_CM_ALPHA.name),
        cm_q=_function_gain(root, P.XML_CM_Q.name),
        cm_de=_function_gain(root, P.XML_CM_DE.name),
        cl_p=_function_gain(root, P.XML_CL_P.name),
        cl_da=_function_gain(root, P.XML_CL_DA.name),
        cn_dr=_function_gain(root, P.XML_CN_DR.name),
        elevator_max_rad=_scale_range(root, P.XML_ELEVATOR_SCALE.name),
        aileron_max_rad=_scale_range(root, P.XML_AILERON_SCALE.name),
        rudder_max_rad=_scale_range(root, P.XML_RUDDER_SCALE.name),
        propeller=propeller, motor=motor,
        hull=_hull(root, _location_m(mb.find("location[@name='CG']"), f"{path}: mass_balance/CG"), str(path)))
