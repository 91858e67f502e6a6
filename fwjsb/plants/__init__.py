"""Plants: the 6-DOF JSBSim airplane and the paper's point-mass model, both taking the paper's Command."""
