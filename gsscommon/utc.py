"""ISO 8601 times as UTC datetimes (a trailing Z accepted; a time without a zone is UTC)."""
from __future__ import annotations

from datetime import UTC, datetime


def parse_utc(text: str) -> datetime:
    """The time in `text`; ValueError when it is not ISO 8601."""
    t = datetime.fromisoformat(str(text).replace("Z", "+00:00"))
    return t if t.tzinfo is not None else t.replace(tzinfo=UTC)
