"""A population's source in the reader's language: the citation as it is (a bibliographic
reference), its caveat translated ("transcription unverified")."""

from __future__ import annotations

from ergonomics.anthropometry import CAVEAT
from web.i18n.catalog import N_
from web.i18n.notes import Note, msg, render, word

#: The caveats a held table's source ends with, in parentheses, marked for the catalogue.
CAVEATS = {CAVEAT: N_("transcription unverified")}


def source_note(source: str) -> Note:
    """``source`` as a structured note (``web.i18n.notes``): the citation and its caveat; a
    source without a known caveat (an imported table's) as it is."""
    for caveat, words in CAVEATS.items():
        suffix = f" ({caveat})"
        if source.endswith(suffix):
            citation = source.removesuffix(suffix)
            return msg(N_("%(citation)s (%(caveat)s)"), citation=citation, caveat=word(words))
    return {"msg": "%(source)s", "args": {"source": source}}


def source_words(source: str) -> str:
    """``source`` in the reader's language (the English exactly as stored)."""
    return render(source_note(source))
