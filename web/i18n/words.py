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
    # a worker's sex
    N_("female"),
    N_("male"),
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
    N_("per min"),
    # records by their model's name (not found, changed by someone else)
    N_("assessment"),
    N_("recordingsession"),
    # how a worker was erased
    N_("pseudonymised"),
    N_("deleted"),
    # the methods' verdicts compared
    N_("agree"),
    N_("disagree"),
)

#: The methods' own action words, as the engine stores them in level labels ("3: ...") and
#: the sheet in its level fields: RULA action levels (McAtamney & Corlett 1993,
#: ``ergonomics.methods.rula.ACTION_LEVEL_TEXT``), OWAS action categories (``owas.ACTION_TEXT``),
#: REBA risk levels and actions (``reba.RISK``, ``web.assessments.worksheets.REBA_ACTION``),
#: ISO 11226 / EN 1005-4 zones (``zones.ZONE_NAMES``), NIOSH LI and the EAWS traffic light.
METHOD_WORDS: tuple[str, ...] = (
    N_("acceptable if not maintained or repeated for long periods"),
    N_("further investigation; change may be needed"),
    N_("investigation and change soon"),
    N_("investigate and change immediately"),
    N_("normal posture, no action"),
    N_("slightly harmful; corrective action in the near future"),
    N_("distinctly harmful; corrective action as soon as possible"),
    N_("extremely harmful; corrective action immediately"),
    N_("negligible"),
    N_("low"),
    N_("medium"),
    N_("high"),
    N_("very high"),
    N_("negligible risk, action none necessary (level 0)"),
    N_("low risk, action may be necessary (level 1)"),
    N_("medium risk, action necessary (level 2)"),
    N_("high risk, action necessary soon (level 3)"),
    N_("very high risk, action necessary now (level 4)"),
    N_("acceptable"),
    N_("conditionally acceptable"),
    N_("not recommended"),
    N_("nearly all workers can do the lift"),
    N_("increased risk for some workers, redesign"),
    N_("high risk for most workers, redesign now"),
    N_("green (0–25)"),
    N_("yellow (> 25–50)"),
    N_("red (> 50)"),
    N_("low risk, no action"),
    N_("possible risk, redesign where possible"),
    N_("high risk, action needed"),
)

#: What the pages' scripts write (``/static/*.js``), handed to them translated as JSON in
#: every page (``<script type="application/json" id="ui-words">``); ``{0}``, ``{1}`` are
#: filled in by the script.
JS_WORDS: tuple[str, ...] = (
    N_("Not recording."),
    N_("Recording: {0} s, {1} frames ({2} with a person)"),
    N_(", task open: {0}"),
    N_("Station {0} (the recording's)"),
    N_("Station {0} (selected)"),
    N_(", task {0}"),
    N_("No station"),
    N_("Not in the station's data, so defaults: {0}."),
    N_("Load scored (kg)"),
    N_("Force (N)"),
    N_("Connection lost, retrying…"),
    N_("error {0}"),
    N_("Live, frame {0}."),
    N_("Fusion service not available."),
    N_("Storing and analysing…"),
    N_("Session {0}"),
    N_("Stored as "),
    N_("State:"),
    N_("idle"),
    N_("capturing"),
    N_("registering"),
    N_("done"),
    N_("failed"),
    N_("{0} frames"),
    N_(", played at their full rate in windows of {0} s"),
    N_("{0} s / {1} s, frame {2}"),
    N_("Playback not available: {0}"),
    N_("top view, 1 m grid"),
    N_("oblique view"),
    N_("play back from the key frame"),
    N_("measured"),
    N_("derived"),
    N_("entered"),
    N_("default"),
)
