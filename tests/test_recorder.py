"""The recorder's packed row blocks give back exactly the rows appended, in order, past any planned size."""

import numpy as np
import pytest

from fwjsb.flight.recorder import BLOCK_ROWS, COLUMNS, Recorder


def test_rows_come_back_exactly_across_blocks_and_beyond_the_planned_size():
    rng = np.random.default_rng(5)
    n = 2 * BLOCK_ROWS + 37
    rows = rng.normal(size=(n, len(COLUMNS)))
    rows[3, 5] = np.nan  # NaN and infinities are data too (the fault monitor needs to see them recorded)
    rows[4, 6] = np.inf
    rec = Recorder(BLOCK_ROWS + 5)  # planned too small: it grows
    for row in rows:
        rec.append(tuple(map(float, row)))
    assert rec.count == n
    frame = rec.frame()
    assert list(frame.columns) == list(COLUMNS)
    np.testing.assert_array_equal(frame.to_numpy(), rows)


def test_a_frame_can_be_taken_mid_flight_and_recording_goes_on():
    rec = Recorder(10)
    rec.append(tuple(float(i) for i in range(len(COLUMNS))))
    assert len(rec.frame()) == 1
    rec.append(tuple(float(-i) for i in range(len(COLUMNS))))
    frame = rec.frame()
    assert len(frame) == 2 and frame.airspeed_mps.tolist() == [1.0, -1.0]


def test_a_laws_diagnostics_are_recorded_under_the_names_it_declares():
    from typing import NamedTuple

    import pytest

    class Toy(NamedTuple):
        lookahead_m: float
        bearing_rad: float

    rec = Recorder(4, COLUMNS + Toy._fields)
    rec.append((*range(len(COLUMNS)), *Toy(25.0, 0.5)))
    frame = rec.frame()
    assert frame.lookahead_m.tolist() == [25.0] and frame.bearing_rad.tolist() == [0.5]
    with pytest.raises(ValueError, match="x_m"):
        Recorder(4, COLUMNS + ("x_m",))  # a law cannot shadow a common column


def test_the_common_row_puts_each_value_under_its_own_name():
    from fwjsb.core.states import Command, ReducedState
    from fwjsb.flight.recorder import common_row
    from fwjsb.plants.jsbsim.plant import Actuators

    st = ReducedState(*(float(i) for i in range(len(ReducedState._fields))))
    cmd = Command(thrust_n=101.0, theta_d_rad=102.0, tau_n_m=103.0, omega_rad_s=104.0, q_d_rad_s=105.0)
    act = Actuators(throttle=201.0, elevator=202.0, aileron=203.0, rudder=204.0, phi_cmd_rad=205.0)
    rec = Recorder(1)
    rec.append(common_row(st, cmd, act, 301.0, 302.0, (401.0, 402.0, 403.0, 404.0)))
    row = rec.frame().iloc[0]
    assert (row.airspeed_mps, row.x_m, row.h_m, row.thrust_n) == (st.v_mps, st.x_m, st.h_m, st.thrust_n)
    assert (row.thrust_cmd_n, row.theta_cmd_rad, row.tau_cmd_n_m, row.omega_cmd_rad_s, row.q_cmd_rad_s) == (
        101.0, 102.0, 103.0, 104.0, 105.0)
    assert (row.throttle, row.elevator, row.aileron, row.rudder, row.phi_cmd_rad) == (
        201.0, 202.0, 203.0, 204.0, 205.0)
    assert (row.airspeed_ref_mps, row.gamma_ref_rad, row.power_w, row.load_factor) == (301.0, 302.0, 401.0, 404.0)


def test_post_flight_columns_have_rows_in_the_recording_and_the_frame_is_one_block_over_it():
    rec = Recorder(8, COLUMNS, post=("path_s_m", "cross_track_m"))
    for k in range(3):
        rec.append((float(k),) * len(COLUMNS))
    frame = rec.frame()
    assert list(frame.columns) == [*COLUMNS, "path_s_m", "cross_track_m"]
    assert frame["path_s_m"].isna().all()
    rec.set_post("cross_track_m", np.array([1.0, 2.0, 3.0]))
    frame = rec.frame()
    assert frame["cross_track_m"].tolist() == [1.0, 2.0, 3.0] and frame["x_m"].tolist() == [0.0, 1.0, 2.0]
    assert np.shares_memory(frame["x_m"].to_numpy(), rec._data) and len(frame._mgr.blocks) == 1
    with pytest.raises(ValueError, match="repeat a name"):
        Recorder(4, COLUMNS, post=("x_m",))
