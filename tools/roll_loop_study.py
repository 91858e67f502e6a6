"""How much of each law's result belongs to fwjsb's fast roll loop: the library flown on three attitude loops.

    python -m tools.roll_loop_study           # fly it (~10 min) and print the tables
    python -m tools.roll_loop_study --write   # and rewrite docs/laws.md's "roll-loop" block

Every law's bank and pitch commands go by default into fwjsb's loops (fwjsb/inner/design.py), whose bank response
is close to a first order of 0.32 s. The autopilots' own attitude controllers are slower: ArduPlane's
AP_RollController has the time constant RLL2SRV_TCONST (default 0.5 s), PX4's fw_att_control FW_R_TC (0.4 s).
controller.attitude flies those controllers themselves (fwjsb/inner/ardupilot_attitude.py, px4_attitude.py), for
every law of a comparison.

Two tables: (1) the baselines' retune search (tools/retune_baselines.py: the guidance period on the calm R = 40 m
circle) rerun on each loop, so that it says which period belongs to which loop; (2) the scenario library (the paper's
law's 6-DOF files, as tools/compare_library.py flies it) by every law on each loop, the baselines with fwjsb's
retuned periods and with the periods the search chose on that loop; cross-track RMS after each file's settling
window (the printed law's two files left out: their elevator takes the paper's torque, which no autopilot's pitch
controller does). The retuned constants in fwjsb/control/baselines.py are the ones for fwjsb's loop. The paper's law
keeps its gains on every loop (its tuning is another study).
"""

from __future__ import annotations

import math
import statistics
import sys
from pathlib import Path

from fwjsb.outputs.markdown import replace_block
from fwjsb.scenario.loader import load_scenario
from fwjsb.studies.compare import fly_all
from tools.compare_library import GROUPS, LAWS, group, library_files, ranking
from tools.retune_baselines import GRID, search

DOC = Path(__file__).resolve().parents[1] / "docs" / "laws.md"
# (the controller keys of the loop, its name): fwjsb's, then the autopilots' own attitude controllers
LOOPS = (({}, "fwjsb's loop (0.32 s)"), ({"attitude": "px4"}, "PX4's attitude controllers (FW_R_TC 0.4 s)"),
         ({"attitude": "ardupilot"}, "ArduPlane's attitude controllers (RLL2SRV_TCONST 0.5 s)"))
SHORT = ("fwjsb's loop", "PX4's controllers", "ArduPlane's controllers")  # the same loops, in the README's sentence
README = DOC.parents[1] / "README.md"


def _set(loop: dict, periods: dict[str, float] | None = None) -> list[str]:
    return ([f"controller.{key}={value}" for key, value in loop.items()]
            + [f"controller.gains.{GRID[law][0]}={period}" for law, period in (periods or {}).items()])


def _cell(x: float) -> str:
    return "fault" if x == math.inf else f"{x:.3g}"


def retunes() -> dict[str, dict[str, tuple[float, float, dict]]]:
    """loop name -> law -> (lowest-RMS period, chosen period, the chosen period's metrics)."""
    out = {}
    for loop, name in LOOPS:
        out[name] = {}
        for law in GRID:
            best, chosen, flights = search(law, loop)
            out[name][law] = (best, chosen, dict(flights)[chosen])
    return out


def columns(found) -> list[tuple[str, list[str]]]:
    """(heading, overrides): fwjsb's loop with its retuned periods, then each slower loop with the same periods and
    with the periods the search chose on it."""
    cols = [(LOOPS[0][1], [])]
    for loop, name in LOOPS[1:]:
        own = {law: found[name][law][1] for law in GRID}
        cols += [(f"{name}, fwjsb's periods", _set(loop)),
                 (f"{name}, its periods ({', '.join(f'{p:g}' for p in own.values())} s)", _set(loop, own))]
    return cols


def study_files() -> list:
    """The library but the printed law's files: its paper mode drives the elevator with the paper's torque
    (elevator: tau), which an autopilot's pitch controller does not take."""
    return [p for p in library_files() if getattr(load_scenario(p).controller, "mode", None) != "paper"]


def library_flights(cols) -> dict[tuple[str, str], list[dict]]:
    """(scenario, law) -> the flight's metrics in each column."""
    files = study_files()
    rows: dict[tuple[str, str], list[dict]] = {}
    for _, overrides in cols:
        for _, law, flight in fly_all(files, LAWS, overrides):
            rows.setdefault((flight.scenario.name, law), []).append(flight.metrics)
    return rows


def library_rows(flights) -> dict[tuple[str, str], list[float]]:
    """(scenario, law) -> cross-track RMS in each column (inf: a fault)."""
    return {key: [math.inf if m["fault"] is not None else m["cross_track_rms_m"] for m in ms]
            for key, ms in flights.items()}


def winners_by_loop(cols, flights) -> tuple[str, str]:
    """Which law wins each kind of flight on each loop, by compare_library's ranking (best or within 15 %), and
    whether the winner holds across the loops. The slower loops are read in their "its periods" columns: each
    baseline with the guidance period the retune search chose on that loop (the fair reading of a slower loop).
    Returns the table and the README's sentence."""
    kinds = {sc.name: group(sc) for sc in map(load_scenario, study_files())}
    fair = [0] + [i for i, (head, _) in enumerate(cols) if "its periods" in head]
    tallies = []  # per fair column: kind -> law -> count of files it wins or ties
    for i in fair:
        tally: dict[str, dict[str, int]] = {}
        for name, kind in kinds.items():
            rows = {law: flights[(name, law)][i] for law in LAWS if (name, law) in flights}
            for law in ranking(rows)[1]:
                tally.setdefault(kind, dict.fromkeys(LAWS, 0))[law] += 1
        tallies.append(tally)
    lines = ["| kind of flight (files) | " + " | ".join(cols[i][0] for i in fair) + " | winner |",
             "|---|" + "---|" * len(fair) + "---|"]
    said = []
    for kind in (k for k in GROUPS if k in kinds.values()):
        n = sum(1 for k in kinds.values() if k == kind)
        tops = []
        cells = []
        for tally in tallies:
            counts = tally.get(kind, {})
            best = max(counts.values(), default=0)
            top = sorted(law for law, c in counts.items() if c == best and c > 0)
            tops.append(tuple(top))
            cells.append(", ".join(f"{law} {c}" for law, c in sorted(counts.items(), key=lambda kv: -kv[1]) if c)
                         or "-")
        kept = sorted(set.intersection(*map(set, tops)))  # best (or tied for best) on every loop
        held = f"{' and '.join(kept)} on every loop" if kept else "depends on the loop"
        lines.append(f"| {kind} ({n}) | " + " | ".join(cells) + f" | {held} |")
        said.append(f"{kind} ({n}): " + (held if kept else "depends on the loop (" + ", ".join(
            f"{' and '.join(top) or 'none'} on {loop}" for top, loop in zip(tops, SHORT, strict=True)) + ")"))
    sentence = ("Who wins each kind of flight (best or tied within 15 %, the tally's rule) on fwjsb's loop and on "
                "the autopilots' own attitude controllers, each baseline with the guidance period chosen on that "
                "loop (`python -m tools.roll_loop_study`): " + "; ".join(said) + ".")
    return "\n".join(lines), sentence


def library_table(cols, rows) -> str:
    out = ["| scenario | law | " + " | ".join(h for h, _ in cols) + " |", "|---|---|" + "---:|" * len(cols)]
    out += [f"| {sc} | {law} | " + " | ".join(_cell(x) for x in rms) + " |" for (sc, law), rms in rows.items()]
    out += ["", "Median ratio of each law's cross-track RMS to its RMS on fwjsb's loop, over the files it flies "
            "without a fault in every column:", "", "| law | " + " | ".join(h for h, _ in cols[1:]) + " |",
            "|---|" + "---:|" * (len(cols) - 1)]
    for law in LAWS:
        ok = [rms for (_, lw), rms in rows.items() if lw == law and all(math.isfinite(x) for x in rms) and rms[0] > 0]
        ratios = [f"{statistics.median(r[i] / r[0] for r in ok):.2f}" if ok else "-" for i in range(1, len(cols))]
        out.append(f"| {law} | " + " | ".join(ratios) + " |")
    return "\n".join(out)


def retune_table(found) -> str:
    out = ["| law | roll loop | lowest-RMS period (s) | chosen (s) | RMS at the chosen (m) | bank limit hit |",
           "|---|---|---:|---:|---:|---:|"]
    for law in GRID:
        for _, name in LOOPS:
            best, chosen, m = found[name][law]
            out.append(f"| {law} | {name} | {best:g} | {chosen:g} | {m['cross_track_rms_m']:.3f} | "
                       f"{m['bank_saturation_fraction']:.3f} |")
    return "\n".join(out)


def main(argv: list[str]) -> None:
    found = retunes()
    cols = columns(found)
    flights = library_flights(cols)
    winners, sentence = winners_by_loop(cols, flights)
    text = (retune_table(found) + "\n\nThe library on each loop (cross-track RMS, m):\n\n"
            + library_table(cols, library_rows(flights))
            + "\n\nWho wins each kind of flight on each loop (files won or tied within 15 %, as the README's "
            "tally counts them; the slower loops with the periods chosen on them):\n\n" + winners)
    print(text + "\n\n" + sentence)
    if "--write" in argv:
        for doc, block, body in ((DOC, "roll-loop", text), (README, "roll-loop-verdict", sentence)):
            print(("updated " if replace_block(doc, block, body) else "unchanged ") + str(doc))


if __name__ == "__main__":
    main(sys.argv[1:])
