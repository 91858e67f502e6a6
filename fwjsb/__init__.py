"""fwjsb: does the Flores et al. "full controller" really fly a 3 kg airplane, and how does it compare with the
autopilots' guidance?

The same law flies the paper's own point-mass model and a JSBSim 6-DOF airplane from one YAML scenario; every flight
is recorded for pandas and Rerun. For scripts and notebooks (docs/api.md):

    import fwjsb
    flight = fwjsb.run(fwjsb.load("paper-circle", ["duration_s=20"]))
    flight.frame, flight.metrics["cross_track_rms_m"]

The package's folders are the data path, each importing only those before it (tests/test_architecture.py):
core (the shared vocabulary: errors, states, path geometry, the hardened YAML reader), airframe (the airplane's
numbers and JSBSim properties), inner (the attitude and thrust loops), plants (JSBSim, the point mass), sensors,
control (the laws and their registry), evaluation (metrics, faults, bounds and drift), scenario (what a user writes),
flight (one flight: the loop, step by step or whole), outputs (run folders, Rerun, figures), studies (compare,
sweep), api (this face), testing (the pytest plugin), cli (the `fwjsb` command).

The names below are loaded on first use, so `import fwjsb` stays light (the console script's signal handlers are
installed before pandas or JSBSim load).
"""

__version__ = "0.1.0"

_FACE = ("Command", "Controller", "Flight", "FlightLoop", "InputError", "Law", "LawOutput", "LawSetup", "LawSpec",
         "ReducedState", "Scenario", "check", "compare", "load", "override", "register_law", "run", "save",
         "shipped_scenarios", "sweep")
__all__ = list(_FACE)


def __getattr__(name: str):
    if name in _FACE:
        from fwjsb import api

        return getattr(api, name)
    raise AttributeError(f"module 'fwjsb' has no attribute {name!r}")


def __dir__():
    return sorted([*globals(), *_FACE])
