"""One validation path for scenarios, whether they come from TOML, the CLI or Python.

Every refusal is a :class:`ScenarioError` naming the parameter as the user wrote it
(``oscillator[2].mass``), its value, its unit and what is allowed.
"""

from __future__ import annotations

import difflib
import math
import numbers
import warnings


class ScenarioError(ValueError):
    """A scenario value that movosc refuses; the message says which, why and what is allowed."""

    def __init__(self, parameter: str, value, unit: str, allowed: str):
        self.parameter, self.value, self.unit, self.allowed = parameter, value, unit, allowed
        shown = f"{value!r}" + (f" {unit}" if unit and unit != "-" and _is_number(value) else "")
        super().__init__(f"{parameter} = {shown}: {allowed}")


class ScenarioWarning(UserWarning):
    """A scenario that runs but deserves attention (advice included in the message)."""


def _is_number(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def number(parameter: str, value, unit: str, *, positive: bool = False, nonnegative: bool = False,
           integer: bool = False, minimum: float | None = None) -> float:
    """A finite real number with the stated sign; returns it as float (or int)."""
    if not _is_number(value):
        kind = "an integer" if integer else "a number"
        raise ScenarioError(parameter, value, unit, f"must be {kind} (got {type(value).__name__})")
    if not math.isfinite(value):
        raise ScenarioError(parameter, value, unit, "must be finite (NaN and infinity are not allowed)")
    if integer and int(value) != value:
        raise ScenarioError(parameter, value, unit, "must be a whole number")
    if positive and not value > 0:
        raise ScenarioError(parameter, value, unit, "must be > 0")
    if nonnegative and not value >= 0:
        raise ScenarioError(parameter, value, unit, "must be >= 0")
    if minimum is not None and value < minimum:
        raise ScenarioError(parameter, value, unit, f"must be >= {minimum:g}")
    return int(value) if integer else float(value)


def boolean(parameter: str, value) -> bool:
    if not isinstance(value, bool):
        raise ScenarioError(parameter, value, "-", "must be true or false")
    return value


def choice(parameter: str, value, allowed: tuple[str, ...]) -> str:
    if value not in allowed:
        hint = difflib.get_close_matches(str(value), allowed, n=1)
        extra = f" (did you mean {hint[0]!r}?)" if hint else ""
        raise ScenarioError(parameter, value, "-", f"must be one of {', '.join(allowed)}{extra}")
    return value


def known_keys(section: str, table: dict, allowed: tuple[str, ...]) -> None:
    """Refuse unknown keys, suggesting the closest valid one."""
    if not isinstance(table, dict):
        raise ScenarioError(section, table, "-", "must be a table of key = value pairs")
    for key in table:
        if key not in allowed:
            hint = difflib.get_close_matches(key, allowed, n=1)
            extra = f"; did you mean {hint[0]!r}?" if hint else ""
            raise ScenarioError(f"{section}.{key}", table[key], "-",
                                f"unknown key{extra} Valid keys: {', '.join(allowed)}")


def warn(message: str) -> None:
    warnings.warn(message, ScenarioWarning, stacklevel=3)
