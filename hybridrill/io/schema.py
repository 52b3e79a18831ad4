"""Typed, located access to the tables of a parsed model file.

A :class:`Table` wraps one TOML table with its dotted key and the file it came from. Each
``take_*`` method reads one key, checks its type and marks it as known; :meth:`Table.finish`
then refuses every key that was not read, listing the ones that are expected and suggesting the
closest ("did you mean 'direction'?"). A required key that is missing while the table has an
unread key much like it (``dirction``) is reported as that unknown key, with the suggestion.
Every error is a :class:`~hybridrill.errors.ModelFileError` naming the file, the key and what
was expected.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from typing import Any

from ..errors import ModelFileError, closest, did_you_mean

__all__ = ["Table", "describe_value"]

_MISSING = object()

MISSPELLING_CUTOFF = 0.75
"""How alike (:func:`difflib.SequenceMatcher` ratio) an unread key must be to a missing required
key to be reported as its misspelling: ``dirction`` for ``direction`` (0.94), ``tpye`` for
``type`` (0.75); high enough that keys of the schema that are merely alike (``edges`` and
``modes``, 0.6; ``condition`` and ``direction``, 0.67) are not taken for each other."""


def describe_value(value: Any) -> str:
    """A short description of a TOML value for error messages."""
    if isinstance(value, bool):
        return f"the boolean {str(value).lower()}"
    if isinstance(value, (int, float)):
        return f"the number {value!r}"
    if isinstance(value, str):
        text = value if len(value) <= 40 else value[:37] + "..."
        return f"the string {text!r}"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list):
        return "an array"
    return f"a {type(value).__name__}"


class Table:
    """One table of a model file.

    Parameters
    ----------
    data : dict
        The table as parsed by :mod:`tomllib`.
    path : sequence of str
        Its keys from the top of the file (``("automaton", "modes", "slip")``).
    file : str
        The file name, for messages.
    """

    def __init__(self, data: dict, path: Sequence[str], file: str):
        self.data = data
        self.path = tuple(path)
        self.file = file
        self._read: set[str] = set()

    def error(self, message: str, *key: str) -> ModelFileError:
        """A :class:`ModelFileError` located at ``key`` of this table."""
        return ModelFileError(message, (*self.path, *key), self.file)

    def __contains__(self, key: str) -> bool:
        return key in self.data

    def keys(self) -> Iterator[str]:
        return iter(self.data)

    def _get(self, key: str, required: bool) -> Any:
        self._read.add(key)
        if key not in self.data:
            if required:
                raise self._missing(key)
            return _MISSING
        return self.data[key]

    def _missing(self, key: str) -> ModelFileError:
        """The error for the required ``key`` that is absent: located at an unread key that
        looks like its misspelling, if there is one."""
        unread = [k for k in self.data if k not in self._read]
        typo = closest(key, unread, MISSPELLING_CUTOFF)
        if typo is None:
            return self.error(f"missing required key {key!r}")
        return self.error(
            f"unknown key {typo!r} (did you mean {key!r}?); {key!r} is required and missing", typo
        )

    def take_value(self, key: str, *, required: bool = False) -> Any:
        """A value of any type (``None`` if it is absent), for the caller to check."""
        value = self._get(key, required)
        return None if value is _MISSING else value

    def take_items(self) -> list[tuple[str, Any]]:
        """Every key and value of a table whose keys are free (parameters, flows, resets)."""
        self._read.update(self.data)
        return list(self.data.items())

    def take_str(self, key: str, *, required: bool = False, default: str | None = None):
        """A string value."""
        value = self._get(key, required)
        if value is _MISSING:
            return default
        if not isinstance(value, str):
            raise self.error(f"expected a string, got {describe_value(value)}", key)
        return value

    def take_number(
        self,
        key: str,
        *,
        required: bool = False,
        default: float | None = None,
        allow_infinity: bool = False,
    ):
        """A finite number (an integer or a float, not a boolean); ``allow_infinity`` also
        accepts ``inf``."""
        value = self._get(key, required)
        if value is _MISSING:
            return default
        if allow_infinity and value == math.inf and not isinstance(value, bool):
            return math.inf
        return self.number(value, key)

    def number(self, value: Any, *key: str) -> float:
        """Check that ``value`` (found at ``key``) is a finite number."""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(f"expected a number, got {describe_value(value)}", *key)
        try:
            number = float(value)
        except OverflowError:
            number = math.inf
        if not math.isfinite(number):
            shown = value if isinstance(value, float) else "an integer too large for a float"
            raise self.error(f"expected a finite number, got {shown}", *key)
        return number

    def take_int(self, key: str, *, required: bool = False, default: int | None = None):
        """An integer value."""
        value = self._get(key, required)
        if value is _MISSING:
            return default
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(f"expected an integer, got {describe_value(value)}", key)
        return value

    def take_bool(self, key: str, *, required: bool = False, default: bool | None = None):
        """A boolean value."""
        value = self._get(key, required)
        if value is _MISSING:
            return default
        if not isinstance(value, bool):
            raise self.error(f"expected true or false, got {describe_value(value)}", key)
        return value

    def take_str_list(self, key: str, *, required: bool = False) -> list[str] | None:
        """An array of strings."""
        value = self._get(key, required)
        if value is _MISSING:
            return None
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise self.error(f"expected an array of strings, got {describe_value(value)}", key)
        return value

    def take_table(self, key: str, *, required: bool = False) -> Table | None:
        """A sub-table."""
        value = self._get(key, required)
        if value is _MISSING:
            return None
        if not isinstance(value, dict):
            raise self.error(f"expected a table, got {describe_value(value)}", key)
        return Table(value, (*self.path, key), self.file)

    def take_tables(self, key: str, *, required: bool = False) -> list[Table]:
        """An array of tables (``[[key]]``)."""
        value = self._get(key, required)
        if value is _MISSING:
            return []
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            raise self.error(f"expected an array of tables, got {describe_value(value)}", key)
        return [Table(v, (*self.path, f"{key}[{i}]"), self.file) for i, v in enumerate(value)]

    def finish(self) -> None:
        """Refuse every key that was not read, suggesting the closest expected key.

        Raises
        ------
        ModelFileError
            At the first unknown key: ``unknown key 'dirction'; did you mean 'direction'?
            expected one of: ...``.
        """
        unknown = [k for k in self.data if k not in self._read]
        if unknown:
            key = unknown[0]
            expected = ", ".join(sorted(self._read)) or "none"
            hint = did_you_mean(key, self._read)
            raise self.error(f"unknown key {key!r}{hint}; expected one of: {expected}", key)
