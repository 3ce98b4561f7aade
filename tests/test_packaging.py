"""Packaging that holds: the lower bounds of pyproject.toml are the versions `make test-min` tests."""

from __future__ import annotations

import re
import tomllib
from importlib import resources
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _lower_bounds() -> dict[str, str]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    bounds = {}
    for spec in [*project["dependencies"], *project["optional-dependencies"]["dev"]]:
        found = re.match(r"^([A-Za-z0-9_.-]+)(\[[a-z,]+\])?\s*>=\s*([0-9.]+)", spec)
        if found is None:  # a tool with no tested floor (types-PyYAML)
            continue
        name, extras, version = found.groups()
        bounds[name.lower()] = version
        for extra in (extras or "[]")[1:-1].split(","):
            if extra:
                bounds[extra] = version  # dask[distributed]: distributed at the same release
    return bounds


def _pins() -> dict[str, str]:
    lines = (ROOT / "constraints" / "minimum.txt").read_text(encoding="utf-8").splitlines()
    pins = [line.split("==") for line in lines if line and not line.startswith("#")]
    return {name.lower(): version for name, version in pins}


def _same_release(bound: str, pin: str) -> bool:
    parts = bound.split(".")
    return pin.split(".")[: len(parts)] == parts or pin == bound


def test_every_lower_bound_is_pinned_for_test_min() -> None:
    bounds, pins = _lower_bounds(), _pins()
    tools = {"ruff", "mypy"}  # lint tools: the newest is what `make lint` runs
    assert set(bounds) - tools == set(pins), "constraints/minimum.txt and pyproject.toml list other packages"
    for name, pin in pins.items():
        assert _same_release(bounds[name], pin), (
            f"{name}: pyproject says >={bounds[name]}, test-min installs {pin}"
        )


def test_package_data_exists() -> None:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    for pattern in project["tool"]["setuptools"]["package-data"]["baseplace"]:
        assert list((ROOT / "src" / "baseplace").glob(pattern)), f"package data {pattern!r} matches nothing"
    assert resources.files("baseplace").joinpath("examples", "example3.yaml").is_file()
