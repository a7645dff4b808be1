"""The form's plain-text editors for target points, postures and the room transform.

Target points, one a line: ``name x y z`` (metres). Reference postures, one a line:
``name: trunk_flexion=20, neck_flexion=10`` (degrees). Room transform: 4 lines of 4 numbers.
Errors name the line, so the form can say what was wrong.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from web.i18n.catalog import gettext as _


def _lines(text: str) -> list[tuple[int, str]]:
    return [(i, ln.strip()) for i, ln in enumerate(text.splitlines(), 1) if ln.strip()]


def _number(word: str, where: str) -> float:
    try:
        return float(word.replace(",", "."))
    except ValueError:
        raise ValueError(
            _("%(where)s: %(word)s is not a number") % {"where": where, "word": repr(word)}
        ) from None


def parse_points(text: str) -> list[dict[str, Any]]:
    points = []
    for n, line in _lines(text):
        words = line.rsplit(maxsplit=3)
        if len(words) != 4:
            raise ValueError(
                _("line %(n)s: expected 'name x y z', got %(line)s") % {"n": n, "line": repr(line)}
            )
        name, *xyz = words
        x, y, z = (_number(w, _("line %(n)s") % {"n": n}) for w in xyz)
        points.append({"name": name, "x_m": x, "y_m": y, "z_m": z})
    return points


def format_points(points: Sequence[dict[str, Any]]) -> str:
    return "\n".join(f"{p['name']} {p['x_m']:g} {p['y_m']:g} {p['z_m']:g}" for p in points)


def parse_postures(text: str) -> list[dict[str, Any]]:
    postures = []
    for n, line in _lines(text):
        name, colon, rest = line.partition(":")
        if not colon or not name.strip():
            raise ValueError(
                _("line %(n)s: expected 'name: angle=degrees, ...', got %(line)s")
                % {"n": n, "line": repr(line)}
            )
        angles: dict[str, float] = {}
        for item in filter(None, (s.strip() for s in rest.split(","))):
            key, eq, value = item.partition("=")
            if not eq or not key.strip():
                raise ValueError(
                    _("line %(n)s: expected 'angle=degrees', got %(item)s")
                    % {"n": n, "item": repr(item)}
                )
            angles[key.strip()] = _number(value.strip(), _("line %(n)s") % {"n": n})
        postures.append({"name": name.strip(), "angles_deg": angles})
    return postures


def format_postures(postures: Sequence[dict[str, Any]]) -> str:
    return "\n".join(
        f"{p['name']}: " + ", ".join(f"{k}={v:g}" for k, v in p["angles_deg"].items())
        for p in postures
    )


def parse_transform(text: str) -> list[float] | None:
    words = text.replace(",", " ").split()
    if not words:
        return None
    return [_number(w, _("value %(i)s") % {"i": i}) for i, w in enumerate(words, 1)]


def format_transform(values: Sequence[float] | None) -> str:
    if not values:
        return ""
    return "\n".join(" ".join(f"{v:g}" for v in values[r * 4 : r * 4 + 4]) for r in range(4))
