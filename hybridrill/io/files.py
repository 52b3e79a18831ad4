"""Writing files safely: under a unique temporary name renamed into place, and with the name of
the file in every :class:`OSError` raised while writing it (reading them:
:mod:`hybridrill.reading`)."""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from collections.abc import Iterator
from typing import TextIO

__all__ = ["naming", "replace_atomically"]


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
