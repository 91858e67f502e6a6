"""A JSBSim model reused by the next flight of the same airplane in a process (fwjsb/plants/jsbsim/loaded_models.py)
flies what a freshly loaded one flies, bit for bit, whatever the flight before it did."""

import numpy as np
import pytest

import fwjsb
from fwjsb.flight.loop import run
from fwjsb.plants.jsbsim import loaded_models


def _fresh(sc):
    loaded_models._kept.clear()
    return run(sc).frame


def _same(a, b) -> list[str]:
    assert list(a.columns) == list(b.columns) and len(a) == len(b)
    return [c for c in a.columns if not np.array_equal(a[c].to_numpy(), b[c].to_numpy(), equal_nan=True)]


FLIGHTS = {  # 3 s each: long enough for the set-up, the trim and the loops to show any difference
    "calm": ("circle-r40-calm", []),
    "turbulent wind": ("circle-r40-wind-3mps-turbulence-seed2", []),
    "sensed, filter": ("circle-r40-wind-3mps-px4-sih", []),
    "python loops": ("circle-r40-wind-6mps", ["controller.inner_loops=python"]),
    "autopilot": ("figure-eight-npfg-tecs", []),
    "other start": ("line-offset-30m", ["initial.airspeed_mps=15", "initial.heading_deg=37"]),
}


@pytest.mark.parametrize(("before", "after"), [("turbulent wind", "calm"), ("calm", "turbulent wind"),
                                               ("sensed, filter", "python loops"), ("python loops", "autopilot"),
                                               ("autopilot", "other start"), ("other start", "sensed, filter")])
def test_a_reused_model_flies_what_a_fresh_one_flies(before, after):
    first, then = (fwjsb.load(FLIGHTS[k][0], ["duration_s=3", *FLIGHTS[k][1]]) for k in (before, after))
    fresh = _fresh(then)
    loaded_models._kept.clear()
    run(first)  # gives its model back
    assert loaded_models._kept, "the first flight's model was not kept"
    assert _same(fresh, run(then).frame) == []


def test_a_model_is_not_given_back_after_a_gust_or_a_numerical_fault(monkeypatch):
    loaded_models._kept.clear()
    run(fwjsb.load("circle-r40-calm", ["duration_s=2", "environment.gust.amplitude_mps=3",
                                       "environment.gust.from_deg=90", "environment.gust.start_s=0.5",
                                       "environment.gust.length_s=1"]))
    assert not any(loaded_models._kept.values())
    import fwjsb.control.flores as flores

    real = flores.longitudinal_law
    monkeypatch.setattr(flores, "longitudinal_law", lambda *a, **k: real(*a, **k)._replace(thrust_n=float("nan")))
    flight = run(fwjsb.load("circle-r40-calm", ["duration_s=2"]))
    assert flight.fault.name == "non_finite" and not any(loaded_models._kept.values())


def test_the_kept_models_are_bounded():
    loaded_models._kept.clear()
    for rate in (120, 240, 360):
        for _ in range(3):
            run(fwjsb.load("circle-r40-calm", ["duration_s=0.5", f"rate_hz={rate}"]))
    assert all(len(models) <= loaded_models.PER_AIRPLANE for models in loaded_models._kept.values())


def test_a_loop_finished_mid_flight_keeps_its_model():
    """finish() before the flight is done leaves the loop steppable: its model is not given to the next flight."""
    sc = fwjsb.load("circle-r40-calm", ["duration_s=3"])
    fresh = _fresh(sc)
    a = fwjsb.FlightLoop(sc)
    a.reset()
    for _ in range(20):
        a.step()
    a.finish()
    b = fwjsb.FlightLoop(sc)
    b.reset()
    assert a.plant.fdm is not b.plant.fdm
    while not b.done:
        b.step()
        if not a.done:
            a.step()
    assert _same(fresh, b.finish().frame) == []


def test_an_aircraft_with_component_noise_is_never_reused(tmp_path):
    """A sensor's <noise> keeps a random state no property reaches, so its models are not kept."""
    import shutil

    from fwjsb.core.resources import AIRCRAFT_DIR

    folder = tmp_path / "aircraft" / "noisy"
    shutil.copytree(AIRCRAFT_DIR / "uav3kg", folder)
    (folder / "uav3kg.xml").rename(folder / "noisy.xml")
    assert loaded_models.reusable(AIRCRAFT_DIR / "uav3kg" / "uav3kg.xml")
    (folder / "Engines" / "noise.xml").write_text("<sensor><noise> 1 </noise></sensor>")
    assert not loaded_models.reusable(folder / "noisy.xml")
