"""Test configuration: property tests explore new examples on a developer's machine, and the same
examples on CI (CI=true), so that a submission is judged on a reproducible run. No property test has
a deadline: these machines are shared, and a first call that waits for a compile or a busy core is
not a failure (timings belong to `benchmarks/`)."""

from __future__ import annotations

import os
from typing import Any

from hypothesis import settings

settings.register_profile("local", deadline=None)
settings.register_profile("ci", parent=settings.get_profile("local"), derandomize=True, print_blob=True)
settings.load_profile("local")
if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
    settings.load_profile("ci")


def pytest_terminal_summary(terminalreporter: Any) -> None:
    """What the tests measured on the way (the report's size and opening time), as figures to
    read, never as assertions."""
    from helpers import MEASURED

    if MEASURED:
        terminalreporter.write_sep("-", "measured (figures, not assertions)")
        for line in MEASURED:
            terminalreporter.write_line(line)
