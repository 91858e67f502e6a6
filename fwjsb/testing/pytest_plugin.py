"""fwjsb's pytest plugin: scenario files with an `expect:` block are tests (registered as the `pytest11` entry point
`fwjsb`, so installing fwjsb is enough).

    pytest my_scenarios/                        # one test per scenario file, named after the scenario
    pytest my_scenarios/ -k circle -m jsbsim    # select as usual (markers: fwjsb, the plant, the law)
    pytest my_scenarios/ --fwjsb-baseline base/ # also fail where a metric drifted from a stored baseline
    pytest my_scenarios/ --fwjsb-save-baseline base/
    pytest my_scenarios/ -n 2                   # in parallel, where pytest-xdist is installed

A YAML file is collected when its top level is a mapping with `path:` and `expect:` keys (a scenario; a CI
workflow file is not). A file that looks like a scenario but does not validate is a failing test with the one
located error line. A miss fails with the table of metric, bound and value; the failed flight is written to a run
directory under pytest's temporary path, and the failure says where. `expect.known_miss: reason` makes the
scenario an expected failure (xfail) with that reason. Bounds and drift are fwjsb.evaluation.regression's, as in
`fwjsb check`.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from fwjsb.core.errors import InputError

SUFFIXES = (".yaml", ".yml")
SNIFF_BYTES = 65_536  # how much of a file that fails to load is read to tell whether it meant to be a scenario
TOP_LEVEL_KEY = re.compile(rb"^(path|expect)\s*:", re.MULTILINE)


def pytest_addoption(parser):
    group = parser.getgroup("fwjsb", "fwjsb scenario files as tests")
    group.addoption("--fwjsb-baseline", metavar="DIR", help="fail where a metric got worse than its baseline in DIR "
                    "by more than its tolerance (expect.drift; docs/testing.md)")
    group.addoption("--fwjsb-save-baseline", metavar="DIR", help="store every flown scenario's metrics in DIR")
    group.addoption("--fwjsb-no-keep", action="store_true", help="do not write failed flights to run directories")


def pytest_configure(config):
    from fwjsb.evaluation import regression

    for option, must_exist in (("fwjsb_baseline", True), ("fwjsb_save_baseline", False)):
        folder = config.getoption(option)
        if folder:
            flag = "--" + option.replace("_", "-")
            try:
                path = regression.check_baseline_dir(folder, must_exist)
                if not must_exist:
                    regression.check_baseline_writable(path)
            except InputError as e:
                raise pytest.UsageError(f"{flag}: {e.what}") from None
    config.stash[_NAMES] = {}
    config.addinivalue_line("markers", "fwjsb: a flight of an fwjsb scenario file")
    for name in ("jsbsim", "reduced"):
        config.addinivalue_line("markers", f"{name}: an fwjsb scenario on the {name} plant")
    from fwjsb.control.registry import LAWS

    for name in LAWS:
        config.addinivalue_line("markers", f"{name}: an fwjsb scenario flown by the {name} law")


_NAMES = pytest.StashKey[dict]()  # scenario name -> the file that has it (one baseline per name)


def _looks_like_scenario(path: Path) -> bool:
    """A mapping with path: and expect: at the top; a file that does not load counts when its text has both keys at
    the start of a line (a scenario with a YAML mistake is a failing test, not a file silently left out)."""
    from fwjsb.core import yamlio
    from fwjsb.core.yamlio import read_input_file

    try:
        data = yamlio.parse_document(read_input_file(path)).data
    except InputError:
        try:
            with open(path, "rb") as f:
                head = f.read(SNIFF_BYTES) if path.is_file() else b""
        except OSError:
            return False
        return {m.group(1) for m in TOP_LEVEL_KEY.finditer(head)} == {b"path", b"expect"}
    return isinstance(data, dict) and "path" in data and "expect" in data


def pytest_collect_file(file_path: Path, parent):
    if file_path.suffix in SUFFIXES and _looks_like_scenario(file_path):
        return ScenarioFile.from_parent(parent, path=file_path)
    return None


class ScenarioFile(pytest.File):
    def collect(self):
        from fwjsb.scenario.loader import load_scenario

        try:
            sc = load_scenario(self.path)
        except InputError as e:
            item = InvalidScenario.from_parent(self, name=self.path.stem, error=str(e))
            item.add_marker("fwjsb")
            yield item
            return
        names = self.config.stash[_NAMES]
        if sc.name in names and names[sc.name] != self.path:
            item = InvalidScenario.from_parent(self, name=sc.name, error=f"{self.path}: name: {sc.name} is also the "
                                               f"name of {names[sc.name]} (a baseline is kept per name)")
            item.add_marker("fwjsb")
            yield item
            return
        names[sc.name] = self.path
        item = ScenarioItem.from_parent(self, name=sc.name, scenario=sc)
        for mark in ("fwjsb", sc.plant, sc.controller.law):
            item.add_marker(mark)
        if sc.expect.known_miss:
            item.add_marker(pytest.mark.xfail(reason=sc.expect.known_miss, strict=False))
        yield item


class ScenarioFailed(Exception):
    """A flight missed a bound or drifted: the message is the table."""


class InvalidScenario(pytest.Item):
    def __init__(self, *, error: str, **kwargs):
        super().__init__(**kwargs)
        self.error = error

    def runtest(self):
        raise ScenarioFailed(f"invalid scenario: {self.error}")

    def repr_failure(self, excinfo):
        return str(excinfo.value) if isinstance(excinfo.value, ScenarioFailed) else super().repr_failure(excinfo)

    def reportinfo(self):
        return self.path, None, f"fwjsb scenario {self.name} (invalid)"


class ScenarioItem(pytest.Item):
    def __init__(self, *, scenario, **kwargs):
        super().__init__(**kwargs)
        self.scenario = scenario

    def runtest(self):
        from fwjsb.evaluation import regression
        from fwjsb.flight.loop import run

        sc = self.scenario
        config = self.config
        flight = run(sc)
        baseline_dir = config.getoption("fwjsb_baseline")
        baseline = None
        if baseline_dir:
            try:
                baseline = regression.load_baseline(Path(baseline_dir), sc.name)
            except InputError as e:
                raise ScenarioFailed(f"--fwjsb-baseline: {e}") from None
            if baseline is None:  # reported through the test's report, which pytest-xdist carries to the controller
                self.user_properties.append(("fwjsb_no_baseline", sc.name))
        verdict = regression.evaluate(sc, flight.metrics, str(self.path), baseline)
        save = config.getoption("fwjsb_save_baseline")
        if save:
            regression.save_baseline(regression.check_baseline_dir(save, False), sc, flight.metrics)
        self.user_properties.append(("fwjsb_metrics", {k: flight.metrics.get(k) for k in (
            "cross_track_rms_m", "cross_track_max_m", "fault", "status")}))
        if verdict.passed:
            return
        if not config.getoption("fwjsb_no_keep"):
            verdict.run_dir = str(self._keep(flight))
        header = f"{sc.name} ({self.path.name}, {sc.controller.label}): "
        header += "missed its bounds" if not verdict.bounds_passed else "drifted from its baseline"
        if baseline_dir and baseline is None:
            header += f" (no baseline for it in {baseline_dir})"
        raise ScenarioFailed(header + "\n" + verdict.table())

    def _keep(self, flight) -> Path:
        from fwjsb.outputs.rundir import finish_run, start_run

        factory = getattr(self.config, "_tmp_path_factory", None)  # pytest's tmp path (--basetemp) when available
        if factory is not None:
            base = factory.mktemp("fwjsb-failed", numbered=True)
        else:
            import tempfile

            base = Path(tempfile.mkdtemp(prefix="fwjsb-failed-"))
        out = base / self.scenario.name
        return finish_run(flight, start_run(out, self.scenario), out, rrd=True)

    def repr_failure(self, excinfo):
        return str(excinfo.value) if isinstance(excinfo.value, ScenarioFailed) else super().repr_failure(excinfo)

    def reportinfo(self):
        return self.path, None, f"fwjsb scenario {self.name}"


def pytest_runtest_logreport(report):
    for key, value in getattr(report, "user_properties", ()):
        if key == "fwjsb_no_baseline" and report.when == "call":
            _NO_BASELINE_SEEN.append(value)


_NO_BASELINE_SEEN: list[str] = []  # this pytest process's (the controller's, under xdist) collected notices


def pytest_terminal_summary(terminalreporter, config):
    missing = list(dict.fromkeys(_NO_BASELINE_SEEN))
    _NO_BASELINE_SEEN.clear()
    if missing:
        terminalreporter.write_line(f"fwjsb: no baseline in {config.getoption('fwjsb_baseline')} for "
                                    f"{', '.join(sorted(missing))}: drift not checked for them")
