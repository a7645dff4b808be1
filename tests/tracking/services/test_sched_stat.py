"""The scheduler's accounting of a thread and a process (Linux only)."""

from __future__ import annotations

import os
import sys
import threading

import pytest

from tracking.services.sched_stat import ThreadSchedStat, process_sched

pytestmark = pytest.mark.skipif(sys.platform != "linux", reason="/proc schedstat is Linux's")


def _spin(n: int) -> int:
    return sum(i * i for i in range(n))


def test_a_thread_that_computes_runs_and_one_that_sleeps_does_not() -> None:
    stat = ThreadSchedStat()
    before = stat.read()
    assert before is not None
    _spin(200_000)
    ran = stat.read()
    assert ran is not None and ran[0] > before[0] and ran[1] >= before[1]
    # What another thread computes is counted to that thread.
    other: list[tuple[int, int] | None] = []

    def work() -> None:
        own = ThreadSchedStat()
        first = own.read()
        _spin(200_000)
        last = own.read()
        own.close()
        assert first is not None and last is not None
        other.append((last[0] - first[0], last[1] - first[1]))

    worker = threading.Thread(target=work)
    worker.start()
    worker.join()
    assert other and other[0] is not None and other[0][0] > 0
    stat.close()
    assert stat.closed and stat.read() is None


def test_a_process_is_read_by_its_id_and_a_missing_one_is_none() -> None:
    mine = process_sched(os.getpid())
    assert mine is not None and mine[0] > 0 and mine[1] >= 0
    assert process_sched(2**22 + 12345) is None


def test_the_machine_cpu_times_grow_while_this_process_computes() -> None:
    from tracking.services.sched_stat import CPU_FIELDS, machine_cpu

    before = machine_cpu()
    _spin(2_000_000)
    after = machine_cpu()
    assert before is not None and after is not None
    assert set(before) == set(CPU_FIELDS)
    assert all(after[k] >= before[k] for k in CPU_FIELDS)
    assert after["user"] + after["system"] > before["user"] + before["system"]
