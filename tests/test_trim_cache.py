"""The trim twin's trims on disk (fwjsb/plants/jsbsim/trim_cache.py): a flight from a cached trim is the flight from a
fresh one, bit for bit; a changed airplane or condition is a miss; a bad file is a miss without a word."""

import numpy as np
import pytest

import fwjsb
from fwjsb.flight.loop import run
from fwjsb.plants.jsbsim import plant as plant_module
from fwjsb.plants.jsbsim import trim_cache


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("FWJSB_CACHE_DIR", str(tmp_path))
    plant_module._TWIN_TRIMS.clear()
    twins = []
    real_reset = plant_module.JSBSimPlant.reset

    def counting_reset(self, initial):
        if not self._flies_physical_rotor:
            twins.append(initial)  # a trim twin trimming
        return real_reset(self, initial)

    monkeypatch.setattr(plant_module.JSBSimPlant, "reset", counting_reset)
    yield tmp_path / "trims", twins
    plant_module._TWIN_TRIMS.clear()


def _flight(*settings):
    plant_module._TWIN_TRIMS.clear()  # as in a fresh process: only the disk remembers
    return run(fwjsb.load("circle-r40-wind-3mps", ["duration_s=3", *settings])).frame


def test_a_fresh_process_reads_the_trim_and_flies_the_same_flight(cache):
    folder, twins = cache
    trimmed = _flight()
    assert len(twins) == 1 and len(list(folder.glob("*.json"))) == 1
    cached = _flight()
    assert len(twins) == 1, "the second flight trimmed again"
    assert all(np.array_equal(trimmed[c].to_numpy(), cached[c].to_numpy(), equal_nan=True) for c in trimmed.columns)


def test_another_condition_or_airplane_is_a_miss(cache):
    folder, twins = cache
    _flight()
    _flight("initial.airspeed_mps=14")
    _flight("uncertainty.drag_scale=1.1")
    _flight("aircraft_variant=paper_inertia")
    assert len(twins) == 4 and len(list(folder.glob("*.json"))) == 4


def test_a_damaged_file_is_trimmed_again_and_rewritten(cache):
    folder, twins = cache
    _flight()
    (path,) = folder.glob("*.json")
    for damage in ("{not json", '{"trim": {"airspeed_mps": 1}}', ""):
        path.write_text(damage)
        _flight()
    assert len(twins) == 4 and trim_cache.load(path.stem)["trim"]["airspeed_mps"] > 12


def test_off_keeps_nothing_on_disk(cache, monkeypatch, tmp_path):
    monkeypatch.setenv("FWJSB_CACHE_DIR", "off")
    _flight()
    assert not list(tmp_path.rglob("*.json"))


def test_an_unwritable_cache_is_a_miss_without_a_word(cache, monkeypatch, tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("")
    monkeypatch.setenv("FWJSB_CACHE_DIR", str(blocker))  # its trims/ cannot be made under a file
    _flight()
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("damage", [
    "[" * 200_000 + "]" * 200_000,  # deep enough to exhaust the JSON parser
    '{"trim": {"airspeed_mps": "13"}, "controls": {}, "phi": 0.0}',
    "TYPES", "NAN_PHI", "NULL_FIELD", "EXTRA_CONTROL"], ids=["deep", "strings", "types", "nan", "null", "extra"])
def test_a_file_this_code_did_not_write_is_a_miss(cache, damage):
    import json

    folder, twins = cache
    _flight()
    (path,) = folder.glob("*.json")
    entry = json.loads(path.read_text())
    if damage == "TYPES":
        entry["controls"] = {k: str(v) for k, v in entry["controls"].items()}
    elif damage == "NAN_PHI":
        entry["phi"] = float("nan")
    elif damage == "NULL_FIELD":
        entry["trim"]["alpha_rad"] = None
    elif damage == "EXTRA_CONTROL":
        entry["controls"]["no_such_node"] = 0.0
    path.write_text(json.dumps(entry) if damage.isupper() else damage)
    trimmed = _flight()
    assert len(twins) == 2 and len(trimmed) > 0  # trimmed again, and flown


def test_a_fifo_where_a_trim_should_be_is_a_miss_not_a_hang(cache):
    import os

    folder, twins = cache
    _flight()
    (path,) = folder.glob("*.json")
    path.unlink()
    os.mkfifo(path)
    _flight()
    assert len(twins) == 2


def test_no_home_to_keep_a_cache_in_is_no_cache(monkeypatch):
    from pathlib import Path

    monkeypatch.delenv("FWJSB_CACHE_DIR", raising=False)
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)

    def no_home():
        raise RuntimeError("Could not determine home directory.")

    monkeypatch.setattr(Path, "home", staticmethod(no_home))
    assert trim_cache.cache_dir() is None
    assert trim_cache.load("anything") is None
    trim_cache.save("anything", {})


def test_the_key_covers_every_file_of_the_aircraft_folder(tmp_path):
    import shutil

    from fwjsb.airframe.variants import aircraft_digest
    from fwjsb.core.resources import AIRCRAFT_DIR

    folder = tmp_path / "uav3kg"
    shutil.copytree(AIRCRAFT_DIR / "uav3kg", folder)
    before = aircraft_digest(folder / "uav3kg.xml")
    (folder / "Systems").mkdir()
    (folder / "Systems" / "extra.xml").write_text("<system/>")
    assert aircraft_digest(folder / "uav3kg.xml") != before
