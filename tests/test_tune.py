"""`fwjsb tune` (fwjsb/studies/tune.py): the search space a law declares, a seeded study that repeats itself, a study
that resumes where it stopped, and a gains file that flies what the study measured."""

from __future__ import annotations

import errno
import json
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml
from support.waiting import HANG_S

from fwjsb.core.errors import InputError
from fwjsb.studies import tune

ROOT = Path(__file__).resolve().parents[1]

TUNE = """law: flores
controller: {mode: practical}
gains: [k_delta_per_m, psi_a_deg]
train:
  - {scenario: circle-r40-calm, set: [duration_s=20, expect.after_s=5]}
  - {scenario: line-offset-30m, set: [duration_s=20, expect.after_s=5]}
held_out:
  - {scenario: figure-eight, set: [duration_s=20, expect.after_s=5]}
budget_flights: BUDGET
batch: 3
seed: 7
"""


class InlineClient:
    """Dask's submit(), run here and now (the study's logic without a cluster's start-up)."""

    class _Done:
        def __init__(self, value):
            self.value = value

        def result(self):
            return self.value

    def submit(self, fn, *args, pure=False):
        return self._Done(fn(*args))


def _spec(tmp_path, budget=8, text=TUNE):
    path = tmp_path / "t.yaml"
    path.write_text(text.replace("BUDGET", str(budget)))
    return tune.load_tune_file(path)


def test_a_seeded_study_repeats_itself_and_spends_its_budget_in_flights(tmp_path):
    spec, folder = _spec(tmp_path)
    first = tune.tune(spec, folder, tmp_path / "a", client=InlineClient())
    second = tune.tune(spec, folder, tmp_path / "b", client=InlineClient())
    a, b = (pd.read_parquet(tmp_path / d / "history.parquet") for d in "ab")
    pd.testing.assert_frame_equal(a, b)
    assert first["best"] == second["best"] and first["flights"] == 8
    assert set(a.columns) >= {"trial", "state", "cost", "gain_k_delta_per_m", "gain_psi_a_deg", "flights"}
    tuned = (tmp_path / "a" / "tuned.yaml").read_text()
    assert "law: flores" in tuned and "k_delta_per_m" in tuned
    assert yaml.safe_load(tuned)["tuned_by"]["loops"] == {}  # fwjsb's own loops: the tune file sets none
    judged = pd.read_parquet(tmp_path / "a" / "held_out.parquet")
    assert set(judged["set"]) == {"train", "held_out"} and set(judged["gains"]) == {"default", "tuned"}
    assert (tmp_path / "a" / "cost_vs_trial.png").stat().st_size > 1000


def test_tuned_yaml_names_the_loops_the_gains_were_found_on(tmp_path):
    spec, folder = _spec(tmp_path, budget=3, text=TUNE.replace("controller: {mode: practical}",
                                                              "controller: {mode: practical, attitude: px4}"))
    tune.tune(spec, folder, tmp_path / "a", client=InlineClient())
    assert yaml.safe_load((tmp_path / "a" / "tuned.yaml").read_text())["tuned_by"]["loops"] == {"attitude": "px4"}


def test_cma_es_searches_the_same_space_and_repeats_itself(tmp_path):
    spec, folder = _spec(tmp_path, budget=8, text=TUNE.replace("seed: 7", "seed: 7\nsampler: cmaes"))
    tune.tune(spec, folder, tmp_path / "a", client=InlineClient())
    tune.tune(spec, folder, tmp_path / "b", client=InlineClient())
    a, b = (pd.read_parquet(tmp_path / d / "history.parquet") for d in "ab")
    pd.testing.assert_frame_equal(a, b)
    for name, t in tune.space(spec).items():
        assert a[f"gain_{name}"].between(t.low, t.high).all()


def test_a_resumed_study_continues_where_it_stopped(tmp_path):
    spec, folder = _spec(tmp_path, budget=6)
    tune.tune(spec, folder, tmp_path / "s", client=InlineClient())
    before = pd.read_parquet(tmp_path / "s" / "history.parquet")
    with pytest.raises(InputError, match="holds a study already"):
        tune.tune(spec, folder, tmp_path / "s", client=InlineClient())
    more, _ = _spec(tmp_path, budget=12)
    summary = tune.tune(more, folder, tmp_path / "s", client=InlineClient(), resume=True)
    after = pd.read_parquet(tmp_path / "s" / "history.parquet")
    assert summary["flights"] == 12 and len(after) > len(before)
    pd.testing.assert_frame_equal(after.iloc[:len(before)][before.columns], before)  # the first trials kept
    other, _ = _spec(tmp_path, budget=12, text=TUNE.replace("seed: 7", "seed: 8"))
    with pytest.raises(InputError, match="holds a study of another tune file"):
        tune.tune(other, folder, tmp_path / "s", client=InlineClient(), resume=True)


@pytest.mark.parametrize(("change", "message"), [
    ("ranges: {k_delta_per_m: [0.001, 0.1]}", "ranges.k_delta_per_m: [0.001, 0.1] is outside the declared range"),
    ("ranges: {psi_a_deg: [60, 40]}", "ranges.psi_a_deg: [60, 40] is outside the declared range"),
    ("gains: []", "gains: "),
    ("gains: [k_s, k_s]", "gains: k_s is named twice"),
    ("cost: {metric: no_such_metric}", "cost.metric: 'no_such_metric' is not a metric flores's flights report"),
    ("budget_flights: 1", "budget_flights: 1 flies no trial: a trial flies the 2 training cases"),
    ("controller: {mode: practical, law: l1_tecs}", "controller.law: the tune file's law: names the law"),
    ("controller: {mode: practical, gains: {k_s: 3}}", "controller.gains: the gains are what is tuned"),
    ("ranges: {k_s: [1, 2]}", "ranges.k_s: not among the gains searched"),
    ("gains: [k_delta_per_m, sign_epsilon]", "gains.1: 'sign_epsilon' is not a tunable gain of flores"),
    ("law: nosuchlaw", "law: unknown law 'nosuchlaw'"),
    ("sampler: grid", "sampler"),
    ("budget_flights: 0", "budget_flights: must be >= 1"),
    ("pruning: 'yes'", "pruning: "),
    ("pruning: 1", "pruning: "),
    ("seed: true", "seed: "),
    ("batch: '3'", "batch: "),
    ("cost: {fault: '100'}", "cost.fault: "),
    ("cost: {fault: 1e308}", "cost.fault: must be <= 1e+06, got 1e+308"),
    ("cost: {bank_saturation: 1e308}", "cost.bank_saturation: must be <= 1e+06, got 1e+308"),
])
def test_a_tune_file_outside_what_the_law_declares_is_refused(tmp_path, change, message):
    key = change.split(":", 1)[0]
    lines = [ln for ln in TUNE.replace("BUDGET", "8").splitlines() if not ln.startswith(f"{key}:")]
    (tmp_path / "t.yaml").write_text("\n".join([*lines, change]) + "\n")
    with pytest.raises(InputError) as e:
        tune.load_tune_file(tmp_path / "t.yaml")
    assert message in str(e.value) and str(tmp_path / "t.yaml") in str(e.value)


def test_every_shipped_law_declares_its_tunable_gains_within_their_bounds():
    from fwjsb.control.registry import LAWS

    for law in ("flores", "l1_tecs", "npfg_tecs"):
        declared = tune.declared(law)
        assert len(declared) >= 2, law
        gains = LAWS[law].spec.model_fields["gains"].annotation
        for name, t in declared.items():
            assert t.low < t.high and (not t.log or t.low > 0), (law, name)
            bounds = {m.__class__.__name__: m for m in gains.model_fields[name].metadata}
            lo = getattr(bounds.get("Ge"), "ge", None) or getattr(bounds.get("Gt"), "gt", -1e300)
            hi = getattr(bounds.get("Le"), "le", 1e300)
            assert lo <= t.low and t.high <= hi, (law, name)


def test_a_study_starts_at_the_untuned_gains_so_tuning_never_loses_on_the_training_set(tmp_path):
    import fwjsb
    from fwjsb.airframe.model import load_airframe
    from fwjsb.control.references import design_airspeed_mps

    for law in ("flores", "l1_tecs", "npfg_tecs"):  # every shipped default lies inside its declared range
        block = "{law: flores, mode: practical}" if law == "flores" else f"{{law: {law}}}"  # the modes flown
        sc = fwjsb.load("circle-r40-calm", [f"controller={block}"])
        af = load_airframe(sc.aircraft)
        values = sc.controller.gain_values(sc, af, design_airspeed_mps(sc, af))
        for name, t in tune.declared(law).items():
            assert t.low <= values[name] <= t.high, (law, name, values[name])
    spec, folder = _spec(tmp_path, budget=6)
    summary = tune.tune(spec, folder, tmp_path / "s", client=InlineClient())
    history = pd.read_parquet(tmp_path / "s" / "history.parquet")
    assert history.loc[0, "gain_k_delta_per_m"] == 0.025 and history.loc[0, "gain_psi_a_deg"] == 180 / 2.1
    judged = summary["judged"]
    train = judged[judged["set"] == "train"].groupby("gains")["cost"].mean()
    assert history.loc[0, "cost"] == pytest.approx(train["default"], rel=1e-12)  # trial 0 is the untuned flight
    assert train["tuned"] <= train["default"]


def test_the_tuned_gains_file_flies_the_metrics_the_study_measured_through_fwjsb_run(tmp_path):
    spec, folder = _spec(tmp_path, budget=6)
    summary = tune.tune(spec, folder, tmp_path / "s", client=InlineClient())
    history = pd.read_parquet(tmp_path / "s" / "history.parquet").set_index("trial")
    best = history.loc[summary["best_trial"]]
    scenario = ROOT / "fwjsb" / "scenarios" / "circle-r40-calm.yaml"
    r = subprocess.run([sys.executable, "-m", "fwjsb.cli", "run", str(scenario), "--set", "duration_s=20",
                        "--set", "expect.after_s=5", "--set", "controller.mode=practical", "--set",
                        f"controller.gains_from={tmp_path / 's' / 'tuned.yaml'}", "--out", str(tmp_path / "run"),
                        "--no-rrd"], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    metrics = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert tune.flight_cost(metrics, spec.cost) == best["cost_train_0"]
    resolved = (tmp_path / "run" / "scenario.yaml").read_text()
    assert "gains_from" not in resolved.replace("gains_from: null", "")  # the run folder flies without the file


def test_fwjsb_tune_runs_on_a_local_cluster_and_reports(tmp_path):
    (tmp_path / "t.yaml").write_text(TUNE.replace("BUDGET", "4"))
    r = subprocess.run([sys.executable, "-m", "fwjsb.cli", "tune", str(tmp_path / "t.yaml"), "--out",
                        str(tmp_path / "out"), "--workers", "1"], capture_output=True, text=True, timeout=HANG_S)
    assert r.returncode == 0, r.stderr
    assert "mean cost per set" in r.stdout and (tmp_path / "out" / "tuned.yaml").is_file()
    again = subprocess.run([sys.executable, "-m", "fwjsb.cli", "tune", str(tmp_path / "t.yaml"), "--out",
                            str(tmp_path / "out")], capture_output=True, text=True, timeout=HANG_S)
    assert again.returncode == 2 and "--resume continues it" in again.stderr
    assert len(again.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize(("gains_file", "message"), [
    (None, "controller.gains_from: {dir}/nope.yaml: no such gains file"),
    ("law: l1_tecs\ngains: {l1_period_s: 8}\n", "holds gains of 'l1_tecs', and this controller is 'flores'"),
    ("gains: 3\n", "must hold law: and a gains: mapping"),
    ("law: flores\ngains: {k_v: -1}\n", "controller.gains.k_v: must be >= 0.001"),
])
def test_a_bad_gains_file_is_one_line_naming_gains_from(tmp_path, gains_file, message):
    name = "nope.yaml" if gains_file is None else "g.yaml"
    if gains_file is not None:
        (tmp_path / name).write_text(gains_file)
    (tmp_path / "s.yaml").write_text(f"name: s\npath: {{type: circle}}\ncontroller: {{gains_from: {name}}}\n")
    r = subprocess.run([sys.executable, "-m", "fwjsb.cli", "validate", str(tmp_path / "s.yaml")], capture_output=True,
                       text=True)
    assert r.returncode == 2 and message.format(dir=tmp_path) in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


ONE_CASE = """law: flores
controller: {mode: practical}
gains: [k_delta_per_m]
train:
  - CASE
budget_flights: 2
batch: 2
"""


@pytest.mark.parametrize(("case", "code", "message"), [
    ("{scenario: line-offset-30m, set: [duration_s=20, expect.after_s=5, faults.max_cross_track_m=1]}", 3,
     "no training flight had a cost: all 2 faulted (path_divergence)"),
    ("{scenario: circle-r40-calm, set: [duration_s=20, expect.after_s=20]}", 2,
     "train.0: flies 20 s, and cross_track_rms_m counts from expect.after_s = 20 s: no flight of it has a cost"),
])
def test_a_study_where_no_flight_has_a_cost_says_so_in_one_line_and_writes_no_tuned_yaml(tmp_path, case, code,
                                                                                          message):
    path, out = tmp_path / "t.yaml", tmp_path / "out"
    path.write_text(ONE_CASE.replace("CASE", case))
    r = subprocess.run([sys.executable, "-m", "fwjsb.cli", "tune", str(path), "--out", str(out), "--workers", "1"],
                       capture_output=True, text=True, timeout=300)
    said = [line for line in r.stderr.splitlines() if line.startswith("fwjsb:")]
    assert r.returncode == code and len(said) == 1 and message in said[0], r.stderr
    assert "Traceback" not in r.stderr and path.read_text() == ONE_CASE.replace("CASE", case)
    assert not (out / "tuned.yaml").exists() and not (out / "summary.md").exists()
    if code == 3:  # flown: the study and each flight's fault are kept
        assert set(pd.read_parquet(out / "history.parquet")["fault_train_0"]) == {"path_divergence"}


@pytest.mark.parametrize("kind", ["train", "held_out"])
def test_a_case_whose_flights_end_before_expect_after_s_is_refused_before_flying(tmp_path, kind):
    case = {"train": "line-offset-30m", "held_out": "figure-eight"}[kind]
    text = TUNE.replace(f"{case}, set: [duration_s=20, expect.after_s=5]", f"{case}, set: [duration_s=20, "
                        "expect.after_s=30]")
    with pytest.raises(InputError) as e:
        _spec(tmp_path, text=text)
    index = 1 if kind == "train" else 0
    assert f"{kind}.{index}: flies 20 s, and cross_track_rms_m counts from expect.after_s = 30 s" in str(e.value)
    other, _ = _spec(tmp_path, text=text.replace("law: flores", "law: flores\ncost: {metric: airspeed_min_mps}"))
    assert other.cost.metric == "airspeed_min_mps"  # a metric of the whole flight has a cost in any flight


CASE_SET = "circle-r40-calm, set: [duration_s=20, expect.after_s=5"


def test_a_cases_set_overrides_the_tune_files_controller_keys_and_the_search_sets_its_gains(tmp_path):
    text = TUNE.replace(CASE_SET, f"{CASE_SET}, controller.guidance_rate_hz=20, controller.mode=paper, "
                        "controller.sign_epsilon=0.2, controller.gains.k_s=3")
    spec, folder = _spec(tmp_path, text=text)
    own = tune.case_scenario(spec.train[0], folder, "flores", spec.controller, {"k_delta_per_m": 0.05}, "train.0")
    c = own.controller
    assert (c.guidance_rate_hz, c.mode, c.sign_epsilon, c.gains.k_s, c.gains.k_delta_per_m) == (20, "paper", 0.2, 3,
                                                                                                 0.05)
    other = tune.case_scenario(spec.train[1], folder, "flores", spec.controller, {}, "train.1").controller
    assert (other.guidance_rate_hz, other.mode, other.gains.k_s) == (None, "practical", None)  # the file's block


@pytest.mark.parametrize(("override", "message"), [
    ("controller.gains.k_delta_per_m=0.1", "train.0.set.2: controller.gains.k_delta_per_m: a searched gain: the search "
     "sets it"),
    ("controller.gains={k_s: 3}", "train.0.set.2: controller.gains: name each gain (controller.gains.NAME=VALUE)"),
    ("controller.law=l1_tecs", "train.0.set.2: controller.law: the tune file's law: names the law"),
    ("controller.gains_from=g.yaml", "train.0.set.2: controller.gains_from: the gains are what is tuned"),
    ("controller={mode: paper}", "train.0.set.2: controller: set its keys one by one (controller.KEY=VALUE)"),
    ("controller.no_such_key=1", "train.0: "),
])
def test_a_cases_set_that_would_undo_the_search_is_refused_in_one_line(tmp_path, override, message):
    text = TUNE.replace(CASE_SET, f"{CASE_SET}, '{override}'")
    with pytest.raises(InputError) as e:
        _spec(tmp_path, text=text)
    assert message in str(e.value) and "\n" not in str(e.value)


RESULT = ("tuned.yaml", "summary.md", "held_out.parquet", "cost_vs_trial.png", "importances.png")


class StopsWhileJudging(InlineClient):
    """Asks to stop after two of the judging flights (those flown once history.parquet is written)."""

    def __init__(self, out: Path):
        self.out, self.judged = out, 0

    def submit(self, fn, *args, pure=False):
        self.judged += (self.out / "history.parquet").exists()
        return super().submit(fn, *args)

    def stop(self) -> bool:
        return self.judged >= 2


def test_a_study_interrupted_while_judging_writes_no_result_and_resume_writes_it(tmp_path):
    spec, folder = _spec(tmp_path, budget=6)
    out = tmp_path / "s"
    client = StopsWhileJudging(out)
    summary = tune.tune(spec, folder, out, client=client, should_stop=client.stop)
    assert summary["interrupted"] and client.judged == 2
    assert [f for f in RESULT if (out / f).exists()] == [] and (out / "history.parquet").is_file()
    resumed = tune.tune(spec, folder, out, client=InlineClient(), resume=True)  # the budget is flown: judging only
    assert resumed["flights"] == summary["flights"] and all((out / f).exists() for f in RESULT[:4])
    more, _ = _spec(tmp_path, budget=9)
    client = StopsWhileJudging(out)
    (out / "history.parquet").unlink()  # so that the client counts the judging flights of this resumption only
    again = tune.tune(more, folder, out, client=client, should_stop=client.stop, resume=True)
    assert again["interrupted"] and again["flights"] > summary["flights"]
    assert [f for f in RESULT if (out / f).exists()] == []  # the earlier result is not this study's any more


@pytest.fixture(scope="module")
def a_study(tmp_path_factory):
    folder = tmp_path_factory.mktemp("study")
    spec, where = _spec(folder, budget=2)
    tune.tune(spec, where, folder / "s", client=InlineClient())
    return spec, where, folder / "s"


def _lines_damaged(data: bytes, how: str) -> bytes:
    lines = data.split(b"\n")
    if how == "junk bytes in a line":
        lines[2] = lines[2][:40] + b"\xff\xfe\x00junk" + lines[2][40:]
    elif how == "a line cut short":
        lines[2] = lines[2][:-20]
    elif how == "a truncated last line":
        return data[:-30]
    elif how == "zero bytes":
        return b"\x00" * 100
    else:
        lines.insert(-1, {"a line that is not an entry": b"[1]", "an entry of no known kind": b'{"op_code": 99}',
                          "an entry without its fields": b'{"op_code": 4}'}[how])
    return b"\n".join(lines)


@pytest.mark.parametrize("how", ["junk bytes in a line", "a line cut short", "a truncated last line", "zero bytes",
                                 "a line that is not an entry", "an entry of no known kind",
                                 "an entry without its fields"])
def test_resume_on_a_damaged_study_log_is_one_line_naming_it_and_leaves_it_unchanged(a_study, tmp_path, how):
    spec, folder, study = a_study
    out = tmp_path / "s"
    out.mkdir()
    damaged = _lines_damaged((study / "study.log").read_bytes(), how)
    (out / "study.log").write_bytes(damaged)
    with pytest.raises(InputError) as e:
        tune.tune(spec, folder, out, client=InlineClient(), resume=True)
    message = str(e.value)
    assert message.startswith(f"{out / 'study.log'}: ") and "\n" not in message, message
    assert (out / "study.log").read_bytes() == damaged and sorted(p.name for p in out.iterdir()) == ["study.log"]


def test_fwjsb_tune_resume_on_junk_in_its_study_log_exits_2_with_one_line(a_study, tmp_path):
    _, _, study = a_study
    (tmp_path / "t.yaml").write_text(TUNE.replace("BUDGET", "2"))
    (tmp_path / "s").mkdir()
    (tmp_path / "s" / "study.log").write_bytes(_lines_damaged((study / "study.log").read_bytes(),
                                                              "junk bytes in a line"))
    r = subprocess.run([sys.executable, "-m", "fwjsb.cli", "tune", str(tmp_path / "t.yaml"), "--out",
                        str(tmp_path / "s"), "--resume"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and r.stderr.startswith(f"fwjsb: {tmp_path / 's' / 'study.log'}: line 3: "), r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def _full_disk_at(monkeypatch, name: str) -> None:
    """Every write of `name` (or of a temporary of it: tuned.*.yaml) meets a full disk after a few bytes."""
    import matplotlib.figure

    stem, suffix = name.split(".")

    def wrap(real, target):
        def write(self, *args, **kw):
            where = Path(target(self, *args))
            if where.name.startswith(f"{stem}.") and where.name.endswith(f".{suffix}"):
                where.write_bytes(b"part")
                raise OSError(errno.ENOSPC, "No space left on device")  # as write() raises it: no file name
            return real(self, *args, **kw)
        return write

    monkeypatch.setattr(pd.DataFrame, "to_parquet", wrap(pd.DataFrame.to_parquet, lambda _, path, *__: path))
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", wrap(matplotlib.figure.Figure.savefig,
                                                                  lambda _, path, *__: path))
    monkeypatch.setattr(Path, "write_text", wrap(Path.write_text, lambda path, *_: path))


@pytest.mark.parametrize("name", ["tune.yaml", "history.parquet", "held_out.parquet", "cost_vs_trial.png",
                                  "summary.md", "tuned.yaml"])
def test_a_full_disk_names_the_file_it_could_not_write_and_leaves_no_tuned_yaml_or_temporary(tmp_path, monkeypatch,
                                                                                              name):
    spec, folder = _spec(tmp_path, budget=4)
    out = tmp_path / "s"
    _full_disk_at(monkeypatch, name)
    with pytest.raises(InputError) as e:
        tune.tune(spec, folder, out, client=InlineClient())
    assert str(e.value).startswith(f"{out / name}: could not be written (No space left on device)"), str(e.value)
    assert "--resume" in str(e.value)
    assert not (out / "tuned.yaml").exists()
    assert {p.name for p in out.iterdir()} <= {"study.log", "tune.yaml", "history.parquet", *RESULT}
    monkeypatch.undo()
    summary = tune.tune(spec, folder, out, client=InlineClient(), resume=True)  # space again: the result is written
    assert summary["flights"] == 4 and (out / "tuned.yaml").is_file() and (out / "summary.md").is_file()


def test_a_full_disk_while_the_study_log_is_written_names_it_and_resume_continues(tmp_path, monkeypatch):
    from optuna.storages.journal import JournalFileBackend

    real, calls = JournalFileBackend.append_logs, {"n": 0}

    def fills_up(self, logs):
        calls["n"] += 1
        if calls["n"] == 30:  # mid-study: half an entry written, then the disk is full
            with open(self._file_path, "ab") as f:
                f.write(b'{"op_code":5,"worker')
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(self, logs)

    monkeypatch.setattr(JournalFileBackend, "append_logs", fills_up)
    spec, folder = _spec(tmp_path, budget=8)
    out = tmp_path / "s"
    with pytest.raises(InputError) as e:
        tune.tune(spec, folder, out, client=InlineClient())
    assert str(e.value).startswith(f"{out / 'study.log'}: could not be written (No space left on device)")
    assert (out / "study.log").read_bytes().endswith(b"}\n")  # the half entry taken back
    monkeypatch.undo()
    assert tune.tune(spec, folder, out, client=InlineClient(), resume=True)["flights"] == 8
