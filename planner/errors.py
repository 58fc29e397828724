"""The project's exceptions: one root, and subclasses that carry what a user needs."""

from __future__ import annotations


class PlannerError(Exception):
    """Root of every error the planner raises on purpose."""


class InputError(PlannerError):
    """A model or scenario file is wrong (CLI exit status 2).

    Attributes:
        file: path of the offending file, or None.
        line: 1-based line number where known, else None.
        column: 1-based column where known, else None.
        key: dotted path of the offending key (``joints[2].limits.velocity``), or None.
        reason: the sentence that says what is wrong and what is allowed.
    """

    def __init__(
        self,
        reason: str,
        *,
        file: str | None = None,
        line: int | None = None,
        column: int | None = None,
        key: str | None = None,
    ) -> None:
        self.reason = reason
        self.file = file
        self.line = line
        self.column = column
        self.key = key
        super().__init__(self.message)

    @property
    def message(self) -> str:
        where = ""
        if self.file:
            where = str(self.file)
            if self.line is not None:
                where += f":{self.line}"
                if self.column is not None:
                    where += f":{self.column}"
            where += ": "
        key = f"{self.key}: " if self.key else ""
        return f"{where}{key}{self.reason}"


class NoSolutionError(PlannerError):
    """The problem is well formed but has no solution (CLI exit status 3).

    Attributes:
        reason: what failed and, where it is known, which limit binds.
        result: the failed result object kept for debugging, or None.
    """

    def __init__(self, reason: str, result: object | None = None) -> None:
        self.reason = reason
        self.result = result
        super().__init__(reason)


def distinct_figures(value: float, reference: float) -> tuple[str, str]:
    """``value`` and ``reference`` with 4 significant figures, or with as many more as
    it takes for a differing pair to read differently (the shortest exact form at most):
    ``0.004999999 m`` against ``0.005 m``, not ``0.005`` against ``0.005``."""
    for digits in range(4, 18):
        a, b = f"{value:.{digits}g}", f"{reference:.{digits}g}"
        if a != b or value == reference:
            return a, b
    return repr(value), repr(reference)
