"""Trims found by the trim twin, kept on disk so that a fresh process's first flight does not trim again (~40 ms).

A trim is a pure function of the airplane JSBSim flies (its XML and engine files, byte for byte), the time step, the
geographic origin, the initial state and the uncertainty, of JSBSim itself and of fwjsb's code that trims: the key is a
digest of all of them, so an edited aircraft file or trim procedure, another JSBSim or another condition is a miss,
never a stale hit. A file holds the twin's
TrimResult, the controls it left and its bank: what JSBSimPlant._trim_with_twin copies onto the airplane. The floats
are written with repr() and read back bit for bit, so a flight from a cached trim is the flight from a fresh one
(tests/test_trim_cache.py).

Where: $FWJSB_CACHE_DIR, else $XDG_CACHE_HOME/fwjsb, else ~/.cache/fwjsb; FWJSB_CACHE_DIR=off keeps nothing on disk.
A file that cannot be read or written is a miss, with no message: the trim is found again, as without a cache.
"""

from __future__ import annotations

import hashlib
import json
import os
import stat
import tempfile
from functools import lru_cache
from pathlib import Path

import jsbsim

FORMAT = 1  # bump when what a file holds changes
# how a trim is found: the plant's trim and spin-up, the initial conditions, the variants. An edit to any of them is a
# new key, so a changed procedure never meets a trim of the old one.
_CODE = tuple(Path(__file__).parent.parent.parent / part for part in (
    "plants/jsbsim/plant.py", "plants/jsbsim/adapter.py", "airframe/variants.py", "airframe/uncertainty_xml.py"))


@lru_cache(maxsize=1)
def _code() -> str:
    h = hashlib.sha256()
    for path in _CODE:
        h.update(path.read_bytes())
    return h.hexdigest()


MAX_BYTES = 65_536  # a trim's file is ~1 kB: anything larger is not one this code wrote


def cache_dir() -> Path | None:
    """Where the trims are, None for nowhere (off, or no home to put them in)."""
    setting = os.environ.get("FWJSB_CACHE_DIR")
    if setting == "off":
        return None
    if setting:
        return Path(setting) / "trims"
    try:
        base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    except RuntimeError:  # no $HOME and no password entry (a container's anonymous user): no cache
        return None
    return Path(base) / "fwjsb" / "trims"


def key(aircraft_digest: str, *condition) -> str:
    """The file name of a trim: the aircraft's files, JSBSim's version, fwjsb's trim code, the format and the
    condition's numbers."""
    text = repr((FORMAT, jsbsim.__version__, _code(), aircraft_digest, condition))
    return hashlib.sha256(text.encode()).hexdigest()[:40]


def load(name: str) -> dict | None:
    """The entry saved under `name`, or None: no file, or one that is not a small regular file of JSON (a FIFO
    would block the read, a deeply nested array would exhaust the parser)."""
    folder = cache_dir()
    if folder is None:
        return None
    try:
        path = folder / f"{name}.json"
        info = path.stat()
        if not stat.S_ISREG(info.st_mode) or info.st_size > MAX_BYTES:
            return None
        return json.loads(path.read_text())
    except (OSError, ValueError, RecursionError):
        return None


def save(name: str, entry: dict) -> None:
    """Written whole or not at all (a temporary file renamed over the name): a reader never sees half a trim."""
    folder = cache_dir()
    if folder is None:
        return
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile("w", dir=folder, suffix=".tmp", delete=False) as f:
            json.dump(entry, f)
        os.replace(f.name, folder / f"{name}.json")
    except OSError:
        try:
            os.unlink(f.name)
        except (OSError, NameError):
            pass
