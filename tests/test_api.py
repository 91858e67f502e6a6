"""The package's face (fwjsb/__init__.py, fwjsb/api.py): docs/api.md runs as written; a user's law flies from every
command (entry point, --plugin, a scenario's plugins:); the step-by-step loop equals run(); the Gymnasium
environment passes gymnasium's own checker."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from support.waiting import HANG_S

import fwjsb
from fwjsb.control import registry

ROOT = Path(__file__).resolve().parents[1]
API_DOC = ROOT / "docs" / "api.md"
BLOCK = re.compile(r"```python\n(.*?)```", re.S)


def _blocks() -> list[str]:
    return BLOCK.findall(API_DOC.read_text())


def _pursuit_module(folder: Path) -> Path:
    """docs/api.md's pursuit.py, written into folder."""
    (source,) = [b for b in _blocks() if b.startswith("# file: pursuit.py")]
    (folder / "pursuit.py").write_text(source)
    return folder / "pursuit.py"


def test_docs_api_md_runs_as_written(tmp_path, monkeypatch, clean_registry, capsys):
    monkeypatch.chdir(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    namespace: dict = {}
    for block in _blocks():
        first = block.splitlines()[0]
        if first.startswith("# file: "):
            (tmp_path / first[len("# file: "):].strip()).write_text(block)
            continue
        exec(compile(block, f"docs/api.md block {block[:40]!r}", "exec"), namespace)  # noqa: S102 - the docs' code
    out = capsys.readouterr().out
    assert "duration_s: must be > 0, got -5" in out
    assert "did you mean lookahead_m" in out
    assert (tmp_path / "runs" / "circle" / "timeseries.parquet").is_file()


def test_the_face_names_are_documented_and_load_lazily():
    for name in fwjsb.__all__:
        obj = getattr(fwjsb, name)
        assert (obj.__doc__ or "").strip(), f"fwjsb.{name} has no docstring"
    with pytest.raises(AttributeError):
        fwjsb.no_such_name  # noqa: B018


def test_load_takes_a_shipped_name_a_file_and_a_dict_alike():
    by_name = fwjsb.load("paper-circle")
    by_file = fwjsb.load(ROOT / "scenarios" / "paper-circle.yaml")
    by_dict = fwjsb.load(by_name.to_dict())
    assert by_name == by_file == by_dict
    with pytest.raises(fwjsb.InputError, match="no-such-scenario"):
        fwjsb.load("no-such-scenario")


def test_model_copy_with_an_update_is_validated():
    sc = fwjsb.load("paper-circle")
    assert sc.model_copy(update={"duration_s": 5.0}).duration_s == 5.0
    with pytest.raises(ValueError, match="duration_s"):
        sc.model_copy(update={"duration_s": -5.0})
    with pytest.raises(fwjsb.InputError, match="path.radius_m: must be >= 1"):
        fwjsb.override(sc, "path.radius_m=0")


# --- a user's law from the command line --------------------------------------------------------------------------
def _fwjsb(*args, cwd, env=None):
    return subprocess.run([sys.executable, "-m", "fwjsb.cli", *args], capture_output=True, text=True, cwd=cwd,
                          env={**os.environ, **(env or {})}, timeout=HANG_S)


SHORT_CIRCLE = """name: pursuit-short
duration_s: 6
initial: {x_m: 0, y_m: -40, heading_deg: 90, s0_m: null}
references: {gamma_deg: 0, altitude_hold_m: 100}
path: {type: circle, radius_m: 40}
"""


def test_plugin_module_flies_with_run_check_compare_and_validate(tmp_path):
    _pursuit_module(tmp_path)
    scenario = tmp_path / "chase.yaml"
    scenario.write_text(SHORT_CIRCLE + "controller: {law: pure_pursuit, gains: {lookahead_m: 30}}\n"
                        "expect: {after_s: 3, max: {cross_track_max_m: 100}}\n")
    r = _fwjsb("run", "--plugin", "pursuit", str(scenario), "--out", "run1", "--no-rrd", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    frame = pd.read_parquet(tmp_path / "run1" / "timeseries.parquet")
    assert "bearing_error_rad" in frame and len(frame) == 240
    assert json.loads((tmp_path / "run1" / "metrics.json").read_text())["law"] == "pure_pursuit"

    r = _fwjsb("check", "--plugin", "pursuit", str(scenario), cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    r = _fwjsb("compare", "--plugin", "pursuit", str(scenario), "--laws", "pure_pursuit,npfg_tecs", "--out", "cmp",
               "--no-rrd", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert set(pd.read_parquet(tmp_path / "cmp" / "comparison.parquet")["law"]) == {"pure_pursuit", "npfg_tecs"}

    typo = tmp_path / "typo.yaml"
    typo.write_text(SHORT_CIRCLE + "controller: {law: pure_pursuit, gains: {lookahed_m: 30}}\n")
    r = _fwjsb("validate", "--plugin", "pursuit", str(typo), cwd=tmp_path)
    assert r.returncode == 2 and "controller.gains.lookahed_m" in r.stderr and "Traceback" not in r.stderr, r.stderr

    r = _fwjsb("run", str(scenario), "--no-rrd", cwd=tmp_path)  # without the plugin the law is unknown: one line
    assert r.returncode == 2 and "pure_pursuit" in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_a_scenarios_plugins_key_is_read_by_run_and_the_pytest_plugin(tmp_path):
    _pursuit_module(tmp_path)
    scenario = tmp_path / "chase.yaml"
    scenario.write_text("plugins: [pursuit]\n" + SHORT_CIRCLE + "controller: {law: pure_pursuit}\n"
                        "expect: {after_s: 3, max: {cross_track_max_m: 100}}\n")
    r = _fwjsb("run", str(scenario), "--no-rrd", "--out", "r", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(scenario)],
                       capture_output=True, text=True, cwd=tmp_path, timeout=HANG_S)
    assert "1 passed" in r.stdout, r.stdout[-2000:]

    broken = tmp_path / "broken.yaml"
    broken.write_text("plugins: [no_such_module_here]\n" + SHORT_CIRCLE)
    r = _fwjsb("validate", str(broken), cwd=tmp_path)
    assert r.returncode == 2 and "plugins.0: cannot import no_such_module_here" in r.stderr, r.stderr


def test_an_installed_entry_point_law_flies_without_a_flag(tmp_path):
    """A package declaring [project.entry-points."fwjsb.laws"]: its dist-info on the path is what pip leaves."""
    site = tmp_path / "site"
    site.mkdir()
    _pursuit_module(site)
    info = site / "pursuit_pkg-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: pursuit-pkg\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text("[fwjsb.laws]\npure_pursuit = pursuit\n")
    scenario = tmp_path / "chase.yaml"
    scenario.write_text(SHORT_CIRCLE + "controller: {law: pure_pursuit}\n")
    env = {"PYTHONPATH": os.pathsep.join([str(site), os.environ.get("PYTHONPATH", "")])}
    r = _fwjsb("run", str(scenario), "--no-rrd", "--out", "r", cwd=tmp_path, env=env)
    assert r.returncode == 0, r.stderr
    r = _fwjsb("sweep", str(scenario), "--vary", "path.radius_m=35,45", "--workers", "1", "--out", "sw", cwd=tmp_path,
               env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    rows = pd.read_parquet(tmp_path / "sw" / "sweep.parquet")
    assert list(rows["law"]) == ["pure_pursuit"] * 2 and not rows["lost"].any() and (rows["fault"] == "none").all()


def test_a_broken_plugin_is_one_line(tmp_path):
    (tmp_path / "bad.py").write_text("raise RuntimeError('boom')\n")
    (tmp_path / "empty.py").write_text("x = 1\n")
    for name, message in (("bad", "cannot import bad: RuntimeError: boom"), ("empty", "registered no law"),
                          ("not a module", "must be a module name"), ("json", "json registered no law")):
        r = _fwjsb("validate", "--plugin", name, str(ROOT / "scenarios" / "paper-circle.yaml"), cwd=tmp_path)
        assert r.returncode == 2 and message in r.stderr and "Traceback" not in r.stderr, (name, r.stderr)


# --- the step-level loop -----------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["circle-r40-calm", "line-offset-30m", "figure-eight-npfg-tecs",
                                  "circle-r40-wind-3mps-px4-sih", "paper-sec4-reduced"])
def test_a_flight_stepped_by_its_law_equals_run_bit_for_bit(name):
    sc = fwjsb.load(name, ["duration_s=8"])
    loop = fwjsb.FlightLoop(sc)
    loop.reset()
    while not loop.done:
        loop.observe()
        loop.observe()  # asked twice: observed (and measured) once
        loop.step()
    stepped, whole = loop.finish(), fwjsb.run(sc)
    pd.testing.assert_frame_equal(stepped.frame, whole.frame, check_exact=True)
    drop = ("wall_time_s", "loop_wall_time_s")
    same = [json.dumps({k: v for k, v in m.items() if k not in drop}, sort_keys=True)
            for m in (stepped.metrics, whole.metrics)]
    assert same[0] == same[1]


def test_commanding_each_step_flies_the_same_airplane_as_a_law_giving_those_commands():
    """The autopilot baseline's own commands, replayed through step(command), fly its flight again, bit for bit."""
    sc = fwjsb.load("line-offset-30m", ["duration_s=6", "expect.after_s=2", "controller={law: npfg_tecs}"])
    by_law = fwjsb.FlightLoop(sc)
    by_law.reset()
    commands = []
    while not by_law.done:
        by_law.step()
        commands.append(by_law.output.command)
    flown = by_law.finish()
    loop = fwjsb.FlightLoop(sc, commands="attitude")
    loop.reset()
    for command in commands:
        loop.step(command)
    replay = loop.finish()
    assert replay.status == "completed" and replay.metrics["law"] == "external (attitude)"
    for column in ("x_m", "y_m", "h_m", "airspeed_mps", "phi_rad", "throttle", "elevator", "aileron", "cross_track_m"):
        assert replay.frame[column].equals(flown.frame[column]), column
    assert replay.frame["gamma_ref_rad"].isna().all()  # the caller's command carries no law's references
    assert loop.running_metrics()["cross_track_rms_m"] == replay.metrics["cross_track_rms_m"]


def test_step_refuses_a_command_the_loop_was_not_built_for_and_a_step_after_the_end():
    loop = fwjsb.FlightLoop(fwjsb.load("paper-circle", ["duration_s=0.05"]))
    loop.reset()
    with pytest.raises(ValueError, match="commands='attitude'"):
        loop.step(fwjsb.Command.attitude(0.5, 0.0, 0.0))
    while not loop.done:
        loop.step()
    with pytest.raises(RuntimeError, match="has ended"):
        loop.step()
    with pytest.raises(ValueError):
        fwjsb.FlightLoop(fwjsb.load("paper-circle"), commands="thrust")


def test_a_fault_in_a_stepped_flight_ends_it_with_the_flight_kept():
    sc = fwjsb.load("paper-circle", ["duration_s=30", "initial.altitude_m=3"])
    loop = fwjsb.FlightLoop(sc, commands="attitude")
    loop.reset()
    while not loop.done:
        loop.step(fwjsb.Command.attitude(0.0, -0.5, 0.0))  # nose down, idle: into the ground
    flight = loop.finish()
    assert flight.status == "fault" and flight.fault.name == "ground_contact" and len(flight.frame) > 0


def test_a_loop_used_before_reset_says_reset_first_in_one_line():
    sc = fwjsb.load("paper-circle", ["duration_s=0.05"])
    for call in (lambda loop: loop.step(), lambda loop: loop.observe(), lambda loop: loop.finish(),
                 lambda loop: loop.running_metrics()):
        with pytest.raises(RuntimeError, match=r"before reset\(\): reset\(\) the loop first") as e:
            call(fwjsb.FlightLoop(sc))
        assert "\n" not in str(e.value)
    loop = fwjsb.FlightLoop(sc)
    loop.reset()
    with pytest.raises(RuntimeError, match="reset\\(\\) once per loop"):
        loop.reset()


def test_a_loop_whose_set_up_faulted_says_so_when_observed_and_finishes_with_the_fault():
    loop = fwjsb.FlightLoop(fwjsb.load("circle-r40-calm", ["duration_s=1", "initial.airspeed_mps=3"]))
    assert loop.reset() is None and loop.done
    with pytest.raises(RuntimeError, match="the flight ended in its set-up \\(trim_failure\\)"):
        loop.observe()
    with pytest.raises(RuntimeError, match="has ended \\(fault\\)"):
        loop.step()
    flight = loop.finish()
    assert flight.status == "fault" and flight.fault.name == "trim_failure" and len(flight.frame) == 0


@pytest.mark.parametrize(("call", "message"), [
    (lambda sc, fl: fwjsb.FlightLoop(None), "FlightLoop takes a Scenario .*got None"),
    (lambda sc, fl: fwjsb.FlightLoop({"name": "x"}), "FlightLoop takes a Scenario .*got dict"),
    (lambda sc, fl: fwjsb.load(None), "a scenario is a file, a shipped scenario's name, a dict or a Scenario, got "
     "None"),
    (lambda sc, fl: fwjsb.load(5), "a scenario is a file, .*got int"),
    (lambda sc, fl: fwjsb.load("paper-circle", "duration_s=3"),
     "overrides is a list of strings, got the string 'duration_s=3': write \\['duration_s=3'\\]"),
    (lambda sc, fl: fwjsb.load("paper-circle", {"duration_s": 3}), "overrides is a list of strings, got dict"),
    (lambda sc, fl: fwjsb.run(None), "a scenario is a file, .*got None"),
    (lambda sc, fl: fwjsb.override({"name": "x"}, "duration_s=3"), "fwjsb.override takes a Scenario .*got dict"),
    (lambda sc, fl: fwjsb.override(None), "fwjsb.override takes a Scenario .*got None"),
    (lambda sc, fl: fwjsb.override(sc, ["duration_s=3"]), "each its own argument .*got list"),
    (lambda sc, fl: fwjsb.check(None), "fwjsb.check takes a Flight .*got None"),
    (lambda sc, fl: fwjsb.check(sc), "fwjsb.check takes a Flight .*got Scenario"),
    (lambda sc, fl: fwjsb.check(fl, 5), "baseline_dir is a folder's path or None, got int"),
    (lambda sc, fl: fwjsb.save(sc, "runs/x"), "fwjsb.save takes a Flight .*got Scenario"),
    (lambda sc, fl: fwjsb.save(fl, None), "out is a folder's path, got None"),
    (lambda sc, fl: fwjsb.compare(None, ["flores"]), "scenarios is a list of strings, got None"),
    (lambda sc, fl: fwjsb.compare("paper-circle", ["flores"]), "scenarios is a list of strings, got the string"),
    (lambda sc, fl: fwjsb.compare([sc], ["flores"]), "scenarios is a list of strings, got an item of type Scenario"),
    (lambda sc, fl: fwjsb.compare(["paper-circle"], "flores"), "laws is a list of strings, got the string 'flores'"),
    (lambda sc, fl: fwjsb.compare(["paper-circle"], None), "laws is a list of strings, got None"),
    (lambda sc, fl: fwjsb.sweep(None, {"path.radius_m": "30,40"}, "sw"), "scenario is a file's path or a shipped "
     "scenario's name, got None"),
    (lambda sc, fl: fwjsb.sweep(sc, {"path.radius_m": "30,40"}, "sw"), "scenario is a file's path .*got Scenario"),
    (lambda sc, fl: fwjsb.sweep("paper-circle", None, "sw"), "vary is a dict of KEY: SPEC or a list of strings, got "
     "None"),
    (lambda sc, fl: fwjsb.sweep("paper-circle", "path.radius_m=30,40", "sw"), "vary is .*got the string"),
    (lambda sc, fl: fwjsb.sweep("paper-circle", {"path.radius_m": "30,40"}, None), "out is a folder's path, got None"),
    (lambda sc, fl: fwjsb.sweep("paper-circle", {"path.radius_m": "30,40"}, "sw", laws="flores"),
     "laws is a list of strings, got the string 'flores'"),
    (lambda sc, fl: fwjsb.sweep("paper-circle", {"path.radius_m": "30,40"}, "sw", runs="3"),
     "runs is an integer, got str"),
    (lambda sc, fl: fwjsb.sweep("paper-circle", {"path.radius_m": "30,40"}, "sw", workers="2"),
     "workers is an integer or None, got str"),
], ids=lambda v: "" if callable(v) else v[:50])
def test_the_face_given_the_wrong_kind_of_argument_says_which_in_one_line(tmp_path, monkeypatch, call, message):
    monkeypatch.chdir(tmp_path)
    sc = fwjsb.load("paper-circle", ["duration_s=0.05"])
    flight = fwjsb.run(sc)
    with pytest.raises(TypeError, match=message) as e:
        call(sc, flight)
    assert "\n" not in str(e.value) and not list(tmp_path.iterdir())  # nothing written


# --- the Gymnasium environment ----------------------------------------------------------------------------------
def test_the_gymnasium_environment_passes_gymnasiums_checker_and_its_episode_is_a_flight():
    gym = pytest.importorskip("gymnasium")
    from gymnasium.utils.env_checker import check_env

    from fwjsb.envs.path_following import OBSERVATION, PathFollowingEnv

    env = PathFollowingEnv(fwjsb.load("circle-r40-calm", ["duration_s=2"]))
    check_env(env, skip_render_check=True)
    obs, _ = env.reset(seed=3)
    assert obs.shape == (len(OBSERVATION),) and obs.dtype.name == "float32"
    steps, done = 0, False
    while not done:
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        steps, done = steps + 1, terminated or truncated
    assert truncated and not terminated and steps == 80 and len(env.flight().frame) == 80
    assert env.observation_space.contains(obs) and isinstance(env.action_space, gym.spaces.Box)


def test_the_environment_before_reset_after_its_end_and_given_a_wrong_action_says_so_in_one_line():
    pytest.importorskip("gymnasium")
    from fwjsb.envs.path_following import PathFollowingEnv

    sc = fwjsb.load("circle-r40-calm", ["duration_s=0.05"])
    with pytest.raises(TypeError, match="PathFollowingEnv takes a Scenario .*got None"):
        PathFollowingEnv(None)
    env = PathFollowingEnv(sc)
    with pytest.raises(RuntimeError, match=r"step\(\) before reset\(\)"):
        env.step([0.0, 0.0, 0.0])
    with pytest.raises(RuntimeError, match=r"flight\(\) before reset\(\)"):
        env.flight()
    env.reset()
    for action in ([0.0], 0.0, None, [0.0, 0.0, 0.0, 0.0], [[0.0, 0.0, 0.0]], ["a", "b", "c"]):
        with pytest.raises(ValueError, match=r"an action is 3 numbers \(throttle, pitch, bank, each in \[-1, 1\]\)"):
            env.step(action)
    _, _, terminated, truncated, _ = env.step([0.0, 0.0, 0.0])  # the episode's 2 steps: the refused ones flew nothing
    assert not (terminated or truncated)
    env.step([0.0, 0.0, 0.0])
    with pytest.raises(RuntimeError, match=r"the episode has ended \(completed\): reset\(\) the environment"):
        env.step([0.0, 0.0, 0.0])


def test_the_environments_reward_follows_the_expect_block_and_a_fault_terminates():
    pytest.importorskip("gymnasium")
    from fwjsb.envs.path_following import FAULT_PENALTY, PathFollowingEnv

    sc = fwjsb.load("circle-r40-calm", ["duration_s=20", "initial.altitude_m=4", "expect.after_s=0"])
    env = PathFollowingEnv(sc)
    env.reset()
    terminated = truncated = False
    while not (terminated or truncated):
        _, reward, terminated, truncated, info = env.step([-1.0, -1.0, 0.0])  # idle, nose down
    assert terminated and info["fault"] == "ground_contact" and reward <= FAULT_PENALTY
    bound = sc.expect.max["cross_track_rms_m"]
    e = env.flight().frame["cross_track_m"].iloc[-1]
    assert reward <= FAULT_PENALTY - 0.5 * (e / bound) ** 2


def test_a_policy_flies_as_a_law_through_compare(clean_registry):
    pytest.importorskip("gymnasium")
    from fwjsb.envs.path_following import policy_law

    fwjsb.register_law(policy_law("level_policy", lambda obs: [0.0, 0.1, -0.5 * float(obs[0]) / 10.0]))
    table = fwjsb.compare(["line-offset-30m"], ["level_policy", "npfg_tecs"], ["duration_s=5"])
    assert list(table["law"]) == ["level_policy", "npfg_tecs"]
    assert table["fault"].isna().all()


def test_the_shipped_laws_cannot_be_replaced_and_bad_laws_are_refused(clean_registry):
    spec = registry.get("flores").spec
    with pytest.raises(ValueError, match="shipped law"):
        fwjsb.register_law(fwjsb.Law("flores", spec, lambda s: None))
    with pytest.raises(TypeError):
        fwjsb.register_law("pure_pursuit")
    with pytest.raises(ValueError, match="command"):
        fwjsb.register_law(fwjsb.Law("odd", spec, lambda s: None, command="thrust"))


def test_compare_writes_each_flight_as_it_lands_and_holds_only_what_the_table_and_overlays_need(tmp_path):
    """Issue 27: the series goes to disk when the flight lands (memory: one flight's), and what is written is the
    flight, bit for bit; the recording reads every series back."""
    import numpy as np
    from rerun.chunk import RrdReader

    from fwjsb.core.resources import SCENARIO_DIR
    from fwjsb.flight.loop import run
    from fwjsb.studies import compare as study

    files = [SCENARIO_DIR / "circle-r40-calm.yaml"]
    writer = study.ComparisonWriter(tmp_path / "cmp")
    held = study.fly_all(files, ["flores", "npfg_tecs"], ["duration_s=3"], keep=writer.add)
    for _, law, stored in held:
        assert stored.parquet.is_file() and tuple(stored.frame.columns) == study.OVERLAY_COLUMNS
        sc, _ = study.scenario_for(files[0], law, ["duration_s=3"])
        flown = run(sc).frame
        on_disk = pd.read_parquet(stored.parquet)
        assert list(on_disk.columns) == list(flown.columns) == list(stored.columns) and stored.rows == len(flown)
        assert all(np.array_equal(on_disk[c].to_numpy(), flown[c].to_numpy(), equal_nan=True) for c in flown.columns)
    writer.finish(rrd=True)
    rrd = RrdReader(str(tmp_path / "cmp" / "comparison.rrd")).stream().collect()
    entities = {c.entity_path for c in rrd.stream()}
    for law in ("flores", "npfg_tecs"):
        assert any(e.startswith(f"/circle-r40-calm/{law}/") for e in entities), law
    assert (tmp_path / "cmp" / "comparison.md").read_text().count("circle-r40-calm") == 2


@pytest.mark.parametrize(("laws", "overrides"), [(["no_such_law"], []), (["flores"], ["duration_s=-3"])],
                         ids=["unknown law", "bad override"])
def test_compare_with_out_validates_every_flight_before_it_makes_out(tmp_path, laws, overrides):
    with pytest.raises(fwjsb.InputError):
        fwjsb.compare(["circle-r40-calm"], laws, overrides, out=tmp_path / "cmp")
    assert not (tmp_path / "cmp").exists()


SWEEP_SCRIPT = """import fwjsb

def sweep():
    rows = fwjsb.sweep("circle-r40-calm", {"path.radius_m": "35,45"}, "out", overrides=["duration_s=2"], workers=2)
    print("rows", len(rows), "lost", int(rows["lost"].sum()))

"""


def test_a_sweep_from_a_script_without_the_main_guard_is_one_line_saying_to_add_it(tmp_path):
    """The sweep's worker processes import the script again (multiprocessing's spawn): outside the guard each would
    start the sweep again (Dask's 'Nanny failed to start'). Refused before anything starts; under the guard it flies."""
    (tmp_path / "unguarded.py").write_text(SWEEP_SCRIPT + "sweep()\n")
    r = subprocess.run([sys.executable, "unguarded.py"], capture_output=True, text=True, cwd=tmp_path, timeout=600)
    last = r.stderr.strip().splitlines()[-1] if r.stderr.strip() else ""
    assert r.returncode == 1 and last.startswith("RuntimeError: ") and 'if __name__ == "__main__":' in last, r.stderr
    assert "unguarded.py" in last and "Nanny" not in r.stderr and not (tmp_path / "out").exists(), r.stderr
    assert r.stderr.count("Traceback") == 1, r.stderr  # the script's own, and no worker's

    (tmp_path / "guarded.py").write_text(SWEEP_SCRIPT + 'if __name__ == "__main__":\n    sweep()\n')
    r = subprocess.run([sys.executable, "guarded.py"], capture_output=True, text=True, cwd=tmp_path, timeout=600)
    assert r.returncode == 0 and "rows 2 lost 0" in r.stdout, r.stdout + r.stderr
