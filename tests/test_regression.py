"""Regression tests where users keep them: fwjsb's pytest plugin on a user's scenario directory, `fwjsb check`'s
JUnit and JSON reports, and drift from a stored baseline."""

import json
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

SCENARIO = """
name: {name}
duration_s: 20
initial: {{x_m: 0, y_m: -45, heading_deg: 90, s0_m: null}}
references: {{gamma_deg: 0, altitude_hold_m: 100}}
path: {{type: circle, radius_m: 40}}
controller: {{mode: practical}}
expect:
  after_s: 10
  max: {{cross_track_rms_m: {bound}}}
"""


def write(folder, name, bound, extra=""):
    f = folder / f"{name}.yaml"
    f.write_text(SCENARIO.format(name=name, bound=bound) + extra)
    return f


def pytest_in(folder, *args):
    return subprocess.run([sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-q", str(folder), *args],
                          capture_output=True, text=True, cwd=folder)


def fwjsb(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "fwjsb.cli", *args], capture_output=True, text=True, cwd=cwd)


@pytest.fixture(scope="module")
def user_repo(tmp_path_factory):
    """A user's scenario folder: one flight within its bound, one outside it, and a CI file that is not a scenario."""
    d = tmp_path_factory.mktemp("user")
    write(d, "within", 5.0)
    write(d, "outside", 0.001)
    (d / "ci.yml").write_text("jobs: {test: {runs-on: ubuntu-latest}}\npath: not-a-scenario\n")
    return d


def test_pytest_collects_the_scenarios_and_fails_the_one_that_misses_with_the_bound_named(user_repo, tmp_path):
    r = pytest_in(user_repo, "--basetemp", str(tmp_path / "bt"))
    assert r.returncode == 1, r.stdout + r.stderr
    assert "1 failed, 1 passed" in r.stdout
    assert "outside (outside.yaml, flores, practical mode): missed its bounds" in r.stdout
    assert "cross_track_rms_m" in r.stdout and "<= 0.001" in r.stdout and "MISS" in r.stdout
    kept = [line.split("flight kept in ", 1)[1].strip() for line in r.stdout.splitlines() if "flight kept in" in line]
    assert kept and str(tmp_path / "bt") in kept[0]
    from pathlib import Path

    files = {p.name for p in Path(kept[0]).iterdir()}
    assert {"metrics.json", "timeseries.parquet", "scenario.yaml", "flight.rrd"} <= files


def test_k_and_m_select_scenarios_as_usual(user_repo):
    r = pytest_in(user_repo, "-k", "within")
    assert r.returncode == 0 and "1 passed, 1 deselected" in r.stdout, r.stdout
    r = pytest_in(user_repo, "-m", "reduced")
    assert r.returncode == 5 and "2 deselected" in r.stdout, r.stdout  # both fly on jsbsim


def test_an_invalid_scenario_is_a_failing_test_with_its_located_line_and_known_misses_xfail(tmp_path):
    write(tmp_path, "typo", 1.0, "limits: {bank_dgr: 30}\n")
    write(tmp_path, "known", 0.001, "  known_miss: the approach is still in the window (0.6 m RMS measured)\n")
    r = pytest_in(tmp_path)
    assert "1 failed, 1 xfailed" in r.stdout, r.stdout
    assert "typo.yaml: line 11: limits.bank_dgr: unknown key (did you mean bank_deg?)" in r.stdout


def test_check_writes_junit_one_testcase_per_scenario_with_failures_where_bounds_were_missed(user_repo, tmp_path):
    junit, report = tmp_path / "check.xml", tmp_path / "check.json"
    r = fwjsb("check", str(user_repo / "within.yaml"), str(user_repo / "outside.yaml"), "--junit", str(junit),
              "--json", str(report))
    assert r.returncode == 1
    root = ET.parse(junit).getroot()
    flights = {c.get("name"): c for c in root.iter("testcase") if c.get("name") in ("within", "outside")}
    assert set(flights) == {"within", "outside"}
    assert flights["within"].find("failure") is None and flights["outside"].find("failure") is not None
    bound = next(c for c in root.iter("testcase") if c.get("name") == "outside: cross_track_rms_m <= 0.001")
    assert "cross_track_rms_m = " in bound.find("failure").get("message")
    data = json.loads(report.read_text())
    assert [s["name"] for s in data["scenarios"]] == ["within", "outside"] and data["passed"] is False
    assert data["scenarios"][1]["bounds"][0]["passed"] is False


def test_a_baseline_then_a_gain_change_reports_the_drift_with_both_values(user_repo, tmp_path):
    base = tmp_path / "baseline"
    f = str(user_repo / "within.yaml")
    saved = fwjsb("check", f, "--save-baseline", str(base))
    assert saved.returncode == 0 and (base / "within.json").is_file()
    stored = json.loads((base / "within.json").read_text())["metrics"]["cross_track_rms_m"]
    r = fwjsb("check", f, "--baseline", str(base), "--set", "controller.gains.k_delta_per_m=0.01")
    assert r.returncode == 1, r.stdout  # within its bound (5 m), but worse than the baseline
    line = next(ln for ln in r.stdout.splitlines() if "drift cross_track_rms_m" in ln)
    assert f"{stored:.4g}" in line and "WORSE" in line
    assert "metric(s) worse" in r.stdout.splitlines()[-1]
    # the same tolerance loosened in the scenario: the drift passes
    loose = fwjsb("check", f, "--baseline", str(base), "--set", "controller.gains.k_delta_per_m=0.01",
                  "--set", "expect.drift={cross_track_rms_m: 1000%, cross_track_max_m: 1000%, settling_time_s: 100}")
    assert loose.returncode == 0, loose.stdout
    # the plugin reads the same baseline
    p = pytest_in(user_repo, "-k", "within", "--fwjsb-baseline", str(base))
    assert p.returncode == 0, p.stdout


def test_check_flies_on_two_cores_and_keeps_the_order(user_repo):
    files = [str(user_repo / n) for n in ("outside.yaml", "within.yaml")]
    one, two = fwjsb("check", *files, "--jobs", "1"), fwjsb("check", *files, "--jobs", "2")
    assert one.returncode == two.returncode == 1
    assert one.stdout == two.stdout  # same rows, same order, same numbers


@pytest.mark.parametrize(("args", "message"), [
    (["--baseline", "nowhere"], "--baseline: nowhere: no such baseline directory"),
    (["--jobs", "0"], "--jobs: must be within 1-256, got 0"),
])
def test_check_refuses_bad_report_options_in_one_line(user_repo, args, message):
    r = fwjsb("check", str(user_repo / "within.yaml"), *args, cwd=user_repo)
    assert r.returncode == 2 and r.stderr.strip().endswith(message) and r.stderr.count("\n") == 1


def test_the_plugin_flies_scenarios_in_parallel_with_xdist(user_repo):
    pytest.importorskip("xdist")
    r = pytest_in(user_repo, "-n", "2")
    assert r.returncode == 1 and "1 failed, 1 passed" in r.stdout, r.stdout


def test_a_baseline_that_is_not_numbers_is_refused_not_trusted(user_repo, tmp_path):
    base = tmp_path / "b"
    f = str(user_repo / "within.yaml")
    assert fwjsb("check", f, "--save-baseline", str(base)).returncode == 0
    stored = json.loads((base / "within.json").read_text())
    # a string or a bool is refused by the baseline's own check; a 400-digit integer already by the hardened reader
    for bad, message in (("0.03", "metrics.cross_track_rms_m: must be a number"),
                         (True, "metrics.cross_track_rms_m: must be a number"), (10**400, "is too large")):
        stored["metrics"]["cross_track_rms_m"] = bad
        (base / "within.json").write_text(json.dumps(stored))
        r = fwjsb("check", f, "--baseline", str(base))
        assert r.returncode == 2 and message in r.stderr, r.stderr
    (base / "within.json").write_text(json.dumps({"metrics": {}}))
    r = fwjsb("check", f, "--baseline", str(base))
    assert r.returncode == 2 and "not a complete fwjsb baseline" in r.stderr


def test_reports_are_checked_before_flying_and_never_overwrite_an_input(user_repo, tmp_path):
    f = str(user_repo / "within.yaml")
    for args, message in ((["--junit", f], "is one of the scenario files"),
                          (["--junit", str(tmp_path / "r"), "--json", str(tmp_path / "r")], "is also --junit's file"),
                          (["--junit", str(tmp_path)], "is a directory"),
                          (["--json", str(tmp_path / "no" / "r.json")], "no such directory")):
        r = fwjsb("check", f, *args)
        assert r.returncode == 2 and message in r.stderr and "scenario" not in r.stdout, (args, r.stderr)


def test_a_signal_to_check_alone_stops_its_workers_and_reports_what_finished(tmp_path):
    files = []
    for name in ("long1", "long2", "long3"):
        files.append(write(tmp_path, name, 5.0).with_name(f"{name}.yaml"))
        files[-1].write_text(files[-1].read_text().replace("duration_s: 20", "duration_s: 1800"))
    junit = tmp_path / "j.xml"
    proc = subprocess.Popen([sys.executable, "-m", "fwjsb.cli", "check", *map(str, files), "--jobs", "2", "--junit",
                             str(junit)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    import signal

    from support.waiting import children, finish, wait_until

    wait_until(lambda: len(children(proc.pid)) >= 2, "check's two workers to start", proc=proc)
    proc.send_signal(signal.SIGTERM)
    _, err = finish(proc, "check to stop its 1800 s flights after SIGTERM")
    assert proc.returncode == 143 and "interrupted after" in err, err
    assert ET.parse(junit).getroot().tag == "testsuites"


def test_the_plugin_fails_broken_and_duplicate_scenarios_instead_of_leaving_them_out(tmp_path):
    (tmp_path / "broken.yaml").write_text("name: broken\npath: {type: circle\nexpect: {max: {cross_track_rms_m: 1}}\n")
    write(tmp_path, "a", 5.0)
    (tmp_path / "b.yaml").write_text((tmp_path / "a.yaml").read_text())  # the same name: one baseline for two
    r = pytest_in(tmp_path, "-m", "fwjsb")
    assert "2 failed, 1 passed" in r.stdout, r.stdout
    assert "YAML syntax error" in r.stdout and "is also the name of" in r.stdout
    r = pytest_in(tmp_path, "--fwjsb-baseline", str(tmp_path / "nowhere"))
    assert r.returncode == 4 and "--fwjsb-baseline:" in r.stderr and "no such baseline directory" in r.stderr


def test_a_metric_the_baseline_predates_is_new_neither_better_nor_worse():
    """A baseline saved before bank_weave_deg existed has no value for it: the drift row says so ("new", passes), and
    is not read as an improvement from nan."""
    from fwjsb.core.resources import SCENARIO_DIR
    from fwjsb.evaluation.regression import Verdict, drift_rows
    from fwjsb.scenario.loader import load_scenario

    sc = load_scenario(SCENARIO_DIR / "line-offset-30m.yaml", ["expect.drift={bank_weave_deg: 0.5}"])
    old = {"cross_track_rms_m": 0.137, "fault": None}
    rows = {d.metric: d for d in drift_rows(sc, {"cross_track_rms_m": 0.137, "bank_weave_deg": 0.0127,
                                                 "fault": None}, {"metrics": old})}
    weave = rows["bank_weave_deg"]
    assert weave.baseline is None and weave.value == 0.0127 and weave.passed and not weave.better
    assert weave.allowed == "not in the baseline"
    verdict = Verdict("line-offset-30m", "line-offset-30m.yaml", "flores", "completed", None, [], [weave])
    assert verdict.table().splitlines()[-1].split()[-1] == "new" and verdict.passed


def test_a_weave_bound_on_a_window_shorter_than_4_s_says_why_it_is_nan():
    from fwjsb.evaluation.regression import no_samples_note

    metrics = {"sim_time_s": 33.0, "after_s": 30.0}
    assert no_samples_note(metrics, ["bank_weave_deg"]) == (
        "the flight ended 3 s after expect.after_s = 30 s, less than the 4 s the weave metrics need (nan: their "
        "bounds are missed); fly longer")
    assert no_samples_note(metrics, ["cross_track_rms_m"]) == ""  # its samples exist: nothing to explain
    assert no_samples_note({"sim_time_s": 40.0, "after_s": 30.0}, ["bank_weave_deg"]) == ""
