"""A sweep's rows on disk: written as they arrive, in memory that does not grow with the flights, claimed by one sweep.

- DIR/sweep.parts/part-NNNNNN.parquet: the rows that arrived since the last write, written every WRITE_EVERY_S (or
  every ROWS_PER_PART rows), each to a temporary name and then renamed, so that a part is whole or absent. A sweep
  killed outright (SIGKILL, a power cut) keeps every part written; `--resume` counts their rows as flown.
- DIR/sweep.parquet: when the sweep ends (complete, Ctrl-C, its scheduler lost, a full disk) the parts and any earlier
  sweep.parquet are merged into it, batch by batch (memory: one part or one row group at a time), under a temporary
  name renamed over the old file, and the parts are removed. Rows are in the order the flights finished (nearly
  the index order: flights are submitted by index); sort by `index`.
- DIR/sweep.lock: held (an advisory lock, released by the system when the process ends however it ends) while a sweep
  writes DIR. A second sweep into the same folder is refused at once instead of mixing its rows with the first's.

Columns differ between rows (a lost flight has no metrics, each law its own diagnostics): the merge takes the union
of the parts' columns, with a column's type promoted across parts (integers and floats to float, anything else
mixed to text) and absent values null.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np
import pandas as pd

from fwjsb.core.errors import InputError
from fwjsb.outputs.rundir import os_reason as _reason
from fwjsb.outputs.rundir import remove_quietly

WRITE_EVERY_S = 5.0  # a part at most this often: a sweep killed outright loses at most the last few seconds
ROWS_PER_PART = 5_000  # and at least this often on a fast cluster
PARTS = "sweep.parts"
RESULTS = "sweep.parquet"
LOCK = "sweep.lock"


class SweepWriteError(InputError):
    """A sweep's rows could not be written (a full disk, the folder removed): what was kept, and how to go on."""


class FolderClaim:
    """DIR claimed by this sweep: the lock file held until release(). Refused if another sweep holds it."""

    def __init__(self, folder: Path):
        self.folder = folder
        self._fd: int | None = None
        try:
            folder.mkdir(parents=True, exist_ok=True)
            fd = os.open(folder / LOCK, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as e:
            raise InputError("--out", f"cannot write {folder} ({e.strerror or e})") from None
        try:
            import fcntl
        except ImportError:  # not on POSIX: no lock (a second sweep into one folder is then the user's to avoid)
            self._fd = fd
            return
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            raise InputError("--out", f"{folder} is being written by another sweep; give another --out (or wait, "
                             "then --resume)") from None
        self._fd = fd

    def release(self) -> None:
        if self._fd is not None:
            os.close(self._fd)  # closing the descriptor releases the lock
            self._fd = None


def has_rows(folder: Path) -> bool:
    return (folder / RESULTS).exists() or any(_parts(folder))


def _parts(folder: Path) -> list[Path]:
    d = folder / PARTS
    return sorted(d.glob("part-*.parquet")) if d.is_dir() else []


def _sources(folder: Path) -> list[Path]:
    return ([folder / RESULTS] if (folder / RESULTS).exists() else []) + _parts(folder)


class RowWriter:
    """Rows in, parts out: add() buffers a row, writes a part when it is due; close() writes the rest and merges."""

    def __init__(self, folder: Path):
        self.folder = folder
        self.buffer: list[dict] = []
        self.written_at = time.monotonic()
        parts = _parts(folder)
        self.next_part = int(parts[-1].stem.split("-")[1]) + 1 if parts else 0
        self.rows_written = 0

    def add(self, row: dict) -> None:
        self.buffer.append(row)
        if len(self.buffer) >= ROWS_PER_PART or time.monotonic() - self.written_at > WRITE_EVERY_S:
            self.flush()

    def flush(self) -> None:
        self.written_at = time.monotonic()
        if not self.buffer:
            return
        part = self.folder / PARTS / f"part-{self.next_part:06d}.parquet"
        rows, self.buffer = self.buffer, []
        _write_atomically(pd.DataFrame(rows), part, len(rows), self.folder)
        self.next_part += 1
        self.rows_written += len(rows)


def _write_atomically(frame: pd.DataFrame, path: Path, n_rows: int, folder: Path) -> None:
    tmp = path.with_name(path.name + ".tmp")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        frame.to_parquet(tmp, index=False)
        os.replace(tmp, path)
    except OSError as e:
        remove_quietly(tmp)
        raise SweepWriteError(str(path), f"could not be written ({_reason(e)}); {n_rows} row(s) not kept, "
                              f"{_kept(folder)}") from None


def _kept(folder: Path) -> str:
    return f"the flights written before are kept in {folder}; free space, then the same command with --resume flies " \
        "the rest"


def _unreadable(source: Path, e: Exception) -> InputError:
    return InputError("--resume", f"{source} is not readable ({type(e).__name__}); it is left as it was (move it "
                      "away to fly its flights again)")


def _schema(source: Path):
    import pyarrow.parquet as pq

    try:
        return pq.read_schema(source)
    except Exception as e:  # noqa: BLE001 - pyarrow raises many kinds for a damaged file
        raise _unreadable(source, e) from None


def _batches(source: Path):
    import pyarrow.parquet as pq

    try:
        yield from pq.ParquetFile(source).iter_batches(batch_size=65_536)
    except Exception as e:  # noqa: BLE001 - a file whose footer reads but whose data does not
        raise _unreadable(source, e) from None


def merge(folder: Path, drop_lost: bool = False) -> None:
    """sweep.parquet := the earlier sweep.parquet + every part, batch by batch; then the parts are removed.
    drop_lost: without the rows of lost flights (--resume flies them again). A failure (a full disk, a damaged
    source) leaves the sources as they were and names what is kept, or what could not be read."""
    import pyarrow as pa
    import pyarrow.compute as pc
    import pyarrow.parquet as pq

    parts = _parts(folder)
    if not parts and not (drop_lost and _has_lost(folder / RESULTS)):
        return
    sources = _sources(folder)
    schema = _union_schema([_schema(p) for p in sources])
    target = folder / RESULTS
    tmp = target.with_name(target.name + ".tmp")
    try:
        with pq.ParquetWriter(tmp, schema) as writer:
            for source in sources:
                for batch in _batches(source):
                    table = pa.Table.from_batches([batch])
                    if drop_lost and "lost" in table.column_names:
                        table = table.filter(pc.invert(pc.fill_null(table.column("lost"), False)))
                    writer.write_table(_conform(table, schema))
        os.replace(tmp, target)
    except OSError as e:
        remove_quietly(tmp)
        raise SweepWriteError(str(target), f"could not be written ({_reason(e)}); the rows are kept in "
                              f"{folder / PARTS} and any earlier {RESULTS}; free space, then the same command with "
                              "--resume merges them") from None
    except InputError:  # a source not readable: named, and nothing replaced or removed
        remove_quietly(tmp)
        raise
    for part in parts:
        remove_quietly(part)
    try:
        (folder / PARTS).rmdir()
    except OSError:
        pass


def _has_lost(path: Path) -> bool:
    if not path.exists() or "lost" not in _schema(path).names:
        return False
    try:
        lost = pd.read_parquet(path, columns=["lost"])["lost"]
    except Exception as e:  # noqa: BLE001 - pyarrow raises many kinds for a damaged file
        raise _unreadable(path, e) from None
    return bool(lost.fillna(False).astype(bool).any())


def remove_leftovers(folder: Path) -> None:
    """Temporary files of a sweep killed while writing (a part, or the merge): never whole, so never read."""
    for tmp in [folder / f"{RESULTS}.tmp", *((folder / PARTS).glob("*.tmp") if (folder / PARTS).is_dir() else [])]:
        remove_quietly(tmp)


def _union_schema(schemas):
    import pyarrow as pa

    types: dict[str, list] = {}
    for schema in schemas:
        for field in schema:
            types.setdefault(field.name, []).append(field.type)
    return pa.schema([pa.field(name, _promote(kinds)) for name, kinds in types.items()])


def _promote(kinds: list):
    import pyarrow as pa

    known = [k for k in kinds if not pa.types.is_null(k)]
    if not known:
        return pa.null()
    if all(k == known[0] for k in known):
        return known[0]
    if all(pa.types.is_integer(k) or pa.types.is_floating(k) for k in known):
        return pa.float64()
    return pa.string()


def _conform(table, schema):
    """The table with every column of the schema, in its order and types (absent columns null)."""
    import pyarrow as pa
    import pyarrow.compute as pc

    columns = []
    for field in schema:
        if field.name not in table.column_names:
            columns.append(pa.nulls(len(table), field.type))
            continue
        column = table.column(field.name)
        if column.type != field.type and pa.types.is_string(field.type) and not pa.types.is_null(column.type):
            # mixed kinds promoted to text (a varied key given as 1 in one part and 'a' in another): each value's str
            column = pa.array([None if v is None else str(v) for v in column.to_pylist()], type=pa.string())
        elif column.type != field.type:
            column = pc.cast(column, field.type)  # null -> any, integer -> float
        columns.append(column)
    return pa.Table.from_arrays(columns, schema=schema)


def done_flights(folder: Path, size: int) -> np.ndarray:
    """Which of the plan's `size` flights have a row (lost ones do not: --resume flies them again). Reads only the
    index and lost columns of sweep.parquet and the parts, after checking they are a sweep's results of this size."""
    import pyarrow.parquet as pq

    done = np.zeros(size, dtype=bool)
    seen = np.zeros(size, dtype=bool)
    for source in _sources(folder):
        try:
            names = pq.read_schema(source).names
            frame = pd.read_parquet(source, columns=[c for c in ("index", "lost") if c in names])
        except Exception as e:  # noqa: BLE001 - pyarrow raises many kinds for a damaged file
            raise _unreadable(source, e) from None
        if "index" not in frame or "lost" not in frame or not pd.api.types.is_integer_dtype(frame["index"]):
            raise InputError("--resume", f"{source} is not a sweep's results (no integer index and lost columns)")
        index = frame["index"].to_numpy()
        if len(index) and not (((index >= 0) & (index < size)).all() and len(np.unique(index)) == len(index)
                               and not seen[index].any()):
            raise InputError("--resume", f"{source} has flight indices outside this plan's 0-{size - 1} or twice")
        seen[index] = True
        done[index[~frame["lost"].fillna(False).to_numpy(dtype=bool)]] = True
    return done


def read_rows(folder: Path, columns: list[str] | None = None) -> pd.DataFrame:
    """The sweep's rows (every part merged first), sorted by index; `columns`: only these (those present)."""
    path = folder / RESULTS
    if not path.exists():
        return pd.DataFrame()
    if columns is not None:
        names = set(_schema(path).names)
        columns = [c for c in dict.fromkeys(["index", *columns]) if c in names]
    try:
        frame = pd.read_parquet(path, columns=columns)
    except Exception as e:  # noqa: BLE001 - pyarrow raises many kinds for a damaged file
        raise _unreadable(path, e) from None
    return frame.sort_values("index", kind="stable").reset_index(drop=True) if "index" in frame else frame
