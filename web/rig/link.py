"""The web app's one link to the fusion service (``ERGOTRACK_FUSION_URL``).

:class:`FusionLink` is the small interface the rig and live pages need; :class:`HttpFusionLink`
talks to a fusion service over HTTP with httpx (a demo running everything in one process serves
the fusion app on loopback with ``tracking.services.server.BackgroundServer`` and passes its URL,
or passes any other object with these methods to ``create_app(..., fusion=...)``).

Errors of the service become :class:`FusionUnavailable` (not reachable, 502 for the API) or
:class:`FusionRefused` (it answered with an error: the message is its ``detail``, said in the
user's language by its ``code``).
"""

from __future__ import annotations

import threading
import time
from typing import Any, Protocol, Self

import httpx

from tracking.body import SensorFrame
from tracking.services import frame_from_json
from tracking.services.keys import auth_header
from web.errors import Conflict
from web.i18n.catalog import N_
from web.i18n.notes import Note, msg, render
from web.rig.service_words import refusal_note


class _Said(Conflict):
    """An error of the fusion link with its structured ``note`` (``web.i18n.notes``) beside
    its message: the message is in the language of the request that met it; a reader in
    another thread or language (a live recording's problem) renders the note instead."""

    def __init__(self, message: str, *, note: Note = "", code: str = "") -> None:
        super().__init__(message)
        self.note: Note = note or message
        self.code = code

    @classmethod
    def saying(cls, note: Note, *, code: str = "") -> Self:
        return cls(render(note), note=note, code=code)


class FusionRefused(_Said):
    """The fusion service answered with an error (409, its message in the user's language
    by the service's ``code`` where it sent one, ``web.rig.service_words``)."""


class FusionUnavailable(_Said):
    """The fusion service cannot be reached (502)."""

    status = 502


class FusionLink(Protocol):
    """What the web app asks of the fusion service."""

    url: str

    def status(self) -> dict[str, Any]:
        """``{"registered", "sensors": [{sensor_id, url, online, offset_ms, frames, fps, ...}],
        "frames_in", "fused_frames", "issues"}``."""
        ...

    def registration(self) -> dict[str, Any]:
        """``{"state": idle|capturing|registering|done|failed, "progress", "failure",
        "result"}``."""
        ...

    def start_registration(self, seconds: float) -> dict[str, Any]: ...

    def accept_registration(self) -> dict[str, Any]: ...

    def latest_frame(self, after: int, wait_s: float) -> SensorFrame | None:
        """The newest fused frame after frame number ``after`` (``None``: none came in time)."""
        ...

    def frames_since(self, since: int, wait_s: float) -> list[SensorFrame]:
        """Every buffered fused frame after frame number ``since``, oldest first."""
        ...

    def close(self) -> None: ...


class HttpFusionLink:
    """:class:`FusionLink` over HTTP; ``token`` is the service's bearer token, sent with
    every request (control needs it, and reading a ``--closed`` service)."""

    def __init__(self, url: str, token: str = "", *, timeout_s: float = 3.0) -> None:
        self.url = url.rstrip("/") + "/"
        headers = auth_header(token)
        self._client = httpx.Client(base_url=self.url, timeout=timeout_s, headers=headers)
        self._rates: dict[str, tuple[float, int, float | None]] = {}
        self._lock = threading.Lock()

    def _call(self, method: str, path: str, **kwargs: Any) -> Any:
        try:
            response = self._client.request(method, path, **kwargs)
        except httpx.HTTPError as exc:
            raise FusionUnavailable.saying(
                msg(
                    N_("the fusion service at %(url)s is not reachable (%(error)s)"),
                    url=self.url,
                    error=f"{type(exc).__name__}: {exc}",
                )
            ) from None
        if response.status_code == 401:
            which = (
                N_(
                    "the fusion service at %(url)s refused the token: set "
                    "ERGOTRACK_FUSION_TOKEN_FILE (or ERGOTRACK_FUSION_TOKEN) to its token"
                )
                if self._client.headers.get("authorization")
                else N_(
                    "the fusion service at %(url)s needs a token: set "
                    "ERGOTRACK_FUSION_TOKEN_FILE (or ERGOTRACK_FUSION_TOKEN) to its token"
                )
            )
            raise FusionRefused.saying(msg(which, url=self.url))
        if response.status_code >= 400:
            try:
                body = response.json()
            except ValueError:
                body = None
            if not isinstance(body, dict):
                body = {"detail": response.text}
            detail = str(body.get("detail", response.text))
            raise FusionRefused.saying(
                msg(
                    N_("the fusion service refused: %(detail)s"),
                    detail=refusal_note(body.get("code"), body.get("params"), detail),
                ),
                code=str(body.get("code") or ""),
            )
        if response.status_code == 304 or not response.content:
            return None  # nothing new (a 304, or an empty answer): not an error
        try:
            return response.json()
        except ValueError:
            raise FusionRefused.saying(
                msg(
                    N_(
                        "the fusion service answered %(path)s with something that is not JSON "
                        "(%(body)s)"
                    ),
                    path=path,
                    body=repr(response.content[:60]),
                )
            ) from None

    def status(self) -> dict[str, Any]:
        status: dict[str, Any] = self._call("GET", "fusion/status")
        now = time.monotonic()
        with self._lock:
            for node in status.get("sensors", []):
                if isinstance(node.get("fps"), int | float):
                    continue  # the fusion service measures it from the frames' timestamps
                key = node.get("sensor_id") or node["url"]
                last = self._rates.get(key)
                fps = last[2] if last else None
                if last and now - last[0] >= 0.5:
                    fps = (node["frames"] - last[1]) / (now - last[0])
                if not last or now - last[0] >= 0.5:
                    self._rates[key] = (now, node["frames"], fps)
                node["fps"] = None if fps is None else round(fps, 1)
        return status

    def registration(self) -> dict[str, Any]:
        result: dict[str, Any] = self._call("GET", "registration")
        return result

    def start_registration(self, seconds: float) -> dict[str, Any]:
        result: dict[str, Any] = self._call(
            "POST", "registration/start", params={"seconds": seconds}
        )
        return result

    def accept_registration(self) -> dict[str, Any]:
        result: dict[str, Any] = self._call("POST", "registration/accept")
        return result

    def latest_frame(self, after: int, wait_s: float) -> SensorFrame | None:
        data = self._call(
            "GET",
            "frames/latest",
            params={"after": after, "wait": wait_s},
            timeout=wait_s + 3.0,
        )
        if data is None:
            return None
        frame = frame_from_json(data)
        return frame if frame.frame_number > after else None

    def frames_since(self, since: int, wait_s: float) -> list[SensorFrame]:
        data = self._call(
            "GET",
            "frames",
            params={"since": since, "wait": wait_s, "limit": 1000},
            timeout=wait_s + 3.0,
        )
        return [frame_from_json(item) for item in data or []]

    def close(self) -> None:
        self._client.close()
