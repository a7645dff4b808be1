"""When the fusion service fuses: as soon as every live camera has a frame after the instant,
or at the interpolation delay's deadline; on a grid that follows the cameras' phases."""

from __future__ import annotations

import pytest

from tracking.services.pacing import FusionPacer

P = 33_333_333  # one Kinect v2 period, ns
MS = 1_000_000
T0 = 1_000 * P  # a grid-aligned start


def feed(pacer: FusionPacer, stamps: dict[str, int]) -> None:
    for sid, t in stamps.items():
        pacer.observe(sid, t)


def test_in_phase_cameras_are_fused_when_the_last_frame_arrives() -> None:
    pacer = FusionPacer(P, P)
    feed(pacer, {"a": T0, "b": T0, "c": T0})
    t, _ = pacer.due(T0 + 3 * MS)
    assert t is not None
    pacer.fused(t)
    # The next capture of two of three cameras: not due yet, wake at the deadline.
    feed(pacer, {"a": T0 + P, "b": T0 + P})
    t2, wake = pacer.due(T0 + P + 3 * MS)
    assert t2 is None and wake == t + P + P
    # The third camera's frame: due at once, 2 ms (the margin) before the capture instant.
    pacer.observe("c", T0 + P)
    t3, _ = pacer.due(T0 + P + 4 * MS)
    assert t3 == T0 + P - 2 * MS == t + P
    pacer.fused(t3)
    assert pacer.due(T0 + P + 5 * MS)[0] is None  # fused once only
    assert pacer.when_ready == 2 and pacer.at_deadline == 0


def test_the_grid_sits_after_the_widest_gap_between_phases() -> None:
    # Phases 0, 5, 10 and 25 ms: the widest gap (15 ms) runs from 10 to 25 ms.
    pacer = FusionPacer(P, P)
    feed(pacer, {"a": T0, "b": T0 + 5 * MS, "c": T0 + 10 * MS, "d": T0 + 25 * MS - P})
    pacer.due(T0 + 11 * MS)
    assert pacer.phase_ns == (T0 + 23 * MS) % P
    # An instant just before d's capture is ready when c's frame after it arrives, ~10 ms
    # after the instant; an instant just before a's capture would wait 33 - 8 ms for d.
    t, _ = pacer.due(T0 + 11 * MS)
    assert t == T0 + 23 * MS - P


def test_a_late_camera_is_waited_for_until_the_delay_has_passed() -> None:
    pacer = FusionPacer(P, P)
    feed(pacer, {"a": T0, "b": T0})
    t, _ = pacer.due(T0 + MS)
    assert t is not None
    pacer.fused(t)
    pacer.observe("a", T0 + P)  # b's frame is late (dropped)
    nothing, wake = pacer.due(T0 + P + MS)
    assert nothing is None and wake == t + P + P
    late, _ = pacer.due(wake)  # the deadline passed: fuse without b's frame after it
    assert late == t + P
    assert pacer.at_deadline == 1


def warm(pacer: FusionPacer, lags_ms: dict[str, float], frames: int = 30) -> int:
    """``frames`` in-phase frames of each camera, each arriving ``lags_ms`` after capture;
    the newest instant is fused. Returns the newest capture instant."""
    for k in range(frames):
        for sid, lag in lags_ms.items():
            pacer.observe(sid, T0 + k * P, T0 + k * P + int(lag * MS))
    newest = T0 + (frames - 1) * P
    t, _ = pacer.due(newest + int(max(lags_ms.values()) * MS))
    assert t is not None
    pacer.fused(t)
    return newest


def test_a_dropped_frame_is_not_waited_for_beyond_its_cameras_own_lag() -> None:
    pacer = FusionPacer(P, P)
    newest = warm(pacer, {"a": 1.0, "b": 1.0})
    assert pacer.grace_ns("b") == 4 * MS  # 1 ms lag + 2 ms margin, at least 4 ms (jitter)
    pacer.observe("a", newest + P, newest + P + MS)  # b's frame is dropped
    nothing, wake = pacer.due(newest + P + MS)
    # Woken when b's frame is overdue by its grace, not at the deadline (a period later).
    assert nothing is None and wake == newest + P + 4 * MS
    t, _ = pacer.due(wake)
    assert t == newest + P - 2 * MS
    assert (pacer.when_ready, pacer.when_missing, pacer.at_deadline) == (1, 1, 0)


def test_a_camera_that_is_always_slow_is_waited_for_as_long_as_it_takes() -> None:
    pacer = FusionPacer(P, P)
    newest = warm(pacer, {"a": 1.0, "slow": 12.0})
    assert pacer.grace_ns("slow") == 14 * MS
    pacer.observe("a", newest + P, newest + P + MS)
    assert pacer.due(newest + P + 13 * MS)[0] is None  # its frame is usually this late
    pacer.observe("slow", newest + P, newest + P + 13 * MS)
    t, _ = pacer.due(newest + P + 13 * MS)
    assert t == newest + P - 2 * MS and pacer.when_missing == 0


def test_one_late_frame_in_the_last_seconds_makes_a_camera_waited_for_as_long() -> None:
    pacer = FusionPacer(P, P)
    lags = {"a": 1.0}
    newest = warm(pacer, lags, frames=29)
    pacer.observe("a", newest + P, newest + P + 9 * MS)  # the 30th frame: 9 ms late
    assert pacer.grace_ns("a") == 11 * MS


def test_a_camera_without_known_lags_is_waited_for_until_the_deadline() -> None:
    pacer = FusionPacer(P, P)
    assert pacer.grace_ns("new") == P
    pacer.observe("new", T0, T0 + MS)
    assert pacer.grace_ns("new") == P  # one lag says nothing yet


def test_a_dead_camera_is_not_waited_for() -> None:
    pacer = FusionPacer(P, P)
    feed(pacer, {"a": T0, "dead": T0 - 3 * P})
    assert pacer.live() == [T0]
    t, _ = pacer.due(T0 + MS)
    assert t == T0 - 2 * MS


def test_after_a_stall_every_instant_is_fused_unless_far_behind() -> None:
    pacer = FusionPacer(P, P)
    feed(pacer, {"a": T0, "b": T0})
    t, _ = pacer.due(T0 + MS)
    assert t is not None
    pacer.fused(t)
    feed(pacer, {"a": T0 + 2 * P, "b": T0 + 2 * P})  # two periods arrive at once
    got = []
    while (due := pacer.due(T0 + 2 * P + MS)[0]) is not None:
        got.append(due)
        pacer.fused(due)
    assert got == [t + P, t + 2 * P]
    feed(pacer, {"a": T0 + 9 * P, "b": T0 + 9 * P})  # seven periods: too far behind
    far = pacer.due(T0 + 9 * P + MS)[0]
    assert far == t + 9 * P and pacer.skipped == 6


def test_no_frames_no_instant_and_bad_settings() -> None:
    assert FusionPacer(P, P).due(T0) == (None, None)
    with pytest.raises(ValueError, match="period_ns"):
        FusionPacer(0, P)


def test_replayed_rig_waits_at_most_the_delay() -> None:
    """The simulated rig's capture instants through the pacer (the bench's ``paced_*``): no
    instant waits longer than the one-frame delay, most are due well before it."""
    from tracking.services.bench import paced_wait
    from tracking.sim import simulate_preset

    p50, p99, at_deadline = paced_wait(simulate_preset("workshop-6", seconds=10, seed=3))
    assert p99 <= P / MS + 0.01
    assert 0 < p50 < P / MS - 3
    assert 0 <= at_deadline < 0.2


def test_latency_split_names_where_the_slowest_frames_spent_their_time() -> None:
    """The bench's split of each read frame's latency, from the fusion service's trace and
    the reader's stamps: 95 frames that wait 20 ms and 5 that queue 30 ms behind the loop."""
    from tracking.services.bench import latency_split

    trace, reads = [], {}
    for k in range(100):
        t = T0 + k * P
        queue = 30 * MS if k % 20 == 0 else MS
        due, start = t + 20 * MS, t + 20 * MS + queue
        trace.append([t, due, start, start + 3 * MS])
        reads[t] = start + 5 * MS
    trace.append([T0 - P, T0 - P + MS, T0 - P + MS, T0 - P + MS])  # never read: left out
    split = latency_split(trace, reads)
    assert split["split_frames"] == 100
    assert split["split_wait_ms_p50"] == split["split_wait_ms_tail"] == 20.0
    assert split["split_queue_ms_p50"] == 1.0 and split["split_queue_ms_tail"] == 30.0
    assert split["split_step_ms_tail"] == 3.0 and split["split_read_ms_tail"] == 2.0
    assert split["split_latency_ms_tail"] == 55.0
    assert latency_split(trace[:10], reads) == {"split_frames": 10}
    assert "split_step_ran_ms_p50" not in split  # rows without the scheduler's figures


def test_latency_split_tells_a_step_that_waited_for_a_cpu_from_one_that_ran() -> None:
    """Rows with the step's scheduler figures (ran, waited): the slow steps of the slowest
    frames waited 12 ms for a CPU; their time on one is the usual 3 ms."""
    from tracking.services.bench import latency_split

    trace, reads = [], {}
    for k in range(100):
        t = T0 + k * P
        waited = 12 * MS if k % 20 == 0 else 0
        start = t + 20 * MS
        published = start + 3 * MS + waited
        trace.append([t, t + 20 * MS, start, published, 3 * MS, waited])
        reads[t] = published + MS
    split = latency_split(trace, reads)
    assert split["split_step_ms_tail"] == 15.0
    assert split["split_step_ran_ms_p50"] == split["split_step_ran_ms_tail"] == 3.0
    assert split["split_step_waited_ms_p50"] == 0.0
    assert split["split_step_waited_ms_tail"] == 12.0
    assert "split_read_waited_ms_p50" not in split  # the reader's waits not given
    # The reader's own waits for a CPU: 0.5 ms of each read's 1 ms on the slow frames.
    waits = {t: (MS // 2 if (t - T0) // P % 20 == 0 else 0) for t in reads}
    split = latency_split(trace, reads, waits)
    assert split["split_read_waited_ms_p50"] == 0.0
    assert split["split_read_waited_ms_tail"] == 0.5
    # One row without them (-1): the step's split is left out rather than skewed.
    trace[0] = [*trace[0][:4], -1, -1]
    assert "split_step_ran_ms_p50" not in latency_split(trace, reads)


def test_frames_stamped_in_the_future_never_make_an_instant_due_before_it_happens() -> None:
    # A sensor whose clock offset came out short stamps its frames 20 ms ahead of this clock:
    # every camera has a frame after the next instants, yet none of them has happened yet.
    pacer = FusionPacer(P, P)
    feed(pacer, {"a": T0, "b": T0})
    t, _ = pacer.due(T0 + 3 * MS)
    assert t is not None
    pacer.fused(t)
    ahead = 20 * MS
    feed(pacer, {"a": T0 + P + ahead, "b": T0 + P + ahead})
    now = T0 + P - 10 * MS  # before the next instant
    t2, wake = pacer.due(now)
    assert t2 is None and wake is not None and wake > now
    t3, _ = pacer.due(wake)
    assert t3 is not None and t3 <= wake
