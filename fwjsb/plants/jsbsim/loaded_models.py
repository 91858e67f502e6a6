"""Loaded JSBSim models kept for the next flight of the same airplane in this process.

Loading an aircraft (FGFDMExec, its XML parse and the property nodes) is ~2.5 ms: a third of a warm flight's set-up
before issue 27. A flight that ends cleanly gives its model back (`give`), and the next plant of the same file and
time step takes it (`take`) instead of loading one. What a taken model must be is a freshly loaded one, as far as any
flight can tell:

- JSBSim's own models are re-initialised (`reset_to_initial_conditions(0)`: every model's InitModel, which zeroes
  the FCS commands and components, the engines, the winds and the turbulence's states), and
- every property fwjsb writes is put back to the value it had when the model was loaded (the inner loops' gains,
  set-points and integrators, the trims, the wind, the turbulence's settings, the sensor errors), and
- the initial-condition object is put back at rest, and JSBSim's random numbers are reseeded as at load
  (restore()).

A model is not given back after a flight with a discrete gust (JSBSim's gust profile is not reset by InitModel) or
one that ended on a numerical fault (a model that produced NaN is not trusted again), and never for an aircraft whose
files give a component <noise> (a sensor's noise keeps a random state no property reaches: a reused model drew other
numbers than a fresh one). tests/test_loaded_models.py flies the shipped scenarios on reused models against fresh
ones, bit for bit.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from fwjsb.airframe import properties as P
from fwjsb.core.memo import BoundedCache

AT_REST = Path(__file__).with_name("at_rest.xml")

# properties whose writing does something (a trim, an engine start, a gust, a reseed) rather than set a value
_ACTIONS = {P.TRIM.name, P.SET_RUNNING.name, P.RANDOM_SEED.name, P.GUST_START.name, P.GUST_STARTUP.name,
            P.GUST_STEADY.name, P.GUST_END.name, P.GUST_MAGNITUDE.name, P.GUST_FRAME.name, P.GUST_X.name,
            P.GUST_Y.name, P.GUST_Z.name}
PER_AIRPLANE = 2  # models kept per (file, time step, uncertainty): two loops alive at once each give one back
_kept: dict[tuple, list] = BoundedCache(8)


class LoadedModel:
    """An FGFDMExec with its resolved property nodes and the values its writable properties had when loaded."""

    def __init__(self, fdm, nodes):
        self.fdm, self.nodes = fdm, nodes
        self._as_loaded = tuple((node, node.get_double_value()) for attr, prop in P.writable_entries()
                                if prop.name not in _ACTIONS and not prop.name.startswith("ic/")
                                and (node := getattr(nodes, attr)) is not None)
        self._seed = nodes.random_seed.get_double_value()  # JSBSim's random numbers (the turbulence's)

    def restore(self) -> None:
        """Back to the state a flight can tell from a freshly loaded model (the module's doc)."""
        # JSBSim's initial-condition object keeps the last flight's state, and each of its setters derives the rest
        # from it (the same settings from two states land ulps apart), and no setter fwjsb can reach zeroes the wind it
        # derives. Loading at_rest.xml (at rest, level, at 0/0/0) puts it where a freshly loaded model has it
        # (FGInitialCondition::InitializeIC), as far as fwjsb's settings can tell (tests/test_loaded_models.py).
        if not self.fdm.load_ic(str(AT_REST), False):
            raise RuntimeError(f"JSBSim could not load {AT_REST}")
        self.fdm.reset_to_initial_conditions(0)
        for node, value in self._as_loaded:
            node.set_double_value(value)
        self.nodes.random_seed.set_double_value(self._seed)  # reseeded: the random numbers start over as at load


def take(key: tuple) -> LoadedModel | None:
    models = _kept.get(key)
    if not models:
        return None
    model = models.pop()
    model.restore()
    return model


@lru_cache(maxsize=32)
def reusable(xml: Path) -> bool:
    """Whether a model of the aircraft `xml` may be reused: none of its folder's files gives a component <noise>."""
    return not any(b"<noise" in part.read_bytes() for part in xml.parent.rglob("*.xml"))


def give(key: tuple, model: LoadedModel) -> None:
    if key not in _kept:
        _kept[key] = []
    models = _kept[key]
    if len(models) < PER_AIRPLANE:
        models.append(model)
