"""The 6-DOF airplane: JSBSim flying aircraft/<name>/, behind the adapter and the inner loops.

    plant = JSBSimPlant("uav3kg", rate_hz=120)
    trim = plant.reset(InitialState(x_m=0, y_m=0, h_m=100, airspeed_mps=13, psi_rad=0))
    plant.apply(Command(...)); plant.step(); state = plant.observe()

`apply` takes the paper's Command at the guidance rate; `step` advances JSBSim by one dt with the inner
loops (throttle, elevator, aileron, rudder) closed at that rate.
"""

from __future__ import annotations

import math
from contextlib import contextmanager
from dataclasses import asdict, dataclass, replace
from functools import lru_cache
from pathlib import Path

import jsbsim

from fwjsb.airframe.model import G0, RHO_SL, Airframe, aircraft_xml_path, load_airframe
from fwjsb.airframe.properties import PropertyNodes
from fwjsb.airframe.variants import TRIM_ROTOR_IXX, aircraft_digest, variant_xml
from fwjsb.core.errors import InputError, TrimError
from fwjsb.core.memo import BoundedCache
from fwjsb.core.states import Command, ReducedState
from fwjsb.inner.aileron_from_bank import AileronFromBank
from fwjsb.inner.attitude import build_attitude, check_placement
from fwjsb.inner.bank_from_yaw_rate import bank_from_yaw_rate
from fwjsb.inner.design import design as design_inner_loops
from fwjsb.inner.elevator_from_pitch import ElevatorFromPitch, ElevatorFromTorque
from fwjsb.inner.rudder_from_sideslip import RudderFromSideslip
from fwjsb.inner.throttle_from_thrust import ThrottleFromThrust
from fwjsb.plants.jsbsim import loaded_models, trim_cache
from fwjsb.plants.jsbsim.adapter import GeoOrigin, JSBSimAdapter
from fwjsb.plants.uncertainty import NOMINAL, AirframeUncertainty

_SILENCED = False


def _silence_jsbsim() -> None:
    """No banner, no XML chatter, no trim messages on stdout (they would bury the CLI's output)."""
    global _SILENCED
    if not _SILENCED:
        jsbsim.FGJSBBase().debug_lvl = 0
        jsbsim.set_logger(jsbsim.DefaultLogger(jsbsim.LogLevel.FATAL))
        _SILENCED = True


@dataclass(frozen=True)
class InitialState:
    """Where and how the flight starts, in the local NED frame (SI)."""

    x_m: float = 0.0
    y_m: float = 0.0
    h_m: float = 100.0
    airspeed_mps: float = 13.0
    psi_rad: float = 0.0
    gamma_rad: float = 0.0
    theta_rad: float | None = None  # only when not trimmed; default: alpha + gamma with alpha = 6 deg
    trimmed: bool = True
    throttle: float = 0.5  # only when not trimmed


@dataclass(frozen=True)
class InnerLoopSettings:
    bank_limit_rad: float = math.radians(45.0)
    elevator_mode: str = "theta"  # "theta" (track theta_d, q_d) or "tau" (realise the paper's tau)
    throttle_min: float = 0.0
    throttle_max: float = 1.0
    pitch_limit_rad: float = math.radians(30.0)
    # "python": the loops of fwjsb/inner/ run in Python at every step (the reference); "jsbsim": the same loops
    # run as JSBSim components inside fdm.run() (the aircraft XML's "fwjsb inner loops" system), for speed, with
    # the same series bit for bit (tests/test_inner_loops_fcs.py). Scenarios default to jsbsim.
    where: str = "python"
    # True for the autopilots' laws (Command.throttle set): the throttle goes straight to the motor, the thrust loop
    # (feed-forward from the thrust model + integral on measured thrust) is off.
    throttle_direct: bool = False
    # the bank loop's first-order time constant (fwjsb/inner/design.py roll_frequency_rad_s); None: fwjsb's own
    roll_time_constant_s: float | None = None
    # which attitude controllers turn bank and pitch into aileron and elevator (fwjsb/inner/attitude.py): None or
    # "fwjsb", fwjsb's own loops; "ardupilot" or "px4", the autopilot's, in Python only
    attitude: str | None = None


@dataclass(frozen=True)
class TrimResult:
    airspeed_mps: float
    gamma_rad: float
    alpha_rad: float
    theta_rad: float
    throttle: float
    elevator: float  # normalised pitch trim
    thrust_n: float
    lift_to_drag: float


@dataclass
class Actuators:
    """The last normalised commands the inner loops sent."""

    throttle: float = 0.0
    elevator: float = 0.0
    aileron: float = 0.0
    rudder: float = 0.0
    phi_cmd_rad: float = 0.0


@dataclass(frozen=True)
class CosineGust:
    """A discrete 1 - cos gust of the air mass, JSBSim's own (FGWinds' cosine gust, in the local NED frame): its speed
    is amplitude/2 (1 - cos(2 pi (t - start) / length)) from start to start + length, blowing TO the direction
    to_ned (north, east, down; any length, JSBSim normalises it). The airplane meets it from the first plant step at or
    after start_s (JSBSimPlant.reset and advance). A vertical gust is a to_ned with a down part: the same
    mechanism."""

    amplitude_mps: float
    to_ned: tuple[float, float, float]
    start_s: float
    length_s: float


@dataclass(frozen=True)
class Environment6DOF:
    wind_ned_mps: tuple[float, float, float] = (0.0, 0.0, 0.0)
    turbulence_severity: int = 0  # 0 off; Milspec 3 light, 4 moderate, 6 severe
    turbulence_wind_20ft_mps: float = 7.7  # Milspec reference (15 kt is the spec's light case)
    seed: int = 1
    gust: CosineGust | None = None


_digest = lru_cache(maxsize=32)(aircraft_digest)  # per file, per process (variants are written once)
ROTOR_SETTLED_PER_STEP = 1e-9  # the held spin-up's end: the rotor's speed changes by less than this of itself a step
ROTOR_SPIN_UP_MAX_S = 5.0  # and at most this long (uav3kg's light rotor settles in ~1.6 s)
SPIN_UP_STEP_S = 0.025  # the held spin-up's first phase steps this long (the steady speed does not depend on it)
_TRIM_CONTROLS = ("pitch_trim", "roll_trim", "yaw_trim", "throttle_cmd", "elevator_cmd", "aileron_cmd", "rudder_cmd")
_TWIN_TRIMS: dict[tuple, tuple] = BoundedCache(256)  # (aircraft, dt, origin, initial, uncertainty) -> the twin's trim,
# per process


def flown_xml(xml: Path, physical_rotor: bool, uncertain: bool) -> Path:
    """The file JSBSim loads for the airplane `xml` (as written): a copy with the propeller's <physical_ixx> as its
    rotor (physical_rotor, when the two differ) and/or the uncertainty's entries (uncertain), else the file itself
    (fwjsb/airframe/variants.py)."""
    prop = load_airframe(str(xml)).propeller
    rotor = prop.ixx_kg_m2 if physical_rotor and prop.ixx_kg_m2 != prop.jsbsim_ixx_kg_m2 else None
    return variant_xml(xml, rotor_ixx_kg_m2=rotor, uncertainty=uncertain)


def _cached_trim(entry) -> tuple | None:
    """(TrimResult, controls, bank) from a trim cache entry, None unless it is exactly what _trim_with_twin saves:
    every TrimResult field and every control of _TRIM_CONTROLS, each a finite float (L/D may be NaN), and a bank."""

    def number(value, finite: bool = True) -> bool:
        return type(value) is float and (math.isfinite(value) or not finite)

    try:
        trim, controls, phi = entry["trim"], entry["controls"], entry["phi"]
        fields = [f.name for f in TrimResult.__dataclass_fields__.values()]
        if sorted(trim) != sorted(fields) or sorted(controls) != sorted(_TRIM_CONTROLS) or not number(phi):
            return None
        if not all(number(trim[f], finite=f != "lift_to_drag") for f in fields):
            return None
        if not all(number(v) for v in controls.values()):
            return None
        return TrimResult(**trim), dict(controls), phi
    except (TypeError, KeyError, AttributeError):
        return None


class JSBSimPlant:
    def __init__(self, aircraft: str = "uav3kg", rate_hz: float = 120.0,
                 inner: InnerLoopSettings | None = None, origin: GeoOrigin | None = None,
                 environment: Environment6DOF | None = None, uncertainty: AirframeUncertainty = NOMINAL,
                 physical_rotor: bool = True):
        """`uncertainty`: how the flown airplane differs from the nominal one (fwjsb/plants/uncertainty.py); the inner
        loops keep the nominal airframe's gains and models, as the law does. `physical_rotor`: fly the propeller's
        <physical_ixx> (the airplane), not the <ixx> plain JSBSim reads and trims (False: the trim twin and the
        linearisation fly the file as written)."""
        inner = inner or InnerLoopSettings()
        origin = origin or GeoOrigin()
        environment = environment or Environment6DOF()
        if not (20.0 <= rate_hz <= 2000.0):
            raise InputError("rate_hz", f"must be within 20..2000 for JSBSim, got {rate_hz}")
        _silence_jsbsim()
        self.airframe: Airframe = load_airframe(str(aircraft))
        self._max_volts = self.airframe.motor.max_volts
        self._hull_reach_m = max((math.hypot(*p[1:]) for p in self.airframe.hull), default=0.0)  # from the CG
        xml = aircraft_xml_path(str(aircraft))
        self._xml = xml  # as written: what JSBSim's trim converges on (docs/aircraft.md)
        self._uncertain = not uncertainty.nominal
        xml = flown_xml(xml, physical_rotor, self._uncertain)
        self._flies_physical_rotor = physical_rotor
        self.dt = 1.0 / rate_hz
        self._model_key = (str(xml), self.dt, self._uncertain)
        self._model = loaded_models.take(self._model_key) or self._load(xml)
        self.fdm, self.nodes = self._model.fdm, self._model.nodes
        self.adapter = JSBSimAdapter(self.nodes, origin)
        self.inner = inner
        self.environment = environment
        self.uncertainty = uncertainty
        self._gust_step: int | None = None  # the step before which JSBSim's gust is started (None: none, or started)
        af = self.airframe
        # the inner loops' gains are tuned at the cruise (best-L/D) dynamic pressure and scheduled from it
        cruise_cl = float(af.cl_static(af.best_lift_to_drag_alpha_rad()))
        qbar_ref = 0.5 * RHO_SL * af.level_flight_airspeed_mps(cruise_cl) ** 2
        # gains from the airframe (inertias, control derivatives, natural dynamics): fwjsb/inner/design.py
        self.gains = design_inner_loops(af, qbar_ref, inner.roll_time_constant_s)
        self._aileron = AileronFromBank(self.dt, qbar_ref, **self.gains.aileron)
        self._rudder = RudderFromSideslip(self.dt, qbar_ref, **self.gains.rudder)
        self._pitch = ElevatorFromPitch(self.dt, qbar_ref, **self.gains.elevator)
        self._torque = ElevatorFromTorque(af)
        # throttle_direct: the same loop object with no integral (gain 0), its feed-forward set to the throttle
        self._throttle = ThrottleFromThrust(af, self.dt, k_i=0.0 if inner.throttle_direct else 0.05)
        self._use_tau = inner.elevator_mode == "tau"
        if inner.elevator_mode not in ("theta", "tau"):
            raise InputError("controller.elevator", f"must be theta or tau, got {inner.elevator_mode!r}")
        self._in_jsbsim = inner.where == "jsbsim"
        # an autopilot's attitude controllers (None: fwjsb's, the loop objects above): fwjsb/inner/attitude.py
        self._attitude = build_attitude(inner.attitude, af, qbar_ref, self.dt, inner.bank_limit_rad,
                                        inner.roll_time_constant_s)
        check_placement(inner.attitude, inner.where, inner.elevator_mode)
        if self._in_jsbsim:
            if self._use_tau:
                raise InputError("controller.inner_loops", "jsbsim runs the theta elevator loop only; use "
                                 "inner_loops: python with elevator: tau")
            self._load_gains_into_jsbsim(qbar_ref)
        self.actuators = Actuators()
        self.t_s = 0.0
        self._steps = 0  # JSBSim steps since reset; t_s = _steps dt
        self._cmd = Command(0.0, 0.0, 0.0, 0.0)
        self._theta_d = 0.0  # the command's theta_d within the pitch limit (set by apply)
        self._thrust_cmd = 0.0  # the thrust loop's setpoint (0 with a direct throttle: its integral gain is 0 too)
        self._run = self.fdm.run
        n = self.nodes  # bound methods fetched once: apply() runs at the guidance rate
        self._set_setpoints = tuple(node.set_double_value for node in (
            n.ap_phi_cmd, n.ap_theta_cmd, n.ap_q_cmd, n.ap_throttle_ff, n.ap_thrust_cmd))
        self._sensor_errors = None  # set_sensor_errors: None while the loops read the truth
        self._set_sensor_errors = tuple(node.set_double_value for node in (
            n.ap_sensor_error_phi, n.ap_sensor_error_theta, n.ap_sensor_error_p, n.ap_sensor_error_q,
            n.ap_sensor_error_r))
        self._get_commands = tuple(node.get_double_value for node in (
            n.throttle_cmd, n.elevator_cmd, n.aileron_cmd, n.rudder_cmd))

    # --- set-up -------------------------------------------------------------------------------------
    def _load(self, xml) -> loaded_models.LoadedModel:
        # JSBSim wants ROOT/<aircraft folder>/NAME/NAME.xml, with paths relative to ROOT; engines are
        # found in NAME/Engines/.
        fdm = jsbsim.FGFDMExec(str(xml.parent.parent.parent), None)
        fdm.set_aircraft_path(xml.parent.parent.name)
        if not fdm.load_model(xml.stem):
            raise InputError("aircraft", f"JSBSim could not load {xml}")
        fdm.disable_output()
        fdm.set_dt(self.dt)
        return loaded_models.LoadedModel(fdm, PropertyNodes(fdm, uncertainty=self._uncertain))

    def release(self) -> None:
        """The flight is over: its JSBSim model may serve the next plant of the same airplane in this process
        (fwjsb/plants/jsbsim/loaded_models.py). Not after a gust, whose profile JSBSim does not reset, nor for an
        airplane with a component <noise>. The plant must not be stepped again."""
        reusable = self.environment.gust is None and loaded_models.reusable(Path(self._model_key[0]))
        if self._model is not None and reusable:
            loaded_models.give(self._model_key, self._model)
        self._model = None

    def reset(self, initial: InitialState) -> TrimResult | None:
        """Put the airplane at its initial state; trim it there if asked. Returns the trim found."""
        env = self.environment
        ad = self.adapter
        self.nodes.ap_enabled.set_double_value(0.0)  # the loops inside JSBSim must not fight the trim
        if self._uncertain:
            self._set_uncertainty()  # before the trim: it trims the true airplane
        alpha0 = math.radians(6.0) if initial.theta_rad is None else initial.theta_rad - initial.gamma_rad
        ad.set_initial_conditions(initial.x_m, initial.y_m, initial.h_m, initial.airspeed_mps,
                                  initial.psi_rad, initial.gamma_rad, alpha0)
        twin = initial.trimmed and self._flies_physical_rotor and self.airframe.propeller.ixx_kg_m2 < TRIM_ROTOR_IXX
        if twin:
            # A twin's trim spins the rotor up itself, at the trimmed state (_trim_with_twin). JSBSim's start of the
            # engines (FGPropulsion::InitRunning, below) ends in a ~0.5 ms search for their steady state, which only
            # JSBSim's trim and the free spin-up start from; a brushless motor's Calculate does not read whether it
            # runs: a twin's flight skips the start, and flies the same bits.
            self.fdm.run_ic()
        else:
            self.nodes.set_running.set_double_value(-1)
            self.fdm.run_ic()
            # Spin the rotor up in 0.5 s of free flight before trimming (or flying untrimmed): JSBSim's engine
            # steady-state search starts from the current rpm and does not converge from rest on a light electric
            # rotor.
            self.nodes.throttle_cmd.set_double_value(initial.throttle)
            for _ in range(int(0.5 / self.dt)):
                self._run()
            ad.set_initial_conditions(initial.x_m, initial.y_m, initial.h_m, initial.airspeed_mps,
                                      initial.psi_rad, initial.gamma_rad, alpha0)
            self.fdm.run_ic()
        if not initial.trimmed:
            trim = None
        elif twin:
            trim = self._trim_with_twin(initial, alpha0)
        else:
            trim = self._trim(initial)
        if any(env.wind_ned_mps):
            # Trimmed in still air (JSBSim's trim does not converge in wind); now the same air-relative state
            # in the moving air mass. Surfaces, throttle and rotor keep their trimmed values.
            n = self.nodes
            theta = n.theta.get_double_value() if trim else alpha0 + initial.gamma_rad
            ad.set_initial_conditions_in_wind(initial.x_m, initial.y_m, initial.h_m, initial.airspeed_mps,
                                              initial.psi_rad, initial.gamma_rad, theta, n.phi.get_double_value(),
                                              env.wind_ned_mps)
            self.fdm.run_ic()
        if any(env.wind_ned_mps) or env.turbulence_severity:
            # the wind exactly as given, with its vertical part, which the IC wind does not carry, and its heading, the
            # turbulence's axis (in calm air too: the IC writes leave ulp noise in the wind, which JSBSim heads by)
            ad.set_wind_ned_mps(*env.wind_ned_mps)
        if env.turbulence_severity:
            ad.set_milspec_turbulence(env.turbulence_wind_20ft_mps, env.turbulence_severity, env.seed)
        self.t_s = 0.0
        self._steps = 0
        self._gust_step = None
        if env.gust is not None:
            # JSBSim's winds are those of the state at the end of a run(), and a gust started before a run() is 0 in
            # it: started one step before the first step at or after start_s, the gust the airplane meets at t is the
            # profile at t - that step's time (a start_s within the first step: from one step on).
            self._gust_step = max(0, math.ceil(env.gust.start_s / self.dt - 1e-9) - 1)
        phi, p, theta, q, beta, r, alpha, v, qbar, thrust = ad.read_inner()
        self._throttle.set_command(thrust, v)
        thr_now = self.nodes.throttle_cmd.get_double_value()
        self._throttle.reset(thr_now - self._throttle.ff)  # the integral holds what the feed-forward misses
        self._aileron.reset()
        self._rudder.reset()
        self._pitch.reset()
        if self._attitude is not None:
            self._attitude.reset()
        self._cmd = Command(thrust_n=thrust, theta_d_rad=theta, tau_n_m=0.0, omega_rad_s=0.0)
        self._theta_d = theta
        self._thrust_cmd = 0.0 if self.inner.throttle_direct else thrust
        if self.inner.throttle_direct:
            self._throttle.reset(0.0)
            self._throttle.ff = thr_now
        self.actuators = Actuators(throttle=thr_now)
        if self._in_jsbsim:
            n = self.nodes
            for node in (n.ap_aileron_i, n.ap_rudder_i, n.ap_elevator_i):
                node.set_double_value(0.0)
            n.ap_throttle_i.set_double_value(self._throttle.integral.value)
            for sampled, now in ((n.ap_sampled_phi, phi), (n.ap_sampled_theta, theta), (n.ap_sampled_p, p),
                                 (n.ap_sampled_q, q), (n.ap_sampled_r, r)):
                sampled.set_double_value(now)  # the loops' first step sees the reset state, as read above
            self._write_setpoints(self._cmd)
            n.ap_enabled.set_double_value(1.0)
        return trim

    def _set_uncertainty(self) -> None:
        """The uncertainty's entries of this airplane's XML copy set to its factors. The mass is a point mass at the CG
        of (mass_scale - 1) x the empty weight: it moves neither the CG nor the inertias."""
        n, u = self.nodes, self.uncertainty
        n.unc_mass.set_double_value((u.mass_scale - 1.0) * n.empty_weight.get_double_value())
        for node, value in ((n.unc_lift_scale, u.lift_scale), (n.unc_drag_scale, u.drag_scale),
                            (n.unc_cm_offset, u.cm_offset), (n.unc_propeller_efficiency, u.propeller_efficiency),
                            (n.unc_motor_efficiency, u.motor_efficiency)):
            node.set_double_value(value)

    def _start_gust(self) -> None:
        g = self.environment.gust
        self.adapter.start_cosine_gust(g.amplitude_mps, g.to_ned, g.length_s)
        self._gust_step = None

    def _load_gains_into_jsbsim(self, qbar_ref_pa: float) -> None:
        """The Python loop objects are the one source of the gains; JSBSim's copy is set from them."""
        n, a, r, e, t = self.nodes, self._aileron, self._rudder, self._pitch, self._throttle
        for node, value in ((n.ap_qbar_ref, qbar_ref_pa),
                            (n.ap_aileron_k_phi, a.k_phi), (n.ap_aileron_k_p, a.k_p),
                            (n.ap_aileron_k_i, a.integral.gain), (n.ap_aileron_limit, a.integral.limit),
                            (n.ap_aileron_band, a.integral.band),
                            (n.ap_rudder_k_beta, r.k_beta), (n.ap_rudder_k_r, r.k_r), (n.ap_rudder_k_p, r.k_p),
                            (n.ap_rudder_k_i, r.integral.gain), (n.ap_rudder_limit, r.integral.limit),
                            (n.ap_elevator_k_theta, e.k_theta), (n.ap_elevator_k_q, e.k_q),
                            (n.ap_elevator_k_i, e.integral.gain), (n.ap_elevator_limit, e.integral.limit),
                            (n.ap_throttle_k_i, t.integral.gain), (n.ap_throttle_limit, t.integral.limit),
                            (n.ap_throttle_min, self.inner.throttle_min), (n.ap_throttle_max, self.inner.throttle_max)):
            node.set_double_value(min(value, 1e30))  # the bank band may be unbounded

    def _write_setpoints(self, cmd: Command) -> None:
        phi, theta, q, throttle_ff, thrust = self._set_setpoints
        phi(self.actuators.phi_cmd_rad)
        theta(self._theta_d)
        q(cmd.q_d_rad_s)
        throttle_ff(self._throttle.ff)
        thrust(self._thrust_cmd)

    def _trim_with_twin(self, initial: InitialState, alpha0: float) -> TrimResult:
        """Trim a light rotor's airplane through its twin, the file as written when its <ixx> is at least
        TRIM_ROTOR_IXX (the shipped uav3kg), else a copy with that rotor (fwjsb/airframe/variants.py): JSBSim trims
        the twin; its solution is this airplane's steady state too (the rotor's inertia does not enter a steady
        state), so it is copied here (surfaces, trims, throttle, alpha, bank) and the rotor is spun up to its
        trimmed speed at the trimmed throttle before the initial state is set again."""
        key = (str(self._xml), self.dt, self.adapter.origin, initial, self.uncertainty)
        if key not in _TWIN_TRIMS:  # numbers only: the same condition in the same process (a sweep) trims once
            trimmable = self.airframe.propeller.jsbsim_ixx_kg_m2 >= TRIM_ROTOR_IXX
            heavy = self._xml if trimmable else variant_xml(self._xml, rotor_ixx_kg_m2=TRIM_ROTOR_IXX)
            # on disk too, keyed by the files the twin flies: a fresh process does not trim again
            on_disk = trim_cache.key(_digest(flown_xml(heavy, False, self._uncertain)), self.dt,
                                     self.adapter.origin, replace(initial, trimmed=True), self.uncertainty)
            cached = _cached_trim(trim_cache.load(on_disk))
            if cached is not None:
                _TWIN_TRIMS[key] = cached
            else:  # no file, or not one this code wrote: trim
                twin = JSBSimPlant(str(heavy), 1.0 / self.dt, InnerLoopSettings(), self.adapter.origin,
                                   uncertainty=self.uncertainty, physical_rotor=False)  # the same airplane, still air
                twin_trim = twin.reset(replace(initial, trimmed=True))
                controls = {node: getattr(twin.nodes, node).get_double_value() for node in _TRIM_CONTROLS}
                _TWIN_TRIMS[key] = (twin_trim, controls, twin.nodes.phi.get_double_value())
                twin.release()
                trim_cache.save(on_disk, {"trim": asdict(twin_trim), "controls": controls, "phi": _TWIN_TRIMS[key][2]})
        trim, controls, phi = _TWIN_TRIMS[key]
        n = self.nodes
        for node, value in controls.items():
            getattr(n, node).set_double_value(value)

        def at_trimmed_state() -> None:
            self.adapter.set_initial_conditions(initial.x_m, initial.y_m, initial.h_m, initial.airspeed_mps,
                                                initial.psi_rad, initial.gamma_rad, trim.alpha_rad, phi)
            self.fdm.run_ic()

        at_trimmed_state()
        with self.airframe_held():
            self._spin_rotor_up()
        at_trimmed_state()  # the airframe's derivatives at the initial state again, the rotor kept at its speed
        return trim

    @contextmanager
    def airframe_held(self):
        """JSBSim's integrators of the airframe's state set to none (FGPropagate leaves the state as it is) while the
        rest, the motor and the propeller among it, steps on; put back as they were on leaving."""
        n = self.nodes
        held = (n.integrator_rotation_rate, n.integrator_translation_rate, n.integrator_attitude,
                n.integrator_position)
        kinds = [node.get_double_value() for node in held]
        try:
            for node in held:
                node.set_double_value(0.0)
            yield
        finally:
            for node, kind in zip(held, kinds, strict=True):
                node.set_double_value(kind)

    def _spin_rotor_up(self) -> None:
        """The rotor to its steady speed at the state set last, the airframe held there (airframe_held).

        The steady speed is where the motor's and the
        propeller's torques balance, whatever the step (the servos' lags, too, end at their commands), so the rotor
        first steps in SPIN_UP_STEP_S steps, 3x the default dt: ~60 of them instead of ~190, since the rotor's
        speed is a first-order lag (~0.08 s on uav3kg) that an Euler step of 0.025 s follows stably for any
        rotor lag over 0.0125 s (an overshoot that grows ends that phase at once). Then at the flight's dt, which
        settles in a step or two, or the whole way if the first phase did not. Each phase ends when the speed
        changes by less than ROTOR_SETTLED_PER_STEP of itself in a step, or after ROTOR_SPIN_UP_MAX_S (a rotor that
        has not settled then starts the flight as it is). It ends ~2e-9 of the speed from steady on uav3kg
        (tests/test_rotor_spin_up.py); before issue 27 the airframe was held by writing its initial state and
        run_ic() at every step of 0.5 s, 7x the cost of a step, and that ended 1.5e-5 of the speed away."""
        if SPIN_UP_STEP_S > self.dt:
            self.fdm.set_dt(SPIN_UP_STEP_S)
            try:
                self._settle_rotor(int(ROTOR_SPIN_UP_MAX_S / SPIN_UP_STEP_S), stop_on_growing_overshoot=True)
            finally:
                self.fdm.set_dt(self.dt)
        self._settle_rotor(int(ROTOR_SPIN_UP_MAX_S / self.dt), stop_on_growing_overshoot=False)

    def _settle_rotor(self, max_steps: int, stop_on_growing_overshoot: bool) -> None:
        rpm_node, run = self.nodes.prop_rpm, self._run
        rpm, change = rpm_node.get_double_value(), 0.0
        for _ in range(max_steps):
            run()
            last, last_change = rpm, change
            rpm = rpm_node.get_double_value()
            change = rpm - last
            if abs(change) <= ROTOR_SETTLED_PER_STEP * abs(rpm):
                return
            if stop_on_growing_overshoot and change * last_change < 0.0 and abs(change) > abs(last_change):
                return  # the step is too long for this rotor: the flight's dt takes over

    def _trim(self, initial: InitialState) -> TrimResult:
        try:
            # Through FGFDMExec, not the cached node: only this path turns JSBSim's C++ trim failure into
            # a Python exception (through the node it aborts the process).
            self.fdm.do_trim(1)
        except jsbsim.TrimFailureError:
            raise TrimError("initial", f"JSBSim cannot trim {self.airframe.name} at airspeed "
                            f"{initial.airspeed_mps:g} m/s, flight-path angle {math.degrees(initial.gamma_rad):g} deg, "
                            f"altitude {initial.h_m:g} m (outside its flight envelope, or on the ground?)") from None
        n = self.nodes
        # JSBSim's trim leaves its aileron and rudder solution in the *commands*, which the inner loops
        # own; move it into the trim inputs so that the loops start from the trimmed surfaces.
        for cmd_node, trim_node in ((n.aileron_cmd, n.roll_trim), (n.rudder_cmd, n.yaw_trim),
                                    (n.elevator_cmd, n.pitch_trim)):
            trim_node.set_double_value(trim_node.get_double_value() + cmd_node.get_double_value())
            cmd_node.set_double_value(0.0)
        lift = n.lift_force.get_double_value()
        if self._uncertain:
            lift += n.unc_lift.get_double_value()  # the true lift
        drag = n.drag_force.get_double_value()  # the wind-axis force: with the uncertainty's share
        return TrimResult(
            airspeed_mps=self.adapter.read_airspeed_mps(),
            gamma_rad=n.gamma.get_double_value(),
            alpha_rad=n.alpha.get_double_value(),
            theta_rad=n.theta.get_double_value(),
            throttle=n.throttle_cmd.get_double_value(),
            elevator=n.pitch_trim.get_double_value(),
            thrust_n=self.adapter.read_thrust_n(),
            lift_to_drag=lift / drag if drag > 0 else float("nan"),
        )

    # --- the loop -----------------------------------------------------------------------------------
    def observe(self) -> ReducedState:
        return self.adapter.read_state(self.t_s)

    def ground_contact(self) -> str:
        """What touches the ground now ("" if nothing): the deepest point of the airframe's hull at or below it
        (Airframe.hull: gear, wing tips, tail), else JSBSim's own contacts (an aircraft whose XML has them) or the CG
        within 0.1 ft. The hull is checked here rather than by JSBSim contacts at every step: the flight ends at its
        first contact (fault ground_contact), so the ground's reaction would never act on a recorded row. Above the
        hull's reach no attitude can touch: one comparison."""
        agl_m = self.adapter.read_agl_m()
        if self.airframe.hull and agl_m <= self._hull_reach_m:
            phi, theta = self.adapter.read_attitude()
            s_theta, c_theta, s_phi, c_phi = math.sin(theta), math.cos(theta), math.sin(phi), math.cos(phi)
            depth, name = max((-s_theta * p.x_m + s_phi * c_theta * p.y_m + c_phi * c_theta * p.z_m, p.name)
                              for p in self.airframe.hull)  # below the CG: the down component of its body offset
            if agl_m <= depth:
                return name
        return "the airframe" if self.adapter.on_ground() else ""

    def wind_ned_mps(self) -> tuple[float, float, float]:
        """The true air-mass velocity at the airplane (what an autopilot's wind estimate estimates)."""
        return self.adapter.read_total_wind_ned_mps()

    def power_state(self) -> tuple[float, float, float, float]:
        """(electrical power W, motor current A, propeller rpm, load factor) now."""
        return self.adapter.read_power(self._max_volts)

    def apply(self, cmd: Command) -> None:
        """A new command from the guidance law (held until the next one)."""
        self._cmd = cmd
        lim = self.inner.pitch_limit_rad
        self._theta_d = lim if cmd.theta_d_rad > lim else (-lim if cmd.theta_d_rad < -lim else cmd.theta_d_rad)
        v = self.adapter.read_airspeed_mps()
        act = self.actuators
        limit = self.inner.bank_limit_rad
        if cmd.throttle is None:
            self._thrust_cmd = cmd.thrust_n
            self._throttle.set_command(cmd.thrust_n, v)
        else:  # an autopilot's throttle, straight to the motor (the thrust loop's integral gain is 0)
            self._throttle.ff = cmd.throttle
        if cmd.bank_rad is None:
            speed = v if cmd.turn_speed_mps is None else cmd.turn_speed_mps
            act.phi_cmd_rad = bank_from_yaw_rate(cmd.omega_rad_s, speed, limit)
        else:  # an autopilot's bank, within the same limit
            act.phi_cmd_rad = limit if cmd.bank_rad > limit else (-limit if cmd.bank_rad < -limit else cmd.bank_rad)
        if self._in_jsbsim:
            self._write_setpoints(cmd)
            throttle, elevator, aileron, rudder = self._get_commands  # what the loops in JSBSim commanded last
            act.throttle, act.elevator, act.aileron, act.rudder = throttle(), elevator(), aileron(), rudder()

    def step(self) -> bool:
        """Advance one dt with the inner loops closed. Returns JSBSim's run() result."""
        return self.advance(1)

    def advance(self, steps: int) -> bool:
        """Hold the current command for `steps` dt, the inner loops closed at every one (inside JSBSim's run()
        or in Python before it). False as soon as JSBSim's run() fails. A gust due within these steps is started
        at its step (see reset): the advance is cut there, in two."""
        due = self._gust_step
        if due is not None and due < self._steps + steps:
            before = max(0, due - self._steps)
            if before and not self._advance(before):
                return False
            self._start_gust()
            return self._advance(steps - before)
        return self._advance(steps)

    def _advance(self, steps: int) -> bool:
        one_step = self._run if self._in_jsbsim else self._python_loops_and_run
        done = steps
        for i in range(steps):
            if not one_step():
                done = i + 1
                break
        self._steps += done
        self.t_s = self._steps * self.dt  # a count of steps, not a running sum of dt: no drift
        return done == steps

    def set_sensor_errors(self, phi: float, theta: float, p: float, q: float, r: float) -> None:
        """What the autopilot's attitude estimate and gyros get wrong now (measured - true; fwjsb/sensors/models.py):
        the
        inner loops read the truth plus these until the next call (the guidance rate), as loops running on the
        IMU and the estimator would. Inside JSBSim they go to the samples the loops read; in Python, to the values
        read before each step. Beta, airspeed and qbar (the rudder loop, the gain schedule) stay the truth."""
        self._sensor_errors = (phi, theta, p, q, r)
        if self._in_jsbsim:
            for node, value in zip(self._set_sensor_errors, self._sensor_errors, strict=True):
                node(value)
            # the samples the next run() reads were taken with the last error: retake them with this one (the
            # Python loops read the new error at once, and the two must fly the same series)
            t_phi, t_p, t_theta, t_q, _, t_r = self.adapter.read_inner()[:6]
            n = self.nodes
            for node, value in ((n.ap_sampled_phi, t_phi + phi), (n.ap_sampled_theta, t_theta + theta),
                                (n.ap_sampled_p, t_p + p), (n.ap_sampled_q, t_q + q), (n.ap_sampled_r, t_r + r)):
                node.set_double_value(value)

    def _python_loops_and_run(self) -> bool:
        phi, p, theta, q, beta, r, alpha, v, qbar, thrust = self.adapter.read_inner()
        if self._sensor_errors is not None:
            e_phi, e_theta, e_p, e_q, e_r = self._sensor_errors
            phi, theta, p, q, r = phi + e_phi, theta + e_theta, p + e_p, q + e_q, r + e_r
        cmd = self._cmd
        act = self.actuators
        if self._attitude is not None:
            # an autopilot's controllers: its airspeed is the equivalent one (as its airspeed sensor reads), with
            # EAS2TAS; it adds its own turn pitch rate, so the law's q_d (that same rate, for fwjsb's loop) is unused
            eas = math.sqrt(2.0 * max(qbar, 0.0) / RHO_SL)
            act.aileron, act.elevator = self._attitude.update(act.phi_cmd_rad, self._theta_d, phi, theta, p, q, eas,
                                                              v / eas if eas > 0.1 else 1.0)
        else:
            act.aileron = self._aileron.update(act.phi_cmd_rad, phi, p, qbar)
            if self._use_tau:
                act.elevator = self._torque.update(cmd.tau_n_m, alpha, q, v, qbar)
            else:
                act.elevator = self._pitch.update(self._theta_d, theta, cmd.q_d_rad_s, q, qbar)
        r_turn = G0 / max(v, 1.0) * math.sin(phi) * math.cos(theta)
        act.rudder = self._rudder.update(beta, r, r_turn, p, qbar)
        thr = self._throttle.update(self._thrust_cmd, thrust)
        lo, hi = self.inner.throttle_min, self.inner.throttle_max
        act.throttle = lo if thr < lo else (hi if thr > hi else thr)
        self.adapter.write_controls(act.throttle, act.elevator, act.aileron, act.rudder)
        return self._run()
