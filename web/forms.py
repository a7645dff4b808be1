"""HTML forms → the API's schemas, and validation errors back onto the form's fields."""

from __future__ import annotations

import copy
import re
from typing import Any, TypeVar

from pydantic import BaseModel
from pydantic import ValidationError as PydanticValidationError
from starlette.datastructures import FormData

from web.errors import Invalid, validation_errors
from web.i18n.catalog import gettext as _

M = TypeVar("M", bound=BaseModel)

_ROW = re.compile(r"^(?P<group>[a-z_]+)-(?P<index>\d+)-(?P<field>[a-z_]+)$")


def form_fields(form: FormData, *, skip: tuple[str, ...] = ("csrf_token",)) -> dict[str, Any]:
    """Plain fields as strings; ``tasks-0-name`` style rows as ``{"tasks": [{...}, ...]}``.

    A row whose fields are all blank is dropped (forms show a few empty rows for new items).
    """
    data: dict[str, Any] = {}
    rows: dict[str, dict[int, dict[str, str]]] = {}
    for key, value in form.multi_items():
        if key in skip or not isinstance(value, str):
            continue
        match = _ROW.match(key)
        if match:
            group = rows.setdefault(match["group"], {})
            group.setdefault(int(match["index"]), {})[match["field"]] = value.strip()
        else:
            data[key] = value.strip()
    for name, by_index in rows.items():
        data[name] = [
            {k: v for k, v in row.items() if v != ""}
            for _, row in sorted(by_index.items())
            if any(v != "" for v in row.values())
        ]
    return data


def blank_to_none(data: dict[str, Any], *keys: str) -> dict[str, Any]:
    """Empty form strings of optional fields → ``None``."""
    return {k: (None if k in keys and v == "" else v) for k, v in data.items()}


class FormInvalid(Exception):
    """A form failed validation; ``errors`` maps field names (``tasks.0.name``) to messages."""

    def __init__(self, errors: dict[str, str]) -> None:
        super().__init__("; ".join(f"{k}: {v}" for k, v in errors.items()))
        self.errors = errors


_DECIMAL_COMMA = re.compile(r"^\s*[-+]?\d*,\d+\s*$")


def _with_decimal_points(data: Any, errors: list[Any]) -> Any | None:
    """``data`` with "60,5" read as 60.5 wherever a number was refused for its decimal comma
    (German forms), or ``None`` where no such number was refused."""
    changed = False
    for e in errors:
        if e.get("type") not in ("float_parsing", "decimal_parsing"):
            continue
        value = e.get("input")
        if not isinstance(value, str) or not _DECIMAL_COMMA.match(value):
            continue
        *path, last = e.get("loc", ())
        node = data
        for p in path:
            node = node[p]
        node[last] = value.strip().replace(",", ".")
        changed = True
    return data if changed else None


def parse(model: type[M], data: dict[str, Any]) -> M:
    """``model`` from form data, or :class:`FormInvalid` naming every wrong field. A decimal
    comma ("60,5") is read as a decimal point where a number is expected."""
    try:
        try:
            return model.model_validate(data)
        except PydanticValidationError as first:
            fixed = _with_decimal_points(copy.deepcopy(data), first.errors())
            if fixed is None:
                raise
            return model.model_validate(fixed)
    except PydanticValidationError as exc:
        errors: dict[str, str] = {}
        for e in validation_errors(exc.errors()):
            errors.setdefault(e["loc"], e["msg"])
        raise FormInvalid(errors) from None


def version_field(form: FormData) -> int:
    """The hidden ``version`` field of a delete or action form (422 if missing or not a number)."""
    raw = form.get("version")
    if not isinstance(raw, str) or not raw.strip().isdigit():
        raise Invalid(
            _("the form has no valid version field; reload the page"),
            errors=[{"loc": "version", "msg": _("missing or not a whole number")}],
        )
    return int(raw)
