"""fwjsb: does the Flores et al. "full controller" really fly a 3 kg airplane?

The same control law runs on the paper's own point-mass model (plants.reduced) and on a JSBSim 6-DOF
airplane (plants.jsbsim_plant), from one YAML scenario, with the flight recorded for pandas and Rerun.
"""

__version__ = "0.1.0"
