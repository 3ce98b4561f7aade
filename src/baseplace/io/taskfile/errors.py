"""The one exception a task file raises, and how a wrong value is named in its message."""

from __future__ import annotations

from typing import Any

from ...errors import FieldError


class TaskFileError(FieldError):
    """A task file that cannot be used; ``str()`` is ``"<file>: <field>: <message>"``, ``file``
    the file's name as the user gave it (or ``"<text>"``)."""


def describe_value(value: Any) -> str:
    """A value as a message says what was found instead: ``nothing``, ``the text 'x'``, ..."""
    if value is None:
        return "nothing"
    if isinstance(value, str):
        return f"the text {value!r}"
    if isinstance(value, dict):
        return "a mapping"
    return f"{value!r}"
