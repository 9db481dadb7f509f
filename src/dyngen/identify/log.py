"""Reading the log: CSV text → a validated :class:`Log`, every problem located."""

from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import Diagnostic, InputError
from ..model import Robot

MAX_JITTER = 0.01  # a sample interval may differ from the median one by at most 1 %
MAX_ERRORS = 20  # diagnostics listed per log before giving up

_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_NON_FINITE = re.compile(r"[+-]?(?:nan|inf|infinity|\.nan|\.inf)", re.IGNORECASE)


@dataclass(frozen=True)
class Log:
    """A validated log: S samples of an N-joint robot, arrays of shape (S, N) (t: (S,)).

    ``qd``/``qdd`` are None when the log gives a time column ``t`` instead; ``t`` is None
    when it gives the velocities and accelerations (or is ignored then). ``lines`` holds
    each sample's line in the file, ``columns`` each column's 1-based character column in
    the header, for locating later errors.
    """

    source: str
    q: np.ndarray
    tau: np.ndarray
    qd: np.ndarray | None
    qdd: np.ndarray | None
    t: np.ndarray | None
    lines: np.ndarray
    columns: dict[str, int]
    header_line: int = 1
    notes: tuple[Diagnostic, ...] = ()  # the columns ignored, named in one note

    @property
    def samples(self) -> int:
        return int(self.q.shape[0])

    @property
    def has_time(self) -> bool:
        return self.qd is None

    @property
    def rate(self) -> float | None:
        """Sample rate in Hz (1 / median interval) of a log with a time column."""
        if self.t is None or self.t.size < 2:
            return None
        return float(1.0 / np.median(np.diff(self.t)))


def _expected(dof: int) -> dict[str, list[str]]:
    n = range(1, dof + 1)
    return {
        "q": [f"q{i}" for i in n],
        "tau": [f"tau{i}" for i in n],
        "qd": [f"qd{i}" for i in n],
        "qdd": [f"qdd{i}" for i in n],
    }


def _expectation(dof: int) -> str:
    return (
        f"q1..q{dof}, tau1..tau{dof} and either qd1..qd{dof}, qdd1..qdd{dof} or a time column t "
        "(seconds)"
    )


def _split(line: str) -> list[tuple[int, str]]:
    """Comma-separated cells with their 1-based character columns, whitespace stripped."""
    cells = []
    start = 0
    for part in line.split(","):
        lead = len(part) - len(part.lstrip())
        cells.append((start + lead + 1, part.strip()))
        start += len(part) + 1
    return cells


def read_log(path: str | Path, robot: Robot, display_name: str | None = None) -> Log:
    """Read a CSV log for ``robot``; raise :class:`InputError` locating every problem.

    The first line names the columns: ``q1..qN`` (rad or m) and ``tau1..tauN`` (N m or N),
    joints numbered from 1, and either ``qd1..qdN`` and ``qdd1..qddN`` or a time column
    ``t`` in seconds, increasing with a uniform interval (jitter below 1 %). Every further
    non-blank line is one sample of finite numbers. When both are given the measured
    velocities and accelerations are used and ``t`` is only checked.
    """
    from ..files import read_input

    path = Path(path)
    name = display_name or str(path)
    data = read_input(path, name, "the log")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise InputError(
            [Diagnostic(name, line, 1, "", f"not UTF-8 text ({exc.reason}); expected a CSV file")]
        ) from exc
    return parse_log(text, robot, name)


def parse_log(text: str, robot: Robot, name: str = "<log>") -> Log:
    """Validate a CSV log given as text (see :func:`read_log`)."""
    errors: list[Diagnostic] = []

    def error(line: int, column: int, key: str, message: str) -> None:
        errors.append(Diagnostic(name, line, column, key, message))

    lines = [line.removesuffix("\r") for line in text.split("\n")]  # as editors number them
    header_index = next((k for k, line in enumerate(lines) if line.strip()), None)
    if header_index is None:
        raise InputError(
            [
                Diagnostic(
                    name,
                    1,
                    1,
                    "",
                    f"the log is empty; expected a header naming {_expectation(robot.dof)}",
                )
            ]
        )
    header_line = header_index + 1
    dof = robot.dof
    expected = _expected(dof)
    known = {c for group in expected.values() for c in group} | {"t"}
    header = _split(lines[header_index])
    if len(header) == 1 and (";" in header[0][1] or "\t" in header[0][1]):
        raise InputError(
            [
                Diagnostic(
                    name,
                    header_line,
                    1,
                    "",
                    "the header has a single column: the log must be comma-separated "
                    f"(found {';' if ';' in header[0][1] else 'tabs'})",
                )
            ]
        )
    columns: dict[str, int] = {}
    index: dict[str, int] = {}
    ignored: list[tuple[int, str]] = []  # (column, name) of columns identification does not use
    for k, (col, raw) in enumerate(header):
        cell = raw.strip('"').strip()
        if not cell:
            error(header_line, col, "", f"column {k + 1} of the header has no name")
            continue
        if cell in columns:
            error(
                header_line,
                col,
                cell,
                f"duplicate column (first at column {columns[cell]}); each column may appear once",
            )
            continue
        if cell not in known:
            match = re.fullmatch(r"(q|qd|qdd|tau)(\d+)", cell)
            if match:  # a joint column, but not of this robot: a wrong robot file or a typo
                hint = (
                    "; joints are numbered from 1"
                    if int(match.group(2)) == 0
                    else f"; the robot has {dof} joint{'s' if dof != 1 else ''}"
                )
                error(
                    header_line, col, cell, f"unknown column (expected {_expectation(dof)}){hint}"
                )
            else:
                ignored.append((col, cell))
            continue
        columns[cell] = col
        index[cell] = k
    missing = [c for c in expected["q"] + expected["tau"] if c not in columns]
    velocity = expected["qd"] + expected["qdd"]
    given = [c for c in velocity if c in columns]
    lacking = [c for c in velocity if c not in columns]
    why = ""
    if given and lacking:
        missing += lacking
        why = (
            " (some qd/qdd columns are there: give all of them, or drop them and give a time "
            "column t to derive them)"
        )
    elif lacking and "t" not in columns:
        missing.append(f"qd1..qd{dof} and qdd1..qdd{dof}, or t")
        why = (
            " (give the measured velocities and accelerations, or a time column t in seconds "
            "to derive them by filtering and differentiation)"
        )
    if missing:
        plural = "s" if len(missing) > 1 or why else ""
        error(header_line, 1, "header", f"missing column{plural} {', '.join(missing)}{why}")
        for col, cell in ignored:  # with a column missing, a near miss is most likely a typo
            close = difflib.get_close_matches(cell, sorted(known), n=1)
            if not close:
                close = difflib.get_close_matches(cell.lower(), sorted(known), n=1)
            if close:
                error(
                    header_line,
                    col,
                    cell,
                    f"unknown column (expected {_expectation(dof)}); did you mean {close[0]!r}?",
                )
    if errors:
        raise InputError(errors)
    notes: tuple[Diagnostic, ...] = ()
    if ignored:
        listed = ", ".join(cell for _, cell in ignored)
        notes = (
            Diagnostic(
                name,
                header_line,
                ignored[0][0],
                "header",
                f"column{'s' if len(ignored) > 1 else ''} not used by identification, ignored: "
                f"{listed}",
                "note",
            ),
        )

    width = len(header)
    table, line_numbers = _fast_table(lines, header_index + 1, width)
    if table is None:
        table, line_numbers = _checked_table(lines, header_index + 1, header, name)
    if not table.shape[0]:
        raise InputError(
            [Diagnostic(name, header_line, 1, "", "the log has a header but no samples")]
        )

    def block(names: list[str]) -> np.ndarray:
        return table[:, [index[c] for c in names]]

    has_velocity = not lacking
    t = table[:, index["t"]] if "t" in index else None
    if t is not None:
        _check_time(t, line_numbers, name, columns["t"])
    return Log(
        source=name,
        q=block(expected["q"]),
        tau=block(expected["tau"]),
        qd=block(expected["qd"]) if has_velocity else None,
        qdd=block(expected["qdd"]) if has_velocity else None,
        t=t,
        lines=line_numbers,
        columns=columns,
        header_line=header_line,
        notes=notes,
    )


_ONLY_NUMBER_CHARACTERS = re.compile(r"[^0-9eE+\-., \t]")


def _fast_table(lines: list[str], first: int, width: int) -> tuple[np.ndarray | None, np.ndarray]:
    """The samples as a table when every row is clean, else None (then checked cell by cell).

    Clean: ``width`` cells per non-blank row, only characters of decimal numbers, each cell
    read by ``float`` (which accepts no more than :data:`_NUMBER` over those characters) to
    a finite value. One pass in C instead of a regular expression per cell: 100 000 rows of
    15 columns in about 0.5 s instead of 5 s.
    """
    numbers = [k + 1 for k in range(first, len(lines)) if lines[k].strip()]
    line_numbers = np.array(numbers, dtype=int)
    rows = [lines[k - 1] for k in numbers]
    if not rows:
        return np.empty((0, width)), line_numbers
    body = ",".join(rows)
    if _ONLY_NUMBER_CHARACTERS.search(body) or any(row.count(",") != width - 1 for row in rows):
        return None, line_numbers
    try:
        cells = body.split(",")
        table = np.fromiter(map(float, cells), dtype=float, count=len(cells))
        table = table.reshape(len(rows), width)
    except ValueError:
        return None, line_numbers
    return (table if np.all(np.isfinite(table)) else None), line_numbers


def _checked_table(
    lines: list[str], first: int, header: list[tuple[int, str]], name: str
) -> tuple[np.ndarray, np.ndarray]:
    """The samples, every cell checked; raise :class:`InputError` locating each problem."""
    errors: list[Diagnostic] = []

    def error(line: int, column: int, key: str, message: str) -> None:
        errors.append(Diagnostic(name, line, column, key, message))

    width = len(header)
    rows: list[list[float]] = []
    row_lines: list[int] = []
    for k in range(first, len(lines)):
        line = lines[k]
        if not line.strip():
            continue
        number = k + 1
        cells = _split(line)
        if len(cells) != width:
            error(
                number,
                1,
                "",
                f"ragged row: {len(cells)} value{'s' if len(cells) != 1 else ''}, expected {width} "
                "(one per column of the header)",
            )
        else:
            values = []
            for (col, cell), heading in zip(cells, header, strict=True):
                key = heading[1].strip('"').strip()
                if _NUMBER.fullmatch(cell):
                    value = float(cell)
                    if math.isfinite(value):
                        values.append(value)
                        continue
                    error(number, col, key, f"{cell} is beyond the floating-point range")
                elif _NON_FINITE.fullmatch(cell):
                    error(
                        number,
                        col,
                        key,
                        f"{cell} is not a finite number; every value must be finite "
                        "(drop or repair the sample)",
                    )
                elif not cell:
                    error(number, col, key, "empty cell; expected a number")
                else:
                    error(number, col, key, f"{cell!r} is not a number")
                values.append(math.nan)
            rows.append(values)
            row_lines.append(number)
        if len(errors) >= MAX_ERRORS:
            error(number, 1, "", f"more than {MAX_ERRORS} problems; stopped reading the log here")
            raise InputError(errors)
    if errors:
        raise InputError(errors)
    return np.array(rows, dtype=float).reshape(len(rows), width), np.array(row_lines, dtype=int)


def _check_time(t: np.ndarray, lines: np.ndarray, name: str, column: int) -> None:
    """t must increase with a uniform interval (jitter below MAX_JITTER)."""
    errors = []
    if t.size < 2:
        return
    dt = np.diff(t)
    bad = np.flatnonzero(dt <= 0)
    for k in bad[:5]:
        errors.append(
            Diagnostic(
                name,
                int(lines[k + 1]),
                column,
                "t",
                f"t = {t[k + 1]!r} s is not after the previous sample's {t[k]!r} s "
                f"(line {lines[k]}): the time column must increase strictly",
            )
        )
    if len(bad) > 5:
        errors.append(
            Diagnostic(name, int(lines[bad[5] + 1]), column, "t", f"… {len(bad) - 5} more")
        )
    if errors:
        raise InputError(errors)
    typical = float(np.median(dt))
    deviation = np.abs(dt - typical) / typical
    off = np.flatnonzero(deviation > MAX_JITTER)
    if off.size:
        k = int(off[0])
        raise InputError(
            [
                Diagnostic(
                    name,
                    int(lines[k + 1]),
                    column,
                    "t",
                    f"sample interval {dt[k]:.6g} s (from line {lines[k]}) differs from the "
                    f"typical {typical:.6g} s by {100 * deviation[k]:.3g} % "
                    f"({off.size} interval{'s' if off.size > 1 else ''} beyond the allowed "
                    f"{100 * MAX_JITTER:g} % jitter): the filter needs uniform sampling; "
                    "resample the log to a constant rate",
                )
            ]
        )
