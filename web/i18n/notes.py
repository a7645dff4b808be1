"""Notes on sheet lines in the reader's language.

A note the app builds is stored twice in a field: ``note``, its English text (what the API
and older readers get), and ``note_msg``, the structured note it was rendered from, so each
reader sees it in their own language when the page or PDF is made:

* ``{"msg": msgid, "args": {name: arg}}``: a catalogue entry with ``%(name)s`` placeholders;
  an ``arg`` is a string shown as it is (a number already formatted, a task's name) or itself
  a structured note (a word to translate, such as ``left``);
* ``{"join": separator, "parts": [note, ...]}``: notes one after the other;
* ``{"engine": text}``: one of the engine's English notes (:func:`engine_words`);
* a plain string: a catalogue entry without placeholders.

A field stored before notes were structured has its English ``note`` only: it is shown
translated where the whole note, or each of its ``"; "``-separated parts, is a catalogue entry
or one of the engine's notes (:func:`engine_words`), else as it was stored.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from typing import Any

from web.i18n.catalog import N_
from web.i18n.catalog import gettext as _
from web.i18n.numbers import written

Note = str | dict[str, Any]


def msg(message: str, **args: Any) -> dict[str, Any]:
    """A catalogue entry ``message`` (marked ``N_`` where it is written) with its arguments."""
    return {"msg": message, "args": args}


def word(text: str) -> dict[str, Any]:
    """A word to translate where it is shown (``left``, ``green``), itself a catalogue entry."""
    return {"msg": text, "args": {}}


def engine(text: str) -> dict[str, Any]:
    """One of the engine's English notes, shown in the reader's language where known."""
    return {"engine": text}


def join(*parts: Note | None, sep: str = "; ") -> dict[str, Any]:
    """``parts`` (empty ones left out) one after the other, separated by ``sep``."""
    return {"join": sep, "parts": [p for p in parts if p]}


def render(note: Any, translate: Callable[[str], str] = _) -> str:
    """``note`` as text; ``translate`` is the catalogue (the reader's language by default,
    ``str`` for the English text stored beside it)."""
    if note is None or note == "":
        return ""
    if isinstance(note, str):
        return translate(note)
    if isinstance(note, Mapping):
        if "engine" in note:
            text = str(note["engine"])
            return text if translate is str else stored_words(text)
        if "join" in note:
            texts = (render(p, translate) for p in note.get("parts", []))
            return str(note["join"]).join(t for t in texts if t)
        message = str(note.get("msg", ""))
        # A number argument is written in the reader's locale; the stored English keeps it.
        shown: Callable[[str], str] = (lambda text: text) if translate is str else written
        args = {
            k: (render(v, translate) if isinstance(v, Mapping) else shown(str(v)))
            for k, v in (note.get("args") or {}).items()
        }
        if not args:
            return translate(message)
        try:
            return translate(message) % args
        except (KeyError, ValueError, TypeError):  # a translation that lost a placeholder
            return message % args
    return str(note)


def english(note: Any) -> str:
    return render(note, str)


def field_note(field: Mapping[str, Any]) -> str:
    """A sheet field's note in the reader's language: its structured note where it has one,
    else its stored English note (translated where the catalogue knows it)."""
    if field.get("note_msg"):
        return render(field["note_msg"])
    return stored_words(str(field.get("note") or ""))


def stored_words(text: str) -> str:
    """A stored English note in the reader's language where the catalogue or the engine's
    notes know it (whole or each ``"; "`` part), else as it is."""
    if not text:
        return ""
    whole = engine_words(text)
    if whole != text:
        return whole
    parts = text.split("; ")
    if len(parts) > 1:
        return "; ".join(engine_words(p) for p in parts)
    return text


#: The engine's own notes (``ergonomics``, English) and their catalogue entries.
_ENGINE: tuple[tuple[re.Pattern[str], str], ...] = (
    (
        re.compile(
            r"^derived from entered force \((?P<force>[\d.e+-]+) N / (?P<g>[\d.]+) m/s² > "
            r"(?P<load>[\d.e+-]+) kg load\)$"
        ),
        N_("derived from entered force (%(force)s N / %(g)s m/s² > %(load)s kg load)"),
    ),
    (
        re.compile(r"^(?P<n>\d+) lift\(s\) in (?P<min>[\d.]+) min$"),
        N_("%(n)s lift(s) in %(min)s min"),
    ),
    (
        re.compile(
            r"^KIM-LHC 2001 scheme, (?P<ops>\d+) lifts per shift \(EAWS section 3 estimate\)$"
        ),
        N_("KIM-LHC 2001 scheme, %(ops)s lifts per shift (EAWS section 3 estimate)"),
    ),
    (
        re.compile(
            r"^no task marks: the load held while working \((?P<task>.+), (?P<load>[\d.e+-]+) kg\) "
            r"applies to the whole recording; heavier loads are lifts$"
        ),
        N_(
            "no task marks: the load held while working (%(task)s, %(load)s kg) applies to the "
            "whole recording; heavier loads are lifts"
        ),
    ),
    (
        re.compile(
            r"^(?P<task>.+): the force (?P<force>[\d.e+-]+) N is scored as (?P<kg>[\d.]+) kg "
            r"\(force / (?P<g>[\d.]+) m/s², more than its (?P<load>[\d.e+-]+) kg load\): RULA "
            r"force/load, REBA load/force and OWAS load derived from entered force$"
        ),
        N_(
            "%(task)s: the force %(force)s N is scored as %(kg)s kg (force / %(g)s m/s², more "
            "than its %(load)s kg load): RULA force/load, REBA load/force and OWAS load derived "
            "from entered force"
        ),
    ),
    (re.compile(r"^origin: (?P<why>.+)$"), N_("origin: %(why)s")),
    (re.compile(r"^destination: (?P<why>.+)$"), N_("destination: %(why)s")),
)

#: The engine's fixed notes, marked for the catalogue.
ENGINE_NOTES: tuple[str, ...] = (
    N_("default"),
    N_(
        "no lift found in the hand trajectory: enter the lift's origin and destination "
        "(heights, distances, asymmetry) with its task on the station form"
    ),
    N_("screening estimate of the lifts"),
    N_("trunk posture at the origin"),
    N_("from the Head joint height"),
    N_("entered geometry"),
    N_("entered instants"),
    N_("detected from the hand trajectory"),
    N_("H above its maximum"),
    N_("V above its maximum"),
    N_("D above its maximum"),
    N_("A above 135°"),
    N_("frequency beyond Table 5"),
    N_("coupling"),
    N_("not rated"),
    N_("derived from entered force"),
    N_("target points mapped from the scene frame by the station's room transform"),
    # EAWS section 1 posture lines (ergonomics.methods.eaws.POSTURE_LINES)
    N_("standing, walking"),
    N_("standing upright"),
    N_("standing, bent forward 20-60°"),
    N_("standing, strongly bent > 60°"),
    N_("standing, elbows at or above shoulder level"),
    N_("standing, hands above head"),
    N_("sitting upright with back support"),
    N_("sitting upright"),
    N_("sitting, bent forward"),
    N_("sitting, elbows at or above shoulder level"),
    N_("sitting, hands above head"),
    N_("kneeling or crouching, upright"),
    N_("kneeling or crouching, bent forward"),
    N_("kneeling or crouching, elbows at or above shoulder level"),
    N_("lying"),
    N_("climbing"),
)


def engine_words(text: str) -> str:
    """One of the engine's English notes in the reader's language; another text as it is."""
    whole = _(text)
    if whole != text:
        return whole
    for pattern, message in _ENGINE:
        m = pattern.match(text)
        if m:
            args = {
                k: engine_words(v) if k == "why" else written(v) for k, v in m.groupdict().items()
            }
            return _(message) % args
    return text
