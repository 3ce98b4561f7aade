"""Each batch kernel compiled serial and parallel keeps two entries in numba's on-disk cache.

Numba files a cached function under its Python name, not its ``parallel`` flag: when both copies
shared one name, whichever compiled first was loaded for both, and the "parallel" RNEA, criteria
and fused kernels ran on one thread after the first run.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from baseplace.kernels import dynamics, move, quadrature

PAIRS = [
    (dynamics._rnea_serial, dynamics._rnea_parallel),
    (quadrature._move_criteria_serial, quadrature._move_criteria_parallel),
    (move._fused_serial, move._fused_parallel),
]

# inverse dynamics of a few samples (the serial kernel) or of many (the parallel one), then
# whether numba's threading layer was started
SCRIPT = """
import sys, numba, numpy as np
import baseplace as bp
robot = bp.load_robot("paper-arm")
samples = int(sys.argv[1])
robot.inverse_dynamics(np.zeros((samples, 6)), np.zeros((samples, 6)), np.zeros((samples, 6)))
try:
    numba.threading_layer()
    print("threads")
except ValueError:
    print("no threads")
"""


@pytest.mark.parametrize(("serial", "parallel"), PAIRS)
def test_serial_and_parallel_are_distinct_compiled_functions(serial: object, parallel: object) -> None:
    assert serial.py_func.__qualname__ != parallel.py_func.__qualname__  # type: ignore[attr-defined]
    assert serial.targetoptions.get("parallel", False) is False  # type: ignore[attr-defined]
    assert parallel.targetoptions["parallel"] is True  # type: ignore[attr-defined]


def test_a_cached_serial_kernel_does_not_stand_in_for_the_parallel_one(tmp_path: Path) -> None:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache"), "NUMBA_NUM_THREADS": "2"}

    def run(samples: int) -> str:
        done = subprocess.run(
            [sys.executable, "-c", SCRIPT, str(samples)], env=env, capture_output=True, text=True, check=True
        )
        return done.stdout.strip()

    assert run(10) == "no threads"  # compiles and caches the serial kernel only
    assert run(dynamics.PARALLEL_SAMPLES) == "threads"  # must compile its own, not load the serial one
    assert run(dynamics.PARALLEL_SAMPLES) == "threads"  # and load its own from the cache
