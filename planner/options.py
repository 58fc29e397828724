"""Options that carry their own schema: a dataclass field's default, range and choices.

An option is declared once, on the field of the dataclass that holds it::

    intervals: int = option(50, key="collocation.intervals", low=2, high=2000)

The field's :class:`Spec` is the one check of that value: the scenario reader maps a
YAML mapping onto the dataclass through it (:func:`planner.io.yaml_reader.read_fields`,
with the file, line and column), :func:`replace_checked` applies overrides from code or
the command line, and :func:`check_fields` checks a dataclass built in code. Each raises
:class:`~planner.errors.InputError` naming the key.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from planner.errors import InputError


@dataclass(frozen=True)
class Spec:
    """What values an option takes.

    Attributes:
        kind: int, float, str or bool.
        key: the option's dotted key in a scenario file ('collocation.intervals'), or
            None for an option set only from code.
        low, high: inclusive bounds of a number, or None.
        positive: a number must be greater than zero.
        nonnegative: a number must not be negative.
        choices: the allowed texts, or None for any.
        optional: None is allowed (and means "the default choice").
        A ``tuple`` option is a list of numbers (each checked like a float option; its
        length is the reader's to check, for it depends on the robot).
    """

    kind: type
    key: str | None = None
    low: float | None = None
    high: float | None = None
    positive: bool = False
    nonnegative: bool = False
    choices: tuple[str, ...] | None = None
    optional: bool = False

    @property
    def name(self) -> str | None:
        """The key inside its mapping ('intervals' for 'collocation.intervals')."""
        return None if self.key is None else self.key.rsplit(".", 1)[-1]

    @property
    def section(self) -> str:
        """The mapping that holds the key ('collocation'; '' at the top level)."""
        return "" if self.key is None or "." not in self.key else self.key.rsplit(".", 1)[0]

    def problem(self, value: Any) -> str | None:
        """Why ``value`` is not allowed (a sentence starting 'must' or naming it), or None."""
        if value is None:
            return None if self.optional else f"must be {self.describe()}, got nothing"
        if self.kind is int:
            if isinstance(value, bool) or not isinstance(value, int | np.integer):
                return f"must be {self.describe()}, got {value!r}"
            if not (self.low is None or value >= self.low) or not (
                    self.high is None or value <= self.high):
                return f"must be {self.describe()}, got {value}"
            return None
        if self.kind is float:
            if isinstance(value, bool) or not isinstance(value, int | float | np.number):
                return f"must be a number, got {kind_of(value)}"
            if not math.isfinite(float(value)):
                return f"must be a finite number, got {float(value)}"
            return range_problem(float(value), positive=self.positive,
                                 nonnegative=self.nonnegative, low=self.low, high=self.high)
        if self.kind is tuple:
            if not isinstance(value, list | tuple | np.ndarray):
                return f"must be a list of numbers, got {kind_of(value)}"
            number = dataclasses.replace(self, kind=float)
            for i, x in enumerate(value):
                reason = number.problem(x)
                if reason:
                    return f"entry {i} {reason}"
            return None
        if self.kind is bool:
            return None if isinstance(value, bool) else (
                f"must be true or false, got {kind_of(value)}")
        if not isinstance(value, str):
            return f"must be text, got {kind_of(value)}"
        return None if self.choices is None else choice_problem(value, self.choices)

    def describe(self) -> str:
        """What the option takes, as words after 'must be'."""
        if self.kind is int and self.low is not None and self.high is not None:
            return f"an integer from {self.low:g} to {self.high:g}"
        return {int: "an integer", float: "a number", bool: "true or false",
                tuple: "a list of numbers"}.get(self.kind, "text")


def option(default: Any, *, kind: type | None = None, **spec: Any) -> Any:
    """A dataclass field holding ``default`` with its :class:`Spec` (keywords as there)."""
    kind = kind or type(default)
    return dataclasses.field(default=default, metadata={"spec": Spec(kind, **spec)})


def spec_of(cls: Any, name: str) -> Spec:
    """The :class:`Spec` of field ``name`` of dataclass ``cls`` (a class or an instance)."""
    return fields_with_spec(cls)[name]


def default_of(cls: Any, name: str) -> Any:
    """The default of field ``name`` of dataclass ``cls``."""
    return next(f.default for f in dataclasses.fields(cls) if f.name == name)


def fields_with_spec(cls: Any) -> dict[str, Spec]:
    """{field name: Spec} of the fields of ``cls`` declared with :func:`option`."""
    return {f.name: f.metadata["spec"] for f in dataclasses.fields(cls) if "spec" in f.metadata}


def check_fields(obj: Any, *, file: str | None = None) -> None:
    """Check every option of dataclass instance ``obj``; InputError at the first wrong one."""
    for name, spec in fields_with_spec(obj).items():
        reason = spec.problem(getattr(obj, name))
        if reason:
            raise InputError(reason, file=file, key=spec.key or name)


def replace_checked(obj: Any, keys: dict[str, str] | None = None, **changes: Any) -> Any:
    """``dataclasses.replace(obj, **changes)`` once each change passes its field's check.

    Args:
        obj: a dataclass instance.
        keys: the name to report for a field (a command-line flag such as
            '--intervals'); default the field's scenario key.
        changes: the new values.

    Raises:
        InputError: a value is not allowed, naming its key.
    """
    specs = fields_with_spec(obj)
    for name, value in changes.items():
        reason = specs[name].problem(value) if name in specs else None
        if reason:
            raise InputError(reason, key=(keys or {}).get(name) or specs[name].key or name)
    return dataclasses.replace(obj, **changes)


# -- the sentences, shared with the YAML reader --------------------------------------------

def exact(x: float) -> str:
    """``x`` in the shortest form (``:g``) when that reads back as the same number, else
    with every digit needed (``repr``): 1.0000001 is not printed as 1."""
    x = float(x)
    short = f"{x:g}"
    return short if float(short) == x else repr(x)


def range_problem(x: float, *, positive: bool = False, nonnegative: bool = False,
                  low: float | None = None, high: float | None = None) -> str | None:
    """Why number ``x`` is out of range, or None."""
    if positive and not x > 0:
        return f"must be greater than zero, got {exact(x)}"
    if nonnegative and x < 0:
        return f"must not be negative, got {exact(x)}"
    if low is not None and x < low:
        return f"must be at least {exact(low)}, got {exact(x)}"
    if high is not None and x > high:
        return f"must be at most {exact(high)}, got {exact(x)}"
    return None


def choice_problem(value: str, choices: Iterable[str]) -> str | None:
    """Why text ``value`` is not one of ``choices`` (with a "did you mean"), or None."""
    choices = list(choices)
    if value in choices:
        return None
    close = difflib.get_close_matches(value, choices, n=1, cutoff=0.6)
    hint = f"; did you mean '{close[0]}'?" if close else ""
    return f"'{value}' is not one of {', '.join(choices)}{hint}"


def kind_of(value: Any) -> str:
    """What ``value`` is, in a user's words ('a number', 'text', 'a mapping', ...)."""
    if value is None:
        return "nothing"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, int | float):
        return "a number"
    if isinstance(value, str):
        return "text"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "a mapping"
    return type(value).__name__


__all__ = ["Spec", "check_fields", "choice_problem", "default_of", "fields_with_spec",
           "kind_of", "option", "range_problem", "replace_checked", "spec_of"]
