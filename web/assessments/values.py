"""What a sheet field accepts: each method's own type and range, typed in by a person.

One parser for the form and the API (``PATCH /api/assessments/{id}`` and the sheet page both
go through :func:`parse_entered`), so a value that is nonsense for the method (RULA 99,
REBA -3, an EAWS total "abc") is refused with a sentence saying what the method allows.
A decimal comma ("60,5") is read as a decimal point: German users type it.

Ranges (``../shared/reference/ergonomics-methods.md``): RULA grand score 1–7 (McAtamney &
Corlett 1993, Table C), REBA 1–15 (Hignett & McAtamney 2000, Table C + activity), OWAS
action category 1–4 (Karhu et al. 1977), NIOSH RWL 0–23 kg (load constant 23 kg, Waters et
al. 1993) and LI ≥ 0, EAWS points ≥ 0 (section caps and the 0–25 / 25–50 / > 50 traffic
light, Schaub et al. 2013).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any, Literal

from web.i18n.catalog import gettext as _
from web.i18n.numbers import written

Kind = Literal["int", "float", "text", "choice", "of"]

_NUMBER = re.compile(r"^[+-]?(\d+([.,]\d*)?|[.,]\d+)$")
_OF = re.compile(r"^\s*(\d+)\s+(?:of|von)\s+(\d+)\s*$")


@dataclass(frozen=True)
class Accepts:
    """What one field takes: ``kind``, the closed range ``lo``–``hi``, the ``choices``."""

    kind: Kind = "text"
    lo: float | None = None
    hi: float | None = None
    choices: tuple[str, ...] = ()
    max_length: int = 2000

    def describe(self) -> str:
        """The rule in words, for the hint beside the field and the error."""
        if self.kind == "int":
            return _("a whole number from %(lo)s to %(hi)s") % {
                "lo": written(f"{self.lo:g}"),
                "hi": written(f"{self.hi:g}"),
            }
        if self.kind == "float":
            if self.hi is None:
                return _("a number of at least %(lo)s") % {"lo": written(f"{self.lo:g}")}
            return _("a number from %(lo)s to %(hi)s") % {
                "lo": written(f"{self.lo:g}"),
                "hi": written(f"{self.hi:g}"),
            }
        if self.kind == "choice":
            return _("one of %(choices)s") % {"choices": ", ".join(_(c) for c in self.choices)}
        if self.kind == "of":
            return _('"k of n" target points (k ≤ n)')
        return _("text of at most %(n)s characters") % {"n": self.max_length}


class NotAccepted(ValueError):
    """A typed value the field does not take; the message is for the user."""


def parse_number(raw: str) -> float:
    """``"60,5"`` or ``"60.5"`` → 60.5 (``NotAccepted`` for anything else)."""
    text = raw.strip().replace("\u2009", "").replace(" ", "")
    if not _NUMBER.match(text):
        raise NotAccepted(_("%(value)s is not a number") % {"value": f'"{raw}"'})
    return float(text.replace(",", "."))


def parse_entered(accepts: Accepts, raw: Any) -> Any:
    """The stored value of what a person typed (``None`` for blank), or ``NotAccepted``."""
    if raw is None or (isinstance(raw, str) and raw.strip() == ""):
        return None
    if isinstance(raw, bool):
        raise NotAccepted(
            _("%(value)s is not a value here; expected %(rule)s")
            % {"value": repr(raw), "rule": accepts.describe()}
        )
    if accepts.kind in ("int", "float"):
        number = parse_number(raw) if isinstance(raw, str) else float(raw)
        if not math.isfinite(number):
            raise NotAccepted(_("expected %(rule)s") % {"rule": accepts.describe()})
        if accepts.kind == "int" and not number.is_integer():
            raise NotAccepted(
                _("%(value)s is not a whole number; expected %(rule)s")
                % {"value": _shown(raw), "rule": accepts.describe()}
            )
        if (accepts.lo is not None and number < accepts.lo) or (
            accepts.hi is not None and number > accepts.hi
        ):
            raise NotAccepted(
                _("%(value)s is out of range; expected %(rule)s")
                % {"value": _shown(raw), "rule": accepts.describe()}
            )
        return int(number) if accepts.kind == "int" else number
    text = str(raw).strip()
    if accepts.kind == "choice":
        if text.lower() not in accepts.choices:
            raise NotAccepted(
                _("%(value)s is not a choice here; expected %(rule)s")
                % {"value": f'"{text}"', "rule": accepts.describe()}
            )
        return text.lower()
    if accepts.kind == "of":
        match = _OF.match(text)
        if not match or int(match[1]) > int(match[2]) or int(match[2]) == 0:
            raise NotAccepted(
                _("%(value)s is not a count; expected %(rule)s")
                % {"value": f'"{text}"', "rule": accepts.describe()}
            )
        return f"{int(match[1])} of {int(match[2])}"
    if len(text) > accepts.max_length:
        raise NotAccepted(
            _("too long (%(n)s characters); expected %(rule)s")
            % {"n": len(text), "rule": accepts.describe()}
        )
    return text


def _shown(raw: Any) -> str:
    return f'"{raw}"' if isinstance(raw, str) else f"{raw:g}"
