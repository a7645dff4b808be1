"""A recording import streamed from the request to its destination.

The multipart body is parsed as it arrives (python-multipart's streaming parser, fed from
``request.stream()``): the form's fields are kept (small, bounded), the file's bytes go
straight into a temporary file in the recordings folder, hashed on the way, and the import
is refused (413) the moment the file passes ``ERGOTRACK_UPLOAD_MAX_MB``, while the rest is
still on its way. Nothing is spooled whole anywhere else first: the temporary file is the one
:func:`~web.sessions.service.import_recording` checks and then moves into place (or deletes).

A form sent by a browser carries its CSRF token as a field; it must come before the file
(the page's form puts it first), so a request without the right one is refused before any of
its file is written.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, TYPE_CHECKING

from python_multipart.exceptions import FormParserError
from python_multipart.multipart import MultipartParser, parse_options_header
from starlette.concurrency import run_in_threadpool
from starlette.requests import Request

from web.auth.security import same_token
from web.errors import Forbidden, Invalid, TooLarge
from web.i18n.catalog import gettext as _

if TYPE_CHECKING:  # a typed dict the library declares for type checkers only
    from python_multipart.multipart import MultipartCallbacks

#: A form field's longest value (the notes: 10 000 characters, up to 4 bytes each).
FIELD_MAX_BYTES = 64 << 10
#: Fields a form may have (the import form has four).
MAX_FIELDS = 16


@dataclass
class ReceivedFile:
    """An upload written to ``path`` (a temporary file the caller moves or deletes):
    ``sha256`` of its bytes, ``size`` in bytes, and the name the client gave it."""

    path: Path
    sha256: str
    size: int
    filename: str


@dataclass
class StreamedForm:
    """The form's fields (text) and its one file, if it had one."""

    fields: dict[str, str] = field(default_factory=dict)
    file: ReceivedFile | None = None


class _Reader:
    """The parser's callbacks: fields into memory, the file part into a file in ``folder``."""

    def __init__(
        self, folder: Path, file_field: str, max_file_bytes: int, csrf_token: str | None
    ) -> None:
        self.folder = folder
        self.file_field = file_field
        self.max_file_bytes = max_file_bytes
        self.csrf_token = csrf_token
        self.form = StreamedForm()
        self._header_name = b""
        self._header_value = b""
        self._disposition = b""
        self._name: str | None = None
        self._value = bytearray()
        self._out: IO[bytes] | None = None
        self._path: Path | None = None
        self._filename = ""
        self._digest = hashlib.sha256()
        self._size = 0
        #: File bytes parsed but not written yet: written off the event loop per chunk.
        self.pending: list[bytes] = []
        self.file_done = False

    # python-multipart's callbacks (synchronous, called from ``parser.write``).
    def on_part_begin(self) -> None:
        self._disposition, self._name = b"", None
        self._value.clear()

    def on_header_field(self, data: bytes, start: int, end: int) -> None:
        self._header_name += data[start:end]

    def on_header_value(self, data: bytes, start: int, end: int) -> None:
        self._header_value += data[start:end]
        if len(self._header_value) > FIELD_MAX_BYTES:
            raise Invalid(_("a part's header of the form is too long"))

    def on_header_end(self) -> None:
        if self._header_name.lower() == b"content-disposition":
            self._disposition = self._header_value
        self._header_name, self._header_value = b"", b""

    def on_headers_finished(self) -> None:
        _value, options = parse_options_header(self._disposition)
        name = options.get(b"name")
        if name is None:
            raise Invalid(_("a part of the form has no name (Content-Disposition)"))
        self._name = name.decode("utf-8", "replace")
        if b"filename" not in options:
            if len(self.form.fields) >= MAX_FIELDS:
                raise Invalid(_("the form has more than %(n)s fields") % {"n": MAX_FIELDS})
            return
        if self._name != self.file_field:
            raise Invalid(
                _("unexpected file field '%(name)s': the recording goes in '%(field)s'")
                % {"name": self._name, "field": self.file_field},
                errors=[{"loc": self._name, "msg": _("unexpected file")}],
            )
        if self._out is not None or self.file_done:
            raise Invalid(
                _("send one recording per import"),
                errors=[{"loc": self.file_field, "msg": _("more than one file")}],
            )
        if self.csrf_token is not None and not same_token(
            self.form.fields.get("csrf_token"), self.csrf_token
        ):
            raise Forbidden(
                _(
                    "missing or wrong CSRF token (it must come before the file): reload the "
                    "page and send the form again"
                )
            )
        self._filename = options[b"filename"].decode("utf-8", "replace")
        fd, path = tempfile.mkstemp(prefix=".upload-", suffix=".tmp", dir=self.folder)
        self._path = Path(path)
        self._out = os.fdopen(fd, "wb")

    def on_part_data(self, data: bytes, start: int, end: int) -> None:
        if self._out is None:
            if len(self._value) + end - start > FIELD_MAX_BYTES:
                raise Invalid(
                    _("the form field '%(name)s' is longer than %(kib)s KiB")
                    % {"name": self._name, "kib": FIELD_MAX_BYTES >> 10},
                    errors=[{"loc": self._name or "", "msg": "too long"}],
                )
            self._value += data[start:end]
            return
        self._size += end - start
        if self._size > self.max_file_bytes:
            raise TooLarge(
                _(
                    "the file is larger than the import limit of %(mib)s MiB "
                    "(ERGOTRACK_UPLOAD_MAX_MB); nothing was stored"
                )
                % {"mib": self.max_file_bytes >> 20},
                errors=[{"loc": self.file_field, "msg": _("too large")}],
            )
        self.pending.append(data[start:end])

    def on_part_end(self) -> None:
        if self._out is None:
            assert self._name is not None
            self.form.fields[self._name] = self._value.decode("utf-8", "replace")
        else:
            self.file_done = True

    def callbacks(self) -> MultipartCallbacks:
        return {
            "on_part_begin": self.on_part_begin,
            "on_part_data": self.on_part_data,
            "on_part_end": self.on_part_end,
            "on_header_field": self.on_header_field,
            "on_header_value": self.on_header_value,
            "on_header_end": self.on_header_end,
            "on_headers_finished": self.on_headers_finished,
        }

    @property
    def writing(self) -> bool:
        """The file part has begun and its file is open."""
        return self._out is not None

    @property
    def to_write(self) -> bool:
        """Bytes to write, or a finished file to close."""
        return bool(self.pending) or (self.file_done and self._out is not None)

    # Off the event loop (a worker thread): the disk and the hash.
    def write_pending(self) -> None:
        out, pending = self._out, self.pending
        self.pending = []
        assert out is not None
        for chunk in pending:
            self._digest.update(chunk)
            out.write(chunk)
        if self.file_done:
            out.close()
            self._out = None

    def finish(self) -> StreamedForm:
        if self._path is not None and self.file_done:
            self.form.file = ReceivedFile(
                self._path, self._digest.hexdigest(), self._size, self._filename
            )
        return self.form

    def discard(self) -> None:
        if self._out is not None:
            self._out.close()
            self._out = None
        if self._path is not None:
            self._path.unlink(missing_ok=True)


async def stream_form(
    request: Request,
    folder: Path,
    *,
    max_file_bytes: int,
    file_field: str = "file",
) -> StreamedForm:
    """Read ``request``'s multipart body as it arrives; the file part (``file_field``) is
    written to a temporary file in ``folder``, which the caller owns once this returns
    (moves or deletes it). A request whose CSRF check was left to its stream (a form
    without the header, :func:`web.deps.check_csrf`) must carry the login's token in its
    ``csrf_token`` field before the file part begins.

    Raises :class:`~web.errors.TooLarge` as soon as the file passes ``max_file_bytes``,
    :class:`~web.errors.Invalid` for a body that is not a well-formed multipart form,
    :class:`~web.errors.Forbidden` for a missing or wrong CSRF token; nothing is left in
    ``folder`` then."""
    ctype, options = parse_options_header(request.headers.get("content-type", ""))
    boundary = options.get(b"boundary")
    if ctype != b"multipart/form-data" or not boundary:
        raise Invalid(
            _("an import is sent as multipart/form-data (with its boundary), got %(type)s")
            % {"type": repr(request.headers.get("content-type") or "no Content-Type")}
        )
    folder.mkdir(parents=True, exist_ok=True)
    csrf_token = getattr(request.state, "csrf_in_stream", None)
    reader = _Reader(folder, file_field, max_file_bytes, csrf_token)
    parser = MultipartParser(boundary, reader.callbacks())
    try:
        async for chunk in request.stream():
            parser.write(chunk)
            if reader.to_write:
                await run_in_threadpool(reader.write_pending)
        parser.finalize()
        if reader.writing:
            raise Invalid(
                _("the form ended inside its file: the upload was cut off"),
                errors=[{"loc": file_field, "msg": _("incomplete")}],
            )
    except FormParserError as exc:
        reader.discard()
        raise Invalid(
            _("the form is not well-formed multipart data (%(why)s)") % {"why": exc}
        ) from None
    except BaseException:
        reader.discard()
        raise
    return reader.finish()
