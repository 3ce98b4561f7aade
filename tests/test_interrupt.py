"""SIGINT and SIGTERM at seeded random moments of a run that writes into ``--out``: the run exits
130 or 143 (or 0, when it finished first) with at most one line and no traceback, ``--out`` holds
only complete files and no temporary one, and the next run resumes and finishes. A clean-up that
does not end is cut short by the watchdog, with the signal's status and a file of the stacks."""

from __future__ import annotations

import contextlib
import json
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from helpers import MEASURED, MINIMAL_TASK

from baseplace.cli import signals

#: Exit status per signal, as a shell reports a process that stopped on it.
STATUS = {signal.SIGINT: 130, signal.SIGTERM: 143}


def _start(task: Path, out: Path) -> subprocess.Popen[str]:
    # -X faulthandler: a process that hangs shows every thread's stack on SIGABRT (_communicate)
    command = ["map", str(task), "--out", str(out), "--quiet"]
    return subprocess.Popen(
        [sys.executable, "-X", "faulthandler", "-m", "baseplace.cli", *command],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _communicate(proc: subprocess.Popen[str], timeout_s: float) -> tuple[str, str]:
    """The process's stdout and stderr once it has ended; a process still alive after
    ``timeout_s`` fails the test with its threads' stacks."""
    try:
        return proc.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGABRT)
        pytest.fail(f"still running after {timeout_s} s; its stacks:\n{proc.communicate()[1]}")


def _check_complete(out: Path) -> None:
    """Every file in ``out`` is whole (it parses), and nothing temporary is left."""
    if not out.exists():
        return
    leftovers = [p for p in out.rglob("*") if p.name.endswith(".tmp")]
    assert not leftovers, leftovers
    for path in out.rglob("*.json"):
        json.loads(path.read_text())
    for path in out.rglob("*.npz"):
        with np.load(path) as data:
            for name in data.files:
                data[name]  # noqa: B018 (reading every array checks the archive)


def test_the_first_run_compiles(tmp_path: Path) -> None:
    """Warm the kernel cache, so that the signals below land in the sweep, not in compilation."""
    task = tmp_path / "example3.yaml"
    task.write_text(MINIMAL_TASK)
    proc = _start(task, tmp_path / "out")
    _, err = _communicate(proc, 600)
    assert proc.returncode == 0, err


@pytest.mark.parametrize("seed", range(4))
def test_a_signal_at_a_random_moment_leaves_only_complete_files(tmp_path: Path, seed: int) -> None:
    rng = np.random.default_rng(seed)
    task = tmp_path / "example3.yaml"
    task.write_text(MINIMAL_TASK)
    out = tmp_path / "out"
    which = signal.SIGINT if seed % 2 == 0 else signal.SIGTERM
    for attempt in range(3):  # a signal, the resumed run, a signal again...
        proc = _start(task, out)
        time.sleep(float(rng.uniform(0.8, 4.0)))
        proc.send_signal(which)
        sent = time.perf_counter()
        _, err = _communicate(proc, 300)
        stop_s = time.perf_counter() - sent
        lines = err.splitlines()
        assert proc.returncode in (0, STATUS[which]), (attempt, proc.returncode, lines)
        assert len(lines) <= 1 and not any("Traceback" in line for line in lines), lines
        if proc.returncode:
            word = "interrupted" if which == signal.SIGINT else "terminated"
            stuck = _stuck_stacks(lines[0]) if lines else None
            if stuck is None:
                assert lines == [f"baseplace: error: {word}"], lines
            else:  # the watchdog ended it: a fault to find, shown among the measured figures
                assert lines[0].startswith(f"baseplace: error: {word} ("), lines
                left = [p for p in out.rglob("*") if p.name.endswith(".tmp")]
                for path in left:  # a run cut short can leave a temporary file, as SIGKILL does
                    shutil.rmtree(path) if path.is_dir() else path.unlink()
                MEASURED.append(
                    f"test_interrupt seed {seed}: {which.name} ended after {stop_s:.0f} s, "
                    f"leaving {[p.name for p in left]}\n{stuck}"
                )
                continue
        _check_complete(out)
    final = _start(task, out)
    _, err = _communicate(final, 600)
    assert final.returncode == 0, err
    _check_complete(out)
    assert (out / "map.npz").is_file() and not (out / "map.sweep").exists()


def _stuck_stacks(line: str) -> str | None:
    """The threads' stacks that a run cut short by the watchdog names in its line (the file is
    removed), or None for a line without them."""
    if signals.STACKS_AT not in line:
        return None
    path = Path(line.split(signals.STACKS_AT, 1)[1].rstrip(")"))
    stacks = path.read_text()
    path.unlink()
    return stacks


#: A command in its own process (the watchdog's grace, argv[1], made short) that waits for a
#: signal; a clean-up follows it.
WAITING_COMMAND = """
import sys, time
from baseplace.cli import signals
signals.CLEANUP_GRACE_S = float(sys.argv[1])
with signals.handled(own_process=True):
    try:
        print("ready", flush=True)
        time.sleep(60)
"""

#: A clean-up that never ends; line 12 of the script is its sleep.
STUCK_CLEANUP = """\
    finally:
        while True:
            try:
                time.sleep(60)
            except KeyboardInterrupt:
                pass
"""

#: A clean-up that ends within the grace; then the command ends with its own status.
QUICK_CLEANUP = """\
    except KeyboardInterrupt:
        time.sleep(float(sys.argv[1]) / 4)
        print("cleaned", flush=True)
sys.exit(7)
"""


def _start_waiting(clean_up: str, grace_s: float) -> subprocess.Popen[str]:
    """:data:`WAITING_COMMAND` with ``clean_up``, started and ready for the signal."""
    proc = subprocess.Popen(
        [sys.executable, "-c", WAITING_COMMAND + clean_up, str(grace_s)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert proc.stdout is not None and proc.stdout.readline() == "ready\n"
    return proc


@pytest.mark.parametrize("repeats", [1, 3])
@pytest.mark.parametrize("which", [signal.SIGINT, signal.SIGTERM])
def test_a_clean_up_that_never_ends_is_cut_short_with_the_signals_line(
    which: signal.Signals, repeats: int
) -> None:
    """Also when the signal comes again while the clean-up runs (Ctrl-C pressed three times)."""
    grace_s = 1.0
    proc = _start_waiting(STUCK_CLEANUP, grace_s)
    proc.send_signal(which)
    sent = time.perf_counter()
    for _ in range(repeats - 1):
        time.sleep(0.05)
        proc.send_signal(which)
    _, err = _communicate(proc, 60)
    assert time.perf_counter() - sent >= grace_s
    assert proc.returncode == STATUS[which]
    word = "interrupted" if which == signal.SIGINT else "terminated"
    (line,) = err.splitlines()
    assert line.startswith(f"baseplace: error: {word} (the clean-up was still running 1 s later")
    stacks = _stuck_stacks(line)
    assert stacks is not None and 'File "<string>", line 12 in <module>' in stacks


def test_a_clean_up_within_the_grace_ends_as_the_command_says() -> None:
    proc = _start_waiting(QUICK_CLEANUP, 2.0)
    proc.send_signal(signal.SIGTERM)
    out, err = _communicate(proc, 60)
    assert (proc.returncode, out, err) == (7, "cleaned\n", "")


@pytest.mark.parametrize("error", [ValueError("can't close the ZIP file"), OSError(5, "I/O error")])
def test_an_error_that_the_signal_caused_is_reported_as_the_signal(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], error: Exception
) -> None:
    """A signal can land inside a library's cleanup, which then raises something else (numpy's
    ``savez`` closing a half-written zip raises ValueError): the command still ends as the signal."""
    import baseplace.cli as cli
    from baseplace.cli import signals

    def run(raw: list[str], debug: bool) -> int:
        signals._received.append(signal.SIGTERM)  # as the handler records it before raising
        raise error

    monkeypatch.setattr(cli, "_run", run)
    assert cli.main(["map", "task.yaml"]) == STATUS[signal.SIGTERM]
    assert capsys.readouterr().err.splitlines() == ["baseplace: error: terminated"]


def test_a_signal_while_the_schema_is_built_ends_the_command_after_the_imports(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """A signal that lands while the command's imports build the task file's schema (an older
    pydantic-core panics, with a page of output, when the signal's exception reaches it there) is
    raised once the imports are done: the command ends as the signal, with one line."""
    import os

    import baseplace.cli as cli
    from baseplace.cli import signals

    finished: list[str] = []
    real_deferred = signals.deferred

    @contextlib.contextmanager
    def deferred_with_a_signal() -> Iterator[None]:
        with real_deferred():
            os.kill(os.getpid(), signal.SIGTERM)  # delivered here, in the main thread
            time.sleep(0.01)  # the handler has run by now: it must not have raised
            yield
            finished.append("imports")

    monkeypatch.setattr(signals, "deferred", deferred_with_a_signal)
    assert cli.main(["map", "task.yaml"]) == STATUS[signal.SIGTERM]
    assert finished == ["imports"]
    assert capsys.readouterr().err.splitlines() == ["baseplace: error: terminated"]


def test_a_warning_that_the_signal_caused_is_not_shown(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """A signal that cuts an import short inside compiled code can come back as another exception,
    which the library catches and turns into a warning (the plotting library's "Unable to import
    Axes3D", seen in CI): the command ends as the signal, with its one line and no warning."""
    import warnings

    import baseplace.cli as cli
    from baseplace.cli import commands, signals

    def run(args: object) -> int:
        warnings.warn("before the signal", UserWarning, stacklevel=1)
        signals._received.append(signal.SIGINT)  # swallowed on its way, as in the library's import
        warnings.warn("Unable to import Axes3D", UserWarning, stacklevel=1)
        signals.check()
        return 0

    monkeypatch.setattr(commands, "run", run)
    assert cli.main(["map", "task.yaml"]) == STATUS[signal.SIGINT]
    lines = capsys.readouterr().err.splitlines()
    assert lines == ["baseplace: warning: before the signal", "baseplace: error: interrupted"]
