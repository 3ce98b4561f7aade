"""Ctrl-C (SIGINT) and SIGTERM during a command: raised in the main thread as an exception, so
that every ``finally`` runs (temporary files removed, a Dask cluster closed) before the exit with
130 or 143 and one line.

An exception raised inside a callback from compiled code (numba's cache loader calls back into
Python) is swallowed by that code and printed as "Exception ignored". Such a swallowed signal is
not lost: it is remembered here, kept off stderr, and raised again at the next progress step
(:func:`check`) or when the command ends. Code that a raised signal would break in ways that
print more than a line runs under :func:`deferred`: a signal there is raised as soon as the block
ends. Pydantic building the task file's schema in compiled code panics; the plotting library's
imports turn an exception from their compiled code into a warning that 3-D axes are unavailable.

The program's own process ends at the latest :data:`CLEANUP_GRACE_S` after the first signal,
with the same status, even when the clean-up never finishes (:func:`_watch`; its line then names
a file of every thread's stack): in CI, a run once stayed alive for more than 300 s after a
SIGTERM, and where it hung was not found.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

#: Exit status after each signal, as a shell reports a command that it stopped.
EXIT_STATUS = {signal.SIGINT: 130, signal.SIGTERM: 143}


class Interrupted(KeyboardInterrupt):
    """A signal asked the command to stop; ``signum`` says which."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum

    @property
    def status(self) -> int:
        return EXIT_STATUS.get(signal.Signals(self.signum), 130)

    @property
    def word(self) -> str:
        return "terminated" if self.signum == signal.SIGTERM else "interrupted"


#: Seconds that the clean-up after a signal may take (files removed, a Dask cluster closed)
#: before the program's own process ends anyway.
CLEANUP_GRACE_S = 30.0

_received: list[int] = []  # the signals received while the handlers are installed
_deferring: list[bool] = []  # non-empty inside deferred(): a signal is remembered, not raised
_reported: list[bool] = []  # non-empty once the command's last line is written
_WATCH_EVERY_S = 0.25  # how often the watchdog looks


def _handle(signum: int, frame: object) -> None:
    _received.append(signum)
    if not _deferring:
        raise Interrupted(signum)


def _watch() -> None:
    """The watchdog of the program's own process: once a signal has come, wait for the command
    to end, and end the process if it has not within :data:`CLEANUP_GRACE_S`.

    A thread of its own, started before any signal, that looks at the signals received every
    :data:`_WATCH_EVERY_S`: the handler takes no lock to wake it, since a second signal can come
    while the first one's handler holds it. It writes every thread's stack to a file, and the
    command's line, which names the file, unless the main thread has written its own; straight
    to the file descriptor (the stream's lock may be held by the stuck thread). Files being
    written then are left as a SIGKILL leaves them: a temporary file beside its target, which
    the next run does not read.
    """
    while not _received:
        time.sleep(_WATCH_EVERY_S)
    # nothing stops the count: after a signal the command ends with os._exit (cli._end_now),
    # so a process still here at the deadline is stuck
    time.sleep(CLEANUP_GRACE_S)
    stop = Interrupted(_received[0])
    stacks = _write_stacks()
    if not _reported:
        why = f"the clean-up was still running {CLEANUP_GRACE_S:g} s later; {STACKS_AT}{stacks}"
        os.write(2, f"baseplace: error: {stop.word} ({why})\n".encode())
    os._exit(stop.status)


#: In the line of a command cut short by the watchdog, what comes before the stacks' file.
STACKS_AT = "its threads' stacks: "


def _write_stacks() -> str:
    """Every thread's stack, into a file of the temporary folder (for a report of the fault); its
    path, or why there is none."""
    import faulthandler
    import tempfile

    path = os.path.join(tempfile.gettempdir(), f"baseplace-stuck-{os.getpid()}.txt")
    try:
        with open(path, "w") as fh:
            faulthandler.dump_traceback(fh, all_threads=True)
    except OSError as exc:
        return f"not written ({exc.strerror or exc})"
    return path


def reported() -> None:
    """Record that the command's last line (the signal's) has been written."""
    _reported.append(True)


@contextmanager
def deferred() -> Iterator[None]:
    """Remember a signal that comes in the block and raise it when the block ends (main thread).

    For code that a signal raised in the middle would break noisily: an older pydantic-core, its
    schema half-built when the signal's exception reached it, panics with a page of Rust's output;
    the plotting library (3.8), its imports cut short inside compiled code, warns "Unable to
    import Axes3D" and draws no 3-D figure.
    """
    _deferring.append(True)
    try:
        yield
    finally:
        _deferring.pop()
        if not _deferring:
            check()


def check() -> None:
    """Raise :class:`Interrupted` if a signal came and was swallowed on its way."""
    if _received and threading.current_thread() is threading.main_thread():
        raise Interrupted(_received[0])


def received() -> int | None:
    """The first signal received, or None."""
    return _received[0] if _received else None


def _quiet_unraisable(default: Callable[[Any], object]) -> Callable[[Any], object]:
    def hook(unraisable: Any) -> object:
        if isinstance(unraisable.exc_value, KeyboardInterrupt):
            return None  # remembered in _received; raised again by check()
        return default(unraisable)

    return hook


@contextmanager
def handled(own_process: bool) -> Iterator[None]:
    """Install the handlers for the block (main thread only). ``own_process``: the block is the
    program's whole life, so a signal after it (while the interpreter exits) is ignored instead of
    killing the process with its output already complete, and the process ends at the latest
    :data:`CLEANUP_GRACE_S` after a signal (:func:`_watch`)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _received.clear()
    _reported.clear()
    if own_process:
        threading.Thread(target=_watch, name="baseplace-watchdog", daemon=True).start()
    previous = {s: signal.signal(s, _handle) for s in EXIT_STATUS}
    previous_hook = sys.unraisablehook
    sys.unraisablehook = _quiet_unraisable(previous_hook)
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, signal.SIG_IGN if own_process else handler)
        sys.unraisablehook = previous_hook
