"""Gettext catalogues for the templates (Jinja2's i18n extension), one language per request.

The catalogues are Babel ``.po`` files in ``web/i18n/locale/<lang>/LC_MESSAGES/messages.po``
(extract new strings with ``pybabel extract -F web/i18n/babel.cfg -o messages.pot .``), read
and compiled in memory once per process, so no binary ``.mo`` file is kept in the repository.
The language of a request is a context variable: ``render`` and the PDF routes set it from the
user's choice (``UserLanguage``), English without one.
"""

from __future__ import annotations

import gettext as _gettext
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from functools import cache
from io import BytesIO
from pathlib import Path

from babel.messages.mofile import write_mo
from babel.messages.pofile import read_po
from babel.support import Translations
from jinja2 import Environment

#: The languages offered, by code, each named in itself.
LANGUAGES: dict[str, str] = {"en": "English", "de": "Deutsch"}
DEFAULT = "en"
LOCALE_DIR = Path(__file__).parent / "locale"

_language: ContextVar[str] = ContextVar("language", default=DEFAULT)


@cache
def translations(language: str) -> _gettext.NullTranslations:
    """The compiled catalogue of ``language`` (no translation for English or an unknown one)."""
    po = LOCALE_DIR / language / "LC_MESSAGES" / "messages.po"
    if language == DEFAULT or not po.is_file():
        return _gettext.NullTranslations()
    with po.open("rb") as f:
        catalog = read_po(f, locale=language)
    buffer = BytesIO()
    write_mo(buffer, catalog)
    buffer.seek(0)
    return Translations(buffer)


def gettext(message: str) -> str:
    return translations(_language.get()).gettext(message)


def N_(message: str) -> str:
    """Mark ``message`` for extraction (``pybabel extract`` finds ``N_``) without translating
    it here: it is stored or passed on in English and translated where it is shown."""
    return message


def ngettext(singular: str, plural: str, n: int) -> str:
    return translations(_language.get()).ngettext(singular, plural, n)


def browser_language(accept_language: str | None) -> str | None:
    """The offered language (:data:`LANGUAGES`) a browser's ``Accept-Language`` header asks
    for first by its q-values (RFC 9110, section 12.5.4; ``de-DE`` asks for ``de``), ``None``
    when it asks for none of them: the language of pages no user is logged in to."""
    ranked = []
    for i, part in enumerate((accept_language or "").split(",")):
        tag, _sep, params = part.partition(";")
        q = 1.0
        for param in params.split(";"):
            key, _eq, value = param.strip().partition("=")
            if key.strip().lower() == "q":
                try:
                    q = float(value)
                except ValueError:
                    q = 0.0
        primary = tag.strip().split("-")[0].lower()
        if primary and q > 0:
            ranked.append((-q, i, primary))
    return next((lang for _q, _i, lang in sorted(ranked) if lang in LANGUAGES), None)


def current() -> str:
    return _language.get()


def use(language: str | None) -> None:
    """Speak ``language`` for the rest of this request (its task's context; another request's
    context is its own): the login sets it, so messages built before a page or PDF is
    rendered (form errors, comparisons) come in the user's language too."""
    _language.set(language if language in LANGUAGES else DEFAULT)


@contextmanager
def speaking(language: str | None) -> Iterator[None]:
    """Render in ``language`` (English for ``None`` or one not offered) inside the block."""
    token = _language.set(language if language in LANGUAGES else DEFAULT)
    try:
        yield
    finally:
        _language.reset(token)


def install(env: Environment) -> None:
    """Jinja2's i18n extension with our per-request catalogues (``{{ _("...") }}``)."""
    env.add_extension("jinja2.ext.i18n")
    env.install_gettext_callables(gettext, ngettext, newstyle=True)  # type: ignore[attr-defined]
    env.globals["languages"] = LANGUAGES
    env.globals["language"] = current
    env.globals["js_words"] = js_words


def js_words() -> dict[str, str]:
    """The scripts' words (``web.i18n.words.JS_WORDS``) in the current language, by their
    English."""
    from web.i18n.words import JS_WORDS

    return {w: gettext(w) for w in JS_WORDS}
