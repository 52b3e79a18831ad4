"""Reading SpaceEx configuration files (``.cfg``): the system, the initial set, the horizon.

A configuration is ``key = value`` lines (``#`` starts a comment; a value may be quoted; a
``[section]`` line starts options of a scenario, which are skipped). hybridrill reads

* ``system``: the network component to simulate;
* ``initially``: the initial set, a conjunction of ``loc(INSTANCE) == LOCATION`` and of
  comparisons of variables (and constants) with numbers;
* ``time-horizon``: the end time.

Every other key (``scenario``, ``directions``, ``forbidden``, ``sampling-time``, ...) is an
option of SpaceEx's reachability algorithms and is ignored.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass

from ..errors import ModelFileError

__all__ = ["Config", "read_config"]


@dataclass(frozen=True)
class Config:
    """What a configuration gives.

    Attributes
    ----------
    system : str or None
    initially : str or None
        The text of the initial set (parsed against the model's names later).
    time_horizon : float or None
    source : str
        The file, for messages.
    """

    system: str | None
    initially: str | None
    time_horizon: float | None
    source: str


_LINE = re.compile(r"\s*([A-Za-z][\w-]*)\s*=\s*(.*?)\s*\Z")


def _value(raw: str) -> str:
    raw = raw.strip()
    if len(raw) >= 2 and raw[0] == raw[-1] and raw[0] in "\"'":
        return raw[1:-1]
    return raw.split("#", 1)[0].strip()


def read_config(text: str, source: str = "<string>") -> Config:
    """Read the text of a SpaceEx configuration file.

    Parameters
    ----------
    text : str
    source : str, optional
        The file's name, for messages.

    Returns
    -------
    Config

    Raises
    ------
    ModelFileError
        If a line is neither ``key = value``, a comment nor a section, a key is given twice
        with different values, or ``time-horizon`` is not a positive finite number; the
        message names the file and the key.
    """
    values: dict[str, str] = {}
    in_scenario = False
    for number, line in enumerate(text.removeprefix("\ufeff").splitlines(), start=1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        if stripped.startswith("[") and stripped.endswith("]"):
            in_scenario = True
            continue
        match = _LINE.match(line)
        if match is None:
            raise ModelFileError(
                f"line {number}: expected key = value, got {stripped[:60]!r}", (), source
            )
        if in_scenario:
            continue
        key, value = match.group(1), _value(match.group(2))
        if key in ("system", "initially", "time-horizon") and values.get(key, value) != value:
            raise ModelFileError(f"{key} is given twice, differently", (key,), source)
        values[key] = value
    return Config(
        values.get("system") or None,
        values.get("initially") or None,
        _horizon(values, source),
        source,
    )


def _horizon(values: Mapping[str, str], source: str) -> float | None:
    text = values.get("time-horizon")
    if text is None:
        return None
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise ModelFileError(
            f"expected a positive number of seconds, got {text!r}", ("time-horizon",), source
        )
    return value
