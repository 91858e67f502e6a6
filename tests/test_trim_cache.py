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
