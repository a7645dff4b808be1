"""The methods and the engine's items in the words people read (the engine's keys are code).

Standard names (RULA, REBA, OWAS, EAWS, NIOSH, ISO 11226, EN 1005-4), critical-posture items
("RULA action level 3 or higher" for the engine's ``rula level >= 3``) and key-frame titles,
each in the user's language (``web.i18n``).
"""

from __future__ import annotations

import re
from typing import Any

from web.i18n.catalog import N_
from web.i18n.catalog import gettext as _
from web.i18n.numbers import decimals_in, written

#: The methods by their standard names.
METHOD_NAMES = {
    "rula": "RULA",
    "reba": "REBA",
    "owas": "OWAS",
    "eaws": "EAWS",
    "niosh": "NIOSH",
    "kim": "KIM",
    "iso11226": "ISO 11226",
    "en1005_4": "EN 1005-4",
}

#: The engine's body-part and item names in words (marked for the catalogue).
ITEM_WORDS = {
    w: w
    for w in (
        N_("trunk flexion"),
        N_("trunk inclination"),
        N_("trunk asymmetry"),
        N_("head inclination"),
        N_("neck flexion"),
        N_("upper arm elevation"),
        N_("shoulder raised"),
        N_("elbow extreme flexion"),
        N_("kneeling or squatting"),
        N_("upper arm elevation (worse side)"),
        N_("knee flexion (worse side)"),
        N_("conditional"),
        N_("not recommended"),
    )
}

_LEVEL = re.compile(r"^(\w+) level >= ([\d.]+)$")
_QUALIFIED = re.compile(r"^(.*?) \((conditional|not recommended)\)$")


def method_name(key: str) -> str:
    """``en1005_4`` → ``EN 1005-4``; an unknown key as it is."""
    return METHOD_NAMES.get(key, key)


def item_words(method: str, item: str) -> str:
    """A critical-posture item in words: ``rula level >= 3`` → "action level 3 or higher",
    ``trunk flexion (conditional)`` → "trunk flexion (conditional)", translated."""
    level = _LEVEL.match(item)
    if level:
        return _("action level %(level)s or higher") % {"level": written(f"{float(level[2]):g}")}
    qualified = _QUALIFIED.match(item)
    if qualified:
        return f"{_(ITEM_WORDS.get(qualified[1], qualified[1]))} ({_(qualified[2])})"
    return _(ITEM_WORDS.get(item, item))


def key_frame_words(k: dict[str, Any]) -> str:
    """What a stored key frame shows, without engine keys: "RULA action level 3 or higher",
    "Reach mount: not reached"."""
    if k.get("kind") == "reach":
        target = str(k.get("label", "")).removeprefix("reach ").rsplit(":", 1)[0]
        reached = "NOT" not in str(k.get("label", ""))
        verdict = _("reached") if reached else _("not reached")
        return _("Reach %(target)s: %(verdict)s") % {"target": target, "verdict": verdict}
    if "method" in k:
        return f"{method_name(str(k['method']))} {item_words(str(k['method']), str(k['item']))}"
    return str(k.get("label", ""))


#: The reference postures' angle names (``ergonomics.angles.body.ANGLE_FIELDS``) in words.
ANGLE_WORDS = {
    "trunk_flexion_deg": N_("trunk flexion"),
    "trunk_inclination_deg": N_("trunk inclination"),
    "trunk_lateral_bend_deg": N_("trunk lateral bend"),
    "trunk_twist_deg": N_("trunk twist"),
    "neck_flexion_deg": N_("neck flexion"),
    "neck_lateral_bend_deg": N_("neck lateral bend"),
    "neck_twist_deg": N_("neck twist"),
    "head_inclination_deg": N_("head inclination"),
    "upper_arm_flexion_deg": N_("upper arm flexion"),
    "upper_arm_abduction_deg": N_("upper arm abduction"),
    "upper_arm_elevation_deg": N_("upper arm elevation"),
    "shoulder_raise_deg": N_("shoulder raise"),
    "elbow_flexion_deg": N_("elbow flexion"),
    "wrist_bend_deg": N_("wrist bend"),
    "knee_flexion_deg": N_("knee flexion"),
}


#: A count of the reach line ("1 of 2", ``web.assessments.values``).
_COUNT = re.compile(r"^(\d+) of (\d+)$")
#: An OWAS action category's head ("AC 2: ...", ``web.assessments.worksheets``).
_CATEGORY = re.compile(r"^AC (\d)$")


def value_words(value: object) -> str:
    """A stored verdict in the user's language: a whole catalogue entry ("agree"), or a
    label with its words after a colon ("3: investigation and change soon", "AC 2: ...",
    "green (0–25): low risk, no action"), each part translated; anything else as it is."""
    from web.stations.task_words import tasks_line_words

    if isinstance(value, float):
        return written(str(value))
    text = str(value)
    whole = _(text)
    if whole != text:
        return whole
    count = _COUNT.match(text)
    if count:
        return _("%(k)s of %(n)s") % {"k": count[1], "n": count[2]}
    tasks = tasks_line_words(text)
    if tasks is not None:
        return tasks
    head, sep, tail = text.partition(": ")
    if sep:
        category = _CATEGORY.match(head)
        head = _("AC %(n)s") % {"n": category[1]} if category else _(head)
        return f"{head}: {_(tail)}"
    return decimals_in(text)


_FUSED = re.compile(
    r"^fused from (?P<sensors>.+?) with (?:registration (?P<id>\d+) of (?P<when>.+?)|known poses)"
    r"(?:; left out \(no pose\): (?P<left>.+))?$"
)
_CAMERA = re.compile(
    r"^camera (?P<sid>\S+), camera space, floor plane as up(?P<why> \(not fused.*)?$"
)
_WORLD = re.compile(r"^(?P<sid>\S+) \(world frame\)$")


def skeleton_words(description: str) -> str:
    """The stored description of an analysed skeleton (``web.analysis.engine``) in the
    user's language; one of another form as it is."""
    m = _FUSED.match(description)
    if m:
        text = (
            _("fused from %(sensors)s with registration %(id)s of %(when)s")
            % {"sensors": m["sensors"], "id": m["id"], "when": m["when"]}
            if m["id"]
            else _("fused from %(sensors)s with known poses") % {"sensors": m["sensors"]}
        )
        if m["left"]:
            text += _("; left out (no pose): %(sensors)s") % {"sensors": m["left"]}
        return text
    m = _CAMERA.match(description)
    if m:
        text = _("camera %(sid)s, camera space, floor plane as up") % {"sid": m["sid"]}
        if m["why"]:
            text += " " + _(
                "(not fused: no accepted registration of these cameras; register the rig)"
            )
        return text
    m = _WORLD.match(description)
    if m:
        return _("%(sid)s (world frame)") % {"sid": m["sid"]}
    return description


_UP_REGISTERED = re.compile(
    r"^the registered world frame's \+y "
    r"\((?:registration (?P<id>\d+) of (?P<when>.+?)|known poses)\)$"
)
_UP_FLOOR = re.compile(r"^the floor clip plane of camera (?P<sid>\S+)$")
_UP_CAMERA = re.compile(r"^camera (?P<sid>\S+)'s own \+y \(no floor plane\)$")
_UP_SKELETON = re.compile(
    r"^the skeleton's standing vertical \(camera (?P<sid>\S+) has no floor plane; "
    r"(?P<n>\d+) standing frames, \+-(?P<ci>[\d.]+) deg at 95 %\)$"
)
_UP_SENSOR = re.compile(r"^(?P<sid>\S+)'s \+y$")


def vertical_words(source: str) -> str:
    """Where the analysis' up came from (``Skeleton.up_source`` of ``web.analysis.engine``)
    in the user's language; one of another form as it is."""
    if source == "the world frame's +y":
        return _("the world frame's +y")
    m = _UP_REGISTERED.match(source)
    if m:
        if m["id"]:
            return _("the registered world frame's +y (registration %(id)s of %(when)s)") % {
                "id": m["id"], "when": m["when"]
            }  # fmt: skip
        return _("the registered world frame's +y (known poses)")
    m = _UP_FLOOR.match(source)
    if m:
        return _("the floor clip plane of camera %(sid)s") % {"sid": m["sid"]}
    m = _UP_CAMERA.match(source)
    if m:
        return _("camera %(sid)s's own +y (no floor plane)") % {"sid": m["sid"]}
    m = _UP_SKELETON.match(source)
    if m:
        return _(
            "the skeleton's standing vertical (camera %(sid)s has no floor plane; %(n)s "
            "standing frames, ±%(ci)s° at 95 %%)"
        ) % {"sid": m["sid"], "n": m["n"], "ci": m["ci"]}
    m = _UP_SENSOR.match(source)
    if m:
        return _("%(sid)s's +y") % {"sid": m["sid"]}
    return source
