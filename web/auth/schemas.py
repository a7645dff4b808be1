"""What the auth API accepts and returns."""

from __future__ import annotations

from datetime import datetime

from pydantic import BaseModel, ConfigDict, Field, field_validator

from web.auth.models import Role
from web.auth.security import MIN_PASSWORD_LENGTH
from web.i18n.catalog import gettext as _


class LoginIn(BaseModel):
    model_config = ConfigDict(extra="forbid")

    username: str = Field(min_length=1, max_length=64)
    password: str = Field(min_length=1, max_length=1024)


class UserCreate(BaseModel):
    model_config = ConfigDict(extra="forbid")

    username: str = Field(min_length=2, max_length=64, pattern=r"^[A-Za-z0-9][A-Za-z0-9._-]*$")
    full_name: str = Field(default="", max_length=200)
    role: Role = Role.EXPERT
    password: str = Field(max_length=1024)

    @field_validator("password")
    @classmethod
    def _long_enough(cls, password: str) -> str:
        if len(password) < MIN_PASSWORD_LENGTH:
            raise ValueError(_("must have at least %(n)s characters") % {"n": MIN_PASSWORD_LENGTH})
        return password


class UserPublic(BaseModel):
    model_config = ConfigDict(from_attributes=True)

    id: int
    username: str
    full_name: str
    role: Role
    is_active: bool
    created_at: datetime


class Me(BaseModel):
    user: UserPublic
    #: Send it back as the ``X-CSRF-Token`` header on every POST, PUT, PATCH and DELETE.
    csrf_token: str


class ThrottlePublic(BaseModel):
    """Failed logins counted for a user name or a client address (``/api/auth/throttles``)."""

    model_config = ConfigDict(from_attributes=True)

    id: int
    kind: str
    key: str
    failures: int
    last_failure_at: datetime
    blocked_until: datetime
    locked_at: datetime | None
