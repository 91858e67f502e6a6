"""What live streaming costs, and that a flight not streamed costs what it did before streaming existed.

Three cases of the same flight (paper-circle, 120 s at 40 Hz, inner loops in Python), each in its own process,
the processes interleaved round by round so that a change of the machine's load hits every case alike:
- before: the guidance loop of REF, the commit before live streaming (a git worktree of it, made if missing);
- not streamed: today's loop, run(scenario) with no viewer (on_step None);
- streamed: today's loop with a LiveFlight to Rerun's gRPC server (`rerun --save`, started here), at --speed max.
Reported: each case's guidance-loop time per step (the median of its rounds, each round the best of its flights) and
the ratios, with the machine's load beside them; and the .rrd's write time and size per row, before and today
(today's recording has more panels).

    python benchmarks/live_viewer.py [--readme] [--ref COMMIT]
"""

from __future__ import annotations

import json
import os
import signal
import socket
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
REF = "4542789"  # main before live streaming (issue 25's second part)
ROUNDS = 7
FLIGHTS = 3  # per round and case; a round's figure is its best

WORKER = r"""
import json, sys, time, tempfile
sys.path.insert(0, sys.argv[1])
from pathlib import Path
from fwjsb.flight.loop import run
from fwjsb.scenario.loader import load_scenario
sc = load_scenario(Path(sys.argv[1]) / "fwjsb/scenarios/paper-circle.yaml", ["duration_s=120"])
case, port = sys.argv[2], sys.argv[3]
run(load_scenario(Path(sys.argv[1]) / "fwjsb/scenarios/paper-circle.yaml", ["duration_s=2"]))  # warm
best, rrd = float("inf"), None
for _ in range(int(sys.argv[4])):
    if case == "streamed":
        from fwjsb.outputs.viewer.live import LiveFlight, LiveTarget
        live = LiveFlight(LiveTarget.parse(port, None), sc)
        flight = run(sc, on_step=live)
        live.finish(flight)
    else:
        flight = run(sc)
    best = min(best, flight.metrics["loop_wall_time_s"] / flight.metrics["steps"])
if case != "streamed":
    try:
        from fwjsb.outputs.viewer.files import write_rrd
        write = lambda path: write_rrd(path, flight)
    except ImportError:  # before: fwjsb/outputs/rerun.py
        from fwjsb.outputs.rerun import write_rrd
        write = lambda path: write_rrd(path, sc.name, flight.frame, flight.path.sample(), sc.initial.altitude_m)
    with tempfile.TemporaryDirectory() as d:
        write(Path(d) / "warm.rrd")  # Rerun's first recording in a process starts its threads
        t0 = time.perf_counter()
        write(Path(d) / "f.rrd")
        rrd = {"write_s": time.perf_counter() - t0, "bytes": (Path(d) / "f.rrd").stat().st_size,
               "rows": len(flight.frame)}
print(json.dumps({"us_per_step": best * 1e6, "rrd": rrd}))
"""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _ref_tree(ref: str) -> Path:
    tree = Path(f"/tmp/fwjsb-ref-{ref}")
    if not (tree / "fwjsb").is_dir():
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree), ref], check=True,
                       capture_output=True)
    return tree


def main() -> None:
    ref = sys.argv[sys.argv.index("--ref") + 1] if "--ref" in sys.argv else REF
    trees = {"before": _ref_tree(ref), "not streamed": ROOT, "streamed": ROOT}
    port = _free_port()
    with open(os.devnull, "w") as null:
        server = subprocess.Popen([sys.executable, "-m", "rerun", "--save", "/dev/null", "--port", str(port)],
                                  stdout=null, stderr=null, env={**os.environ, "RUST_LOG": "off"},
                                  start_new_session=True)
    try:
        time.sleep(2.0)
        per_step: dict[str, list[float]] = {case: [] for case in trees}
        rrd: dict[str, dict] = {}
        loads = []
        for r in range(ROUNDS):
            cases = list(trees)[r % 3:] + list(trees)[:r % 3]  # the order rotated
            for case in cases:
                loads.append(os.getloadavg()[0])
                out = subprocess.run([sys.executable, "-c", WORKER, str(trees[case]), case, str(port), str(FLIGHTS)],
                                     capture_output=True, text=True, check=True)
                got = json.loads(out.stdout.strip().splitlines()[-1])
                per_step[case].append(got["us_per_step"])
                if got["rrd"]:
                    rrd.setdefault(case, got["rrd"])
    finally:
        os.killpg(server.pid, signal.SIGTERM)
        server.wait()
    med = {case: statistics.median(v) for case, v in per_step.items()}
    lines = [f"guidance loop per step, paper-circle at 40 Hz (median of {ROUNDS} rounds, each the best of {FLIGHTS} "
             f"flights; load {min(loads):.1f}-{max(loads):.1f} on {os.cpu_count()} cores):",
             f"  before live streaming ({ref})   {med['before']:7.1f} us",
             f"  today, not streamed            {med['not streamed']:7.1f} us   "
             f"x{med['not streamed'] / med['before']:.3f} of before",
             f"  today, streamed (--speed max)  {med['streamed']:7.1f} us   "
             f"x{med['streamed'] / med['not streamed']:.3f} of not streamed",
             "flight.rrd of the same flight (after it, not in the loop):"]
    for case in ("before", "not streamed"):
        w = rrd[case]
        lines.append(f"  {case + ':':14} {w['write_s'] * 1e3:6.0f} ms, {w['bytes'] / w['rows']:5.0f} bytes a row "
                     f"({w['rows']:,} rows)")
    print("\n".join(lines))
    if "--readme" in sys.argv:
        sys.path.insert(0, str(ROOT))
        from fwjsb.outputs.markdown import replace_block

        replace_block(ROOT / "README.md", "live-viewer", "```\n" + "\n".join(lines) + "\n```")


if __name__ == "__main__":
    main()
