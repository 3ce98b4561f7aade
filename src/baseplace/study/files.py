"""Writing files atomically: a reader never sees half a file, and an interrupted run leaves the old one."""

from __future__ import annotations

import os
import shutil
import tempfile
import zipfile
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to a temporary file in the target's folder, then rename it into place, so a
    reader never sees half a file and an interrupted run leaves the old one."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    _atomic_write_with(target, lambda fh: fh.write(data))
    return target


def _atomic_write_with(target: Path, write: Callable[[BinaryIO], object]) -> None:
    """``write(file)`` into a temporary file in ``target``'s folder, then rename it into place."""
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        # mkstemp makes the file private (0600); a result file gets what open() would give it
        os.chmod(tmp, 0o666 & ~_umask())
        with os.fdopen(fd, "wb") as fh:
            write(fh)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write_text(path: str | os.PathLike[str], text: str) -> Path:
    """:func:`atomic_write_bytes` for UTF-8 text."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def atomic_save_npz_blocks(
    path: str | os.PathLike[str],
    shape: tuple[int, ...],
    blocks: Iterable[Mapping[str, np.ndarray]],
    scratch: str | os.PathLike[str] | None = None,
    **arrays: Any,
) -> Path:
    """``numpy.savez_compressed`` of ``arrays`` and of arrays of ``shape`` given block by block,
    written as :func:`atomic_write_bytes` writes, in bounded memory.

    Parameters
    ----------
    path : path
    shape : tuple of int
        The shape of every array of ``blocks``.
    blocks : iterable of mappings of str to 1-D arrays
        Consecutive pieces of the arrays in C order, the same names in each; together each
        array's pieces have ``prod(shape)`` values.
    scratch : path, optional
        A folder for the blocks' values before they go into the file (the target's folder by
        default): give one that is removed after an interrupted run.
    **arrays
        Arrays written whole, before the others.

    Returns
    -------
    Path
        ``path``.
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    room = target.parent if scratch is None else Path(scratch)
    room.mkdir(parents=True, exist_ok=True)
    pieces = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".tmp", dir=room))
    try:
        dtypes: dict[str, np.dtype[Any]] = {}
        for block in blocks:  # each array's values, in order, to a file of its own
            for name, values in block.items():
                dtypes.setdefault(name, np.asarray(values).dtype)
                with open(pieces / name, "ab") as fh:
                    fh.write(np.ascontiguousarray(values, dtype=dtypes[name]).data.cast("B"))
        for name, dtype in dtypes.items():
            if (pieces / name).stat().st_size != int(np.prod(shape)) * dtype.itemsize:
                raise ValueError(f"{name}: the blocks do not fill shape {shape}")

        def write(fh: BinaryIO) -> None:
            with zipfile.ZipFile(fh, "w", zipfile.ZIP_DEFLATED, allowZip64=True) as zf:
                for name, value in arrays.items():
                    with zf.open(f"{name}.npy", "w", force_zip64=True) as member:
                        np.lib.format.write_array(member, np.asanyarray(value), allow_pickle=False)
                for name, dtype in dtypes.items():
                    header = {
                        "descr": np.lib.format.dtype_to_descr(dtype),
                        "fortran_order": False,
                        "shape": shape,
                    }
                    with (
                        zf.open(f"{name}.npy", "w", force_zip64=True) as member,
                        open(pieces / name, "rb") as src,
                    ):
                        np.lib.format.write_array_header_1_0(member, header)
                        shutil.copyfileobj(src, member, 2**20)

        _atomic_write_with(target, write)
    finally:
        shutil.rmtree(pieces, ignore_errors=True)
    return target
