"""A per-process cache that forgets its oldest entries past a size.

The caches that save a worker repeated work (the trim of a condition, an airframe's figures at an airspeed) are keyed
by numbers a sweep may draw afresh for every flight: unbounded, they would grow with the flights a worker flies.
"""

from __future__ import annotations


class BoundedCache(dict):
    """A dict holding at most `size` entries: setting a new one past that drops the oldest set."""

    def __init__(self, size: int):
        super().__init__()
        self.size = size

    def __setitem__(self, key, value) -> None:
        super().__setitem__(key, value)
        if len(self) > self.size:
            del self[next(iter(self))]
