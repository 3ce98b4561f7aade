"""A fuzz suite over task files and URDFs: whatever the input, ``baseplace`` exits 0 or 2, raises
nothing (an exception escaping ``main`` is what a user sees as a traceback), prints at most 4 lines
on stderr, and stays within a time and memory bound. On CI (CI=true) the examples are
derandomised (see conftest.py), so that a run is reproducible."""

from __future__ import annotations

import contextlib
import io
import os
import time
import tracemalloc
from pathlib import Path
from typing import Any

import yaml
from helpers import MINIMAL_TASK
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from baseplace.cli import main

#: A 5 x 5 grid: a good input finishes in milliseconds, so the bounds below only catch hangs.
BASE_DOCUMENT: dict[str, Any] = yaml.safe_load(MINIMAL_TASK.replace('"-1:0.01:1"', '"-1:0.5:1"'))
#: Per example: a hang guard, not a speed target [s], and the most Python memory [bytes].
TIME_BOUND_S = 30.0
MEMORY_BOUND_BYTES = 512 * 2**20

FUZZ = settings(
    max_examples=int(os.environ.get("BASEPLACE_FUZZ_EXAMPLES", "120")),
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)

numbers = st.one_of(
    st.integers(min_value=-(10**400), max_value=10**400),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, -1, 1e-300, 1e300, 1e-3, 1e5, 2**63, -(2**63)]),
)
texts = st.one_of(
    st.text(max_size=30),
    st.sampled_from(["-1:0.5:1", "1e999999999", "0:1e-999999:1", "\x1b]0;x\x07", "paper-arm", "auto", "nan"]),
)
scalars = st.one_of(st.none(), st.booleans(), numbers, texts)
values = st.recursive(
    scalars,
    lambda inner: st.one_of(st.lists(inner, max_size=5), st.dictionaries(texts, inner, max_size=4)),
    max_leaves=20,
)

#: Where in the document a value is replaced: a path of keys and list indices.
PATHS = [
    ("robot",),
    ("moves",),
    ("moves", 0),
    ("moves", 0, "start"),
    ("moves", 0, "start", 0),
    ("moves", 0, "goal"),
    ("moves", 0, "duration"),
    ("moves", 0, "payload"),
    ("human",),
    ("human", 2),
    ("search",),
    ("search", "x"),
    ("search", "z"),
    ("search", "yaw"),
    ("criterion",),
    ("method",),
    ("payload",),
    ("profile",),
    ("configuration",),
    ("tool",),
]


def _replaced(document: Any, path: tuple[Any, ...], value: Any) -> Any:
    """A copy of ``document`` with the value at ``path`` replaced (or added)."""
    if not path:
        return value
    head, rest = path[0], path[1:]
    if isinstance(document, dict):
        out = dict(document)
        out[head] = _replaced(document.get(head), rest, value)
        return out
    if isinstance(document, list) and isinstance(head, int) and head < len(document):
        out_list = list(document)
        out_list[head] = _replaced(document[head], rest, value)
        return out_list
    return _replaced({}, path, value) if isinstance(head, str) else value


def check_command(tmp_path: Path, text: str, *command: str) -> None:
    """Run ``baseplace`` on ``text`` as a task file and check the contract of the suite."""
    path = tmp_path / "task.yaml"
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    err = io.StringIO()
    tracemalloc.start()
    start = time.perf_counter()
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            status = main(
                [*(command or ("evaluate",)), str(path), *(() if command else ("--base", "0", "0", "0"))]
            )
        elapsed = time.perf_counter() - start
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    lines = err.getvalue().splitlines()
    assert status in (0, 2), (status, lines)
    assert len(lines) <= 4, lines
    assert not any("Traceback" in line for line in lines), lines
    assert elapsed < TIME_BOUND_S, elapsed
    assert peak < MEMORY_BOUND_BYTES, peak


@FUZZ
@given(path=st.sampled_from(PATHS), value=values)
def test_any_field_replaced_by_anything(tmp_path_factory, path, value):
    document = _replaced(BASE_DOCUMENT, path, value)
    text = yaml.safe_dump(document, allow_unicode=False)
    check_command(tmp_path_factory.mktemp("task"), text)


@FUZZ
@given(key=texts, value=values)
def test_any_extra_field(tmp_path_factory, key, value):
    document = dict(BASE_DOCUMENT)
    document[key] = value
    check_command(tmp_path_factory.mktemp("task"), yaml.safe_dump(document, allow_unicode=False))


@FUZZ
@given(cut=st.integers(min_value=0, max_value=400), junk=st.text(max_size=40))
def test_any_text_spliced_into_a_file(tmp_path_factory, cut, junk):
    text = MINIMAL_TASK.replace('"-1:0.01:1"', '"-1:0.5:1"')
    cut = min(cut, len(text))
    check_command(tmp_path_factory.mktemp("task"), text[:cut] + junk + text[cut:])


# --- URDFs -------------------------------------------------------------------------------------

URDF = """<robot name="fuzz">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="{com}"/><mass value="{mass}"/>
    <inertia ixx="{ixx}" iyy="0.01" izz="0.01" ixy="{ixy}" ixz="0" iyz="0"/></inertial></link>
  <link name="l2"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01"/></inertial></link>
  <joint name="j1" type="{kind}"><parent link="base"/><child link="l1"/>
    <origin xyz="{origin}" rpy="{rpy}"/><axis xyz="{axis}"/>
    <limit lower="{lower}" upper="{upper}" effort="{effort}" velocity="{velocity}"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.5 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="100" velocity="3"/></joint>
</robot>
"""
URDF_GOOD = {
    "com": "0.25 0 0",
    "mass": "2",
    "ixx": "0.01",
    "ixy": "0",
    "kind": "revolute",
    "origin": "0 0 0.3",
    "rpy": "0 0 0",
    "axis": "0 0 1",
    "lower": "-3",
    "upper": "3",
    "effort": "100",
    "velocity": "3",
}
attribute_texts = st.one_of(
    st.text(max_size=20),
    st.lists(numbers.map(str), min_size=1, max_size=4).map(" ".join),
    st.sampled_from(["1e308 1e308 0", "0 0 0", "nan", "-1", "1e309", "continuous", "fixed", "prismatic"]),
)
URDF_TASK = """robot: {{urdf: arm.urdf, tip: l2}}
moves:
  - {{start: [0.5, 0.3, 0.3], goal: [0.3, 0.5, 0.3], duration: 1.0}}
human: [0, 0, 0]
search: {{x: "-0.1:0.1:0.1", y: 0, z: 0}}
"""


@FUZZ
@given(field=st.sampled_from(sorted(URDF_GOOD)), value=attribute_texts)
def test_any_urdf_attribute(tmp_path_factory, field, value):
    folder = tmp_path_factory.mktemp("urdf")
    attributes = {**URDF_GOOD, field: value.replace("&", "&amp;").replace('"', "&quot;").replace("<", "&lt;")}
    (folder / "arm.urdf").write_text(URDF.format(**attributes), encoding="utf-8", errors="surrogatepass")
    check_command(folder, URDF_TASK.format())


@FUZZ
@given(cut=st.integers(min_value=0, max_value=900), junk=st.text(max_size=30))
def test_any_text_spliced_into_a_urdf(tmp_path_factory, cut, junk):
    folder = tmp_path_factory.mktemp("urdf")
    text = URDF.format(**URDF_GOOD)
    cut = min(cut, len(text))
    (folder / "arm.urdf").write_text(text[:cut] + junk + text[cut:], encoding="utf-8", errors="surrogatepass")
    check_command(folder, URDF_TASK.format())
