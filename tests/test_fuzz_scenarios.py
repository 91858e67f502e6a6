"""Fuzzed scenario documents: every one either flies (0.5 s of it) or is one located InputError line
naming the file.

One test per generator class (support.fuzz.CLASSES), so a failure says which kind of input broke the loader,
and one over their union. Each example is guarded by a timeout: a hang is reported as a failure.
"""

import contextlib
import signal
import threading

import pytest
from hypothesis import HealthCheck, given, settings
from support.fuzz import CLASSES, FILE, check_document, scenario_documents

EXAMPLE_TIMEOUT_S = 30
SETTINGS = {"deadline": None, "suppress_health_check": list(HealthCheck)}


@contextlib.contextmanager
def _timeout(seconds: int):
    if not hasattr(signal, "SIGALRM") or threading.current_thread() is not threading.main_thread():
        yield
        return

    def hang(signum, frame):
        raise TimeoutError(f"example did not finish within {seconds} s (a hang)")

    previous = signal.signal(signal.SIGALRM, hang)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def _check(doc: bytes) -> None:
    with _timeout(EXAMPLE_TIMEOUT_S):
        outcome, message = check_document(doc, fly_s=0.5)
    assert outcome in ("valid", "rejected"), message
    if outcome == "rejected":
        assert "\n" not in message and "\r" not in message, message
        assert ": " in message and FILE in message, message


def _class_test(name: str, examples: int):
    @settings(max_examples=examples, **SETTINGS)
    @given(CLASSES[name])
    def test(doc):
        _check(doc)

    test.__name__ = test.__qualname__ = f"test_fuzzed_{name}_documents_validate_or_give_one_located_line"
    return test


test_fuzzed_mutation_documents_validate_or_give_one_located_line = _class_test("mutation", 80)
test_fuzzed_grammar_documents_validate_or_give_one_located_line = _class_test("grammar", 80)
test_fuzzed_hostile_documents_validate_or_give_one_located_line = _class_test("hostile", 60)


@settings(max_examples=100, **SETTINGS)
@given(scenario_documents())
def test_fuzzed_scenario_validates_or_gives_one_located_line(doc):
    _check(doc)


@pytest.mark.parametrize("name", sorted(CLASSES))
def test_every_class_draws_bytes(name):
    doc = CLASSES[name].example()
    assert isinstance(doc, bytes) and len(doc) <= 1_200_000
