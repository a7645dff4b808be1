"""Imported populations: stored in the database and registered beside the ones the code holds
(``ergonomics.anthropometry.POPULATIONS``), so workers, the reach check and the sheet name
and use them as they do the held ones.

The registry is per process: it is filled at start (``create_app``) and again from the
database before a worker's anthropometry is read or a session analysed (:func:`sync`), so a
table imported through another process is found too.
"""

from __future__ import annotations

import re
import unicodedata

from sqlalchemy.engine import Engine
from sqlmodel import Session, select

from ergonomics.anthropometry import POPULATIONS, BodySize, Population
from web import crud
from web.audit.service import record
from web.auth.models import User
from web.errors import Conflict, Invalid
from web.i18n.catalog import gettext as _
from web.populations.models import PopulationTable
from web.populations.table import Table, TableInvalid, read_table

PREFIX = "imported-"
#: The populations the code holds (never replaced by an import).
HELD = frozenset(POPULATIONS)


def key_of(name: str) -> str:
    """``imported-din-33402-2-2020``: the name's letters and digits, lower case."""
    plain = unicodedata.normalize("NFKD", name).encode("ascii", "ignore").decode()
    slug = re.sub(r"[^a-z0-9]+", "-", plain.lower()).strip("-")
    return PREFIX + (slug or "table")[:60]


def _population(row: PopulationTable) -> Population:
    sizes = tuple(BodySize(**s) for s in row.sizes)
    return Population(row.key, row.name, row.source, sizes)


def sync(session: Session) -> None:
    """Make the registered imported populations those of this database (a table is never
    changed once imported; one no longer in the database is dropped)."""
    rows = {row.key: row for row in session.exec(select(PopulationTable)).all()}
    for key in [k for k in POPULATIONS if k.startswith(PREFIX) and k not in rows]:
        del POPULATIONS[key]
    for key, row in rows.items():
        if key not in POPULATIONS:
            POPULATIONS[key] = _population(row)


def sync_engine(engine: Engine) -> None:
    with Session(engine) as session:
        sync(session)


def imported(session: Session) -> list[PopulationTable]:
    return list(session.exec(select(PopulationTable).order_by(PopulationTable.name)).all())


def import_table(session: Session, name: str, data: bytes, *, user: User) -> PopulationTable:
    """Read, check and store the table ``data`` (CSV) as the population ``name`` (audited);
    ``Invalid`` with each problem in words, nothing stored then."""
    name = " ".join(name.split())
    errors = []
    if not 3 <= len(name) <= 200:
        errors.append({"loc": "name", "msg": _("name the population (3 to 200 characters)")})
    try:
        table: Table | None = read_table(data)
    except TableInvalid as exc:
        table = None
        errors += [
            {"loc": f"file.{i}", "msg": f"{where}: {msg}"}
            for i, (where, msg) in enumerate(exc.problems)
        ]
    if errors:
        raise Invalid("; ".join(e["msg"] for e in errors), errors=errors)
    assert table is not None
    key = key_of(name)
    taken = session.exec(
        select(PopulationTable).where((PopulationTable.key == key) | (PopulationTable.name == name))
    ).first()
    if taken is not None or key in HELD or any(p.name == name for p in POPULATIONS.values()):
        raise Conflict(
            _("a population named '%(name)s' is held already: give the table another name")
            % {"name": name},
            errors=[{"loc": "name", "msg": _("in use")}],
        )
    pop = table.population(key, name)
    row = PopulationTable(
        key=key,
        name=name,
        source=pop.source,
        sizes=[
            {
                "label": b.label,
                "sex": b.sex,
                "percentile": b.percentile,
                "stature_m": b.stature_m,
                "shoulder_height_m": b.shoulder_height_m,
                "forward_grip_reach_m": b.forward_grip_reach_m,
                "vertical_grip_reach_m": b.vertical_grip_reach_m,
            }
            for b in pop.sizes
        ],
        imported_by_id=user.id,
    )
    session.add(row)
    session.flush()
    record(
        session,
        user,
        "create",
        row,
        summary=f"population {name} ({pop.source})",
        changes={"name": [None, name], "source": [None, pop.source]},
    )
    crud.commit(session)
    session.refresh(row)
    POPULATIONS[key] = pop
    return row
