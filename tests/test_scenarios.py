"""Every shipped scenario flies and meets its expect block (one test per scenario file)."""

import pytest

from fwjsb.metrics import check_expectations
from fwjsb.resources import scenario_files
from fwjsb.scenario import load_scenario
from fwjsb.sim import run

# Scenarios whose bounds are known not to hold, with the measured value and the reason (none today:
# keep the bound, add the scenario here with the numbers if that changes).
KNOWN_MISSES: dict[str, str] = {}


@pytest.mark.parametrize("path", scenario_files(), ids=lambda p: p.stem)
def test_shipped_scenario_meets_its_expect_block(path):
    sc = load_scenario(path)
    if sc.name in KNOWN_MISSES:
        pytest.xfail(KNOWN_MISSES[sc.name])
    flight = run(sc)
    rows = check_expectations(flight.metrics, flight.metrics["fault"], sc.expect)
    missed = [f"{metric} {bound}: measured {value}" for metric, bound, value, ok in rows if not ok]
    assert not missed, f"{sc.name}: " + "; ".join(missed)
    assert sc.expect.max or sc.expect.min or sc.expect.fault, f"{sc.name}: an expect block that checks nothing"
