"""Reading a population table from CSV: named columns ``dimension, sex, P5, P50, P95, source``,
one row per dimension and sex, values in millimetres (a decimal comma is read).

Dimensions (as :data:`ergonomics.anthropometry.DIMENSIONS`): ``stature``, ``shoulder height``,
``forward grip reach`` (back of the shoulders to the grip axis), ``vertical grip reach``;
sexes ``female`` and ``male`` (or ``f``/``m``, ``weiblich``/``männlich``). Every dimension of
both sexes once; the percentiles in order; the source (standard, edition, table) given.
Every problem is reported with its row, in words; nothing is stored unless all is right.
"""

from __future__ import annotations

import csv
import io
import re
from dataclasses import dataclass
from typing import Literal

from ergonomics.anthropometry import DIMENSIONS, BodySize, Population
from web.i18n.catalog import gettext as _

COLUMNS = ("dimension", "sex", "P5", "P50", "P95", "source")
PERCENTILES = (5, 50, 95)
#: The CSV's dimension names and the BodySize field each fills, with the range (mm) a person of
#: working age falls in at P5-P95 in any population (wider than any published table).
DIMENSION_NAMES: dict[str, tuple[str, int, int]] = {
    "stature": ("stature_m", 1300, 2100),
    "shoulder height": ("shoulder_height_m", 1000, 1800),
    "forward grip reach": ("forward_grip_reach_m", 500, 1000),
    "vertical grip reach": ("vertical_grip_reach_m", 1500, 2500),
}
SEXES: dict[str, Literal["f", "m"]] = {
    "female": "f",
    "f": "f",
    "weiblich": "f",
    "w": "f",
    "male": "m",
    "m": "m",
    "männlich": "m",
}
MAX_BYTES = 64 << 10


class TableInvalid(ValueError):
    """The table's problems, each ``(where, message)``."""

    def __init__(self, problems: list[tuple[str, str]]) -> None:
        self.problems = problems
        super().__init__("; ".join(f"{w}: {m}" for w, m in problems))


@dataclass(frozen=True)
class Table:
    source: str
    sizes: tuple[BodySize, ...]

    def population(self, key: str, name: str) -> Population:
        return Population(key, name, self.source, self.sizes)


def _number(text: str) -> float | None:
    text = text.strip().replace(" ", "")
    if re.fullmatch(r"\d+(?:[.,]\d+)?", text) is None:
        return None
    return float(text.replace(",", "."))


def read_table(data: bytes) -> Table:
    """The population table in ``data`` (CSV, UTF-8), or :class:`TableInvalid` with every
    problem found."""
    if len(data) > MAX_BYTES:
        raise TableInvalid([(_("file"), _("larger than %(kb)s KB") % {"kb": MAX_BYTES >> 10})])
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise TableInvalid(
            [(_("file"), _("not UTF-8 text: save the table as CSV (UTF-8)"))]
        ) from None
    sample = text[:2048]
    try:
        dialect: type[csv.Dialect] | csv.Dialect = csv.Sniffer().sniff(sample, delimiters=",;\t")
    except csv.Error:
        dialect = csv.excel
    reader = csv.DictReader(io.StringIO(text), dialect=dialect)
    header = [h.strip() for h in reader.fieldnames or []]
    missing = [c for c in COLUMNS if c not in header]
    unknown = [h for h in header if h and h not in COLUMNS]
    if missing or unknown:
        header_problems: list[tuple[str, str]] = []
        if missing:
            header_problems.append(
                (_("header"), _("missing columns: %(columns)s") % {"columns": ", ".join(missing)})
            )
        if unknown:
            header_problems.append(
                (_("header"), _("unknown columns: %(columns)s") % {"columns": ", ".join(unknown)})
            )
        header_problems.append(
            (_("header"), _("expected the columns %(columns)s") % {"columns": ", ".join(COLUMNS)})
        )
        raise TableInvalid(header_problems)
    problems: list[tuple[str, str]] = []
    values: dict[tuple[str, str], dict[int, float]] = {}
    sources: set[str] = set()
    for n, raw in enumerate(reader, start=2):
        row = {(k or "").strip(): (v or "").strip() for k, v in raw.items() if k is not None}
        if not any(row.values()):
            continue
        where = _("row %(n)s") % {"n": n}
        dim = row["dimension"].lower().replace("_", " ")
        sex = SEXES.get(row["sex"].lower())
        if dim not in DIMENSION_NAMES:
            problems.append(
                (
                    where,
                    _("unknown dimension '%(got)s'; one of: %(known)s")
                    % {"got": row["dimension"], "known": ", ".join(DIMENSION_NAMES)},
                )
            )
            continue
        if sex is None:
            problems.append(
                (where, _("unknown sex '%(got)s'; female or male") % {"got": row["sex"]})
            )
            continue
        if (dim, sex) in values:
            problems.append(
                (where, _("%(dimension)s of this sex is given twice") % {"dimension": dim})
            )
            continue
        _field, lo, hi = DIMENSION_NAMES[dim]
        got: dict[int, float] = {}
        for p in PERCENTILES:
            value = _number(row[f"P{p}"])
            if value is None:
                problems.append(
                    (
                        where,
                        _("P%(p)s: '%(got)s' is not a number of millimetres")
                        % {"p": p, "got": row[f"P{p}"]},
                    )
                )
            elif not lo <= value <= hi:
                problems.append(
                    (
                        where,
                        _("P%(p)s: %(value)s mm is outside %(lo)s–%(hi)s mm for the %(dimension)s")
                        % {"p": p, "value": f"{value:g}", "lo": lo, "hi": hi, "dimension": dim},
                    )
                )
            else:
                got[p] = value
        if len(got) == len(PERCENTILES) and not got[5] <= got[50] <= got[95]:
            problems.append((where, _("the percentiles must not decrease: P5 ≤ P50 ≤ P95")))
        if not row["source"]:
            problems.append(
                (where, _("the source is empty: name the standard, its edition and table"))
            )
        else:
            sources.add(row["source"])
        values[(dim, sex)] = got
    for dim in DIMENSION_NAMES:
        for sex, word in (("f", _("female")), ("m", _("male"))):
            if (dim, sex) not in values:
                problems.append(
                    (
                        _("table"),
                        _("no row for the %(dimension)s, %(sex)s")
                        % {"dimension": dim, "sex": word},
                    )
                )
    if problems:
        raise TableInvalid(problems)
    sizes = []
    body_sexes: tuple[tuple[Literal["f", "m"], str], ...] = (("f", "female"), ("m", "male"))
    for code, word in body_sexes:
        for p in PERCENTILES:
            mm = {DIMENSION_NAMES[d][0]: values[(d, code)][p] for d in DIMENSION_NAMES}
            sizes.append(BodySize(f"P{p} {word}", code, p, *(mm[d] / 1000 for d in DIMENSIONS)))
            if not mm["shoulder_height_m"] < mm["stature_m"] < mm["vertical_grip_reach_m"]:
                problems.append(
                    (
                        f"P{p} {_(word)}",
                        _(
                            "the shoulder height must be below the stature and the vertical "
                            "grip reach above it"
                        ),
                    )
                )
    if problems:
        raise TableInvalid(problems)
    return Table("; ".join(sorted(sources)), tuple(sizes))
