"""A flight on disk: DIR/timeseries.parquet, metrics.json, scenario.yaml (fully resolved), flight.rrd.

Everything is written into DIR.incomplete/ and renamed to DIR when complete, so a killed run leaves a
directory marked incomplete, never files that look finished. A run never overwrites another's directory.
"""

from __future__ import annotations

import json
import math
import os
import time
from pathlib import Path

from fwjsb.errors import InputError
from fwjsb.scenario import dump_scenario

INCOMPLETE_SUFFIX = ".incomplete"
PARQUET_ROW_GROUP = 65_536


def default_run_dir(base: Path, name: str, taken: set[Path] = frozenset()) -> Path:
    """runs/<name>-<timestamp>[-k]: new on disk and not among `taken` (the other runs of this command)."""
    stamp = time.strftime("%Y%m%d-%H%M%S")
    candidate = base / f"{name}-{stamp}"
    k = 1
    while (candidate in taken or candidate.exists()
           or candidate.with_name(candidate.name + INCOMPLETE_SUFFIX).exists()):
        k += 1
        candidate = base / f"{name}-{stamp}-{k}"
    return candidate


def refuse_existing(out: Path) -> None:
    if out.exists():
        raise InputError("--out", f"{out} exists; fwjsb never overwrites a run (choose a new directory)")


def claim_run_dir(out: Path) -> Path:
    """Create DIR.incomplete for a new run in DIR; refuse a DIR that exists."""
    refuse_existing(out)
    tmp = out.with_name(out.name + INCOMPLETE_SUFFIX)
    try:
        tmp.mkdir(parents=True, exist_ok=False)
    except FileExistsError:
        raise InputError("--out", f"{tmp} exists (another run is writing there, or one was killed)") from None
    except OSError as e:
        raise InputError("--out", f"cannot create {tmp}: {e.strerror}") from None
    return tmp


def _json_safe(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def start_run(out: Path, scenario) -> Path:
    """Claim DIR.incomplete before flying, with the resolved scenario in it: a run killed mid-flight
    leaves this directory, plainly marked incomplete."""
    tmp = claim_run_dir(out)
    (tmp / "scenario.yaml").write_text(dump_scenario(scenario))
    return tmp


def finish_run(flight, tmp: Path, out: Path, rrd: bool = True) -> Path:
    """Write the flight into DIR.incomplete, then rename it to DIR."""
    # Row groups of 64k rows: the writer holds one group's pages, not a long flight's whole file (~90 MB less for
    # a 1-hour flight recorded at 120 Hz). No dictionary encoding (float series barely repeat: it made the file
    # larger and the write 4x slower); zstd: a 10-minute flight 29 -> 20.5 MB, written in 70 ms instead of 250.
    flight.frame.to_parquet(tmp / "timeseries.parquet", index=False, row_group_size=PARQUET_ROW_GROUP,
                            compression="zstd", use_dictionary=False)
    metrics = {k: _json_safe(v) for k, v in flight.metrics.items()}
    (tmp / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    if rrd:
        from fwjsb.rerun_sink import write_rrd

        write_rrd(tmp / "flight.rrd", flight.scenario.name, flight.frame, flight.path.sample(),
                  flight.scenario.initial.altitude_m)
    os.replace(tmp, out)
    return out
