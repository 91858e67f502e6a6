"""`fwjsb tune` (fwjsb/studies/tune.py): the search space a law declares, a seeded study that repeats itself, a study
that resumes where it stopped, and a gains file that flies what the study measured."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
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
    judged = pd.read_parquet(tmp_path / "a" / "held_out.parquet")
    assert set(judged["set"]) == {"train", "held_out"} and set(judged["gains"]) == {"default", "tuned"}
    assert (tmp_path / "a" / "cost_vs_trial.png").stat().st_size > 1000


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
