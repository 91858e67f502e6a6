"""Fuzzed scenario documents: every one either flies (0.5 s of it) or is one located InputError line.

CI runs a few hundred examples; benchmarks/fuzz_scenarios.py runs tens of thousands.
"""

from hypothesis import HealthCheck, given, settings

from fwjsb.fuzz import check_document, scenario_documents


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenario_documents())
def test_fuzzed_scenario_validates_or_gives_one_located_line(doc):
    outcome, message = check_document(doc, fly_s=0.5)
    assert outcome in ("valid", "rejected"), message
    if outcome == "rejected":
        assert "\n" not in message and ": " in message, message
