"""Text made safe for a terminal (kept apart so that the command line imports it at once)."""

from __future__ import annotations

import unicodedata


def printable(text: str, keep: str = "\n") -> str:
    """``text`` with every control or format character escaped (``\\x1b``, ``\\u202e``), so that
    a name from a user's file cannot move the cursor, retitle the terminal or reorder the line;
    the characters in ``keep`` stay as they are."""
    return "".join(
        c if c in keep or not unicodedata.category(c).startswith("C") else _escape(c) for c in text
    )


def _escape(c: str) -> str:
    code = ord(c)
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}" if code < 0x10000 else f"\\U{code:08x}"
