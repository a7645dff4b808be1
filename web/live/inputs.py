"""The station data behind the live scores: the mapping the sessions' analysis uses.

Live RULA and REBA take a station's task data as :mod:`web.analysis.engine` does for the
sheets: while a task is open in a running recording and names one of the station's tasks,
that task's load (as the analysis of the recording will apply in the marked window);
otherwise the load held while working (:func:`~web.analysis.engine.held_load_task`, as an
analysis without task marks). The station is the running recording's, else the one selected
on the page (``/api/live/stream?station_id=``); without one, the engine's defaults (0 kg).
The station is read again every :data:`RELOAD_S`, so an edit shows within seconds.

Every value is reported with its provenance: ``entered`` (from the station), ``derived`` or
``default``. The task's force is scored with its load as in the analysis: ``load_kg`` is the
load scored, ``max(load_kg, force_n / g)`` (:attr:`ergonomics.inputs.TaskInput.scored_load_kg`),
``derived`` from the entered force where the force decides.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

from sqlalchemy.engine import Engine
from sqlmodel import Session

from ergonomics.inputs import StationInput, TaskInput
from web.analysis.engine import held_load_task, task_input
from web.i18n.catalog import N_
from web.i18n.catalog import gettext as _
from web.i18n.notes import engine_words
from web.live.recorder import LiveRecording
from web.stations.models import Station, Task

#: Seconds between two reads of the station while streaming.
RELOAD_S = 2.0
#: What the station records do not hold: the engine's default applies.
NOT_ENTERED = N_("the wrist bend measured from the hand joints (the wrist is entered)")


@dataclass(frozen=True)
class LiveInputs:
    """What the scores use: ``station`` for ``score_frames`` and ``view`` for the page."""

    station: StationInput | None
    view: dict[str, Any]


def _value(value: float, provenance: str, note: str) -> dict[str, Any]:
    return {"value": value, "provenance": provenance, "note": note}


def live_inputs(station: Station | None, open_task: str | None, source: str) -> LiveInputs:
    """The scoring input for ``station`` with ``open_task`` running (see the module doc);
    ``source`` says where the station came from (``recording`` or ``selected``). The notes
    are in the language of the stream's user (``web.i18n``)."""
    if station is None:
        view = {
            "station": None,
            "source": None,
            "task": None,
            "load_kg": _value(0.0, "default", _("no station selected: the engine's default")),
            "force_n": _value(0.0, "default", _("no station selected")),
            "defaults": _(NOT_ENTERED),
        }
        return LiveInputs(None, view)
    tasks: list[Task] = list(station.tasks)
    by_name = {t.name: t for t in tasks}
    task: Task | None
    if open_task is not None:
        task = by_name.get(open_task)
        why = (
            _("open task '%(task)s'") if task else _("open task '%(task)s' is not a task here")
        ) % {"task": open_task}
    else:
        task = held_load_task(tasks)
        why = _("no task open: the load held while working (heaviest of at most 3 kg)")
    if task is None:
        load = _value(0.0, "default", _("%(why)s: the engine's default") % {"why": why})
        force = _value(0.0, "default", why)
        defaults = TaskInput()
    else:
        where = _("task '%(task)s' of %(station)s") % {"task": task.name, "station": station.name}
        defaults = task_input(task)
        scored = defaults.scored_load()
        if scored.provenance == "derived":
            load = _value(
                round(scored.value, 2), "derived", f"{where} ({why}): {engine_words(scored.note)}"
            )
            use = _("scored as the load (force / g)")
        else:
            load = _value(task.load_kg, "entered", f"{where} ({why})")
            use = _("scored with the load as max(load, force / g): the load (%(load)s kg)") % {
                "load": f"{task.load_kg:g}"
            }
        force = _value(task.force_n, "entered", f"{where}; {use}")
    view = {
        "station": {"id": station.id, "name": station.name, "version": station.version},
        "source": source,
        "task": task.name if task else None,
        "load_kg": load,
        "force_n": force,
        "defaults": _(NOT_ENTERED),
    }
    return LiveInputs(StationInput(name=station.name, defaults=defaults), view)


class LiveStation:
    """Per stream: the station whose data the scores use now (re-read every RELOAD_S)."""

    def __init__(self, engine: Engine | None, selected_id: int | None) -> None:
        self.engine = engine
        self.selected_id = selected_id
        self._key: int | None = None
        self._station: Station | None = None
        self._read_at = -float("inf")

    def _read(self, station_id: int | None) -> Station | None:
        now = time.monotonic()
        if station_id != self._key or now - self._read_at > RELOAD_S:
            self._station = None
            if station_id is not None and self.engine is not None:
                with Session(self.engine) as session:
                    found = session.get(Station, station_id)
                    if found is not None:
                        _ = list(found.tasks)  # loaded before the session closes
                    self._station = found
            self._key, self._read_at = station_id, now
        return self._station

    def current(self, rec: LiveRecording | None) -> LiveInputs:
        if rec is not None:
            open_task = rec.open_mark.name if rec.open_mark else None
            return live_inputs(self._read(rec.station_id), open_task, "recording")
        return live_inputs(self._read(self.selected_id), None, "selected")
