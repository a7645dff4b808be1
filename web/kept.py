"""A bounded, thread-safe least-recently-used store of computed values, one per app process.

Used for what is costly to make and never changes under its key: drawn SVG of a stored
analysis (``web.analysis.drawn``, keyed by the analysis' content) and a session's skeleton for
playback (``web.sessions.playback``, keyed by the file it is read from). ``functools.lru_cache``
does not fit: its keys are a function's arguments (a database session here), it cannot be told
a key built from content, and it counts no hits for the benchmark's notes.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Generic, TypeVar

V = TypeVar("V")


class Kept(Generic[V]):
    """At most ``max_items`` values, the least recently used dropped first."""

    def __init__(self, max_items: int) -> None:
        if max_items < 1:
            raise ValueError(f"max_items must be at least 1, got {max_items}")
        self.max_items = max_items
        self._items: OrderedDict[Hashable, V] = OrderedDict()
        self._lock = threading.Lock()
        #: Values made and found (for tests and the benchmark's notes).
        self.misses = 0
        self.hits = 0

    def get(self, key: Hashable, make: Callable[[], V]) -> V:
        """The value under ``key``, made by ``make()`` if it is not kept. ``make`` runs outside
        the lock (two threads may both make it at once; either result is the same), and an
        exception from it keeps nothing."""
        with self._lock:
            if key in self._items:
                self._items.move_to_end(key)
                self.hits += 1
                return self._items[key]
            self.misses += 1
        value = make()
        with self._lock:
            self._items[key] = value
            self._items.move_to_end(key)
            while len(self._items) > self.max_items:
                self._items.popitem(last=False)
        return value

    def clear(self) -> None:
        with self._lock:
            self._items.clear()

    def __len__(self) -> int:
        return len(self._items)
