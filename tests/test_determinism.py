"""The same scenario and seed give bit-identical data; another seed gives other turbulence."""

import hashlib
import io

from fwjsb.core.resources import SCENARIO_DIR
from fwjsb.flight.loop import run
from fwjsb.scenario.loader import load_scenario

TURBULENT = SCENARIO_DIR / "circle-r40-wind-3mps-turbulence-seed1.yaml"


def _parquet_hash(flight) -> str:
    buf = io.BytesIO()
    flight.frame.to_parquet(buf, index=False)
    return hashlib.sha256(buf.getvalue()).hexdigest()


def test_same_scenario_and_seed_give_bit_identical_parquet():
    a = run(load_scenario(TURBULENT, ["duration_s=20"]))
    b = run(load_scenario(TURBULENT, ["duration_s=20"]))
    assert _parquet_hash(a) == _parquet_hash(b)


def test_another_seed_gives_other_turbulence():
    a = run(load_scenario(TURBULENT, ["duration_s=20"]))
    c = run(load_scenario(TURBULENT, ["duration_s=20", "environment.seed=7"]))
    assert _parquet_hash(a) != _parquet_hash(c)
    assert abs(a.frame.airspeed_mps.iloc[-1] - c.frame.airspeed_mps.iloc[-1]) > 1e-6
