"""The paper's full controller (Flores, Flores, Montes de Oca), as pure functions plus a thin wrapper.

Longitudinal (eq. control_T1, control_T2, T_control, alpha_comand, control_tau) and lateral
(eq. sdot, control_omega) laws are pure functions of (state, reference, gains) returning frozen records;
`FloresController` keeps the only state the law has (the virtual particle's s) and the Lyapunov P.

Where m and g re-enter (the paper derives the laws with m = I_y = 1 and g absorbed, eq.
longitudinal_simple), we restore them so that the closed-loop error dynamics are exactly the proof's:
    u1 = D + m g sin(gamma) - m k_v v~                 ->  v~'     = -k_v v~        (eq. vv)
    u2 = -L + m g cos(gamma) - m v k_gamma gamma~      ->  gamma~' = -k_gamma gamma~ (eq. vgamma)
    tau = I_y (q_d' - k_theta1 theta~1 - k_theta2 theta~2)  ->  theta~' = A~ theta~  (eq. vtheta)
L and D are evaluated at the current alpha = theta - gamma and airspeed (the airplane's alpha is not an
input: it follows theta, which the pitch loop drives to theta_d).

`mode="paper"` is the law as printed. `PracticalChanges` holds the named, switchable changes that a
real airframe needs (docs/practical-changes.md says why, and what each does to the metrics).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import NamedTuple

import numpy as np

from fwjsb.airframe.model import G0, RHO_SL, Airframe
from fwjsb.control.law import LawOutput
from fwjsb.control.lyapunov import LYAPUNOV_COLUMNS, lyapunov_columns, pitch_lyapunov_matrix
from fwjsb.core.numerics import max_abs, rms
from fwjsb.core.paths import Path, wrap_angle
from fwjsb.core.states import Command, ReducedState


# --------------------------------------------------------------------------------------------------
# Gains and switches
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class FloresGains:
    """Gains of the law; defaults are the paper's Sec. IV values where it gives them."""

    k_v: float = 50.0  # 1/s, airspeed error (eq. control_T1)
    k_gamma: float = 2.0  # 1/s, flight-path error (eq. control_T2)
    k_theta1: float = 10.0  # 1/s^2, pitch error (eq. control_tau)
    k_theta2: float = 5.0  # 1/s, pitch-rate error (eq. control_tau)
    k_s: float = 2.0  # m/s, virtual particle (eq. sdot)
    k_omega: float = 20.25  # rad/s, heading switching gain (eq. control_omega)
    psi_a: float = math.pi / 2.1  # rad, largest approach angle (Sec. IV)
    k_delta: float = 0.5  # 1/m, approach-angle slope: not given in the paper (docs/paper-choices.md)
    sign: str = "exact"  # "exact" (the paper) or "tanh" (boundary layer tanh(x / sign_epsilon))
    sign_epsilon: float = 0.05
    thrust_max_n: float = math.inf  # the paper has no thrust limit
    alpha_min_rad: float = -math.pi / 2  # limits on alpha_d (the paper has none)
    alpha_max_rad: float = math.pi / 2

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "sign":
                if value not in ("exact", "tanh"):
                    raise ValueError(f"sign: must be exact or tanh, got {value!r}")
            elif isinstance(value, float | int) and not math.isnan(value):
                if f.name.startswith("alpha_"):
                    continue
                if value <= 0:
                    raise ValueError(f"{f.name}: must be > 0, got {value}")
            else:
                raise ValueError(f"{f.name}: must be a number, got {value!r}")
        if self.alpha_min_rad >= self.alpha_max_rad:
            raise ValueError("alpha_min_rad: must be below alpha_max_rad")


@dataclass(frozen=True)
class PracticalChanges:
    """Named departures from the printed law, each off in `paper` mode (docs/practical-changes.md)."""

    signed_thrust: bool = False  # T = u1 / cos(alpha), clipped at 0, instead of T = |u| (eq. T_control)
    alpha_from_lift_slope: bool = False  # alpha_d = alpha + (u2 - T sin a)/(qbar S CL_a + T cos a) (eq. alpha_comand)
    turn_compensation: bool = False  # normal force / cos(phi), theta_d = gamma_d + alpha_d cos(phi), q_d
    cross_term_weight: float = 1.0  # weight on -v e_d (sin psi~ - sin delta)/(psi~ - delta) (eq. control_omega)
    heading_gain: float = 0.0  # > 0: k (psi~ - delta) replaces k_omega sign(psi~ - delta) (eq. control_omega)
    course_and_ground_speed: bool = False  # lateral law on course over ground and ground speed (wind)
    cross_track_integral: float = 0.0  # 1/(m s): integral of e_d added to e_d inside delta(e_d)

    @property
    def any(self) -> bool:
        return self != PracticalChanges()


PAPER = PracticalChanges()
CROSS_TRACK_INTEGRAL_BAND_M = 3.0  # the cross-track integral only runs this close to the path


# --------------------------------------------------------------------------------------------------
# The approach angle delta(e_d) and the sign function
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class TanhApproach:
    """delta(e_d) = -psi_a tanh(k_delta e_d): saturated, and e_d delta(e_d) <= 0 for every e_d.

    Any object with value(e_d), derivative(e_d) and value_and_derivative(e_d) satisfying that sign
    condition can replace it.
    """

    psi_a: float
    k_delta: float

    def value_and_derivative(self, e_d: float) -> tuple[float, float]:
        """(value, derivative) with one tanh: what the law needs every step."""
        t = math.tanh(self.k_delta * e_d)
        return -self.psi_a * t, -self.psi_a * self.k_delta * (1.0 - t * t)

    def value(self, e_d: float) -> float:
        return -self.psi_a * math.tanh(self.k_delta * e_d)

    def derivative(self, e_d: float) -> float:
        t = math.tanh(self.k_delta * e_d)
        return -self.psi_a * self.k_delta * (1.0 - t * t)


def make_sign(mode: str, epsilon: float):
    if mode == "exact":
        return lambda x: (x > 0.0) - (x < 0.0)
    inv = 1.0 / epsilon
    return lambda x: math.tanh(x * inv)


def sin_difference_ratio(a: float, b: float) -> float:
    """(sin a - sin b) / (a - b), finite at a = b (where it is cos a).

    sin a - sin b = 2 cos((a+b)/2) sin((a-b)/2), so the ratio is cos((a+b)/2) sinc((a-b)/2).
    """
    h = 0.5 * (a - b)
    sinc = 1.0 - h * h / 6.0 if abs(h) < 1e-4 else math.sin(h) / h
    return math.cos(0.5 * (a + b)) * sinc


# --------------------------------------------------------------------------------------------------
# The laws
# --------------------------------------------------------------------------------------------------
class LongitudinalOutput(NamedTuple):
    thrust_n: float
    alpha_d_rad: float
    theta_d_rad: float
    q_d_rad_s: float
    tau_n_m: float
    u1_n: float
    u2_n: float
    v_err_mps: float
    gamma_err_rad: float
    theta1_err_rad: float
    theta2_err_rad_s: float


@dataclass(frozen=True)
class AirplaneConstants:
    mass_kg: float
    iyy_kg_m2: float
    g: float = G0
    rho: float = RHO_SL


def longitudinal_law(v: float, gamma: float, theta: float, q: float, alpha: float, phi: float,
                     v_d: float, gamma_d: float, q_d_dot: float, gains: FloresGains, airframe: Airframe,
                     k: AirplaneConstants, changes: PracticalChanges = PAPER) -> LongitudinalOutput:
    m, g = k.mass_kg, k.g
    lift, drag = airframe.lift_drag_n(alpha, v, k.rho)
    v_err = v - v_d
    gamma_err = gamma - gamma_d
    u1 = drag + m * g * math.sin(gamma) - m * gains.k_v * v_err  # eq. control_T1
    weight_normal = m * g * math.cos(gamma)
    if changes.turn_compensation:  # in a bank only L cos(phi) acts in the vertical plane
        weight_normal /= max(math.cos(phi), 0.2)
    u2 = -lift + weight_normal - m * v * gains.k_gamma * gamma_err  # eq. control_T2
    if changes.signed_thrust:
        thrust = u1 / math.cos(alpha)  # the propeller pushes along the body axis; it cannot pull back
    else:
        thrust = math.hypot(u1, u2)  # eq. T_control
    thrust = 0.0 if thrust < 0.0 else (gains.thrust_max_n if thrust > gains.thrust_max_n else thrust)
    if changes.alpha_from_lift_slope:
        # u2 is the normal force wanted beyond L(alpha); the thrust already gives T sin(alpha) of it. The
        # shortfall goes to lift through the slope d(L + T sin alpha)/d alpha = qbar S CL_alpha + T cos alpha.
        qs = 0.5 * k.rho * v * v * airframe.wing_area_m2
        shortfall = u2 - thrust * math.sin(alpha)
        alpha_d = alpha + shortfall / (qs * airframe.cl_alpha_per_rad + thrust * math.cos(alpha) + 1e-9)
    else:
        alpha_d = math.asin(max(-1.0, min(1.0, u2 / thrust))) if thrust > 0.0 else 0.0  # eq. alpha_comand
    lo, hi = gains.alpha_min_rad, gains.alpha_max_rad
    alpha_d = lo if alpha_d < lo else (hi if alpha_d > hi else alpha_d)
    if changes.turn_compensation:
        theta_d = gamma_d + alpha_d * math.cos(phi)  # pitch seen by the attitude is alpha cos(phi) in a bank
        q_d = g / max(v, 1.0) * math.sin(phi) * math.tan(phi) * math.cos(theta)  # steady-turn pitch rate
    else:
        theta_d = alpha_d + gamma_d  # eq. alpha_comand: theta_d = alpha_d + gamma_d
        q_d = 0.0  # theta_d held between updates (Assumption 2: v_d, gamma_d constant)
    theta1 = theta - theta_d
    theta2 = q - q_d
    tau = k.iyy_kg_m2 * (q_d_dot - gains.k_theta1 * theta1 - gains.k_theta2 * theta2)  # eq. control_tau
    return LongitudinalOutput._make((thrust, alpha_d, theta_d, q_d, tau, u1, u2, v_err, gamma_err, theta1, theta2))


class LateralOutput(NamedTuple):
    omega_rad_s: float
    s_dot_mps: float
    psi_tilde_rad: float
    delta_rad: float


def lateral_law(e_s: float, e_d: float, psi_tilde: float, v: float, curvature: float, gains: FloresGains,
                approach, sign, changes: PracticalChanges = PAPER, e_d_integral: float = 0.0) -> LateralOutput:
    e_d_eff = e_d + changes.cross_track_integral * e_d_integral
    delta, d_delta = approach.value_and_derivative(e_d_eff)
    s_dot = gains.k_s * sign(e_s) + v * math.cos(psi_tilde)  # eq. sdot
    e_d_rate = v * math.sin(psi_tilde) - curvature * e_s * s_dot  # eq. error_changed_model
    weight = changes.cross_term_weight
    cross = weight * v * e_d * sin_difference_ratio(psi_tilde, delta) if weight else 0.0
    heading_err = wrap_angle(psi_tilde - delta)
    if changes.heading_gain > 0.0:
        heading = changes.heading_gain * heading_err
    else:
        heading = gains.k_omega * sign(heading_err)
    omega = curvature * s_dot + d_delta * e_d_rate - cross - heading  # eq. control_omega
    return LateralOutput._make((omega, s_dot, psi_tilde, delta))


# --------------------------------------------------------------------------------------------------
# The stateful wrapper: the law behind fwjsb/control/law.py's Controller protocol
# --------------------------------------------------------------------------------------------------
class FloresDiagnostics(NamedTuple):
    """The law's own recorded columns: its errors at the virtual particle and its internal commands."""

    e_s_m: float  # along-track error at the particle (eq. error_changed_model)
    e_d_m: float  # cross-track error at the particle (not the geometric distance to the path: the particle lags)
    s_m: float  # the particle's arc length
    psi_tilde_rad: float
    delta_rad: float  # the approach angle delta(e_d)
    s_dot_mps: float  # eq. sdot
    alpha_cmd_rad: float  # alpha_d (eq. alpha_comand)


# The law's own metrics (flight_metrics), beside the common ones of fwjsb/evaluation/metrics.py.
FLORES_METRICS = (
    "particle_cross_track_rms_m", "particle_cross_track_max_m", "along_track_rms_m", "along_track_max_m",
    "omega_total_variation", "omega_max_rad_s", "omega_max_after_5s_rad_s", "omega_sign_switches_per_s",
    "lyapunov_max_rise_fraction",
)


@dataclass
class Reference:
    airspeed_mps: float
    gamma_rad: float
    altitude_m: float | None = None  # hold this altitude (an extension: gamma_d from the height error)
    altitude_gain_rad_per_m: float = 0.02
    gamma_limit_rad: float = math.radians(10.0)

    def gamma_d(self, h_m: float) -> float:
        if self.altitude_m is None:
            return self.gamma_rad  # the paper: a constant gamma_d
        g = self.gamma_rad + self.altitude_gain_rad_per_m * (self.altitude_m - h_m)
        return max(-self.gamma_limit_rad, min(self.gamma_limit_rad, g))


@dataclass
class FloresController:
    path: Path
    reference: Reference
    airframe: Airframe
    constants: AirplaneConstants
    dt: float
    gains: FloresGains = field(default_factory=FloresGains)
    changes: PracticalChanges = PAPER
    s0_m: float | None = 0.0  # None: start the particle at the closest point of the path

    diagnostics = FloresDiagnostics
    flight_column_names = LYAPUNOV_COLUMNS  # what flight_columns returns

    def __post_init__(self):
        self.approach = TanhApproach(self.gains.psi_a, self.gains.k_delta)
        self.sign = make_sign(self.gains.sign, self.gains.sign_epsilon)
        self.p_matrix = pitch_lyapunov_matrix(self.gains.k_theta1, self.gains.k_theta2)
        self.p_entries = (float(self.p_matrix[0, 0]), float(self.p_matrix[0, 1]), float(self.p_matrix[1, 1]))
        self.s = self.s0_m
        self.e_d_integral = 0.0

    def reset(self, st: ReducedState) -> None:
        self.s = self.path.closest_s(st.x_m, st.y_m) if self.s0_m is None else self.s0_m
        self.e_d_integral = 0.0

    def step(self, st: ReducedState) -> LawOutput:
        use_course = self.changes.course_and_ground_speed
        psi = st.course_rad if use_course else st.psi_rad
        v_lat = st.ground_speed_mps if use_course else st.v_mps
        e_s, e_d, psi_f, cc = self.path.frenet(self.s, st.x_m, st.y_m)
        psi_tilde = wrap_angle(psi - psi_f)
        ref = self.reference
        gamma_d = ref.gamma_d(st.h_m)
        lon = longitudinal_law(st.v_mps, st.gamma_rad, st.theta_rad, st.q_rad_s, st.alpha_rad, st.phi_rad,
                               ref.airspeed_mps, gamma_d, 0.0, self.gains, self.airframe, self.constants,
                               self.changes)
        lat = lateral_law(e_s, e_d, psi_tilde, v_lat, cc, self.gains, self.approach, self.sign,
                          self.changes, self.e_d_integral)
        # In field order, through _make: this runs every step, and a NamedTuple built with keywords costs ~3x
        # more, positionally ~2x (the records of the laws above are built the same way).
        command = Command._make((lon.thrust_n, lon.theta_d_rad, lon.tau_n_m, lat.omega_rad_s, lon.q_d_rad_s,
                                 v_lat if use_course else None, None, None))
        diagnostics = FloresDiagnostics._make((e_s, e_d, self.s, psi_tilde, lat.delta_rad, lat.s_dot_mps,
                                               lon.alpha_d_rad))
        out = LawOutput._make((command, gamma_d, e_d, self.s, diagnostics))
        self.s += lat.s_dot_mps * self.dt  # the virtual particle moves at s_dot (eq. sdot)
        if abs(e_d) < CROSS_TRACK_INTEGRAL_BAND_M:  # trim out the steady offset, not the approach
            self.e_d_integral += e_d * self.dt
        return out

    def flight_columns(self, frame) -> dict:
        """The Lyapunov function of the proof and its terms, from the recorded errors (control/lyapunov.py)."""
        return lyapunov_columns(frame, self.p_entries)

    def flight_metrics(self, frame, common: dict) -> dict:
        return flores_metrics(frame, common["after_s"], common["sim_time_s"])


def flores_metrics(frame, after_s: float, duration: float) -> dict:
    """The paper's own figures: its errors at the particle (e_d, e_s), omega's chattering, V's rises."""
    t = frame["t_s"].to_numpy()
    late = t >= after_s
    e_d = frame["e_d_m"].to_numpy()[late]
    e_s = frame["e_s_m"].to_numpy()[late]
    omega = frame["omega_cmd_rad_s"].to_numpy()
    switches = int(np.sum(np.diff(np.sign(omega[t >= 5.0])) != 0)) if len(t) > 1 else 0
    return {
        "particle_cross_track_rms_m": rms(e_d),
        "particle_cross_track_max_m": max_abs(e_d),
        "along_track_rms_m": rms(e_s),
        "along_track_max_m": max_abs(e_s),
        "omega_total_variation": float(np.sum(np.abs(np.diff(omega))) / duration) if duration > 0 else math.nan,
        "omega_max_rad_s": max_abs(omega),
        "omega_max_after_5s_rad_s": max_abs(omega[t >= 5.0]),
        "omega_sign_switches_per_s": switches / max(duration - 5.0, 1e-9) if duration > 5.0 else math.nan,
        "lyapunov_max_rise_fraction": _lyapunov_rise(frame["lyapunov_v"].to_numpy()),
    }


def _lyapunov_rise(v: np.ndarray) -> float:
    """Largest one-sample increase of V, as a fraction of V(0) (the proof says V never increases)."""
    if v.size < 2 or not v[0] > 0:
        return math.nan
    return float(np.max(np.diff(v)) / v[0])
