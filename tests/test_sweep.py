"""`fwjsb sweep`: plans, seeds, Dask (a LocalCluster, and a real scheduler with two workers on loopback), resume."""

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from support.waiting import HANG_S, finish, parts_written, wait_until

from fwjsb.core.errors import InputError
from fwjsb.core.resources import SCENARIO_DIR
from fwjsb.studies import sweep, sweep_cluster, sweep_plan

CIRCLE = str(SCENARIO_DIR / "circle-r40-calm.yaml")
SHORT = ["duration_s=8", "expect.after_s=4"]
# columns that say where and how fast a flight ran, not what it flew
RUNTIME = ["worker", "worker_flights_before", "setup_wall_s", "flight_wall_s", "wall_time_s", "loop_wall_time_s",
           "worker_peak_rss_mb"]


def plan(*vary, laws=None, runs=1, seed=3, sets=SHORT):
    return sweep_plan.plan_from_args(CIRCLE, list(vary), laws, runs, seed, list(sets))


def flown(df: pd.DataFrame) -> pd.DataFrame:
    return df.drop(columns=[c for c in RUNTIME if c in df]).sort_values("index").reset_index(drop=True)


def test_specs_lists_ranges_and_distributions():
    assert sweep_plan.parse_axis("a.b", "0,2,4").values == (0, 2, 4)
    assert sweep_plan.parse_axis("a.b", "0:8:5").values == (0, 2, 4, 6, 8)
    assert sweep_plan.parse_axis("a.b", "0:1:3").values == (0.0, 0.5, 1.0)
    u = sweep_plan.parse_axis("a", "uniform(-5, 5)")
    assert (u.kind, u.a, u.b) == ("uniform", -5.0, 5.0)
    assert sweep_plan.parse_axis("a", "normal(0,1)").kind == "normal"
    for bad, message in (("uniform(5,1)", "a < b"), ("normal(0,-1)", "sd > 0"), ("0:1:2.5", "whole count"),
                         ("1,,2", "empty item"), ("uniform(a,1)", "expected a number")):
        with pytest.raises(InputError, match=message):
            sweep_plan.parse_axis("k", bad)


def test_a_flights_values_depend_on_the_seed_and_its_index_only():
    p = plan("initial.airspeed_mps=uniform(12.5,13.5)", "environment.wind_ned_mps.1=0,3", runs=3)
    a, b = sweep.flights(p), sweep.flights(p)
    assert [(f.index, f.values, f.seed) for f in a] == [(f.index, f.values, f.seed) for f in b]
    assert len(a) == 6 and len({f.seed for f in a}) == 6
    assert [f.scenario.environment.wind_ned_mps[1] for f in a] == [0, 0, 0, 3, 3, 3]
    other = sweep.flights(plan("initial.airspeed_mps=uniform(12.5,13.5)", "environment.wind_ned_mps.1=0,3", runs=3,
                               seed=4))
    assert [f.values for f in other] != [f.values for f in a]


def test_bad_specs_are_one_located_line_before_any_flight():
    with pytest.raises(InputError, match=r"--vary \(path.radius_m=-5\).*path.radius_m: must be >= 1"):
        sweep.flights(plan("path.radius_m=-5,40")).validate()
    with pytest.raises(InputError, match="wind_ned_mps is a list of 3: no element 7"):
        sweep.flights(plan("environment.wind_ned_mps.7=1,2")).validate()
    with pytest.raises(InputError, match="unknown key"):
        sweep.flights(plan("path.radius=40,50")).validate()
    with pytest.raises(InputError, match="a key is varied twice"):
        plan("path.radius_m=40", "path.radius_m=50")


def test_the_same_sweep_on_1_and_on_2_local_workers_gives_identical_rows(tmp_path):
    p = plan("environment.wind_ned_mps.1=0,4", "environment.seed=1,2", laws="flores,npfg_tecs",
             sets=[*SHORT, "environment.turbulence=light"])
    one = sweep.run_sweep(p, tmp_path / "one", workers=1)
    two = sweep.run_sweep(p, tmp_path / "two", workers=2)
    assert len(one) == 8 and set(one["law"]) == {"flores", "npfg_tecs"}
    pd.testing.assert_frame_equal(flown(one), flown(two))
    assert pd.read_parquet(tmp_path / "two" / "sweep.parquet").shape[0] == 8
    assert two["worker"].nunique() == 2


def test_resume_flies_only_what_is_missing(tmp_path):
    p = plan("environment.wind_ned_mps.1=0,2,4")
    full = sweep.run_sweep(p, tmp_path / "s", workers=1)
    partial = pd.read_parquet(tmp_path / "s" / "sweep.parquet").iloc[[0, 2]]
    partial.to_parquet(tmp_path / "s" / "sweep.parquet", index=False)  # as if killed after two flights
    resumed = sweep.run_sweep(p, tmp_path / "s", workers=1, resume=True)
    assert resumed.loc[resumed["index"] == 1, "worker_flights_before"].item() == 0  # the only one flown now
    pd.testing.assert_frame_equal(flown(resumed), flown(full))
    with pytest.raises(InputError, match="holds a different sweep"):
        sweep.run_sweep(plan("environment.wind_ned_mps.1=0,2"), tmp_path / "s", workers=1, resume=True)


def test_a_faulting_flight_is_a_row_not_a_failed_sweep(tmp_path):
    p = plan("faults.max_cross_track_m=5,500")  # it starts 10 m outside the circle: the first diverges at once
    df = sweep.run_sweep(p, tmp_path / "f", workers=1)
    assert list(df["fault"]) == ["path_divergence", "none"] and not df["lost"].any()
    assert not df["passed"][0] and "fault" in df["missed"][0]


def die_on_flight_1(spec, keep, keep_dir):
    """A worker that dies whenever it flies flight 1 (the process exits mid-task)."""
    if spec.index == 1:
        os._exit(1)
    return sweep.fly_one(spec, keep, keep_dir)


def test_a_flight_whose_worker_dies_is_retried_once_then_recorded_as_lost(tmp_path):
    p = plan("environment.wind_ned_mps.1=0,2,4")
    df = sweep.run_sweep(p, tmp_path / "d", workers=2, fly=die_on_flight_1)
    assert len(df) == 3 and df["lost"].tolist() == [False, True, False]
    assert "worker died" in df.loc[1, "missed"] and df.loc[1, "fault"] == "lost"


def test_a_real_scheduler_and_two_workers_on_loopback_give_the_local_rows(tmp_path):
    """The multi-machine path: `dask scheduler` and two `dask worker` processes, talking TCP on 127.0.0.1."""
    dask = shutil.which("dask") or str(Path(sys.executable).parent / "dask")
    port = 28786 + os.getpid() % 1000
    address = f"tcp://127.0.0.1:{port}"
    env = {**os.environ, "DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES": "1"}
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--dashboard-address", ":0"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              env=env, start_new_session=True)]
    try:
        time.sleep(2.0)
        for name in ("w1", "w2"):
            procs.append(subprocess.Popen([dask, "worker", address, "--nthreads", "1", "--nworkers", "1",
                                           "--name", name, "--no-dashboard"], stdout=subprocess.DEVNULL,
                                          stderr=subprocess.DEVNULL, env=env, start_new_session=True))
        from distributed import Client

        with Client(address, timeout="20s") as client:
            client.wait_for_workers(2, timeout=HANG_S)
        p = plan("environment.wind_ned_mps.1=0,3", "environment.seed=5,6",
                 sets=[*SHORT, "environment.turbulence=light"])
        remote = sweep.run_sweep(p, tmp_path / "remote", scheduler=address)
        local = sweep.run_sweep(p, tmp_path / "local", workers=2)
        pd.testing.assert_frame_equal(flown(remote), flown(local))
        assert set(remote["worker"]) <= {"w1", "w2"}
    finally:
        for proc in procs:
            try:
                os.killpg(proc.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
            proc.wait(timeout=HANG_S)


def test_fwjsb_sweep_writes_the_parquet_summary_and_figures_and_refuses_bad_specs(tmp_path):
    out = tmp_path / "cli"
    r = subprocess.run([sys.executable, "-m", "fwjsb.cli", "sweep", CIRCLE, "--vary", "environment.wind_ned_mps.1=0,4",
                        "--vary", "uncertainty.drag_scale=0.9,1.1", "--set", "duration_s=8", "--workers", "2",
                        "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert {"sweep.parquet", "sweep.yaml", "summary.md"} <= {p.name for p in out.iterdir()}
    assert (out / "envelope_environment.wind_ned_mps.1_uncertainty.drag_scale.png").is_file()
    assert "| flores | 4 |" in (out / "summary.md").read_text()
    bad = subprocess.run([sys.executable, "-m", "fwjsb.cli", "sweep", CIRCLE, "--vary", "path.radius_m=0:50:2",
                          "--out", str(tmp_path / "bad")], capture_output=True, text=True)
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "path.radius_m: must be >= 1" in bad.stderr
    assert not (tmp_path / "bad").exists()


def test_a_sweep_file_is_validated_like_a_scenario(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text(f"scenario: {CIRCLE}\nvary:\n  environment.wind_ned_mps.1: [0, 2]\nruns: 1\nlaws: [flores]\n"
                 "set: [duration_s=8]\n")
    p = sweep_plan.plan_from_args(str(f), [], None, 1, 0, [])
    assert p.size == 2 and p.axes[0].values == (0, 2)
    f.write_text(f"scenario: {CIRCLE}\nvary: {{path.radius_m: 40}}\nrnus: 3\n")
    with pytest.raises(InputError, match="line 3: rnus: unknown key"):
        sweep_plan.plan_from_args(str(f), [], None, 1, 0, [])
    f.write_text(f"scenario: {CIRCLE}\nvary: {{path.radius_m: 'uniform(5,1)'}}\n")
    with pytest.raises(InputError, match="line 2: vary: path.radius_m: uniform"):
        sweep_plan.plan_from_args(str(f), [], None, 1, 0, [])


def test_ctrl_c_keeps_a_valid_parquet_and_resume_completes_it(tmp_path):
    out = tmp_path / "int"
    # 12 flights of 1200 s: ~17 s on an idle machine (a 300 s flight takes 0.36 s there: the sweep ended before the
    # first part, written after 5 s), so that the interrupt comes mid-sweep
    args = [sys.executable, "-m", "fwjsb.cli", "sweep", CIRCLE, "--vary", "environment.seed=1:12:12", "--set",
            "duration_s=1200", "--workers", "1", "--out", str(out)]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # some flights written (a part, as they arrive), then interrupt
    wait_until(lambda: sum(len(pd.read_parquet(part)) for part in parts_written(out)) >= 2, "two rows in the parts",
               proc=proc)
    proc.send_signal(signal.SIGINT)
    _, err = finish(proc, "the sweep to stop after SIGINT")
    assert proc.returncode == 130, err
    kept = pd.read_parquet(out / "sweep.parquet")
    assert 2 <= len(kept) < 12 and "--resume" in err
    done = subprocess.run([*args, "--resume"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    final = pd.read_parquet(out / "sweep.parquet")
    assert sorted(final["index"]) == list(range(12))
    kept_rows = final.set_index("index").loc[kept["index"], "cross_track_rms_m"]
    assert kept_rows.tolist() == kept["cross_track_rms_m"].tolist()  # what finished was kept, not flown again


def test_hostile_plans_are_refused_before_anything_is_built_or_flown(tmp_path):
    with pytest.raises(InputError, match="10,000,000,000 flights"):  # counted, never built
        plan("uncertainty.drag_scale=0.5:2:100000", "uncertainty.mass_scale=0.5:2:100000")
    with pytest.raises(InputError, match="the law is chosen with --laws"):
        plan("controller.law=l1_tecs")
    with pytest.raises(InputError, match="expected an address like tcp://host:8786"):
        sweep_cluster.start_client(None, "nonsense")


def test_resume_refuses_an_edited_scenario_and_a_foreign_parquet(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text(Path(CIRCLE).read_text())
    p = sweep_plan.plan_from_args(str(f), ["environment.wind_ned_mps.1=0,2"], None, 1, 0, SHORT)
    sweep.run_sweep(p, tmp_path / "out", workers=1)
    f.write_text(Path(CIRCLE).read_text().replace("radius_m: 40", "radius_m: 80"))  # the same path, another flight
    edited = sweep_plan.plan_from_args(str(f), ["environment.wind_ned_mps.1=0,2"], None, 1, 0, SHORT)
    with pytest.raises(InputError, match="holds a different sweep"):
        sweep.run_sweep(edited, tmp_path / "out", workers=1, resume=True)
    f.write_text(Path(CIRCLE).read_text())
    pd.DataFrame({"a": [1]}).to_parquet(tmp_path / "out" / "sweep.parquet")
    with pytest.raises(InputError, match="not a sweep's results"):
        sweep.run_sweep(p, tmp_path / "out", workers=1, resume=True)


def test_a_key_with_named_levels_gets_a_figure_and_missing_metrics_none(tmp_path):
    from fwjsb.studies import sweep_report

    p = plan("environment.turbulence=none,light")
    df = pd.DataFrame({"index": [0, 1], "law": ["flores"] * 2, "environment.turbulence": ["none", "light"],
                       "cross_track_rms_m": [0.1, 0.3], "cross_track_max_m": [0.2, 0.9], "passed": [True, False],
                       "fault": ["none"] * 2, "lost": [False] * 2, "missed": ["", "cross_track_rms_m"]})
    names = {f.name for f in sweep_report.figures(df, p, tmp_path)}
    assert names == {f"{m}_vs_environment.turbulence.png" for m in ("cross_track_rms_m", "cross_track_max_m")}
    lost = df.drop(columns=["cross_track_rms_m", "cross_track_max_m"])  # every flight lost: nothing to draw, no error
    assert sweep_report.figures(lost, p, tmp_path / "x") == []


def test_every_law_flies_the_same_draws_and_the_same_air():
    p = plan("initial.airspeed_mps=uniform(12.5,13.5)", "environment.wind_ned_mps.1=0,3", laws="flores,npfg_tecs",
             runs=2)
    specs = sweep.flights(p)
    by_law = {law: [(f.values, f.seed) for f in specs if f.law == law] for law in ("flores", "npfg_tecs")}
    assert by_law["flores"] == by_law["npfg_tecs"] and len(by_law["flores"]) == 4
    assert len({seed for _, seed in by_law["flores"]}) == 4  # a seed of its own for every condition
