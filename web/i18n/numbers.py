"""Figures in the reader's language: the decimal comma where the language writes one.

A figure is rounded once, the same for every language, by Python's own formatting (what the
English pages and sheets have always shown); Babel's ``format_decimal`` then writes that
rounded decimal with the locale's symbols, so the German sheet shows "0,4 kg" where the
English one shows "0.4 kg", never a differently rounded figure. Digits are not grouped
(the tables hold millimetres and seconds such as 1750, as the English ones do).

Stored text (a sheet's fields, the notes' English ``note``, the audit log) keeps the point:
only what is shown is written in the reader's locale.
"""

from __future__ import annotations

import math
import re
from decimal import Decimal
from typing import Any

from babel.numbers import format_decimal

from web.i18n.catalog import DEFAULT, current

#: A number as Python writes it in fixed notation ("0.4", "-12", "+1.25").
_NUMBER = re.compile(r"^([+-]?)(\d+)(?:\.(\d+))?$")
#: A decimal inside a text ("0.4 kg"), not part of a longer dotted run ("1.2.3", "v1.2").
_DECIMAL_IN_TEXT = re.compile(r"(?<![\w.])\d+\.\d+(?![\w.]|\.\d)")


def number(value: float | int | str | None, digits: int = 1) -> str:
    """``value`` for the page or sheet, in the current language: a whole number as it is,
    another one with ``digits`` decimals (``0.4`` → "0.4" in English, "0,4" in German); a
    text already formatted (``"%+g" | format(x)``) is only written in the locale; ``None``
    gives ""."""
    if value is None:
        return ""
    if isinstance(value, str):
        return written(value)
    if isinstance(value, int) or float(value).is_integer():
        return written(str(int(value)))
    return written(f"{value:.{digits}f}")


def written(text: str, language: str | None = None) -> str:
    """A number as Python formats it (``"0.4"``, ``"-12.25"``, ``"+3"``) in the locale of
    ``language`` (the current one by default), with its digits as they are; any other text
    (``"1e-05"``, ``"inf"``, words) as it is."""
    language = language or current()
    if language == DEFAULT:
        return text
    m = _NUMBER.match(text)
    if m is None:
        return text
    sign, whole, fraction = m.groups()
    pattern = "0." + "0" * len(fraction) if fraction else "0"
    digits = f"{whole}.{fraction}" if fraction else whole
    shown = format_decimal(Decimal(digits), format=pattern, locale=language)
    return f"{sign}{shown}" if sign else shown


def decimals_in(text: str) -> str:
    """``text`` with each decimal in it ("0.4 kg, 30 N", "0.85 · 1.00") written in the
    current locale; the English text as it is."""
    if current() == DEFAULT:
        return text
    return _DECIMAL_IN_TEXT.sub(lambda m: written(m[0]), text)


def form_values(values: dict[str, Any]) -> dict[str, Any]:
    """A form's stored values with each decimal number written in the current locale, every
    digit kept (``81.5`` → "81,5" in German): the forms read the comma back as the same
    number. Other values as they are."""
    return {
        k: written(str(v)) if isinstance(v, float) and math.isfinite(v) else v
        for k, v in values.items()
    }
