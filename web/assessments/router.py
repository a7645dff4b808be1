"""``/api/assessments``: sheets (draft → final, revisions) and their PDF."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, Depends, Request
from fastapi.responses import Response
from sqlmodel import Session

from tracking.recording import read_recording
from web.analysis.service import page_context
from web.assessments import service
from web.assessments.frozen import KEPT, thaw
from web.assessments.models import Assessment
from web.assessments.pdf import html_to_pdf
from web.assessments.schemas import AssessmentCreate, AssessmentPublic, AssessmentUpdate, Finalize
from web.assessments.sheet import SECTIONS
from web.auth.models import User
from web.auth.roles import SIGNS_OFF
from web.deps import LOGGED_IN, CurrentUser, SessionDep, SettingsDep, require_role
from web.i18n import catalog
from web.pages import user_language
from web.schemas import Page, PathId
from web.sessions.service import get_session, stored_path
from web.settings import Settings

router = APIRouter(prefix="/api/assessments", tags=["assessments"], dependencies=LOGGED_IN)


async def valid_assessment(assessment_id: PathId, session: SessionDep) -> Assessment:
    return service.get_assessment(session, assessment_id)


AssessmentDep = Annotated[Assessment, Depends(valid_assessment)]
#: A user who may sign a sheet off (experts and admins, ``web.auth.roles.SIGNS_OFF``).
SignerUser = Annotated[User, Depends(require_role(*SIGNS_OFF))]


def live_context(session: Session, settings: Settings, a: Assessment) -> dict[str, Any]:
    """The records and analysis of a sheet's session as they are now."""
    row, station, worker = service.context(session, a)
    return {
        "row": row,
        "station": station,
        "worker": worker,
        **page_context(session, row, lambda: read_recording(stored_path(settings, row))),
    }


def signing_context(session: Session, settings: Settings, a: Assessment) -> dict[str, Any]:
    """:func:`live_context` for a sign-off: besides, in ``drawn``, the plots, key frames and
    critical postures drawn in every language the app offers, so that the frozen sheet reads
    in its reader's language what was drawn at sign-off (:func:`web.assessments.frozen.thaw`)."""
    records = live_context(session, settings, a)
    drawn = {catalog.current(): records}
    for language in catalog.LANGUAGES:
        if language not in drawn:
            with catalog.speaking(language):
                drawn[language] = live_context(session, settings, a)
    return records | {"drawn": {lang: {k: c.get(k) for k in KEPT} for lang, c in drawn.items()}}


def sheet_context(session: Session, settings: Settings, a: Assessment) -> dict[str, Any]:
    """What the sheet templates (page and PDF) show: a final sheet its frozen document, a
    draft the records as they are now."""
    signer = session.get(User, a.signed_off_by_id) if a.signed_off_by_id else None
    records = thaw(a.frozen) if a.frozen else live_context(session, settings, a)
    return {
        "sheet": a,
        "sections": SECTIONS,
        "signer": signer,
        "signs_off": SIGNS_OFF,
        **records,
    }


@router.get("", response_model=Page[AssessmentPublic])
async def list_assessments(session: SessionDep) -> Page[AssessmentPublic]:
    rows = service.list_assessments(session)
    return Page(data=[AssessmentPublic.model_validate(r) for r in rows], count=len(rows))


@router.post("", response_model=AssessmentPublic, status_code=201)
def create_assessment(data: AssessmentCreate, session: SessionDep, user: CurrentUser) -> Assessment:
    return service.create_assessment(session, get_session(session, data.session_id), user=user)


@router.get("/{assessment_id}", response_model=AssessmentPublic)
async def read_assessment(a: AssessmentDep) -> Assessment:
    return a


@router.patch("/{assessment_id}", response_model=AssessmentPublic)
def update_assessment(
    a: AssessmentDep, data: AssessmentUpdate, session: SessionDep, user: CurrentUser
) -> Assessment:
    return service.update_assessment(session, a, data, user=user)


@router.post("/{assessment_id}/finalize", response_model=AssessmentPublic)
def finalize(
    a: AssessmentDep, data: Finalize, session: SessionDep, settings: SettingsDep, user: SignerUser
) -> Assessment:
    """Sign the sheet off (experts and admins): it becomes final and never changes again."""
    return service.finalize(
        session, a, data.version, user=user, records=signing_context(session, settings, a)
    )


@router.post("/{assessment_id}/revisions", response_model=AssessmentPublic, status_code=201)
def revise(a: AssessmentDep, session: SessionDep, user: CurrentUser) -> Assessment:
    """A new draft from a final sheet."""
    return service.revise(session, a, user=user)


@router.get("/{assessment_id}/pdf", response_class=Response)
def sheet_pdf(
    request: Request, a: AssessmentDep, session: SessionDep, settings: SettingsDep
) -> Response:
    """The sheet as PDF (plots, station, worker, date and sign-off)."""
    template = request.app.state.templates.get_template("sheets/assessment.html")
    with catalog.speaking(user_language(request)):
        pdf = html_to_pdf(template.render(sheet_context(session, settings, a)))
    name = f"assessment-{a.id}-rev{a.revision}-{a.status}.pdf"
    return Response(
        pdf,
        media_type="application/pdf",
        headers={"Content-Disposition": f'attachment; filename="{name}"'},
    )
