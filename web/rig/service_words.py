"""What the fusion service says, in the user's language, by the codes it sends.

The service answers in English and, beside each sentence, by code: the registration's hints
(``progress.hint_codes``), its failure (``failure_code``, ``failure_params``, from
``tracking.registration.errors.RegistrationError``), its refusals (``code`` beside
``detail``, ``tracking.services.refusals``) and a node's rejected answers (counted by
reason). Each code has its sentence here, marked for the catalogue; a code this app does not
know (a newer service) is shown in the service's English.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from web.i18n.catalog import DEFAULT, N_, current
from web.i18n.catalog import gettext as _
from web.i18n.notes import Note, msg
from web.i18n.numbers import written

#: Refusals of the services (``tracking.services.refusals``), by code.
REFUSALS: dict[str, str] = {
    "no_frame_yet": N_("no frame yet: the source has not delivered one"),
    "control_disabled": N_("control is disabled: the service was started without a token"),
    "capture_running": N_("a registration capture is already running"),
    "no_sensor_online": N_("no sensor service is online: nothing to register"),
    "no_result": N_("no registration result to accept"),
    "bad_anchor": N_("the station frame (anchor) is not usable: %(reason)s"),
}

#: The registration's hints while it captures, by code.
HINTS: dict[str, str] = {
    "no_common_view": N_("%(a)s and %(b)s have no common view yet: walk where both see you"),
    "several_people": N_(
        "%(sensor)s sees %(frames)s frames with several people: only one person may walk"
    ),
    "cut_short": N_(
        "no frames after the capture's end from %(sensors)s within %(patience_s)s s: "
        "registered without their last part"
    ),
}

#: Why a registration failed, by ``RegistrationError.code``.
FAILURES: dict[str, str] = {
    "saw_nobody": N_(
        "sensors %(sensors)s saw no person long enough (%(needed)s samples with a tracked "
        "neck needed): walk through their views, or check that they are running"
    ),
    "unlinked": N_(
        "sensors %(sensors)s cannot be linked to the master %(master)s: no pair with enough "
        "overlap (%(pairs)s)"
    ),
    "crowded": N_(
        "sensor %(sensor)s: %(crowded)s of %(frames)s frames show two or more people; "
        "registration needs exactly one person walking (ask everyone else to leave the "
        "tracking area)"
    ),
    "clock_back": N_(
        "sensor %(sensor)s: the clock jumps back by %(ms)s ms at frame %(frame)s (timestamps "
        "must increase); check the sensor PC's time synchronisation and register again"
    ),
    "clock_jump": N_(
        "sensor %(sensor)s: the clock jumps by %(ms)s ms at frame %(frame)s; check the sensor "
        "PC's time synchronisation and register again"
    ),
    "too_few_sensors": N_("a registration relates at least two sensors; there are %(n)s"),
    "nobody_seen": N_(
        "no sensor saw a person with a tracked neck; one person must walk through the "
        "overlapping views"
    ),
    "unknown_master": N_("the master %(master)s is not a sensor of the recording"),
}

#: Why a pair could not be registered (``PairFailed.code``), inside ``unlinked``.
PAIR_FAILURES: dict[str, str] = {
    "few_samples": N_("too few neck samples (%(a)s and %(b)s; %(needed)s needed)"),
    "no_offset": N_(
        "no clock offset makes the two neck trajectories agree: the views may not overlap, "
        "or the person was not the same"
    ),
    "few_instants": N_(
        "only %(n)s instants where both see the person (%(needed)s needed): walk where both "
        "views overlap"
    ),
    # The pair's fit (``FitFailed.code``).
    "few_correspondences": N_("%(n)s correspondences; at least %(needed)s are needed"),
    "few_joint_correspondences": N_("%(n)s joint correspondences; at least %(needed)s are needed"),
    "no_spread": N_(
        "the points do not span the space a %(model)s fit needs (extent %(major_m)s / "
        "%(minor_m)s m)"
    ),
    "few_agree": N_(
        "only %(agree)s of %(n)s correspondences agree on one pose within %(mm)s mm (two "
        "people, a wrong time alignment or no overlap?)"
    ),
    "reweighted_away": N_("the robust reweighting left too few correspondences"),
    "icp_few_points": N_("ICP needs %(needed)s points per cloud, got %(a)s and %(b)s"),
    "icp_no_neighbours": N_("ICP found no neighbours within %(mm)s mm"),
    "icp_no_start": N_("ICP did not converge from any start"),
    # Refused on estimated clocks: the overlap does not determine the clock offset.
    "offset_no_velocity": N_("the overlap gives no velocity to determine the clock offset from"),
    "offset_line_or_circle": N_(
        "the overlap does not determine the clock offset: the walk both views share is, within "
        "its noise, a straight line or a circle at constant pace; walk longer through both "
        "views, a figure of eight"
    ),
    "offset_beyond_reach": N_(
        "the overlap does not determine the clock offset: its 95 %% bound +-%(bound_ms)s ms "
        "exceeds the +-%(reach_ms)s ms the time refinement searches; walk longer through both "
        "views, a figure of eight"
    ),
    "offset_rival": N_(
        "another clock offset fits the overlap as well as the chosen one; walk longer through "
        "both views, along curves"
    ),
    "offset_loop": N_(
        "its clock offset contradicts the loops of pairs through the other cameras, and no "
        "loop that closes confirms it"
    ),
}

#: A node's rejected answers (``tracking.services.poller``), by reason.
REJECTED: dict[str, str] = {
    "oversized": N_("too large"),
    "malformed": N_("malformed"),
    "out_of_order": N_("out of order"),
    "clock_jump": N_("clock jump"),
    "unauthorized": N_("token refused"),
    "http_error": N_("HTTP error"),
}


def _text(value: Any) -> str:
    """A parameter as the sentence shows it: a list of sensors joined, a number in the
    user's locale (the decimal comma in German)."""
    if isinstance(value, list | tuple):
        return ", ".join(_text(v) for v in value)
    if isinstance(value, float):
        return written(f"{value:g}")
    return str(value)


def _say(message: str, params: Mapping[str, Any], fallback: str) -> str:
    """``message`` in the user's language with ``params``; in English the service's own
    sentence (``fallback``) where it sent one."""
    if current() == DEFAULT and fallback:
        return fallback
    try:
        return _(message) % {k: _text(v) for k, v in params.items()}
    except (KeyError, TypeError, ValueError):  # params of another shape: the English
        return fallback


def refusal_note(code: Any, params: Any, detail: str) -> Note:
    """A refusal as a structured note (``web.i18n.notes``) by its ``code``: rendered later,
    in the reader's language; the service's ``detail`` as it is for a code not known here."""
    message = REFUSALS.get(code) if isinstance(code, str) else None
    if message is None:
        return detail
    return msg(message, **{k: _text(v) for k, v in (params or {}).items()})


def hint_words(hint: Any, english: str = "") -> str:
    """One of ``progress.hint_codes`` as a sentence."""
    if not isinstance(hint, Mapping) or hint.get("code") not in HINTS:
        return english
    params = dict(hint)
    if hint["code"] == "no_common_view":
        sensors = list(hint.get("sensors") or [])
        params |= {"a": sensors[0] if sensors else "?", "b": sensors[-1] if sensors else "?"}
    return _say(HINTS[str(hint["code"])], params, english)


def pair_failure_words(pair: Mapping[str, Any]) -> str:
    """Why a pair of a stored registration failed (its ``failed``), in the user's language by
    its ``failed_code`` and ``failed_params``; a registration stored before pairs carried a
    code, or a code not known here, in its English."""
    english = str(pair.get("failed") or "")
    message = PAIR_FAILURES.get(str(pair.get("failed_code") or ""))
    params = pair.get("failed_params")
    if message is None or not isinstance(params, Mapping):
        return english
    return _say(message, _fit_params(params), english)


#: A pair fit's model (``no_spread``'s ``model``), in words.
FIT_MODELS: dict[str, str] = {"full": N_("full (6 degrees of freedom)"), "yaw": N_("yaw-only")}


def _fit_params(params: Mapping[str, Any]) -> dict[str, Any]:
    """``params`` with a fit's model in the user's words."""
    model = params.get("model")
    return {**params, "model": _(FIT_MODELS[model])} if model in FIT_MODELS else dict(params)


def _pair(p: Mapping[str, Any]) -> str:
    names = " – ".join(str(s) for s in p.get("sensors") or [])
    reason = str(p.get("reason", ""))
    message = PAIR_FAILURES.get(str(p.get("code", "")))
    return f"{names}: {_say(message, _fit_params(p), reason) if message else reason}"


def failure_words(code: Any, params: Any, english: str | None) -> str:
    """A failed registration's reason in the user's language by its code."""
    message = FAILURES.get(code) if isinstance(code, str) else None
    if message is None or not isinstance(params, Mapping):
        return english or ""
    args = dict(params)
    if code == "unlinked":
        args["pairs"] = "; ".join(_pair(p) for p in params.get("pairs") or [])
    return _say(message, args, english or "")


def registration_words(reg: dict[str, Any]) -> dict[str, Any]:
    """The service's registration state with its words for the user beside its own:
    ``state_text``, ``failure_text`` and ``progress.hint_texts``."""
    out = dict(reg)
    out["state_text"] = _(str(reg.get("state", "idle")))
    if reg.get("failure"):
        out["failure_text"] = failure_words(
            reg.get("failure_code"), reg.get("failure_params"), reg.get("failure")
        )
    progress = reg.get("progress")
    if isinstance(progress, Mapping):
        hints = list(progress.get("hints") or [])
        codes = list(progress.get("hint_codes") or [])
        texts = [
            hint_words(codes[i] if i < len(codes) else None, english)
            for i, english in enumerate(hints)
        ]
        out["progress"] = dict(progress) | {"hint_texts": texts}
    return out


def rejected_words(reason: str) -> str:
    """A rejected answer's reason (``malformed``) in words."""
    return _(REJECTED[reason]) if reason in REJECTED else reason
