"""The recent frames of one service: a bounded buffer that pollers can wait on."""

from __future__ import annotations

import asyncio
from collections import deque

from tracking.body import SensorFrame


class FrameBuffer:
    """Keeps the last ``capacity`` frames in arrival order; lives on one asyncio loop.

    Producers call :meth:`push` (from another thread use ``loop.call_soon_threadsafe``);
    readers ask for the latest frame, frames after a frame number, or wait for a newer one.
    """

    def __init__(self, capacity: int = 300) -> None:
        if capacity < 1:
            raise ValueError(f"capacity must be >= 1, got {capacity}")
        self._frames: deque[SensorFrame] = deque(maxlen=capacity)
        #: ``pushed`` after each buffered frame's push, for :meth:`pushed_through`.
        self._counts: deque[int] = deque(maxlen=capacity)
        # One future per frame to come, shared by every waiter: a push wakes them all with one
        # call, without a task or a lock per frame.
        self._next: asyncio.Future[None] | None = None
        self.pushed = 0
        self.rejected = 0

    def push(self, frame: SensorFrame) -> bool:
        """Add a frame; one whose frame number does not increase is rejected (returns False)."""
        if self._frames and frame.frame_number <= self._frames[-1].frame_number:
            self.rejected += 1
            return False
        self._frames.append(frame)
        self.pushed += 1
        self._counts.append(self.pushed)
        waiting, self._next = self._next, None
        if waiting is not None and not waiting.done():
            waiting.set_result(None)
        return True

    def pushed_through(self, frame_number: int) -> int | None:
        """How many frames had been pushed once frame ``frame_number`` was (the frames up to
        and including it), or ``None`` when that frame is not in the buffer."""
        for f, count in zip(reversed(self._frames), reversed(self._counts), strict=True):
            if f.frame_number == frame_number:
                return count
            if f.frame_number < frame_number:
                break
        return None

    @property
    def latest(self) -> SensorFrame | None:
        return self._frames[-1] if self._frames else None

    def since(self, frame_number: int, limit: int = 300) -> list[SensorFrame]:
        """Frames with a number above ``frame_number``, oldest first, at most ``limit``."""
        frames = self._frames
        if not frames or frames[-1].frame_number <= frame_number:
            return []
        # Frame numbers increase along the buffer: walk back from the newest end only as far
        # as needed (a poller that keeps up asks for one or two frames).
        out = []
        for f in reversed(frames):
            if f.frame_number <= frame_number:
                break
            out.append(f)
        out.reverse()
        return out[:limit]

    async def wait_newer(self, frame_number: int, timeout_s: float) -> SensorFrame | None:
        """The latest frame once its number exceeds ``frame_number``, or ``None`` after
        ``timeout_s`` seconds."""
        loop = asyncio.get_running_loop()
        deadline = loop.time() + timeout_s
        while True:
            latest = self.latest
            if latest is not None and latest.frame_number > frame_number:
                return latest
            remaining = deadline - loop.time()
            if remaining <= 0:
                return None
            if self._next is None:
                self._next = loop.create_future()
            try:
                async with asyncio.timeout(remaining):
                    # Shielded: one waiter timing out must not cancel the others' future.
                    await asyncio.shield(self._next)
            except TimeoutError:
                return None
