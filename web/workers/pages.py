"""Worker pages: list, detail, new and edit forms."""

from __future__ import annotations

import re
from typing import Any, TypeVar

from fastapi import APIRouter, Request
from fastapi.responses import HTMLResponse, Response
from sqlmodel import Session, col, select

from ergonomics.anthropometry import DEFAULT_POPULATION, POPULATIONS
from web.assessments.values import NotAccepted, parse_number
from web.audit.models import AuditEntry
from web.audit.sentences import sentence
from web.deps import LOGGED_IN, AdminUser, CurrentUser, SessionDep, SettingsDep
from web.forms import FormInvalid, form_fields, parse
from web.i18n.catalog import gettext as _
from web.i18n.catalog import speaking
from web.i18n.numbers import form_values
from web.pages import redirect, render, submit, user_language
from web.workers import anthropometry, erasure, segments, service
from web.workers.anthropometry import MEASURED, AnthropometryIn, check_against
from web.workers.models import Worker
from web.workers.router import WorkerDep
from web.workers.schemas import ErasureIn, SegmentMeasure, WorkerIn, WorkerUpdate

M = TypeVar("M", bound=WorkerIn)
pages = APIRouter(tags=["pages"], dependencies=LOGGED_IN, include_in_schema=False)


def _form(worker: Worker | None, values: dict[str, Any]) -> dict[str, Any]:
    return {
        "worker": worker,
        "values": values,
        "errors": {},
        "populations": POPULATIONS,
        "default_population": DEFAULT_POPULATION,
        "measured_fields": [m[0] for m in MEASURED],
    }


def _values(worker: Worker) -> dict[str, Any]:
    """The edit form's fields of ``worker`` (its anthropometry as the ``body_*`` fields)."""
    values = worker.model_dump(exclude={"anthropometry"})
    for key, value in (worker.anthropometry or {}).items():
        if value is not None:
            values[f"body_{key}"] = value
    return form_values(values)


#: The worker form's numbers: field, range, words (decimal comma read).
_NUMBERS: dict[str, tuple[float, float, str]] = {
    "stature_mm": (1000, 2300, "mm"),
    "mass_kg": (30, 250, "kg"),
} | {f"body_{name}": (lo, hi, "mm") for name, _d, lo, hi in MEASURED}


def _number(values: dict[str, Any], key: str, errors: dict[str, str]) -> float | None:
    raw = str(values.get(key, "")).strip()
    if raw == "":
        return None
    lo, hi, unit = _NUMBERS[key]
    try:
        number = parse_number(raw)
    except NotAccepted:
        errors[key] = _('"%(raw)s" is not a number; enter %(lo)g to %(hi)g %(unit)s') % {
            "raw": raw,
            "lo": lo,
            "hi": hi,
            "unit": unit,
        }
        return None
    if not lo <= number <= hi:
        errors[key] = _("%(value)s %(unit)s is out of range; enter %(lo)g to %(hi)g %(unit)s") % {
            "value": raw,
            "lo": lo,
            "hi": hi,
            "unit": unit,
        }
        return None
    return number


def _input(values: dict[str, Any]) -> dict[str, Any]:
    """The worker form as :class:`WorkerIn` data, or :class:`FormInvalid` in words beside each
    field (numbers with a decimal comma read; the anthropometry checked against the sex and
    stature)."""
    errors: dict[str, str] = {}
    data = {k: v for k, v in values.items() if not k.startswith("body_")}
    for key in ("stature_mm", "mass_kg"):
        number = _number(values, key, errors)
        if number is not None:
            data[key] = round(number) if key == "stature_mm" else number
    code = str(values.get("code", ""))
    if code and not _CODE.match(code):
        errors["code"] = _(
            "only letters A–Z, digits, - and _ (no umlauts or spaces), starting with a letter "
            "or digit: a pseudonym, never a name"
        )
    basis = values.get("body_basis", "")
    if basis:
        a: dict[str, Any] = {
            "population": values.get("body_population") or DEFAULT_POPULATION,
            "basis": basis,
        }
        if basis == "percentile":
            raw = str(values.get("body_percentile", ""))
            if not raw.isdigit():
                errors["body_percentile"] = _("choose the percentile")
            else:
                a["percentile"] = int(raw)
        elif basis == "measured":
            for name, *_r in MEASURED:
                number = _number(values, f"body_{name}", errors)
                if number is None and f"body_{name}" not in errors:
                    errors[f"body_{name}"] = _("enter the measured value in mm")
                a[name] = round(number) if number is not None else None
        else:
            errors["body_basis"] = _("choose percentile or measured")
        if not errors and a["population"] not in POPULATIONS:
            errors["body_population"] = _("choose a population from the list")
        if not errors and isinstance(data.get("stature_mm"), int):
            errors |= check_against(
                AnthropometryIn.model_validate(a), str(data.get("sex")), data["stature_mm"]
            )
        data["anthropometry"] = a
    if errors:
        raise FormInvalid(errors)
    return data


_CODE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_-]*$")


def _parse(model: type[M], values: dict[str, Any]) -> M:
    try:
        return parse(model, _input(values))
    except FormInvalid as exc:  # the nested anthropometry's fields by their form names
        raise FormInvalid(
            {
                (
                    f"body_{k.removeprefix('anthropometry.')}"
                    if k.startswith("anthropometry")
                    else k
                ): v
                for k, v in exc.errors.items()
            }
        ) from None


@pages.get("/workers", response_class=HTMLResponse)
async def worker_list(request: Request, session: SessionDep) -> Response:
    ctx: dict[str, Any] = {
        "workers": service.list_workers(session),
        "erased": None,
        "sentence": sentence,
    }
    pseudonym = request.query_params.get("erased", "")
    if pseudonym.startswith("erased-"):  # after an erasure that deleted the record
        query = select(AuditEntry).where(
            AuditEntry.action == "erase",
            col(AuditEntry.summary).contains(pseudonym, autoescape=True),
        )
        ctx["erased"] = session.exec(query.order_by(col(AuditEntry.id).desc())).first()
    return render(request, "workers/list.html", ctx)


@pages.get("/workers/new", response_class=HTMLResponse)
async def worker_new(request: Request) -> Response:
    return render(request, "workers/form.html", _form(None, {}))


@pages.post("/workers", response_class=HTMLResponse)
async def worker_create(request: Request, session: SessionDep, user: CurrentUser) -> Response:
    values = form_fields(await request.form())

    def action() -> str:
        worker = service.create_worker(session, _parse(WorkerIn, values), user=user)
        return f"/workers/{worker.id}"

    with speaking(user_language(request)):  # the form's messages in the user's language
        return submit(request, "workers/form.html", _form(None, values), action)


def _detail(session: Session, worker: Worker) -> dict[str, Any]:
    return {
        "worker": worker,
        "erasure_entry": _erasure_entry(session, worker.id) if worker.erasure else None,
        "sentence": sentence,
        "anthropometry_rows": anthropometry.rows(worker),
        "population": POPULATIONS.get((worker.anthropometry or {}).get("population", "")),
        "sessions": segments.sessions_of(session, worker.id),  # type: ignore[arg-type]
        "values": {},
        "errors": {},
    }


@pages.get("/workers/{worker_id}", response_class=HTMLResponse)
async def worker_detail(request: Request, worker: WorkerDep, session: SessionDep) -> Response:
    return render(request, "workers/detail.html", _detail(session, worker))


@pages.post("/workers/{worker_id}/segments", response_class=HTMLResponse)
async def worker_measure(
    request: Request,
    worker: WorkerDep,
    session: SessionDep,
    settings: SettingsDep,
    user: CurrentUser,
) -> Response:
    values = form_fields(await request.form())

    def action() -> str:
        data = parse(SegmentMeasure, values)
        segments.measure(
            session, settings, worker, session_id=data.session_id, version=data.version, user=user
        )
        return f"/workers/{worker.id}"

    return submit(
        request, "workers/detail.html", _detail(session, worker) | {"values": values}, action
    )


@pages.get("/workers/{worker_id}/edit", response_class=HTMLResponse)
async def worker_edit(request: Request, worker: WorkerDep) -> Response:
    return render(request, "workers/form.html", _form(worker, _values(worker)))


@pages.post("/workers/{worker_id}/edit", response_class=HTMLResponse)
async def worker_update(
    request: Request, worker: WorkerDep, session: SessionDep, user: CurrentUser
) -> Response:
    values = form_fields(await request.form())

    def action() -> str:
        service.update_worker(session, worker, _parse(WorkerUpdate, values), user=user)
        return f"/workers/{worker.id}"

    with speaking(user_language(request)):
        return submit(request, "workers/form.html", _form(worker, values), action)


def _erasure_entry(session: Session, worker_id: int | None) -> AuditEntry | None:
    """The audit entry of the worker's erasure (its sentence says what was erased)."""
    query = select(AuditEntry).where(
        AuditEntry.entity == "worker",
        AuditEntry.entity_id == worker_id,
        AuditEntry.action == "erase",
    )
    return session.exec(query.order_by(col(AuditEntry.id).desc())).first()


def _erase_context(session: Session, worker: Worker, values: dict[str, Any]) -> dict[str, Any]:
    return {"worker": worker, "plan": erasure.plan(session, worker), "values": values, "errors": {}}


@pages.get("/workers/{worker_id}/erase", response_class=HTMLResponse)
def worker_erase_review(
    request: Request, worker: WorkerDep, session: SessionDep, user: AdminUser
) -> Response:
    """The confirmation step: what erasing will do, both ways, before anything happens."""
    if worker.erasure == erasure.ERASURE["delete"]:
        return redirect(f"/workers/{worker.id}")
    return render(request, "workers/erase.html", _erase_context(session, worker, {}))


@pages.post("/workers/{worker_id}/erase", response_class=HTMLResponse)
async def worker_erase(
    request: Request,
    worker: WorkerDep,
    session: SessionDep,
    settings: SettingsDep,
    user: AdminUser,
) -> Response:
    values = form_fields(await request.form())
    ctx = _erase_context(session, worker, values)
    worker_id, code = worker.id, worker.code

    def action() -> str:
        errors = {}
        if values.get("mode") not in erasure.MODES:
            errors["mode"] = _("choose to pseudonymise or to delete")
        if values.get("confirm_code", "") != code:
            errors["confirm_code"] = _("type the code %(code)s exactly as shown") % {"code": code}
        if errors:
            raise FormInvalid(errors)
        data = parse(ErasureIn, {k: values.get(k) for k in ("mode", "version", "token")})
        result = erasure.erase(
            session,
            settings,
            worker,
            mode=data.mode,
            version=data.version,
            token=data.token,
            user=user,
        )
        if result.worker_deleted:
            return f"/workers?erased={result.pseudonym}"
        return f"/workers/{worker_id}"

    with speaking(user_language(request)):
        return submit(request, "workers/erase.html", ctx, action)
