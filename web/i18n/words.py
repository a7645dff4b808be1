"""Words the pages show from stored values (a sheet's status, a provenance, a role, a
verdict, a colour, a coupling), marked here for the catalogue: templates translate them with
``_(value)`` where they are shown, and ``pybabel extract`` finds them in this list.
"""

from __future__ import annotations

from web.i18n.catalog import N_

VOCABULARY: tuple[str, ...] = (
    # sheet status and provenance
    N_("draft"),
    N_("final"),
    N_("measured"),
    N_("derived"),
    N_("entered"),
    N_("default"),
    N_("missing"),
    N_("to enter"),
    # roles
    N_("admin"),
    N_("expert"),
    N_("planner"),
    # compare verdicts, session sources
    N_("better"),
    N_("worse"),
    N_("same"),
    N_("live"),
    N_("import"),
    # traffic colours
    N_("green"),
    N_("yellow"),
    N_("orange"),
    N_("red"),
    # couplings and load patterns (the station form's choices)
    N_("good"),
    N_("fair"),
    N_("poor"),
    N_("unacceptable"),
    N_("intermittent"),
    N_("static"),
    N_("repeated"),
    N_("neutral"),
    # critical posture kinds
    N_("sustained"),
    N_("frequent"),
)
