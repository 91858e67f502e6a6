"""Inner loops: one small module each, named after what they make from what.

They turn the paper's Command (thrust, pitch, yaw rate) into the JSBSim airplane's throttle, elevator,
aileron and rudder. Each loop is a plain object with `reset()` and `update(...)` on floats (no numpy,
no allocation): they run at every JSBSim step.
"""
