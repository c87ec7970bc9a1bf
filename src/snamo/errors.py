"""User-facing errors. Each carries everything needed for a one-paragraph message."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Problem:
    """One thing wrong with an input file.

    ``path`` is the field path in the file (``world.obstacles[1].polygon``),
    ``line`` the 1-based line in the file where known.
    """

    path: str
    message: str
    line: int | None = None

    def __str__(self) -> str:
        where = f"line {self.line}, " if self.line is not None else ""
        return f"{where}{self.path or '<file>'}: {self.message}"


@dataclass
class ScenarioError(Exception):
    """A scenario (or imported) file is invalid. Lists every problem found at once."""

    source: str
    problems: list[Problem] = field(default_factory=list)

    def __post_init__(self) -> None:
        super().__init__(self.format())

    def format(self, limit: int | None = None) -> str:
        """One paragraph; with ``limit``, at most that many problems then "... and N more"."""
        n = len(self.problems)
        head = f"{self.source}: {n} problem{'s' if n != 1 else ''} found"
        shown = self.problems if limit is None else self.problems[:limit]
        body = "; ".join(str(p) for p in shown)
        if len(shown) < n:
            body += f"; ... and {n - len(shown)} more"
        return f"{head}: {body}." if body else f"{head}."

    def __str__(self) -> str:
        return self.format()
