"""fwjsb against jsbgym at jsbgym's own set-up, side by side in one process (issue 27).

    pip install -e '.[bench]'          # jsbgym 0.4.3, an optional benchmark dependency
    python benchmarks/peer_jsbgym.py [--readme]

jsbgym: its C172 heading-control task as published (JsbSimEnv: JSBSim at 60 Hz, the agent acting every 12th step,
5 Hz), whole episodes (reset, then steps with a constant action until the episode ends). fwjsb: the paper-circle
scenario at the same rates (rate_hz 60, controller.guidance_rate_hz 5), whole 60 s flights as fwjsb.run flies them
(the JSBSim model loaded or reused, the trim, the loop with the law and the inner loops, the metrics; no files).

Each is normalised by bare fdm.run() on its own aircraft at 60 Hz: JSBSim's c172p for jsbgym, fwjsb's uav3kg file
as plain JSBSim loads it (nothing of fwjsb running) for fwjsb. The four are interleaved round by round and timed in
CPU seconds of this process (time.process_time), so that the machine's other load slows all four alike; a figure is
the median over the rounds of its ratio within a round. The machine's load average is printed beside each round.
"""

from __future__ import annotations

import os
import statistics
import sys
import time

import jsbsim
import numpy as np
from machine import write_readme_block

ROUNDS = 7
PER_ROUND = 3  # episodes, flights, and bare runs of the same length, in each round
BARE_STEPS = 3600  # 60 s at 60 Hz


def _load() -> str:
    return f"{os.getloadavg()[0]:.1f}"


def bare_c172p() -> float:
    """CPU seconds per JSBSim step of JSBSim's c172p at 60 Hz, cruising (jsbgym's aircraft and rate)."""
    fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir(), None)
    fdm.load_model("c172p")
    fdm.set_dt(1.0 / 60.0)
    fdm["ic/h-sl-ft"], fdm["ic/vc-kts"] = 5000.0, 100.0
    fdm["propulsion/set-running"] = -1
    return _bare(fdm, throttle=0.8)


def bare_uav3kg() -> float:
    """CPU seconds per JSBSim step of the uav3kg file in plain JSBSim at 60 Hz, in flight (fwjsb's loops off)."""
    from fwjsb.core.resources import PACKAGE_DIR

    fdm = jsbsim.FGFDMExec(str(PACKAGE_DIR), None)
    fdm.load_model("uav3kg")
    fdm.set_dt(1.0 / 60.0)
    fdm["ic/h-sl-ft"], fdm["ic/vt-fps"], fdm["ic/alpha-deg"] = 330.0, 42.6, 6.0
    fdm["propulsion/set-running"] = -1
    return _bare(fdm, throttle=0.5)


def _bare(fdm, throttle: float) -> float:
    fdm.disable_output()
    times = []
    for _ in range(PER_ROUND):
        fdm.run_ic()
        fdm["fcs/throttle-cmd-norm"] = throttle
        run = fdm.run
        t0 = time.process_time()
        for _ in range(BARE_STEPS):
            run()
        times.append((time.process_time() - t0) / BARE_STEPS)
    return min(times)


class Jsbgym:
    def __init__(self):
        from jsbgym.aircraft import c172
        from jsbgym.environment import JsbSimEnv
        from jsbgym.tasks import HeadingControlTask

        self.env = JsbSimEnv(aircraft=c172, task_type=HeadingControlTask, agent_interaction_freq=5)
        self.action = np.zeros(self.env.action_space.shape)
        self.seed = 0

    def episode(self) -> tuple[float, int]:
        """(CPU seconds, JSBSim steps) of one whole episode."""
        env, action = self.env, self.action
        t0 = time.process_time()
        env.reset(seed=self.seed)
        agent_steps = 0
        while True:
            _, _, terminated, truncated, _ = env.step(action)
            agent_steps += 1
            if terminated or truncated:
                break
        self.seed += 1
        return time.process_time() - t0, agent_steps * env.sim_steps_per_agent_step


def fwjsb_flight(scenario) -> tuple[float, int]:
    """(CPU seconds, JSBSim steps) of one whole fwjsb.run flight."""
    from fwjsb.flight.loop import run

    t0 = time.process_time()
    flight = run(scenario)
    cpu = time.process_time() - t0
    assert flight.status == "completed", flight.fault
    return cpu, round(flight.metrics["sim_time_s"] * scenario.rate_hz)


def main() -> str:
    jsbsim.FGJSBBase().debug_lvl = 0
    import warnings

    import fwjsb

    warnings.filterwarnings("ignore", message="Use NoFG")  # jsbgym's advice on FlightGear ids: no FlightGear here
    scenario = fwjsb.load("paper-circle", ["rate_hz=60", "controller.guidance_rate_hz=5", "duration_s=60"])
    gym = Jsbgym()
    fwjsb_flight(scenario), gym.episode()  # warm: the first of each loads its model (jsbgym reuses its sim too)
    rows, lines = [], []
    for k in range(ROUNDS):
        load = _load()
        c172 = bare_c172p()
        gym_runs = [gym.episode() for _ in range(PER_ROUND)]
        uav = bare_uav3kg()
        ours = [fwjsb_flight(scenario) for _ in range(PER_ROUND)]
        gym_step = sum(c for c, _ in gym_runs) / sum(n for _, n in gym_runs)
        our_step = sum(c for c, _ in ours) / sum(n for _, n in ours)
        row = {"gym_ratio": c172 / gym_step, "our_ratio": uav / our_step, "gym_sim_per_cpu": 1.0 / (gym_step * 60.0),
               "our_sim_per_cpu": 1.0 / (our_step * 60.0), "bare_c172": 1.0 / c172, "bare_uav": 1.0 / uav}
        rows.append(row)
        lines.append(f"  round {k + 1} (load {load} on {os.cpu_count()} cores): jsbgym {row['gym_ratio']:.2f} of bare, "
                     f"{row['gym_sim_per_cpu']:.0f} sim s/CPU s; fwjsb {row['our_ratio']:.2f} of bare, "
                     f"{row['our_sim_per_cpu']:.0f} sim s/CPU s")

    def med(key):
        return statistics.median(r[key] for r in rows)

    gym_steps = gym_runs[0][1]
    text = "\n".join([
        f"jsbgym {_version('jsbgym')} C172 heading task (60 Hz, agent at 5 Hz, {gym_steps} JSBSim steps an episode) "
        "against fwjsb paper-circle (60 Hz, law at 5 Hz, 60 s flights), whole episodes and flights, CPU time, "
        f"{ROUNDS} interleaved rounds of {PER_ROUND} each:",
        *lines,
        f"medians: bare fdm.run() c172p {med('bare_c172'):,.0f} steps/CPU s, uav3kg {med('bare_uav'):,.0f}",
        f"  ratio to bare JSBSim on its own aircraft:  jsbgym {med('gym_ratio'):.2f}   fwjsb {med('our_ratio'):.2f}"
        f"   ({'fwjsb' if med('our_ratio') > med('gym_ratio') else 'jsbgym'} ahead)",
        f"  simulated seconds per CPU second:          jsbgym {med('gym_sim_per_cpu'):.0f}   fwjsb "
        f"{med('our_sim_per_cpu'):.0f}   ({'fwjsb' if med('our_sim_per_cpu') > med('gym_sim_per_cpu') else 'jsbgym'}"
        " ahead)",
    ])
    return text


def _version(name: str) -> str:
    from importlib.metadata import version

    return version(name)


if __name__ == "__main__":
    try:
        import jsbgym  # noqa: F401
    except ImportError:
        sys.exit("benchmarks/peer_jsbgym.py needs jsbgym: pip install -e '.[bench]'")
    text = main()
    print(text)
    if "--readme" in sys.argv:
        write_readme_block("peer-jsbgym", text)
