"""A live recording's problem (the fusion service gone, the frame limit) is kept as a
structured note and read in each viewer's language: the recording's thread has none."""

from __future__ import annotations

import pytest

from tests.waiting import REQUEST_S, eventually
from web.errors import Conflict
from web.i18n.catalog import speaking
from web.live.recorder import LiveRecorder, LiveRecording
from web.rig.link import HttpFusionLink


def test_the_recordings_problem_reads_in_each_viewers_language() -> None:
    link = HttpFusionLink("http://127.0.0.1:9/", timeout_s=REQUEST_S)  # nothing listens there
    live = LiveRecorder()
    rec = LiveRecording(station_id=1, worker_id=1, notes="", user_id=None, link=link)
    try:
        with speaking("de"):
            live.start(rec)
        eventually(lambda: bool(rec.problem), "the recording meets the unreachable service")
        with speaking("de"):
            german = rec.view()["problem"]
        with speaking("en"):
            english = rec.view()["problem"]
        assert german.startswith(
            "der Fusionsdienst unter http://127.0.0.1:9/ ist nicht erreichbar"
        ), german
        assert english.startswith("the fusion service at http://127.0.0.1:9/ is not reachable"), (
            english
        )
        with speaking("de"):
            assert live.running() is rec
            again = LiveRecording(station_id=1, worker_id=1, notes="", user_id=None, link=link)
            with pytest.raises(Conflict, match=r"^eine Aufnahme läuft bereits \(seit "):
                live.start(again)
    finally:
        taken = live.take()
        taken.stop.set()
        assert taken.thread is not None
        taken.thread.join(timeout=REQUEST_S + 5)
        link.close()
