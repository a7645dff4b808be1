"""Every table, imported once so ``SQLModel.metadata`` is complete (Alembic and tests use it)."""

from web.analysis.models import SessionAnalysis
from web.assessments.models import Assessment, Status
from web.audit.models import AuditEntry
from web.auth.models import LoginSession, LoginThrottle, Role, User
from web.i18n.models import UserLanguage
from web.populations.models import PopulationTable
from web.rig.models import RigRegistration
from web.sessions.models import RecordingSession
from web.stations.models import Station, Task
from web.workers.models import Worker

__all__ = [
    "Assessment",
    "AuditEntry",
    "LoginSession",
    "LoginThrottle",
    "PopulationTable",
    "RecordingSession",
    "RigRegistration",
    "Role",
    "SessionAnalysis",
    "Station",
    "Status",
    "Task",
    "User",
    "UserLanguage",
    "Worker",
]
