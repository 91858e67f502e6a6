"""What a plant is to the loop (fwjsb/flight/loop.py): the explicit interface both plants implement.

    reset(...)            put the airplane at its initial state (each plant has its own initial record; the factory,
                          fwjsb/plants/factory.py, builds both from a scenario)
    observe()             the true state now, a ReducedState in SI (fwjsb/core/states.py)
    apply(command)        a law's Command, held until the next one (the guidance rate)
    advance(steps)        `steps` plant steps with the command held (and, on JSBSim, the inner loops closed); False if
                          the plant refused to step
    ground_contact()      what touches the ground ("": nothing)
    power_state()         (electrical power W, motor current A, propeller rpm, load factor): NaN where the plant has
                          no motor
    wind_ned_mps()        the true air-mass velocity at the airplane (north, east, down; where it blows to), m/s
    set_sensor_errors(...) what the autopilot's attitude estimate and gyros get wrong now: the inner loops read
                          the truth plus these (a plant without inner loops ignores them)
    actuators             the last normalised commands of the inner loops (an Actuators record), or None when the
                          plant takes the law's command directly (the point-mass model)
    t_s                   the plant's time
"""

from __future__ import annotations

from typing import Protocol

from fwjsb.core.states import Command, ReducedState


class Plant(Protocol):
    t_s: float
    actuators: object | None

    def observe(self) -> ReducedState: ...

    def apply(self, cmd: Command) -> None: ...

    def advance(self, steps: int) -> bool: ...

    def ground_contact(self) -> str: ...

    def power_state(self) -> tuple[float, float, float, float]: ...

    def wind_ned_mps(self) -> tuple[float, float, float]: ...

    def set_sensor_errors(self, phi: float, theta: float, p: float, q: float, r: float) -> None: ...
