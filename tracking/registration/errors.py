"""Why a registration cannot be made from the data given.

::

    ErgotrackError
    └── RegistrationError     bad or insufficient registration input; the message says what
                              to do (walk more, one person only, check the clocks ...)
"""

from __future__ import annotations

from typing import Any

from tracking.errors import ErgotrackError


class RegistrationError(ErgotrackError):
    """The registration input cannot give a trustworthy result; ``reason`` says why (English),
    ``code`` names the case for machines (a client translates by it, with ``params``: the
    sensors and numbers of the message; ``sensor`` is among them where one is to blame)."""

    def __init__(
        self,
        reason: str,
        *,
        sensor: str | None = None,
        code: str = "registration_failed",
        params: dict[str, Any] | None = None,
    ) -> None:
        self.reason = reason
        self.sensor = sensor
        self.code = code
        self.params = dict(params or {}) | ({"sensor": sensor} if sensor else {})
        super().__init__(f"sensor {sensor!r}: {reason}" if sensor else reason)
