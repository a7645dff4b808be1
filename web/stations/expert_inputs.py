"""The yes/no expert inputs of a station task: what the methods need that no skeleton gives
(:class:`ergonomics.inputs.TaskInput` fields of the same names), "no" unless ticked."""

from __future__ import annotations

from typing import Final

from web.i18n.catalog import N_

#: Field name -> label (form, detail page, sheet), in the order they are shown.
TASK_FLAGS: Final[dict[str, str]] = {
    "wrist_deviated": N_("wrist deviated"),
    "wrist_twist_end_of_range": N_("wrist twist at end of range"),
    "arm_supported": N_("arm supported"),
    "trunk_supported": N_("trunk supported"),
    "seated": N_("seated"),
    "back_support": N_("back support"),
    "shock": N_("shock or rapid force"),
    "rapid_changes": N_("rapid changes or unstable base"),
}
