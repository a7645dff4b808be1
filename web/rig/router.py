"""``/api/rig``: sensor status, the registration wizard, accepted registrations."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, Depends, Request
from fastapi.responses import Response
from pydantic import Field

from web.auth.models import User
from web.auth.roles import OWNS_RIG
from web.deps import LOGGED_IN, SessionDep, require_role
from web.errors import NotFound
from web.i18n.catalog import gettext as _
from web.rig import service
from web.rig.link import FusionLink
from web.rig.models import RigRegistration
from web.rig.service_words import registration_words
from web.schemas import Input, Output, Page, PathId

router = APIRouter(prefix="/api/rig", tags=["rig"], dependencies=LOGGED_IN)


def fusion_link(request: Request) -> FusionLink:
    link: FusionLink | None = request.app.state.fusion
    if link is None:
        raise NotFound(
            _(
                "no fusion service is configured: set ERGOTRACK_FUSION_URL (and "
                "ERGOTRACK_FUSION_TOKEN for registration)"
            )
        )
    return link


LinkDep = Annotated[FusionLink, Depends(fusion_link)]
#: Starting and accepting a registration (``web.auth.roles.OWNS_RIG``: admins).
RigOwner = Annotated[User, Depends(require_role(*OWNS_RIG))]


class RegistrationStart(Input):
    seconds: float = Field(default=10.0, gt=1, le=120, description="capture length")


class RegistrationPublic(Output):
    id: int
    fusion_url: str
    master: str
    n_sensors: int
    worst_rms_mm: float | None
    extrinsics: dict[str, Any]
    accepted_by_id: int | None
    created_at: Any


async def valid_registration(registration_id: PathId, session: SessionDep) -> RigRegistration:
    return service.get_registration(session, registration_id)


RegistrationDep = Annotated[RigRegistration, Depends(valid_registration)]


def svg(markup: str) -> Response:
    return Response(markup, media_type="image/svg+xml")


@router.get("/status")
def status(link: LinkDep) -> dict[str, Any]:
    """Every sensor (online, clock offset, frame rate, rejected answers) and fusion counters."""
    return link.status()


@router.get("/registration")
def registration(link: LinkDep) -> dict[str, Any]:
    """The wizard's state: capturing / registering / done / failed, progress and result, as
    the fusion service says it, with the words for the user beside (``state_text``,
    ``failure_text``, ``progress.hint_texts``, in the user's language)."""
    return registration_words(link.registration())


@router.post("/registration/start")
def start(data: RegistrationStart, link: LinkDep, user: RigOwner) -> dict[str, Any]:
    """Start capturing ``seconds`` of one person walking through every camera's view."""
    return link.start_registration(data.seconds)


@router.post("/registration/accept", response_model=RegistrationPublic, status_code=201)
def accept(link: LinkDep, session: SessionDep, user: RigOwner) -> RigRegistration:
    """Fuse with the finished registration from now on and keep it in the history."""
    return service.accept(session, link, user=user)


@router.get("/registration/top-view.svg", response_class=Response)
def pending_top_view(link: LinkDep) -> Response:
    """The finished (not yet accepted) result from above."""
    result = link.registration().get("result")
    if not result:
        raise NotFound(_("no registration result yet"))
    return svg(service.top_view(result, _("Registration result (not accepted yet)")))


@router.get("/registrations", response_model=Page[RegistrationPublic])
def registrations(session: SessionDep) -> Page[RegistrationPublic]:
    rows = service.history(session)
    return Page(data=[RegistrationPublic.model_validate(r) for r in rows], count=len(rows))


@router.get("/registrations/{registration_id}", response_model=RegistrationPublic)
def read_registration(r: RegistrationDep) -> RigRegistration:
    return r


@router.get("/registrations/{registration_id}/top-view.svg", response_class=Response)
def top_view(r: RegistrationDep) -> Response:
    return svg(service.top_view(r.extrinsics, _("Registration %(id)s") % {"id": r.id}))
