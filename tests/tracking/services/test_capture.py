"""The fusion service's registration capture: one clock mapping per sensor, no repeated frames."""

from __future__ import annotations

import numpy as np

from tracking.body import Body, SensorFrame
from tracking.conventions import KINECT2_PERIOD_NS
from tracking.registration.capture import check_clock
from tracking.services.fusion_service import _Capture


def _frame(sensor: str, n: int) -> SensorFrame:
    body = Body(tracking_id=1, positions=np.zeros((25, 3)), states=np.full(25, 2))
    return SensorFrame(sensor, n, 5_000_000_000 + n * KINECT2_PERIOD_NS, (body,))


def test_offset_estimates_that_move_do_not_make_the_clock_jump() -> None:
    """The poller's offset estimate wanders by up to +-40 ms (a loaded machine): mapped frame by
    frame the capture would run backwards; mapped with one offset it keeps the sensor's own
    spacing, and a frame delivered twice (a reconnect) is kept once."""
    rng = np.random.default_rng(3)
    true_offset = 1_000_000_000
    # The window: from before the first frame (on the reference clock) past the last one.
    cap = _Capture(["a"], seconds=12.0, start_ns=5_000_000_000 - true_offset - 500_000_000)
    numbers = [*range(0, 150), 149, 148, *range(150, 300)]
    for n in numbers:
        f = _frame("a", n)
        t_ref = f.timestamp_ns - true_offset + int(rng.uniform(-40e6, 40e6))
        cap.add("a", f, t_ref)
    stream = cap.recording().streams["a"]
    assert stream.frame_number.tolist() == list(range(300))
    check_clock(stream)  # raises on any step back or jump
    spacing = np.diff(stream.timestamp_ns)
    assert np.all(spacing == KINECT2_PERIOD_NS)
    # One offset, the median of the estimates: within the wander of the true one.
    shift = int(_frame("a", 0).timestamp_ns - stream.timestamp_ns[0])
    assert abs(shift - true_offset) < 40_000_000


def test_the_window_is_by_capture_time_and_complete_when_every_online_sensor_delivered_it() -> None:
    """Frames count by when they were captured (the reference time the poller gives them), not
    by when they arrived: a late frame of the window is kept, one from before or after it is
    not; the capture is complete once every online sensor delivered a frame after the window
    (a sensor offline throughout is not waited for; one that delivered part of the window is)."""
    start = 5_000_000_000
    cap = _Capture(["a", "b"], seconds=1.0, start_ns=start)
    period = KINECT2_PERIOD_NS
    for n in range(-10, 40):  # a: from before the window to past its end
        cap.add("a", _frame("a", n + 10), start + n * period)
    assert not cap.complete({"a", "b"})  # b, online, has not delivered the window yet
    assert cap.complete({"a"})  # b offline: nothing to wait for
    for n in range(0, 20):  # b: only the window's first part so far
        cap.add("b", _frame("b", n), start + n * period)
    assert not cap.complete({"a", "b"})
    # b drops offline mid-window (its polls time out): still waited for, it has frames in it.
    assert not cap.complete({"a"})
    cap.add("b", _frame("b", 40), start + 40 * period)
    assert cap.complete({"a", "b"})
    in_window = range(0, int(1e9 // period) + 1)
    assert len(cap.frames["a"]) == len(in_window)
    assert len(cap.frames["b"]) == 20
