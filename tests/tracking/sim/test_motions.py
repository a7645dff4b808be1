"""Walking progress of the simulated worker: monotone, continuous, ends at the path's end."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from tracking.sim.motions import Segment, along_path, walk_progress


def _walk(length_m: float, speed: float) -> Segment:
    dur = length_m / speed + 0.6  # as compile_script lays a walk out
    path = np.array([[0.0, 0.0], [length_m, 0.0]])
    return Segment("walk", 0.0, dur, (0.0, 0.0), 0.0, np.pi / 2, path, speed)


@given(
    length_m=st.floats(min_value=0.01, max_value=20.0),
    speed=st.floats(min_value=0.3, max_value=2.0),
)
def test_walk_progress_rises_from_zero_to_the_length_without_jumps(
    length_m: float, speed: float
) -> None:
    seg = _walk(length_m, speed)
    dur = seg.t1 - seg.t0
    tau = np.linspace(-0.1, dur + 0.1, 4001)
    s = walk_progress(seg, tau)
    assert s[0] == 0.0
    assert np.isclose(s[-1], length_m, rtol=1e-9, atol=1e-12)
    assert np.all(np.diff(s) >= -1e-12), "walked distance went backwards"
    assert s.max() <= length_m * (1 + 1e-9), f"overshoot: {s.max()} m on a {length_m} m path"
    # Continuity: no step larger than the peak speed allows over one sample.
    step = np.diff(tau)[0]
    peak = max(speed, 2 * length_m / dur)
    assert np.max(np.diff(s)) <= peak * step * 1.01


def test_a_short_walk_keeps_its_heading_to_the_end() -> None:
    # The regression: a 0.3 m walk ran past its path's end, where the heading came out of
    # atan2(0, 0) and turned the worker by 180 degrees within one sample.
    seg = _walk(0.3, 1.2)
    assert seg.path is not None
    tau = np.linspace(0.0, seg.t1 - seg.t0, 200)
    _, heading = along_path(seg.path, walk_progress(seg, tau))
    assert np.allclose(heading, np.pi / 2)
