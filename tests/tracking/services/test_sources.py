"""The simulated cameras behind the sensor services."""

from __future__ import annotations

import asyncio
import time

import numpy as np

from tracking.body import SensorFrame
from tracking.conventions import KINECT2_PERIOD_NS, NS_PER_S
from tracking.services.sources import SimulatedSource
from tracking.sim import simulate_preset


def test_a_lap_begun_late_serves_its_first_frames_late_instead_of_dropping_them() -> None:
    """The computer is busy across a loop boundary (the push of a lap's last frame blocks the
    event loop for most of a second): the next lap's frames still all come, in order, late."""
    rec = simulate_preset("two-sensors", seconds=4, seed=4, noise="ideal")
    span_ns = SimulatedSource(rec, "kinect-1").span_ns
    # The loop boundary three seconds from now.
    epoch = time.time_ns() + 3 * NS_PER_S - span_ns
    source = SimulatedSource(rec, "kinect-1", epoch_ns=epoch)

    def numbers_of(lap: int) -> list[int]:
        capture = epoch + lap * span_ns + source.phase_ns
        return np.rint(capture / KINECT2_PERIOD_NS).astype(int).tolist()

    last_of_lap, next_lap = numbers_of(0)[-1], numbers_of(1)
    numbers: list[int] = []

    def push(frame: SensorFrame) -> None:
        numbers.append(frame.frame_number)
        if frame.frame_number == last_of_lap:
            time.sleep(0.75)

    async def serve() -> None:
        task = asyncio.create_task(source.run(push))
        while not numbers or numbers[-1] < next_lap[9]:
            await asyncio.sleep(0.01)
        task.cancel()

    asyncio.run(asyncio.wait_for(serve(), 60))
    assert last_of_lap in numbers
    after = numbers[numbers.index(last_of_lap) + 1 :]
    assert after[:10] == next_lap[:10]
