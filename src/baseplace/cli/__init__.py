"""The ``baseplace`` command line: ``main(argv=None) -> int``.

Exit status 0 on success, 2 on bad input (a task file, an argument, a task no base can do) with
one line ``baseplace: error: <file>: <field>: <message>`` on stderr, 1 when writing results fails,
130 after Ctrl-C (SIGINT) and 143 after SIGTERM, each with one line and no temporary file left.
``--debug`` re-raises instead, with the traceback. Names from the user's files are printed with
their control characters escaped.
"""

from __future__ import annotations

import argparse
import math
import signal
import sys
import warnings
from collections.abc import Sequence
from typing import NoReturn

from ..errors import FieldError
from . import signals
from .text import printable

__all__ = ["main", "build_parser"]


class UsageError(ValueError):
    """A bad command-line argument."""


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error (no usage dump) and exit status 2."""

    def error(self, message: str) -> NoReturn:
        raise UsageError(f"{message} (see '{self.prog} --help')")


def _base_value(text: str) -> list[float]:
    """``--base`` after :func:`_join_base`: ``X,Y,Z[,YAW_DEG]``."""
    parts = [p for p in text.replace(",", " ").split() if p]
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected numbers X Y Z [YAW_DEG], got {text!r}") from None
    if len(values) not in (3, 4):
        raise argparse.ArgumentTypeError(
            f"expected 3 numbers X Y Z [m] and optionally a yaw [deg], got {len(values)}"
        )
    if not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"expected finite numbers, got {text!r}")
    return values


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def _join_base(argv: Sequence[str]) -> list[str]:
    """Turn ``--base -0.5 -0.13 0`` into ``--base=-0.5,-0.13,0``: argparse would read a token such
    as ``-1e-3`` as an option, so the numbers after ``--base`` are collected here."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        token = argv[i]
        if token == "--base":
            j = i + 1
            while j < len(argv) and j - i <= 4 and _is_number(argv[j]):
                j += 1
            if j > i + 1:
                out.append("--base=" + ",".join(argv[i + 1 : j]))
                i = j
                continue
        out.append(token)
        i += 1
    return out


def _whole_number(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None


def _positive_int(text: str) -> int:
    value = _whole_number(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {value}")
    return value


def _count(text: str) -> int:
    value = _whole_number(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a number of bases >= 0, got {value}")
    return value


def _seed(text: str) -> int:
    value = _whole_number(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a non-negative seed, got {value}")
    return value


def _finite_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def _dask_address(text: str) -> str:
    address = text.strip()
    if not address:
        raise argparse.ArgumentTypeError("expected a scheduler address such as tcp://HOST:8786, or 'local'")
    return address


def build_parser() -> argparse.ArgumentParser:
    # the tables of names load here, not on import, so that the module imports in milliseconds
    from ..model.task import CRITERIA
    from ..search import AUTO_DEFAULT_BUDGETS, DEFAULT_BUDGET, METHODS
    from ..search.grid import DEFAULT_MAX_GRID

    pacs = METHODS["pacs"].parameters
    budget_help = (
        f"distinct evaluations (default {DEFAULT_BUDGET}; auto: {AUTO_DEFAULT_BUDGETS[2]} on 2-D "
        f"spaces, {AUTO_DEFAULT_BUDGETS[3]} on larger; "
        f"PACS: {int(pacs['max_iterations'] or 0)} iterations x {int(pacs['n_ants'] or 0)} ants)"
    )
    common = _Parser(add_help=False)
    common.add_argument("--json", action="store_true", help="print one JSON document on stdout")
    common.add_argument("--out", metavar="DIR", help="write result files (JSON, figures) into DIR")
    common.add_argument("--quiet", action="store_true", help="no progress indication on stderr")
    common.add_argument("--debug", action="store_true", help="show the traceback of an error")

    parser = _Parser(
        prog="baseplace",
        description="Where to put an industrial arm's base: simulate the task's dynamics at candidate "
        "bases and search for the one that needs the least energy.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", parser_class=_Parser)

    def criterion_options(p: argparse.ArgumentParser) -> None:
        p.add_argument("--criterion", choices=CRITERIA, help="override the task file's criterion")
        p.add_argument("--gamma", type=_finite_float, help="PACS-T exponent (implies --criterion pacs-t)")

    def max_grid_option(p: argparse.ArgumentParser) -> None:
        p.add_argument(
            "--max-grid",
            type=_positive_int,
            default=DEFAULT_MAX_GRID,
            help="largest exhaustive search run (default %(default)s bases)",
        )

    def max_exhaustive_option(p: argparse.ArgumentParser) -> None:
        p.add_argument(
            "--max-exhaustive",
            type=_count,
            metavar="N",
            help="auto: search every base when the space has at most N (default: what this machine "
            "evaluates in about 10 s, measured at run time; 0: never)",
        )

    def dask_option(p: argparse.ArgumentParser) -> None:
        p.add_argument(
            "--dask",
            metavar="ADDRESS",
            type=_dask_address,
            help="run the exhaustive search's chunks on the Dask scheduler at ADDRESS "
            "(tcp://HOST:8786), or on a cluster of this machine's cores started for the run: 'local'",
        )

    p = sub.add_parser("evaluate", parents=[common], help="every criterion of a task at one base")
    p.add_argument("task", help="task file (YAML)")
    p.add_argument(
        "--base",
        type=_base_value,
        required=True,
        metavar="X Y Z [YAW_DEG]",
        help="base position [m] and optional yaw [deg]; negative numbers as typed: --base -0.5 -0.13 0",
    )
    criterion_options(p)

    p = sub.add_parser(
        "solve", parents=[common], help="search for the best base and compare it with the human base"
    )
    p.add_argument("task", help="task file (YAML)")
    p.add_argument(
        "--method", choices=list(METHODS), help="search method (default: the task file's, else auto)"
    )
    p.add_argument("--seed", type=_seed, help="random seed (default: the task file's, else 0)")
    p.add_argument("--budget", type=_positive_int, help=budget_help)
    max_exhaustive_option(p)
    max_grid_option(p)
    dask_option(p)
    criterion_options(p)

    p = sub.add_parser(
        "compare", parents=[common], help="the paper's Table 2: human base, PACS, PACS-T and the optimum"
    )
    p.add_argument("task", help="task file (YAML)")
    p.add_argument(
        "--seed", type=_seed, help="random seed of every search (default: the task file's, else 0)"
    )
    p.add_argument("--budget", type=_positive_int, help="distinct evaluations per search")
    max_exhaustive_option(p)
    max_grid_option(p)
    dask_option(p)

    p = sub.add_parser("map", parents=[common], help="the cost over the whole search space (data and figure)")
    p.add_argument("task", help="task file (YAML)")
    max_grid_option(p)
    dask_option(p)
    criterion_options(p)

    p = sub.add_parser(
        "pareto", parents=[common], help="the trade-off front of two or three objectives (data and figure)"
    )
    p.add_argument("task", help="task file (YAML)")
    p.add_argument(
        "--objectives",
        default="energy,critic-torque",
        metavar="A,B[,C]",
        help="two or three of energy, index-ed, absolute-work, critic-torque (default %(default)s)",
    )
    p.add_argument("--seed", type=_seed, help="seed of NSGA-II and of the PACS-T runs marked on the front")
    p.add_argument(
        "--budget",
        type=_positive_int,
        help="beyond --max-grid: distinct (base, configuration) pairs NSGA-II evaluates (default 2000)",
    )
    max_grid_option(p)
    dask_option(p)
    criterion_options(p)

    p = sub.add_parser(
        "report",
        parents=[common],
        help="an interactive page: the cost map, the cell in 3-D, the cycle (default --out out/report)",
    )
    p.add_argument("task", help="task file (YAML)")
    p.add_argument(
        "--method", choices=list(METHODS), help="search method (default: the task file's, else auto)"
    )
    p.add_argument("--seed", type=_seed, help="random seed (default: the task file's, else 0)")
    p.add_argument("--budget", type=_positive_int, help=budget_help)
    p.add_argument("--open", action="store_true", help="open the page in the web browser")
    max_exhaustive_option(p)
    max_grid_option(p)
    dask_option(p)
    criterion_options(p)

    sub.add_parser("robots", parents=[common], help="list the built-in robots")

    p = sub.add_parser("export-urdf", parents=[common], help="write a built-in robot as URDF")
    p.add_argument("name", help="built-in robot name (see 'baseplace robots')")
    p.add_argument("-o", "--output", metavar="FILE", help="URDF file to write (default: stdout)")

    sub.add_parser(
        "demo",
        parents=[common],
        help="compare on the paper's Example 3, its figures and its report (out/demo)",
    )
    return parser


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("baseplace")
    except PackageNotFoundError:
        return "unknown"


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (130 after SIGINT, 143 after SIGTERM)."""
    raw = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in raw
    try:
        with signals.handled(own_process=argv is None):
            try:
                status = _run(raw, debug)
            except Exception:
                # an error that the signal caused on its way (numpy closing a half-written zip
                # raises ValueError) is reported as the signal
                signals.check()
                raise
            signals.check()  # a signal swallowed on its way still ends the command as one
            return status
    except KeyboardInterrupt as exc:
        if debug:
            raise
        stop = exc if isinstance(exc, signals.Interrupted) else signals.Interrupted(signal.SIGINT)
        status = _fail(stop.word, status=stop.status)
        signals.reported()
        if argv is None:
            _end_now(status)
        return status


def _end_now(status: int) -> None:
    """End the program's own process after a signal, its clean-up done (every ``finally`` has
    run): with worker threads that the signal left mid-step, the interpreter's shutdown, which
    joins them, once hung for minutes on a loaded machine."""
    import os

    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    os._exit(status)


def _run(raw: list[str], debug: bool) -> int:
    try:
        args = build_parser().parse_args(_join_base(raw))
    except UsageError as exc:
        if debug:
            raise
        return _fail(str(exc))
    except SystemExit as exc:  # --help
        return int(exc.code or 0)
    from . import commands  # each command loads the layers it needs (commands.run)

    try:
        with warnings.catch_warnings():  # restores the caller's warning display afterwards
            warnings.showwarning = _warn
            return commands.run(args)
    except (FieldError, UsageError) as exc:  # a task file's, a study's (--out, ...)
        signals.check()
        if debug:
            raise
        return _fail(str(exc))
    except BrokenPipeError:  # e.g. `baseplace ... | head`: the reader has gone, nothing to report
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as exc:
        signals.check()
        if debug:
            raise
        return _fail(f"{exc.filename or ''}: {exc.strerror or exc}".lstrip(": "), status=1)


def _warn(message: Warning | str, category: type[Warning], *args: object, **kwargs: object) -> None:
    """A warning as one line on stderr, with no source line (the file is in the message); none
    once a signal has come: the command is stopping, and a warning then is most likely the
    signal's own doing (an import cut short inside compiled code that warns and goes on)."""
    if signals.received() is not None:
        return
    text = " ".join(str(message).split())
    print(f"baseplace: warning: {printable(text)}", file=sys.stderr)


def _fail(message: str, status: int = 2) -> int:
    text = " ".join(message.split())  # one line, whatever the message holds
    print(f"baseplace: error: {printable(text)}", file=sys.stderr)
    return status
