"""What a command prints: its document or text on stdout, a progress indicator on stderr (files are
written by :mod:`baseplace.io.files`)."""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any, TextIO

from .. import reports
from . import signals
from .text import printable

__all__ = ["Progress", "emit"]


def emit(args: argparse.Namespace, document: dict[str, Any], text: str) -> None:
    """The JSON document (``--json``) or the text on stdout."""
    print(reports.dumps(document) if args.json else printable(text))


class Progress:
    """A one-line progress indicator on stderr for steps that take more than a second.

    Call it as ``progress(done, total, note)``. Nothing is shown for the first second; after that
    the line is rewritten in place on a terminal (at most 10 times a second) and printed as
    separate lines every few seconds otherwise (logs, CI).
    """

    def __init__(self, label: str, stream: TextIO | None = None, enabled: bool = True):
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled
        self.start = time.perf_counter()
        self.last = 0.0
        self.shown = False
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())

    def __call__(self, done: int, total: int, note: str = "") -> None:
        signals.check()  # a step of a long run: where a swallowed Ctrl-C takes effect
        if not self.enabled:
            return
        now = time.perf_counter()
        elapsed = now - self.start
        if elapsed < 1.0 or now - self.last < (0.1 if self.tty else 3.0):
            return
        self.last = now
        share = f" {done}/{total}" if total else (f" {done}" if done else "")
        text = f"{self.label}{':' if share else ''}{share} ({elapsed:.0f} s) {note}".rstrip()
        if self.tty:
            self.stream.write("\r\x1b[K" + text)
        else:
            self.stream.write(text + "\n")
        self.stream.flush()
        self.shown = True

    def done(self, note: str = "") -> None:
        """End the indicator (a final line when anything was shown)."""
        if not (self.enabled and self.shown):
            return
        elapsed = time.perf_counter() - self.start
        text = f"{self.label}: done in {elapsed:.1f} s {note}".rstrip()
        self.stream.write(("\r\x1b[K" if self.tty else "") + text + "\n")
        self.stream.flush()
