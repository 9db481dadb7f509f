"""Diagnostics: problems in an input file, located by line, column and key path."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True, order=True)
class Diagnostic:
    """One problem, printed as ``file:line:col: key: message`` (warnings say so); line 0
    means the whole file (``file: message``), e.g. a file that cannot be read."""

    file: str
    line: int
    column: int
    key: str
    message: str
    severity: str = "error"  # "error" | "warning" | "note" (information, not a problem)

    def __str__(self) -> str:
        where = f"{self.file}:{self.line}:{self.column}: " if self.line else f"{self.file}: "
        kind = "" if self.severity == "error" else f"{self.severity}: "
        key = f"{self.key}: " if self.key else ""
        return f"{where}{kind}{key}{self.message}"


class InputError(Exception):
    """The input is invalid; ``diagnostics`` lists every problem found (errors first)."""

    def __init__(self, diagnostics: list[Diagnostic]):
        super().__init__("\n".join(str(d) for d in diagnostics))
        self.diagnostics = diagnostics


@dataclass
class Collector:
    """Accumulates diagnostics for one file so that all problems are reported in one run."""

    file: str
    items: list[Diagnostic] = field(default_factory=list)

    def error(self, line: int, column: int, key: str, message: str) -> None:
        self.items.append(Diagnostic(self.file, line, column, key, message, "error"))

    def warning(self, line: int, column: int, key: str, message: str) -> None:
        self.items.append(Diagnostic(self.file, line, column, key, message, "warning"))

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.items if d.severity == "error"]

    @property
    def warnings(self) -> list[Diagnostic]:
        return [d for d in self.items if d.severity == "warning"]
