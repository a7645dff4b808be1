"""How long a thread ran and how long it waited for a CPU: its CPU clock, and the Linux
scheduler's own accounting of its waits (``/proc/thread-self/schedstat``,
``/proc/<pid>/schedstat``: ns on a CPU, ns runnable but waiting on a run queue, time slices).
A wait is added when it ends, so a thread reading its own figures has every wait so far;
its time on a CPU there is only brought up to date at scheduler events, so a thread's own
comes from its CPU clock (``time.thread_time_ns``) instead.

A step that takes longer in wall time than it ran on a CPU either waited for one (another
process had it: the machine's share of the tail) or blocked (the software's); these two
numbers tell which. Elsewhere than on Linux the figures are ``None``.
"""

from __future__ import annotations

import os
import time
from pathlib import Path


class ThreadSchedStat:
    """Reads the calling thread's scheduler figures; open it in the thread it measures."""

    def __init__(self) -> None:
        try:
            self._fd: int | None = os.open("/proc/thread-self/schedstat", os.O_RDONLY)
        except OSError:
            self._fd = None

    @property
    def closed(self) -> bool:
        return self._fd is None

    def read(self) -> tuple[int, int] | None:
        """``(ran_ns, waited_ns)`` so far: on a CPU, and runnable waiting for one."""
        if self._fd is None:
            return None
        try:
            waited = int(os.pread(self._fd, 64, 0).split()[1])
        except (OSError, ValueError, IndexError):
            return None
        return time.thread_time_ns(), waited

    def close(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None


def process_sched(pid: int) -> tuple[int, int] | None:
    """``(ran_ns, waited_ns)`` of process ``pid``'s main thread (``None``: not readable)."""
    try:
        ran, waited = Path(f"/proc/{pid}/schedstat").read_text().split()[:2]
    except (OSError, ValueError):
        return None
    return int(ran), int(waited)


#: The fields of ``/proc/stat``'s ``cpu`` line, in order (clock ticks over all CPUs).
CPU_FIELDS = ("user", "nice", "system", "idle", "iowait", "irq", "softirq", "steal")


def machine_cpu() -> dict[str, int] | None:
    """The machine's CPU time so far by kind (:data:`CPU_FIELDS`, clock ticks over all CPUs;
    ``None``: not readable)."""
    try:
        with open("/proc/stat", encoding="ascii") as f:
            fields = f.readline().split()
    except OSError:
        return None
    if len(fields) < len(CPU_FIELDS) + 1 or fields[0] != "cpu":
        return None
    return {k: int(v) for k, v in zip(CPU_FIELDS, fields[1:], strict=False)}
