"""Reading a task file: bounded YAML (size, depth, aliases) with no repeated keys, checked by
:mod:`.schema`, built by :mod:`.build`.

Every failure on the way (an unreadable file, malformed YAML, the first pydantic error) becomes one
:class:`~.errors.TaskFileError` with a dotted field path and a one-line message.
"""

from __future__ import annotations

import difflib
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from ..reading import MAX_TASK_FILE_BYTES, FileReadError, read_bounded_text
from .build import TaskFile, build_task_file
from .errors import TaskFileError, describe_value
from .schema import SPEC_MODELS, TaskSpec

#: Deepest nesting of lists and mappings a task file may use (a real one needs 4).
MAX_DEPTH = 32
#: Most YAML nodes a task file may hold once its aliases are expanded (an alias bomb of a few
#: hundred bytes expands to billions).
MAX_NODES = 2_000_000


#: libyaml's parser when PyYAML has it (ten times faster on a long cycle of moves), else PyYAML's.
_SAFE_LOADER: type[yaml.SafeLoader] = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _UniqueKeyLoader(_SAFE_LOADER):  # type: ignore[valid-type,misc]
    """A safe loader that refuses a key given twice in one mapping (PyYAML keeps the last) and a
    key that is not a name (a list, a mapping, a number)."""


def _construct_mapping(loader: yaml.SafeLoader, node: yaml.MappingNode, deep: bool = False) -> Any:
    seen: set[str] = set()
    for key_node, _ in node.value:
        mark = key_node.start_mark
        if not isinstance(key_node, yaml.ScalarNode):
            kind = "list" if isinstance(key_node, yaml.SequenceNode) else "mapping"
            raise yaml.constructor.ConstructorError(None, None, f"a key must be a name, not a {kind}", mark)
        key = loader.construct_object(key_node, deep=deep)
        if not isinstance(key, str):
            raise yaml.constructor.ConstructorError(
                None, None, f"a key must be a name, got {key!r} (quote it to make it one)", mark
            )
        if key in seen:
            raise yaml.constructor.ConstructorError(None, None, f"the key {key!r} is given twice", mark)
        seen.add(key)
    return loader.construct_mapping(node, deep=deep)


def _mark(event: yaml.Event) -> yaml.Mark | None:
    mark = event.start_mark
    return mark if isinstance(mark, yaml.Mark) else None


def _check_size(text: str) -> None:
    """Refuse nesting deeper than :data:`MAX_DEPTH` and more than :data:`MAX_NODES` nodes with
    aliases expanded, from the parser's events (no recursion, nothing built)."""
    depth = 0
    total = 0
    open_at: list[tuple[str | None, int]] = []  # per open collection: its anchor, nodes before it
    anchored: dict[str, int] = {}  # anchor -> nodes it stands for
    for event in yaml.parse(text, Loader=_SAFE_LOADER):
        if isinstance(event, yaml.CollectionStartEvent):
            depth += 1
            if depth > MAX_DEPTH:
                raise yaml.MarkedYAMLError(
                    problem=f"nested more than {MAX_DEPTH} levels deep",
                    problem_mark=_mark(event),
                )
            open_at.append((event.anchor, total))
            total += 1
        elif isinstance(event, yaml.CollectionEndEvent):
            depth -= 1
            anchor, before = open_at.pop()
            if anchor is not None:
                anchored[anchor] = total - before
        elif isinstance(event, yaml.ScalarEvent):
            total += 1
            if event.anchor is not None:
                anchored[event.anchor] = 1
        elif isinstance(event, yaml.AliasEvent):
            total += anchored.get(event.anchor or "", 1)
        if total > MAX_NODES:
            raise yaml.MarkedYAMLError(
                problem=f"more than {MAX_NODES:,} values once its aliases (*name) are expanded",
                problem_mark=_mark(event),
            )


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def load_task_file(path: str | Path) -> TaskFile:
    """Read, validate and build a task file.

    Parameters
    ----------
    path : str or Path
        The YAML file. A URDF robot path inside it is relative to the file's folder.

    Raises
    ------
    TaskFileError
        For a missing or unreadable file, malformed YAML, a field of the wrong shape, an unknown or
        misspelt field, an unknown robot, a bad range, or values the model refuses.
    """
    p = Path(path)
    label = str(path)
    try:
        text = read_bounded_text(p, MAX_TASK_FILE_BYTES)
    except FileReadError as exc:
        raise TaskFileError(label, "", str(exc)) from None
    return parse_task_text(text, name=label, folder=p.parent)


def parse_task_text(text: str, name: str = "<text>", folder: str | Path = ".") -> TaskFile:
    """Validate and build a task from YAML text.

    Parameters
    ----------
    text : str
        The YAML document.
    name : str
        The file's name in error messages.
    folder : str or Path
        Where a URDF path in the document is relative to.

    Raises
    ------
    TaskFileError
        As :func:`load_task_file` does, for everything after reading the file.
    """
    if len(text) > MAX_TASK_FILE_BYTES:
        raise TaskFileError(name, "", f"is more than the {MAX_TASK_FILE_BYTES:,} characters read")
    try:
        _check_size(text)
        document = yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 (a SafeLoader subclass)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = exc.problem or exc.context or "malformed YAML"
        raise TaskFileError(name, where, f"malformed YAML: {problem}") from None
    except yaml.YAMLError as exc:
        raise TaskFileError(name, "", f"malformed YAML: {exc}") from None
    if document is None:
        raise TaskFileError(name, "", "the file is empty: it needs robot, moves and search")
    if not isinstance(document, dict):
        raise TaskFileError(
            name,
            "",
            f"expected a mapping of fields (robot, moves, search, ...), got {describe_value(document)}",
        )
    try:
        spec = TaskSpec.model_validate(document)
    except ValidationError as exc:
        raise _from_validation(name, exc) from None
    return build_task_file(spec, name, Path(folder))


def _from_validation(name: str, exc: ValidationError, prefix: str = "") -> TaskFileError:
    """The first pydantic error as one TaskFileError, with a dotted field path."""
    error = _pick_error(exc.errors())
    loc = [str(x) for x in error["loc"] if not _is_union_tag(x)]
    where = prefix
    for part in loc:
        if part.isdigit():
            where += f"[{part}]"
        else:
            where += f".{part}" if where else part
    kind = error["type"]
    if kind == "missing":
        message = "this field is required"
    elif kind == "extra_forbidden":
        message = _unknown_field_message(loc)
    else:
        message = str(error["msg"])
        for lead in ("Value error, ", "Assertion failed, "):
            if message.startswith(lead):
                message = message[len(lead) :]
        if kind == "literal_error":
            message = f"{message}, got {error['input']!r}"
    return TaskFileError(name, where, message)


def _pick_error(errors: list[Any]) -> Any:
    """The most telling error: a misspelt field first (it explains the 'missing' one beside it),
    then a missing field or a bad value, not the 'wrong branch of a union' echo of another one."""
    for kinds in (("extra_forbidden",), ("missing", "value_error")):
        for error in errors:
            if error["type"] in kinds:
                return error
    return errors[0]


def _known_fields() -> set[str]:
    names: set[str] = set()
    for model in SPEC_MODELS:
        names.update(model.model_fields)
    return names


def _unknown_field_message(loc: list[str]) -> str:
    message = "unknown field"
    if loc:
        close = difflib.get_close_matches(loc[-1], sorted(_known_fields()), n=1, cutoff=0.75)
        if close:
            return f"{message} (did you mean {close[0]!r}?)"
    return f"{message} (check its spelling)"


def _is_union_tag(part: Any) -> bool:
    text = str(part)
    return (
        text.startswith(("list[", "function-", "tagged-union", "literal["))
        or text in ("str", "float", "int")
        or text.endswith("Spec")
    )
