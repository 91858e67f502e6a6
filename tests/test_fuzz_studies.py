"""Fuzzed sweep specs, sweep files, baseline files and tune files (tests/support/fuzz_studies.py): each is planned /
loaded, or refused with one InputError line; nothing else. Each example is guarded by a timeout: a hang is a failure."""

import tempfile
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from support.fuzz_laws import check_law, hostile_laws
from support.fuzz_studies import (
    baseline_files,
    check_baseline,
    check_sweep,
    check_sweep_file,
    check_tune_file,
    sweep_files,
    sweep_specs,
    tune_files,
)
from test_fuzz_scenarios import _timeout

SETTINGS = {"deadline": None, "suppress_health_check": list(HealthCheck)}


@settings(max_examples=150, **SETTINGS)
@given(sweep_specs())
def test_fuzzed_sweep_specs_plan_or_give_one_line(args):
    with _timeout(30):
        outcome, message = check_sweep(args)
    assert outcome in ("valid", "rejected"), message


@settings(max_examples=80, **SETTINGS)
@given(sweep_files())
def test_fuzzed_sweep_files_plan_or_give_one_line(raw):
    with tempfile.TemporaryDirectory() as d, _timeout(30):
        outcome, message = check_sweep_file(raw, Path(d))
    assert outcome in ("valid", "rejected"), message


@settings(max_examples=150, **SETTINGS)
@given(baseline_files())
def test_fuzzed_baseline_files_load_or_give_one_line(raw):
    with tempfile.TemporaryDirectory() as d, _timeout(30):
        outcome, message = check_baseline(raw, Path(d))
    assert outcome in ("valid", "rejected"), message
    if outcome == "rejected":
        assert "fuzz.json" in message, message  # the line names the file


@settings(max_examples=150, **SETTINGS)
@given(tune_files())
def test_fuzzed_tune_files_load_or_give_one_line_and_fwjsb_tune_exits_2(raw):
    with tempfile.TemporaryDirectory() as d, _timeout(30):
        outcome, message = check_tune_file(raw, Path(d))
    assert outcome in ("valid", "rejected"), message


def _outcomes(strategy, check, examples: int) -> set[str]:
    seen = set()

    @settings(max_examples=examples, database=None, **SETTINGS)
    @given(strategy)
    def collect(value):
        seen.add(check(value)[0])

    collect()
    return seen


def test_the_generators_reach_both_outcomes():
    """Not only rejections: a fuzzer that never produced a valid input would test one branch."""
    assert _outcomes(sweep_specs(), check_sweep, 60) == {"valid", "rejected"}
    with tempfile.TemporaryDirectory() as d:
        assert _outcomes(baseline_files(), lambda raw: check_baseline(raw, Path(d)), 80) == {"valid", "rejected"}
        assert _outcomes(tune_files(), lambda raw: check_tune_file(raw, Path(d)), 40) == {"valid", "rejected"}
        assert _outcomes(hostile_laws(), lambda drawn: check_law(drawn, Path(d)), 40) == {"valid", "rejected"}


@settings(max_examples=120, **SETTINGS)
@given(hostile_laws())
def test_fuzzed_plugin_laws_are_refused_in_one_line_or_flown_and_judged_by_fwjsb(drawn):
    with tempfile.TemporaryDirectory() as d, _timeout(60):
        outcome, message = check_law(drawn, Path(d))
    assert outcome in ("valid", "rejected"), message
