"""Schema pieces every domain uses: strict input, names, lists with count, versioned edits."""

from __future__ import annotations

from typing import Annotated, Any, ClassVar, Generic, TypeVar

from fastapi import Path
from pydantic import BaseModel, ConfigDict, Field, StringConstraints, model_validator

T = TypeVar("T")

#: The largest id, version, count or offset the API accepts: a PostgreSQL ``INTEGER``
#: column's (SQLite's is larger). A larger number is a 422 that says so, never a database
#: error.
MAX_ID = 2**31 - 1
#: A row id, a version, a count or an offset in a request body or query.
Id = Annotated[int, Field(ge=1, le=MAX_ID)]
Count = Annotated[int, Field(ge=0, le=MAX_ID)]
#: A row id in the path (``/api/stations/{station_id}``).
PathId = Annotated[int, Path(ge=1, le=MAX_ID)]

Name = Annotated[str, StringConstraints(strip_whitespace=True, min_length=1, max_length=200)]
ShortName = Annotated[str, StringConstraints(strip_whitespace=True, min_length=1, max_length=100)]


class Input(BaseModel):
    """Input: unknown fields, NaN and infinity are errors, not silently dropped or stored."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


class RoundTrip(BaseModel):
    """Input that takes back what a GET returned: the fields named in ``READ_ONLY`` (times,
    measurements the server made) are accepted and dropped; ``id``, when sent, is kept so the
    route can check that it names the row being changed."""

    READ_ONLY: ClassVar[frozenset[str]] = frozenset({"created_at", "updated_at"})

    id: int | None = Field(
        default=None, ge=1, le=MAX_ID, description="read-only: if sent, the id of this row"
    )

    @model_validator(mode="before")
    @classmethod
    def _drop_read_only(cls, data: Any) -> Any:
        if isinstance(data, dict):
            return {k: v for k, v in data.items() if k not in cls.READ_ONLY}
        return data


def check_same_id(sent: int | None, row_id: int | None, what: str) -> None:
    """A body's ``id`` must be the path's (a GET of one row sent back to another is a 422)."""
    from web.errors import Invalid
    from web.i18n.catalog import gettext as _

    if sent is not None and sent != row_id:
        message = _("the body is %(what)s %(sent)s, the address %(what)s %(id)s") % {
            "what": _(what),
            "sent": sent,
            "id": row_id,
        }
        raise Invalid(message, errors=[{"loc": "id", "msg": message}])


class Output(BaseModel):
    model_config = ConfigDict(from_attributes=True)


class Page(BaseModel, Generic[T]):
    data: list[T]
    count: int


class Versioned(BaseModel):
    """The version the client edited; a newer one in the database gives 409."""

    version: int = Field(ge=1, le=MAX_ID, description="the version this edit was made from")
