"""Each posture method's score scale and action levels, as the score plots shade them.

RULA grand score 1–7, action levels 1–4 (McAtamney & Corlett 1993); REBA score 1–15, risk
levels negligible to very high (Hignett & McAtamney 2000); OWAS action category 1–4 (Karhu et
al. 1977). The bands' colours are the worksheets' traffic colours (green, yellow, orange, red).
"""

from __future__ import annotations

from dataclasses import dataclass

from web.i18n.catalog import N_

#: Light traffic colours for the bands behind the lines.
BAND_COLOURS = {"green": "#2b8a3e", "yellow": "#f08c00", "orange": "#e8590c", "red": "#c92a2a"}


@dataclass(frozen=True)
class ScoreScale:
    """A method's score axis (``lo``–``hi``, whole numbers) and its levels: ``(first score,
    last score, words, colour name)`` each."""

    method: str
    title: str
    y_label: str
    lo: int
    hi: int
    levels: tuple[tuple[int, int, str, str], ...]


SCALES: dict[str, ScoreScale] = {
    "rula": ScoreScale(
        "rula",
        N_("RULA grand score per frame, with its action levels"),
        N_("grand score"),
        1,
        7,
        (
            (1, 2, N_("AL 1 acceptable"), "green"),
            (3, 4, N_("AL 2 investigate further"), "yellow"),
            (5, 6, N_("AL 3 investigate, change soon"), "orange"),
            (7, 7, N_("AL 4 change immediately"), "red"),
        ),
    ),
    "reba": ScoreScale(
        "reba",
        N_("REBA score per frame, with its risk levels"),
        N_("REBA score"),
        1,
        15,
        (
            (1, 1, N_("negligible"), "green"),
            (2, 3, N_("low"), "green"),
            (4, 7, N_("medium"), "yellow"),
            (8, 10, N_("high"), "orange"),
            (11, 15, N_("very high"), "red"),
        ),
    ),
    "owas": ScoreScale(
        "owas",
        N_("OWAS action category per frame"),
        N_("action category"),
        1,
        4,
        (
            (1, 1, N_("AC 1 no action"), "green"),
            (2, 2, N_("AC 2 action in the near future"), "yellow"),
            (3, 3, N_("AC 3 action as soon as possible"), "orange"),
            (4, 4, N_("AC 4 action immediately"), "red"),
        ),
    ),
}
