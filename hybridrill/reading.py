"""Reading files safely: only regular files, and at most a bound of bytes (a model file, a saved
run), refused with the file's name before anything is read. A module of the bottom layer: the
model-file loader and the analysis of saved runs both use it."""

from __future__ import annotations

import os
import pathlib
import stat
import sys
import tempfile

from .errors import ModelFileError

__all__ = [
    "MAX_MODEL_BYTES",
    "MAX_DOCUMENT_BYTES",
    "private_dir",
    "read_limited",
    "trusted_cache",
]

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


def private_dir(path: str | os.PathLike) -> bool:
    """Whether the directory ``path`` is this user's own: owned by them and writable by no one
    else (one of theirs that the group or others may write is made so). A cache of compiled
    code is imported from: one that another user may write is not trusted.

    Parameters
    ----------
    path : str or os.PathLike
        An existing directory (links followed).

    Returns
    -------
    bool
        Always true where the system has no user ids.
    """
    if not hasattr(os, "getuid"):
        return True
    try:
        status = os.stat(path)
    except OSError:
        return False
    if not stat.S_ISDIR(status.st_mode) or status.st_uid != os.getuid():
        return False
    if status.st_mode & 0o022:
        try:
            os.chmod(path, stat.S_IMODE(status.st_mode) & ~0o022)
        except OSError:
            return False
    return True


_TRUSTED: dict[pathlib.Path, pathlib.Path] = {}


def trusted_cache(path: str | os.PathLike) -> pathlib.Path:
    """The cache directory ``path`` (made if need be) where it is this user's own
    (:func:`private_dir`), else a private temporary directory for this process, said once on
    standard error: compiled code is loaded from a cache (numba's index, the kernels' modules),
    so one that another user may write is not used.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    pathlib.Path
        ``path``, or the temporary directory (the same for every later call with ``path``).
    """
    path = pathlib.Path(path)
    found = _TRUSTED.get(path)
    if found is not None:
        return found
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError:  # one that cannot be made: where it is written says so
        found = path
    else:
        found = path if private_dir(path) else None
    if found is None:
        found = pathlib.Path(tempfile.mkdtemp(prefix="hybridrill-cache-"))
        print(
            f"hybridrill: warning: the cache {path} is not this user's own (another user may "
            f"write it): the compiled code in it is not used; compiling into {found} instead",
            file=sys.stderr,
        )
    _TRUSTED[path] = found
    return found
