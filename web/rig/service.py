"""Accepting a registration (stored with who and when), the history, and the poses sessions use.

A registration is computed by the fusion service; accepting it here tells the service to fuse
with it and keeps the ``ergotrack-extrinsics`` document in ``rig_registration``. Sessions are
fused with the newest accepted registration that knows at least two of their cameras.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np
from sqlmodel import Session, col, select

from tracking.errors import ValidationError
from tracking.registration.extrinsics import Extrinsics, ExtrinsicsError
from web import crud
from web.analysis.engine import AcceptedRegistration
from web.auth.models import User
from web.db import as_utc
from web.errors import Conflict
from web.i18n.catalog import gettext as _
from web.plots import rig_top_view
from web.rig.link import FusionLink
from web.rig.models import RigRegistration
from web.rig.service_words import registration_words


def history(session: Session) -> list[RigRegistration]:
    query = select(RigRegistration).order_by(col(RigRegistration.id).desc())
    return list(session.exec(query).all())


def get_registration(session: Session, registration_id: int) -> RigRegistration:
    return crud.get_or_404(session, RigRegistration, registration_id, "registration")


def _snapshot(r: RigRegistration) -> dict[str, Any]:
    return {"master": r.master, "n_sensors": r.n_sensors, "worst_rms_mm": r.worst_rms_mm}


def store(
    session: Session, doc: dict[str, Any], *, user: User, fusion_url: str = "", notes: str = ""
) -> RigRegistration:
    """Keep an extrinsics document (checked by ``Extrinsics.from_dict``) as accepted."""
    try:
        ext = Extrinsics.from_dict(doc)
    except (ExtrinsicsError, ValidationError) as exc:
        raise Conflict(_("the registration result is not usable: %(why)s") % {"why": exc}) from None
    rms = [p["rms_mm"] for p in ext.pairs if isinstance(p.get("rms_mm"), int | float)]
    row = RigRegistration(
        fusion_url=fusion_url[:500],
        master=ext.master,
        n_sensors=len(ext.sensors),
        worst_rms_mm=float(max(rms)) if rms else None,
        extrinsics=ext.to_dict(),
        notes=notes,
        accepted_by_id=user.id,
    )
    return crud.create(
        session,
        row,
        user=user,
        snapshot=_snapshot,
        summary=f"registration of {len(ext.sensors)} sensors",
    )


def accept(session: Session, link: FusionLink, *, user: User) -> RigRegistration:
    """Accept the fusion service's finished registration: it fuses with it, we keep it."""
    state = link.registration()
    if state.get("state") != "done" or not state.get("result"):
        words = registration_words(state)
        why = words["state_text"] + (f", {words['failure_text']}" if state.get("failure") else "")
        raise Conflict(_("no finished registration to accept (state: %(why)s)") % {"why": why})
    link.accept_registration()
    return store(session, state["result"], user=user, fusion_url=link.url)


def poses_for(session: Session, sensor_ids: Iterable[str]) -> AcceptedRegistration:
    """The newest accepted registration knowing at least two of ``sensor_ids``: its poses, a
    label naming it and the clocks it stores (an empty one when there is none)."""
    wanted = set(sensor_ids)
    if len(wanted) < 2:
        return AcceptedRegistration()
    for r in history(session):
        sensors = r.extrinsics.get("sensors", {})
        known = wanted & set(sensors)
        if len(known) >= 2:
            poses = {sid: np.asarray(sensors[sid]["cam_to_world"], dtype=float) for sid in known}
            try:
                clocks = Extrinsics.from_dict(r.extrinsics).clocks()
            except (ExtrinsicsError, ValidationError):
                clocks = {}  # checked when it was stored; an unreadable clock fuses as stamped
            when = as_utc(r.created_at).strftime("%Y-%m-%d %H:%M UTC")
            return AcceptedRegistration(
                poses, f"registration {r.id} of {when}", {s: clocks[s] for s in known & set(clocks)}
            )
    return AcceptedRegistration()


def quality_labels(doc: dict[str, Any]) -> dict[str, str]:
    """One line per sensor: master, or its chain's RMS and error metric."""
    out = {}
    for sid, s in doc.get("sensors", {}).items():
        q = s.get("quality", {})
        if sid == doc.get("master"):
            out[sid] = _("master")
        elif isinstance(q.get("rms_mm"), int | float):
            metric = q.get("error_metric_mm")
            extra = (
                _(", metric %(mm)s mm") % {"mm": f"{metric:.0f}"}
                if isinstance(metric, int | float)
                else ""
            )
            out[sid] = f"RMS {q['rms_mm']:.0f} mm{extra}"
    return out


def top_view(doc: dict[str, Any], title: str, truth: dict[str, Any] | None = None) -> str:
    """Cameras and their frusta from above, with quality (the paper's figure 5)."""
    cams = {sid: s["cam_to_world"] for sid, s in doc.get("sensors", {}).items()}
    points = None
    if truth:
        points = {f"{sid} (truth)": np.asarray(m)[:3, 3] for sid, m in truth.items()}
    return rig_top_view(cams, title=title, labels=quality_labels(doc), points=points)


def pair_rows(doc: dict[str, Any]) -> list[dict[str, Any]]:
    """The pairwise figures for a table: sensors, RMS, error metric, samples, or why it failed."""
    rows = []
    for p in doc.get("pairs", []):
        rows.append(
            {
                "pair": f"{p.get('sensor_a')} – {p.get('sensor_b')}",
                "rms_mm": p.get("rms_mm"),
                "error_metric_mm": p.get("error_metric_mm"),
                "samples": p.get("n_pairs") or p.get("n_inliers"),
                "failed": p.get("failed"),
            }
        )
    return rows
