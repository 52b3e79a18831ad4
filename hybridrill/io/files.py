"""Reading and writing files safely: reading only regular files and at most a bound of bytes
(:func:`read_limited`); writing under a unique temporary name renamed into place, and with the
name of the file in every :class:`OSError` raised while writing it."""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from collections.abc import Iterator
from typing import TextIO

from ..errors import ModelFileError

__all__ = ["MAX_MODEL_BYTES", "MAX_DOCUMENT_BYTES", "naming", "read_limited", "replace_atomically"]

MAX_MODEL_BYTES = 16 << 20
"""The largest model file read (16 MiB): the largest example is some 10 KB."""
MAX_DOCUMENT_BYTES = 256 << 20
"""The largest saved run (``hybridrill run --json``) that ``analyze`` reads (256 MiB)."""


def read_limited(path: str | os.PathLike, limit: int, what: str) -> bytes:
    """The bytes of the regular file ``path``, refused before reading if it is larger than
    ``limit`` or not a regular file (a FIFO would block, ``/dev/zero`` never ends).

    The file is opened without blocking and checked again once open (it may have been
    replaced since), and at most ``limit`` bytes are read whatever its size said.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    limit : int
        The most bytes accepted (:data:`MAX_MODEL_BYTES`, :data:`MAX_DOCUMENT_BYTES`).
    what : str
        What the file is, for messages (``"the model file"``).

    Returns
    -------
    bytes

    Raises
    ------
    ModelFileError
        If the file cannot be read, is not a regular file or is larger than ``limit``; the
        message names the file.
    """
    name = os.fspath(path)

    def refuse(mode: int, size: int) -> None:
        if not stat.S_ISREG(mode):
            raise ModelFileError(
                f"cannot read {what}: not a regular file (a FIFO, a device or a folder)",
                (),
                name,
            )
        if size > limit:
            raise ModelFileError(
                f"cannot read {what}: larger than {limit} bytes ({size}); the limit is "
                f"{limit >> 20} MiB",
                (),
                name,
            )

    try:
        status = os.stat(name)
        refuse(status.st_mode, status.st_size)
        descriptor = os.open(name, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        with open(descriptor, "rb") as handle:
            status = os.fstat(descriptor)
            refuse(status.st_mode, status.st_size)
            data = handle.read(limit + 1)
    except OSError as exc:
        raise ModelFileError(f"cannot read {what}: {exc.strerror or exc}", (), name) from None
    refuse(stat.S_IFREG, len(data))  # grown since it was measured
    return data


@contextlib.contextmanager
def naming(path: str | os.PathLike) -> Iterator[None]:
    """Give ``path`` to every :class:`OSError` raised inside that names no file.

    A failed ``write`` or ``flush`` (a full disk) raises an ``OSError`` without a file name; the
    command line prints ``FILE: REASON``, so the error must say which file it was writing.

    Parameters
    ----------
    path : str or os.PathLike
        The file being read or written inside the block.
    """
    try:
        yield
    except OSError as exc:
        if exc.filename is None:
            exc.filename = os.fspath(path)
        raise


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def replace_atomically(path: str | os.PathLike, newline: str | None = None) -> Iterator[TextIO]:
    """Write a text file under a unique temporary name in its folder, then rename it to
    ``path``: a reader sees the old file or the whole new one, never half of it, and two
    writers of one file never share their temporary file (the last to finish wins).

    The temporary file is ``PATH.XXXXXXXX.partial`` (:func:`tempfile.mkstemp`), given the
    permissions of a new file (``0o666`` less the umask); it is removed if the block raises.
    A path that names something other than a regular file (a symbolic link such as
    ``/dev/stdout``, a FIFO, a device) is written in place, through the link, not replaced.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write.
    newline : str, optional
        As for :func:`open` (``""`` for the :mod:`csv` module).

    Yields
    ------
    TextIO
        The temporary file, open for writing in UTF-8.
    """
    target = os.fspath(path)
    try:
        special = not stat.S_ISREG(os.lstat(target).st_mode)
    except OSError:  # none yet (or unreadable: mkstemp or os.replace will say)
        special = False
    if special:
        with naming(target), open(target, "w", encoding="utf-8", newline=newline) as handle:
            yield handle
        return
    folder, name = os.path.split(target)
    with naming(target):
        descriptor, partial = tempfile.mkstemp(
            dir=folder or ".", prefix=f"{name}.", suffix=".partial"
        )
        try:
            os.fchmod(descriptor, 0o666 & ~_umask())
            with open(descriptor, "w", encoding="utf-8", newline=newline) as handle:
                yield handle
            os.replace(partial, target)
        except BaseException:
            with contextlib.suppress(OSError):
                os.unlink(partial)
            raise
