"""Scenario files: defaults, overrides, and bad input that gives one located line (exit code 2)."""

import subprocess
import sys
from pathlib import Path

import pytest

from fwjsb.core.errors import InputError
from fwjsb.core.resources import scenario_files
from fwjsb.scenario.loader import dump_scenario, load_scenario, parse_yaml_text, scenario_from_data

BAD = sorted((Path(__file__).parent / "bad_scenarios").glob("*.yaml"))


def _expected_fragment(path: Path) -> str:
    text = path.read_bytes().decode("utf-8", errors="replace")
    for line in text.splitlines():
        if "# expect:" in line:
            return line.split("# expect:", 1)[1].strip()
    raise AssertionError(f"{path.name} has no '# expect:' line")


def test_there_are_at_least_20_hand_written_bad_scenarios():
    assert len(BAD) >= 20


@pytest.mark.parametrize("bad", BAD, ids=lambda p: p.stem)
def test_bad_scenario_is_one_located_line(bad):
    with pytest.raises(InputError) as e:
        load_scenario(bad)
    message = str(e.value)
    assert "\n" not in message
    assert message.startswith(str(bad)), f"message does not name the file: {message}"
    assert _expected_fragment(bad) in message, message


def test_a_50mb_file_is_refused_before_it_is_read(tmp_path):
    big = tmp_path / "big.yaml"
    with open(big, "wb") as f:
        f.write(b"name: big\ndescription: '")
        f.write(b"x" * (50 * 1024 * 1024))
        f.write(b"'\n")
    with pytest.raises(InputError, match="at most 1000000"):
        load_scenario(big)


def test_defaults_are_the_papers_values():
    sc = scenario_from_data({"name": "d", "plant": "reduced", "path": {"type": "circle"}})
    assert (sc.initial.x_m, sc.initial.y_m) == (10.0, -5.0)
    assert sc.references.gamma_deg == 1.0 and sc.path.radius_m == 20.0
    assert sc.controller.mode == "paper" and sc.initial.s0_m == 0.0


def test_set_overrides_are_yaml_scalars_never_evaluated(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text("name: s\npath: {type: circle, radius_m: 20}\n")
    sc = load_scenario(f, ["path.radius_m=40", "controller.mode=practical", "description=__import__('os')"])
    assert sc.path.radius_m == 40.0 and sc.controller.mode == "practical"
    assert sc.description == "__import__('os')"
    with pytest.raises(InputError, match="--set path.radius_m: must be >= 1"):
        load_scenario(f, ["path.radius_m=-1"])
    with pytest.raises(InputError, match="--set"):
        load_scenario(f, ["noequals"])


def test_resolved_scenario_round_trips(tmp_path):
    for shipped in scenario_files():
        sc = load_scenario(shipped)
        again = tmp_path / shipped.name
        again.write_text(dump_scenario(sc))
        assert load_scenario(again) == sc, shipped.name


def test_aliases_within_the_limit_are_fine():
    data = parse_yaml_text(b"a: &x 1\nb: *x\n").data
    assert data == {"a": 1, "b": 1}


@pytest.mark.parametrize("bad", BAD[:6], ids=lambda p: p.stem)
def test_cli_validate_gives_exit_2_and_no_traceback(bad):
    r = subprocess.run([sys.executable, "-m", "fwjsb.cli", "validate", str(bad)], capture_output=True, text=True)
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_fuzz_found_keys_with_newlines_and_unhashable_path_types_give_one_line():
    with pytest.raises(InputError) as e:
        scenario_from_data({"name": "x", "path": {"type": "circle"}, "bad\nkey": 1})
    assert "\n" not in str(e.value) and "unknown key" in str(e.value)
    with pytest.raises(InputError, match="path.type: must be one of"):
        scenario_from_data({"name": "x", "path": {"type": ["circle"]}})
