"""Reading a user's file with bounds: a regular file only (not a FIFO, a device or a folder), and
no more than a stated size, so that ``/dev/zero`` or a named pipe neither fills memory nor hangs."""

from __future__ import annotations

import os
import stat
from pathlib import Path

#: Largest task file read [bytes]: a cycle of tens of thousands of moves fits.
MAX_TASK_FILE_BYTES = 8 * 2**20
#: Largest URDF file read [bytes] (its meshes are separate files).
MAX_URDF_FILE_BYTES = 32 * 2**20


class FileReadError(ValueError):
    """A file that cannot be read, with the reason as its message (the caller names the file)."""


def read_bounded_text(path: str | os.PathLike[str], limit_bytes: int) -> str:
    """The UTF-8 text of a regular file of at most ``limit_bytes`` bytes.

    Raises
    ------
    FileReadError
        When the path does not exist, is not a regular file, is larger than the limit, is not
        UTF-8 text or cannot be read.
    """
    p = Path(path)
    try:
        # O_NONBLOCK: opening a FIFO with no writer returns at once instead of waiting for one
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise FileReadError("no such file") from None
    except IsADirectoryError:
        raise FileReadError("is a folder, not a file") from None
    except OSError as exc:
        raise FileReadError(f"cannot read it ({exc.strerror or exc})") from None
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise FileReadError("is a folder, not a file")
        if not stat.S_ISREG(info.st_mode):
            raise FileReadError("is not a regular file (a device, a pipe or a socket)")
        if info.st_size > limit_bytes:
            raise FileReadError(f"is {info.st_size:,} bytes, more than the {limit_bytes:,} read")
        with os.fdopen(fd, "rb", closefd=False) as fh:
            data = fh.read(limit_bytes + 1)  # the file may grow while it is read
    except OSError as exc:
        raise FileReadError(f"cannot read it ({exc.strerror or exc})") from None
    finally:
        os.close(fd)
    if len(data) > limit_bytes:
        raise FileReadError(f"is more than the {limit_bytes:,} bytes read")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise FileReadError(f"is not UTF-8 text (byte {exc.start})") from None
