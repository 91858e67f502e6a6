"""A flight on disk: DIR/timeseries.parquet, metrics.json, scenario.yaml (fully resolved), flight.rrd.

Everything is written into DIR.incomplete/ and renamed to DIR when complete, so a killed run leaves a
directory marked incomplete, never files that look finished. A run never overwrites another's directory.
When writing fails after the flight (a full disk, an I/O error, DIR taken meanwhile), what was written stays
where the error message says: DIR.incomplete (an output is missing) or DIR-2 (complete, DIR was taken).
"""

from __future__ import annotations

import json
import math
import os
import re
import time
from pathlib import Path

from fwjsb.core.errors import InputError
from fwjsb.scenario.loader import dump_scenario

INCOMPLETE_SUFFIX = ".incomplete"
PARQUET_ROW_GROUP = 65_536


class OutputError(InputError):
    """The run's outputs could not be written where asked (exit 2); the message says where the data is."""


def normalise_out(out: str | Path) -> Path:
    """An absolute --out with `..` and `.` resolved lexically (`nothere/..` is the current directory) and a
    usable last component."""
    text = os.fsdecode(out)
    if not text.strip():
        raise InputError("--out", "is empty")
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        raise InputError("--out", f"not valid UTF-8 ({text.encode('utf-8', 'backslashreplace').decode()}): the "
                         "parquet and Rerun writers need UTF-8 file names") from None
    path = Path(os.path.abspath(text))
    if path.name in ("", ".", "..") or path == path.parent:
        raise InputError("--out", f"{text!r} is not a directory name a run can take")
    if path.name.endswith(INCOMPLETE_SUFFIX):
        raise InputError("--out", f"must not end in '{INCOMPLETE_SUFFIX}' (fwjsb marks unfinished runs that way)")
    return path


def default_run_dir(base: Path, name: str, taken: set[Path] = frozenset()) -> Path:
    """runs/<name>-<timestamp>[-k]: new on disk and not among `taken` (the other runs of this command)."""
    stamp = time.strftime("%Y%m%d-%H%M%S")
    candidate = base / f"{name}-{stamp}"
    k = 1
    while candidate in taken or _taken(candidate):
        k += 1
        candidate = base / f"{name}-{stamp}-{k}"
    return candidate


def _taken(path: Path) -> bool:
    """A path is taken if anything is there (a dangling symlink too), or a run is writing there."""
    return os.path.lexists(path) or os.path.lexists(path.with_name(path.name + INCOMPLETE_SUFFIX))


def refuse_existing(out: Path) -> None:
    if os.path.lexists(out):
        what = "is a dangling symlink" if out.is_symlink() and not out.exists() else "exists"
        raise InputError("--out", f"{out} {what}; fwjsb never overwrites a run (choose a new directory)")
    tmp = out.with_name(out.name + INCOMPLETE_SUFFIX)
    if os.path.lexists(tmp):
        raise InputError("--out", f"{tmp} exists (another run is writing there, or one was killed)")
    parent = out.parent
    if os.path.lexists(parent) and not parent.is_dir():
        raise InputError("--out", f"{parent} is not a directory")


def claim_run_dir(out: Path) -> Path:
    """Create DIR.incomplete for a new run in DIR; refuse a DIR that exists."""
    refuse_existing(out)
    tmp = out.with_name(out.name + INCOMPLETE_SUFFIX)
    try:
        tmp.mkdir(parents=True, exist_ok=False)
    except FileExistsError:
        raise InputError("--out", f"{tmp} exists (another run is writing there, or one was killed)") from None
    except OSError as e:
        raise InputError("--out", f"cannot create {tmp}: {e.strerror or e}") from None
    return tmp


def _json_safe(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def start_run(out: Path, scenario) -> Path:
    """Claim DIR.incomplete before flying, with the resolved scenario in it: a run killed mid-flight
    leaves this directory, plainly marked incomplete."""
    tmp = claim_run_dir(out)
    try:
        (tmp / "scenario.yaml").write_text(dump_scenario(scenario))
    except OSError as e:
        raise OutputError("--out", f"cannot write {tmp / 'scenario.yaml'}: {e.strerror or e}") from None
    return tmp


def write_metrics(flight, folder: Path) -> None:
    metrics = {k: _json_safe(v) for k, v in flight.metrics.items()}
    (folder / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")


def write_series(frame, path: Path) -> None:
    """A flight's time series as parquet. Row groups of 64k rows: the writer holds one group's pages, not a long
    flight's whole file (~90 MB less for a 1-hour flight recorded at 120 Hz). No dictionary encoding (float series
    barely repeat: it made the file larger and the write 4x slower); zstd: a 10-minute flight 29 -> 20.5 MB, in 70 ms
    instead of 250."""
    frame.to_parquet(path, index=False, row_group_size=PARQUET_ROW_GROUP, compression="zstd", use_dictionary=False)


def finish_run(flight, tmp: Path, out: Path, rrd: bool = True) -> Path:
    """Write the flight into DIR.incomplete, smallest and most valuable first, then rename it to DIR.

    Returns where the complete run is. Raises OutputError naming where the data stayed if a write fails.
    """
    step = "metrics.json"
    try:
        if not tmp.is_dir():  # removed while flying: the flight is still in memory, so make it again
            tmp.mkdir(parents=True)
            (tmp / "scenario.yaml").write_text(dump_scenario(flight.scenario))
        write_metrics(flight, tmp)
        step = "timeseries.parquet"
        write_series(flight.frame, tmp / "timeseries.parquet")
        if rrd:
            step = "flight.rrd"
            from fwjsb.outputs.viewer.files import write_rrd

            write_rrd(tmp / "flight.rrd", flight)
    except OSError as e:  # disk full, I/O error, the directory removed under us
        if step != "metrics.json":
            remove_quietly(tmp / step)
        kept = [f for f in ("scenario.yaml", "metrics.json", "timeseries.parquet") if (tmp / f).is_file()]
        reason = os_reason(e)
        raise OutputError(str(tmp), f"could not write {step} ({reason}); kept there: "
                          f"{', '.join(kept) or 'nothing'}") from None
    return move_into_place(tmp, out)


def move_into_place(tmp: Path, out: Path) -> Path:
    """Rename DIR.incomplete to DIR; if DIR appeared meanwhile, to DIR-2, DIR-3, ... and say so."""
    target = out
    for k in range(2, 1000):
        if not os.path.lexists(target):
            try:
                os.rename(tmp, target)  # an empty directory made at DIR meanwhile would be replaced: checked above
                if target != out:
                    raise OutputError("--out", f"{out} was created by something else during the flight; the "
                                      f"complete run is in {target}")
                return target
            except OSError as e:
                if os.path.lexists(target):
                    pass  # taken between the check and the rename: try the next name
                else:
                    raise OutputError(str(tmp), f"complete, but could not be renamed to {target}: "
                                      f"{e.strerror or e}") from None
        target = out.with_name(f"{out.name}-{k}")
    raise OutputError(str(tmp), f"complete, but {out} and its alternatives are all taken")


def os_reason(e: OSError) -> str:
    """'No space left on device', also from pyarrow, whose OSError carries the errno only in its text."""
    found = re.search(r"\[errno (\d+)\]", str(e), re.I)
    if found:
        return os.strerror(int(found.group(1)))
    return e.strerror or " ".join(str(e).split())[:120]


def remove_quietly(path: Path) -> None:
    try:
        path.unlink()
    except OSError:
        pass
