"""pydantic's validation errors in words a user understands, in the user's language.

pydantic says ``String should match pattern '^[A-Za-z0-9][A-Za-z0-9_-]*$'`` or ``Input should
be a valid number, unable to parse string as a number``; a form says what is allowed and what
arrived instead: ``may hold only letters A–Z, digits, - and _ (first a letter or a digit); got
"W-Ü-200"``. Messages of our own validators (``value_error``) are kept, without pydantic's
"Value error, " prefix.
"""

from __future__ import annotations

from typing import Any

from web.i18n.catalog import N_
from web.i18n.catalog import gettext as _
from web.i18n.numbers import written

#: Known patterns in words.
PATTERNS = {
    r"^[A-Za-z0-9][A-Za-z0-9_-]*$": N_(
        "may hold only letters A–Z, digits, - and _ (first a letter or a digit)"
    ),
}


#: Input of the wrong shape: pydantic's English words (kept for English readers), translated.
_SHAPES = {
    "list_type": N_("Input should be a valid list"),
    "dict_type": N_("Input should be a valid dictionary"),
    "string_type": N_("Input should be a valid string"),
    "extra_forbidden": N_("Extra inputs are not permitted"),
}
_LIST_LENGTH = {
    "too_long": N_("List should have at most %(n)s items after validation, not %(actual)s"),
    "too_short": N_("List should have at least %(n)s items after validation, not %(actual)s"),
}


def _got(value: Any) -> str:
    text = str(value)
    return f'"{text[:60]}{"…" if len(text) > 60 else ""}"'


def _limit(value: Any) -> str:
    """A bound as people write it: 0 for 0.0, 1000 for 1000.0."""
    return written(f"{value:g}") if isinstance(value, int | float) else str(value)


def in_words(error: dict[str, Any]) -> str:
    """One pydantic error dict (``type``, ``msg``, ``input``, ``ctx``) as a sentence."""
    kind = str(error.get("type", ""))
    ctx = error.get("ctx") or {}
    value = error.get("input")
    msg = str(error.get("msg", ""))
    if kind == "string_pattern_mismatch":
        rule = PATTERNS.get(str(ctx.get("pattern", "")))
        allowed = _(rule) if rule else _("has characters that are not allowed here")
        return _("%(rule)s; got %(value)s") % {"rule": allowed, "value": _got(value)}
    if kind in ("float_parsing", "float_type", "decimal_parsing"):
        return _("%(value)s is not a number") % {"value": _got(value)}
    if kind in ("int_parsing", "int_type", "int_from_float"):
        return _("%(value)s is not a whole number") % {"value": _got(value)}
    if kind in ("bool_parsing", "bool_type"):
        return _("%(value)s is neither yes nor no") % {"value": _got(value)}
    if kind == "greater_than_equal":
        return _("must be at least %(limit)s; got %(value)s") % {
            "limit": _limit(ctx.get("ge")),
            "value": _got(value),
        }
    if kind == "greater_than":
        return _("must be more than %(limit)s; got %(value)s") % {
            "limit": _limit(ctx.get("gt")),
            "value": _got(value),
        }
    if kind == "less_than_equal":
        return _("must be at most %(limit)s; got %(value)s") % {
            "limit": _limit(ctx.get("le")),
            "value": _got(value),
        }
    if kind == "less_than":
        return _("must be less than %(limit)s; got %(value)s") % {
            "limit": _limit(ctx.get("lt")),
            "value": _got(value),
        }
    if kind == "string_too_short":
        if ctx.get("min_length") == 1:
            return _("must not be empty")
        return _("needs at least %(n)s characters") % {"n": ctx.get("min_length")}
    if kind == "string_too_long":
        return _("may have at most %(n)s characters") % {"n": ctx.get("max_length")}
    if kind == "missing":
        return _("is required")
    if kind in ("literal_error", "enum"):
        return _("choose one of %(choices)s; got %(value)s") % {
            "choices": ctx.get("expected", ""),
            "value": _got(value),
        }
    if kind == "finite_number":
        return _("must be a finite number")
    # pydantic's own sentences, which English readers keep as they were, in other languages.
    if kind in _SHAPES:
        return _(_SHAPES[kind])
    if kind in ("too_long", "too_short") and ctx.get("field_type") == "List":
        limit = "max_length" if kind == "too_long" else "min_length"
        return _(_LIST_LENGTH[kind]) % {"n": ctx.get(limit), "actual": ctx.get("actual_length")}
    if kind == "value_error":
        return msg.removeprefix("Value error, ")
    return msg
