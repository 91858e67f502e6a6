"""Issue 22's reproductions, each a test: hostile sweep specs, hostile baseline files, reports that would overwrite
their inputs, a flight shorter than its expect.after_s, and compare's fault column. Each ends in one located line
and exit 2 (or the promised result), never a traceback or a hang."""

from __future__ import annotations

import os

import pytest

from fwjsb.cli import main as cli

OK = "name: base\nduration_s: 2\npath: {type: circle, radius_m: 40}\n"


def _one_line_exit_2(capsys, argv, *expected):
    code = cli.main(argv)
    err = capsys.readouterr().err.strip()
    assert code == 2, err
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    for text in expected:
        assert text in err, err
    return err


@pytest.fixture()
def ok(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(cli.STOP, "signum", None)
    (tmp_path / "ok.yaml").write_text(OK)
    return tmp_path / "ok.yaml"


@pytest.mark.parametrize("spec, expected", [
    ("environment.seed=a,b", "environment.seed: must be an integer, got 'a'"),
    ("environment.seed=null,1", "environment.seed: must be an integer"),
    ("environment.seed=.inf,1", "environment.seed: must be an integer, got inf"),
    ("environment.seed=1.5,2", "must be an integer, got 1.5"),
    ("path.radius_m=1e308:-1e308:3", "spans more than a float holds"),
    ("path.radius_m=uniform(-1e308,1e308)", "spans more than a float holds"),
    ("path.radius_m=normal(40,1e308)", "spans more than a float holds"),
])
def test_a_hostile_sweep_spec_is_one_line_before_anything_flies(ok, capsys, spec, expected):
    _one_line_exit_2(capsys, ["sweep", str(ok), "--vary", spec, "--out", "sw", "--workers", "1"], expected)
    assert not (ok.parent / "sw").exists()


def _baseline(folder, text: str | None = None):
    folder.mkdir(exist_ok=True)
    if text is not None:
        (folder / "base.json").write_text(text)
    return folder / "base.json"


@pytest.mark.parametrize("make, expected", [
    (lambda b: b.write_text("[" * 100_000), "nested deeper than"),
    (lambda b: b.write_text('{"metrics": {"fault": null, "cross_track_rms_m": ' + "9" * 5001 + "}}"), "too large"),
    (lambda b: os.mkfifo(b), "is not a regular file"),
    (lambda b: os.symlink("/dev/zero", b), "is not a regular file"),
    (lambda b: os.symlink(b.parent / "nowhere.json", b), "no such baseline file"),
    (lambda b: os.symlink(b.name, b), "cannot open"),
    (lambda b: b.write_text("\xff\xfe garbage"), "not a"),
])
def test_a_hostile_baseline_file_is_one_line_not_a_missing_baseline(ok, capsys, make, expected):
    b = _baseline(ok.parent / "B")
    make(b)
    _one_line_exit_2(capsys, ["check", str(ok), "--baseline", str(b.parent)], expected, "base.json")


def test_save_baseline_never_overwrites_the_scenario_it_checks(ok, capsys):
    folder = ok.parent / "sj"
    folder.mkdir()
    scenario = folder / "base.json"
    scenario.write_text(OK)
    _one_line_exit_2(capsys, ["check", str(scenario), "--save-baseline", str(folder)], "would overwrite it")
    assert scenario.read_text() == OK


def test_save_baseline_into_the_out_folder_is_refused_and_leaves_nothing(ok, capsys):
    _one_line_exit_2(capsys, ["check", str(ok), "--out", "D", "--save-baseline", "D"], "overlap")
    assert not (ok.parent / "D").exists()


def test_a_flight_shorter_than_after_s_is_explained_by_check(ok, capsys):
    (ok.parent / "short.yaml").write_text(OK + "expect: {after_s: 30, max: {cross_track_rms_m: 1}}\n")
    assert cli.main(["check", str(ok.parent / "short.yaml")]) == 1
    out = capsys.readouterr().out
    assert "the flight ended at 2 s, before expect.after_s = 30 s" in out and "lower expect.after_s" in out


def test_compare_writes_no_fault_as_null_as_metrics_json_does(ok, capsys):
    import pandas as pd

    assert cli.main(["compare", str(ok), "--laws", "flores", "--out", "cmp", "--no-rrd"]) == 0
    df = pd.read_parquet(ok.parent / "cmp" / "comparison.parquet")
    assert df["fault"].isna().all()
    assert "| none |" in (ok.parent / "cmp" / "comparison.md").read_text()


def test_a_wide_but_representable_uniform_is_a_valid_axis_and_a_normal_reaching_infinity_is_not():
    from fwjsb.core.errors import InputError
    from fwjsb.studies.sweep_plan import parse_axis

    axis = parse_axis("path.radius_m", "uniform(40,1e308)")  # its draws are values; the scenario bounds judge them
    assert (axis.kind, axis.a, axis.b) == ("uniform", 40.0, 1e308)
    with pytest.raises(InputError, match="spans more than a float holds"):
        parse_axis("path.radius_m", "normal(1e308,1e308)")
