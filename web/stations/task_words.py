"""A station's tasks in one line, as the sheet lists them, and that line in the reader's
language.

The sheet stores the line in English (``Batteriemodul: 12 kg, 0 N, 60/h, coupling fair``): a
signed-off sheet is a document, and its fields and the audit log's snapshots keep the text
as it was. A reader of another language gets it from :func:`tasks_line_words`, which reads
the line back by its fixed parts (load, force, frequency, the coupling and load pattern
choices of ``ergonomics.inputs``, the wrist bend, muscle use and the yes/no inputs of
:data:`~web.stations.expert_inputs.TASK_FLAGS`); the task names are the user's and stay.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from typing import get_args

from ergonomics.inputs import LoadPattern, RebaCoupling
from web.i18n.catalog import N_
from web.i18n.catalog import gettext as _
from web.i18n.numbers import decimals_in, written
from web.stations.expert_inputs import TASK_FLAGS
from web.stations.models import Task

_NUM = r"[+-]?\d+(?:\.\d+)?(?:e[+-]?\d+)?"
_COUPLINGS = "|".join(get_args(RebaCoupling))
_PATTERNS = "|".join(get_args(LoadPattern))
_FLAGS = "|".join(re.escape(label) for label in TASK_FLAGS.values())
_PART = (
    rf"coupling (?:{_COUPLINGS})|(?:{_PATTERNS}) load|wrist bend {_NUM}°|muscle use (?:yes|no)"
    rf"|{_FLAGS}"
)
_TASK = (
    rf"(?P<name>.+?): (?P<kg>{_NUM}) kg, (?P<n>{_NUM}) N, (?P<f>{_NUM})/h"
    rf"(?P<rest>(?:, (?:{_PART}))*)"
)
_ONE = re.compile(rf"^{_TASK}$")


def task_line(t: Task) -> str:
    """One task in English: load, force, frequency and the entered expert inputs."""
    parts = [f"{t.load_kg:g} kg", f"{t.force_n:g} N", f"{t.frequency_per_h:g}/h"]
    if t.coupling is not None:
        parts.append(f"coupling {t.coupling}")
    if t.load_pattern is not None:
        parts.append(f"{t.load_pattern} load")
    if t.wrist_bend_deg is not None:
        parts.append(f"wrist bend {t.wrist_bend_deg:g}°")
    if t.muscle_use is not None:
        parts.append("muscle use " + ("yes" if t.muscle_use else "no"))
    parts += [label for name, label in TASK_FLAGS.items() if getattr(t, name)]
    return f"{t.name}: {', '.join(parts)}"


def tasks_line(tasks: Iterable[Task]) -> str:
    """Every task's :func:`task_line`, separated by ``"; "`` (empty for none)."""
    return "; ".join(task_line(t) for t in tasks)


def _part_words(part: str) -> str:
    kind, _sep, value = part.rpartition(" ")
    if kind == "coupling":
        return _("coupling %(coupling)s") % {"coupling": _(value)}
    if value == "load" and kind in get_args(LoadPattern):
        return _("%(pattern)s load") % {"pattern": _(kind)}
    if kind == "wrist bend":
        return _("wrist bend %(deg)s") % {"deg": decimals_in(value)}
    if kind == "muscle use":
        return _("muscle use %(answer)s") % {"answer": _(value)}
    return _(part)


def _task_words(text: str) -> str:
    m = _ONE.match(text)
    if m is None:
        return text
    rest = [p for p in m["rest"].split(", ") if p]
    parts = [
        f"{written(m['kg'])} kg",
        f"{written(m['n'])} N",
        f"{written(m['f'])}/h",
        *(_part_words(p) for p in rest),
    ]
    return f"{m['name']}: {', '.join(parts)}"


def tasks_line_words(text: str) -> str | None:
    """A stored :func:`tasks_line` in the reader's language; ``None`` for a text of
    another form. Tasks are separated by ``"; "``; a name holding ``"; "`` is read whole,
    since a task is only complete with its load, force and frequency."""
    tasks: list[str] = []
    held = ""
    for piece in text.split("; "):
        held = f"{held}; {piece}" if held else piece
        if _ONE.match(held):
            tasks.append(_task_words(held))
            held = ""
    return None if held or not tasks else "; ".join(tasks)


#: The line's words, marked for the catalogue.
LINE_WORDS: tuple[str, ...] = (
    N_("coupling %(coupling)s"),
    N_("%(pattern)s load"),
    N_("wrist bend %(deg)s"),
    N_("muscle use %(answer)s"),
)
