"""Each inner loop on its own: signs, limits, scheduling, and the thrust inversion."""

import math

import pytest

from fwjsb.airframe.model import G0
from fwjsb.inner.aileron_from_bank import AileronFromBank
from fwjsb.inner.bank_from_yaw_rate import bank_from_yaw_rate, yaw_rate_from_bank
from fwjsb.inner.elevator_from_pitch import ElevatorFromPitch, ElevatorFromTorque
from fwjsb.inner.pi import Integrator
from fwjsb.inner.rudder_from_sideslip import RudderFromSideslip
from fwjsb.inner.throttle_from_thrust import ThrottleFromThrust

DT = 1 / 120
QBAR = 100.0


def test_bank_from_yaw_rate_is_the_coordinated_turn():
    v, phi = 13.0, math.radians(25.0)
    omega = G0 * math.tan(phi) / v
    assert bank_from_yaw_rate(omega, v, math.radians(45)) == pytest.approx(phi, abs=1e-12)
    assert yaw_rate_from_bank(phi, v) == pytest.approx(omega, rel=1e-12)
    assert bank_from_yaw_rate(-omega, v, math.radians(45)) == pytest.approx(-phi, abs=1e-12)


def test_bank_from_yaw_rate_respects_the_bank_limit():
    assert bank_from_yaw_rate(20.0, 13.0, math.radians(45)) == pytest.approx(math.radians(45))
    assert bank_from_yaw_rate(-20.0, 13.0, math.radians(30)) == pytest.approx(-math.radians(30))


def test_aileron_rolls_towards_the_bank_command_and_damps_roll_rate():
    loop = AileronFromBank(DT, QBAR)
    assert loop.update(math.radians(20), 0.0, 0.0, QBAR) > 0, "bank right needs right aileron"
    loop.reset()
    assert loop.update(0.0, 0.0, 1.0, QBAR) < 0, "rolling right: aileron opposes"
    loop.reset()
    assert loop.update(math.radians(90), 0.0, 0.0, QBAR) == 1.0, "saturates at full deflection"


def test_aileron_gain_is_scheduled_on_dynamic_pressure():
    slow, fast = AileronFromBank(DT, QBAR), AileronFromBank(DT, QBAR)
    err = math.radians(2)
    assert slow.update(err, 0, 0, QBAR / 2) == pytest.approx(2 * fast.update(err, 0, 0, QBAR), rel=1e-2)


def test_bank_integral_only_acts_near_the_command():
    loop = AileronFromBank(DT, QBAR)
    for _ in range(240):
        loop.update(math.radians(30), 0.0, 0.0, QBAR)  # far from the command: no wind-up
    assert loop.integral.value == 0.0
    for _ in range(240):
        loop.update(math.radians(3), 0.0, 0.0, QBAR)
    assert loop.integral.value > 0.0


def test_rudder_pushes_the_nose_into_the_relative_wind():
    loop = RudderFromSideslip(DT, QBAR)
    assert loop.update(math.radians(3), 0.0, 0.0, 0.0, QBAR) < 0, "beta > 0 needs nose right (rudder < 0)"
    loop.reset()
    assert loop.update(0.0, 0.3, 0.0, 0.0, QBAR) > 0, "yawing right faster than the turn: rudder opposes"
    loop.reset()
    assert loop.update(0.0, 0.3, 0.3, 0.0, QBAR) == 0.0, "a coordinated turn's yaw rate is not damped"


def test_elevator_pitches_towards_theta_d():
    loop = ElevatorFromPitch(DT, QBAR)
    assert loop.update(math.radians(5), 0.0, 0.0, 0.0, QBAR) < 0, "nose up needs trailing edge up (< 0)"
    loop.reset()
    assert loop.update(0.0, 0.0, 0.0, 0.5, QBAR) > 0, "pitching up faster than q_d: nose-down elevator"


def test_elevator_from_torque_inverts_the_pitching_moment_model(airframe):
    loop = ElevatorFromTorque(airframe)
    alpha, q, v = math.radians(4.0), 0.1, 13.0
    qbar = 0.5 * 1.225 * v * v
    tau = 1.3
    de = loop.update(tau, alpha, q, v, qbar) * airframe.elevator_max_rad
    cm = (airframe.cm0 + airframe.cm_alpha * alpha + airframe.cm_q * airframe.chord_m / (2 * v) * q
          + airframe.cm_de * de)
    assert qbar * airframe.wing_area_m2 * airframe.chord_m * cm == pytest.approx(tau, rel=1e-9)


def test_throttle_feed_forward_inverts_the_steady_thrust_model(airframe):
    loop = ThrottleFromThrust(airframe, DT)
    for v in (8.0, 12.9, 17.5):
        for throttle in (0.55, 0.7, 0.9):
            thrust = airframe.steady_thrust_n(throttle, v)
            assert loop.feed_forward(thrust, v) == pytest.approx(throttle, abs=0.01), f"{v} m/s, {throttle}"


def test_throttle_integral_corrects_on_measured_thrust(airframe):
    loop = ThrottleFromThrust(airframe, DT)
    loop.set_command(5.0, 13.0)
    first = loop.update(5.0, 4.0)
    for _ in range(120):
        later = loop.update(5.0, 4.0)
    assert later > first, "measured thrust short of the command raises the throttle"


def test_integrator_clamps_its_value():
    i = Integrator(gain=10.0, limit=0.2, dt=0.1)
    for _ in range(100):
        i.update(1.0)
    assert i.value == 0.2
