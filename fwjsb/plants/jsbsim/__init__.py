"""Everything that knows JSBSim: the plant (plant.py), the adapter between JSBSim's properties and the reduced state
in SI (adapter.py: the only place feet, pounds and slugs exist) and the property catalogue (properties.py). The
aircraft's inner-loop system is the `fwjsb inner loops` system of its XML (fwjsb/aircraft/uav3kg/uav3kg.xml), loaded
and driven by plant.py."""
