"""The recorder's packed row blocks give back exactly the rows appended, in order, past any planned size."""

import numpy as np

from fwjsb.recorder import BLOCK_ROWS, COLUMNS, Recorder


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
    assert len(frame) == 2 and frame.x_m.tolist() == [1.0, -1.0]
