"""`fwjsb compare`: every law on every scenario, on the same airframe, wind, turbulence seed and start.

    fwjsb compare scenarios/circle-r40-calm.yaml scenarios/line-offset-30m.yaml --laws flores,l1_tecs,npfg_tecs

A law other than the scenario file's own gets its own controller block (its defaults; the paper's law in its
practical mode, the one that flies the 6-DOF airplane), keeping every key of the file's block that defines the
airframe's loops (law_block: the guidance rate, the inner-loop placement, the bank loop's time constant, the attitude
controllers; every law's block has them); everything else in the scenario is shared. `--set` applies to every
flight after that. The table names the roll loop each flight flew. Writes, in DIR:
comparison.parquet and comparison.md (one row per scenario and law), <scenario>.png (the ground tracks and the
cross-track error against time, overlaid), flights/<scenario>/<law>.parquet (each time series) and comparison.rrd
(one Rerun recording, one entity tree per scenario and law, on one timeline).

Each flight's time series goes to disk as soon as it is flown (ComparisonWriter.add) and is dropped: what stays is its
metrics and the few columns of the overlay figure (StoredFlight), and the recording reads each series back, one at a
time, at the end. A comparison's memory is one flight's, however many it flies (3 laws of 2-hour flights: 1,010 MB
while every flight was held, 539 MB now, one flight 422 MB; benchmarks/compare_memory.py).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import pandas as pd

from fwjsb.core.errors import InputError

TABLE = (  # metric, column heading, digits
    ("cross_track_rms_m", "cross-track RMS (m)", 3), ("cross_track_max_m", "cross-track max (m)", 3),
    ("settling_time_s", "settling (s)", 3), ("airspeed_rms_mps", "airspeed RMS (m/s)", 3),
    ("altitude_rms_m", "altitude RMS (m)", 3), ("bank_saturation_fraction", "bank limit", 2),
    ("throttle_variation_per_s", "throttle TV (1/s)", 3), ("aileron_variation_per_s", "aileron TV (1/s)", 3),
    ("bank_weave_deg", "bank weave (deg)", 2), ("cross_track_weave_m", "cross-track weave (m)", 3),
    ("energy_wh", "energy (Wh)", 3), ("path_speed_mps", "path speed (m/s)", 3),
)


def law_block(law: str, own) -> dict:
    """The controller block a law flies with when the scenario file names another law: the law's defaults, and every
    key of the file's block that defines the airframe's loops (fwjsb.control.law.LOOP_KEYS: guidance_rate_hz,
    inner_loops, roll_time_constant_s, attitude), so that every law flies the file's loops. Every law's block has them:
    fwjsb.control.registry.register takes only LawSpec subclasses."""
    from fwjsb.control.law import LOOP_KEYS

    block: dict = {"law": law}
    if law == "flores":
        block["mode"] = "practical"
    block.update({key: getattr(own, key) for key in LOOP_KEYS if getattr(own, key) is not None})
    return block


def roll_loop(sc) -> str:
    """The roll loop a flight flew, for the table: an autopilot's attitude controllers with their roll time constant
    ("ardupilot 0.5 s", "px4 0.4 s": controller.attitude, RLL2SRV_TCONST / FW_R_TC), or fwjsb's bank loop with the
    first-order time constant it was designed for (controller.roll_time_constant_s: "0.5 s") or its own loop's
    equivalent one ("0.32 s (fwjsb)", fwjsb/inner/design.py); 'none' on a plant without inner loops."""
    from fwjsb.inner.attitude import FWJSB, family_name, roll_time_constant_s
    from fwjsb.plants.factory import PLANTS

    if not PLANTS[sc.plant].has_inner_loops:
        return "none"
    ctl = sc.controller
    family = family_name(ctl.attitude)
    if family != FWJSB:
        return f"{family} {roll_time_constant_s(family, ctl.roll_time_constant_s):g} s"
    if ctl.roll_time_constant_s is None:
        return f"{roll_time_constant_s(None, None):.2f} s (fwjsb)"
    return f"{ctl.roll_time_constant_s:g} s"


def _load_for(path, law: str, overrides: list[str]):
    from fwjsb.scenario.loader import load_scenario

    own = load_scenario(path, [o for o in overrides if not o.startswith("controller.")])
    if own.controller.law == law:
        return load_scenario(path, overrides)
    try:
        block = f"controller={json.dumps(law_block(law, own.controller))}"
        return load_scenario(path, [block, *overrides])
    except InputError as e:
        where = e.where.replace("--set controller", "controller")  # the block compare set, not the user's --set
        raise InputError(f"--laws {law}", f"{where}: {e.what}") from None


def scenario_for(path, law: str, overrides: list[str]):
    """The scenario flown by `law`: its own controller block when the file names another law. A `--set` under
    controller. goes to the laws whose block has that key (controller.gains.l1_period_s to l1_tecs only); one of the
    loops' keys (fwjsb.control.law.LOOP_KEYS) is in every law's block, so it goes to every law."""
    from fwjsb.control.registry import LAWS, load_entry_points

    load_entry_points()
    if law not in LAWS:
        raise InputError("--laws", f"unknown law {law!r:.40} (registered: {', '.join(LAWS)})")
    for o in overrides:
        key = o.split("=", 1)[0].strip()
        if key in ("controller", "controller.law"):
            raise InputError(f"--set {key}", "compare chooses each flight's law (--laws); set a law's own keys "
                             "instead, e.g. controller.gains.l1_period_s=5")
    plain = [o for o in overrides if not o.startswith("controller.")]
    mine = []
    for o in (o for o in overrides if o.startswith("controller.")):
        try:
            _load_for(path, law, [*plain, o])
            mine.append(o)
        except InputError as e:
            if "unknown key" not in e.what:
                raise
    return _load_for(path, law, [*plain, *mine]), mine


def parse_laws(text: str) -> list[str]:
    from fwjsb.control.registry import LAWS, load_entry_points

    load_entry_points()
    laws = [w.strip() for w in text.split(",")]
    if not any(laws):
        raise InputError("--laws", "name at least one law")
    if not all(laws):
        raise InputError("--laws", f"an empty name in {text!r:.60}")
    for law in laws:
        if law not in LAWS:
            raise InputError("--laws", f"unknown law {law!r:.40} (registered: {', '.join(LAWS)})")
    if len(set(laws)) < len(laws):
        raise InputError("--laws", f"{next(w for w in laws if laws.count(w) > 1)} is named twice")
    return laws


def plan_flights(paths: list, laws: list[str], overrides: list[str]) -> list[tuple[object, str, object]]:
    """(scenario file, law, scenario) for every pair, all validated before any flies."""
    plan, used = [], set()
    for p in paths:
        for law in laws:
            sc, mine = scenario_for(p, law, overrides)
            used.update(mine)
            plan.append((p, law, sc))
    unused = [o for o in overrides if o.startswith("controller.") and o not in used]
    if unused:
        raise InputError(f"--set {unused[0].split('=', 1)[0]}", f"no law of {', '.join(laws)} has this key")
    names = [(sc.name, law) for _, law, sc in plan]
    if len(set(names)) < len(names):
        dup = next(n for n in names if names.count(n) > 1)[0]
        raise InputError("SCENARIO", f"two scenarios are named {dup} (their rows would mix)")
    return plan


def fly_all(paths: list, laws: list[str], overrides: list[str], fly: Callable | None = None,
            should_stop: Callable | None = None, plan: list | None = None,
            keep: Callable | None = None) -> list[tuple[object, str, object]]:
    """(scenario file, law, flight) for every pair, in order; stops early (what was flown kept) on should_stop.
    plan: plan_flights' result, when the caller has it already. keep(file, law, flight): what to hold of each flight
    instead of the flight (ComparisonWriter.add writes it and holds a StoredFlight)."""
    from fwjsb.flight.loop import run

    fly = fly or run
    flown = []
    for p, law, sc in plan if plan is not None else plan_flights(paths, laws, overrides):
        if should_stop is not None and should_stop():
            break
        flight = fly(sc)
        flown.append((p, law, keep(p, law, flight) if keep is not None else flight))
        del flight  # only what keep returned stays
    return flown


OVERLAY_COLUMNS = ("t_s", "x_m", "y_m", "h_m", "cross_track_m")  # read by the overlay figure and the recording


@dataclass(frozen=True)
class StoredFlight:
    """A flown flight whose time series is on disk: its frame holds only OVERLAY_COLUMNS; pieces() and load() read
    the rest."""

    flight: object  # the Flight, its frame cut to OVERLAY_COLUMNS
    parquet: Path
    columns: tuple[str, ...]  # of the whole series
    rows: int

    scenario = property(lambda self: self.flight.scenario)
    frame = property(lambda self: self.flight.frame)
    metrics = property(lambda self: self.flight.metrics)
    status = property(lambda self: self.flight.status)
    fault = property(lambda self: self.flight.fault)
    path = property(lambda self: self.flight.path)
    airspeed_ref_mps = property(lambda self: self.flight.airspeed_ref_mps)

    def pieces(self, rows: int):
        """The whole series again, `rows` rows at a time ({column: array}), read from its parquet a batch at a time:
        the recording logs a 2-hour flight without holding it (a frame read back whole took 300 MB)."""
        import pyarrow.parquet as pq

        with pq.ParquetFile(self.parquet) as file:
            for batch in file.iter_batches(batch_size=rows):
                yield {name: batch.column(i).to_numpy(zero_copy_only=False)  # a missing value (NaN) comes back NaN
                       for i, name in enumerate(batch.schema.names)}

    def load(self):
        """The Flight with its whole time series."""
        return replace(self.flight, frame=pd.read_parquet(self.parquet))


class ComparisonWriter:
    """Writes a comparison into `out` a flight at a time (add), then its table, figures and recording (finish)."""

    def __init__(self, out: Path):
        self.out = out
        out.mkdir(parents=True, exist_ok=True)
        self.flights: list[tuple[object, str, StoredFlight]] = []

    def add(self, path, law: str, flight) -> StoredFlight:
        from fwjsb.outputs.rundir import write_series

        folder = self.out / "flights" / flight.scenario.name
        folder.mkdir(parents=True, exist_ok=True)
        file = folder / f"{law}.parquet"
        write_series(flight.frame, file)  # as a run folder's timeseries.parquet: a row group at a time
        stored = StoredFlight(replace(flight, frame=flight.frame[list(OVERLAY_COLUMNS)].copy()), file,
                              tuple(flight.frame.columns), len(flight.frame))
        self.flights.append((path, law, stored))
        return stored

    def finish(self, rrd: bool = True) -> list[Path]:
        """The table, the overlays and (rrd) comparison.rrd of the flights added; returns every file written."""
        out, flights = self.out, self.flights
        df = table(flights)
        written = [out / "comparison.parquet", out / "comparison.md"]
        df.to_parquet(written[0], index=False)
        written[1].write_text(markdown(df) + "\n")
        by_scenario: dict[str, list] = {}
        for item in flights:
            by_scenario.setdefault(item[2].scenario.name, []).append(item)
        for name, items in by_scenario.items():
            overlay_png(out / f"{name}.png", items)
            written.append(out / f"{name}.png")
            written += [stored.parquet for _, _, stored in items]
        if rrd and flights:
            from fwjsb.outputs.viewer.files import write_comparison_rrd

            write_comparison_rrd(out / "comparison.rrd", [(law, stored) for _, law, stored in flights])
            written.append(out / "comparison.rrd")
        return written


def table(flights) -> pd.DataFrame:
    rows = []
    for _, law, flight in flights:
        m = flight.metrics
        rows.append({"scenario": flight.scenario.name, "law": law, "label": flight.scenario.controller.label,
                     "roll_loop": roll_loop(flight.scenario),
                     **{k: m.get(k, math.nan) for k, _, _ in TABLE}, "status": flight.status,
                     "wind_speed_mps": m["wind_speed_mps"], "airspeed_ref_mps": m["airspeed_ref_mps"],
                     "fault": m["fault"], "sim_time_s": m["sim_time_s"]})
    return pd.DataFrame(rows)


def fault_name(value) -> str | None:
    """A table's fault cell as the fault's name, None when the flight had none (pandas 3 holds a missing value in a
    text column as NaN, older pandas as None)."""
    return value if isinstance(value, str) and value not in ("", "none") else None


def _cell(value, digits: int) -> str:
    if isinstance(value, float) and math.isnan(value):
        return "-"
    return f"{value:.{digits}g}" if isinstance(value, float) else str(value)


def markdown(df: pd.DataFrame) -> str:
    head = "| scenario | law | roll loop | " + " | ".join(h for _, h, _ in TABLE) + " | fault |"
    rule = "|---|---|---|" + "---:|" * len(TABLE) + "---|"
    lines = [head, rule]
    for row in df.itertuples(index=False):
        cells = [_cell(getattr(row, k), d) for k, _, d in TABLE]
        fault = fault_name(row.fault) or "none"
        lines.append(f"| {row.scenario} | {row.label} | {row.roll_loop} | " + " | ".join(cells) + f" | {fault} |")
    return "\n".join(lines)


def overlay_png(path: Path, scenario_flights) -> None:
    """The ground tracks over the desired path, and the cross-track error against time, one line per law."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (top, err) = plt.subplots(1, 2, figsize=(11, 4.5), gridspec_kw={"width_ratios": [1, 1.4]})
    desired = scenario_flights[0][2].path.sample(800)
    top.plot(desired[:, 1], desired[:, 0], "k--", lw=1, alpha=0.6, label="desired")
    for _, law, flight in scenario_flights:
        df = flight.frame
        top.plot(df["y_m"], df["x_m"], lw=1, label=law)
        err.plot(df["t_s"], df["cross_track_m"], lw=1, label=law)
    top.set_xlabel("y east (m)")
    top.set_ylabel("x north (m)")
    top.set_aspect("equal", adjustable="datalim")
    err.set_xlabel("t (s)")
    err.set_ylabel("cross-track (m, > 0 right of the path)")
    for ax in (top, err):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(scenario_flights[0][2].scenario.name)
    fig.tight_layout()
    try:
        fig.savefig(path, dpi=100)
    finally:
        plt.close(fig)


def write(out: Path, flights, rrd: bool = True) -> list[Path]:
    """Write flights already flown (and held) into out (a directory: made if missing); returns the files written.
    `fwjsb compare` writes as it flies instead (fly_all's keep=ComparisonWriter(out).add)."""
    writer = ComparisonWriter(out)
    for path, law, flight in flights:
        writer.add(path, law, flight)
    return writer.finish(rrd)
