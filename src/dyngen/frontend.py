"""Which front end reads a robot file: URDF (``.urdf``, or an XML document) or robot YAML.

Both give a :class:`~dyngen.load.LoadResult`; ``tip`` and ``lock`` (the command line's
``--tip LINK`` and ``--lock JOINT=VALUE``) choose the degrees of freedom of a tree
(see :mod:`dyngen.assemble`) and take precedence over a YAML file's ``tip:``/``lock:``.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from .errors import Diagnostic, InputError
from .load import LoadResult


def is_urdf(path: Path, data: bytes) -> bool:
    """A URDF by its extension, or by content: the first thing in the file is an XML tag."""
    if path.suffix.lower() == ".urdf":
        return True
    head = data[:512].lstrip(b"\xef\xbb\xbf \t\r\n")
    return head.startswith(b"<?xml") or head.startswith(b"<robot")


def parse_lock(texts: tuple[str, ...] | list[str], file: str) -> dict[str, float]:
    """``JOINT=VALUE`` strings (VALUE in rad or m, π expressions allowed) → a mapping."""
    from .quantity import QuantityError, parse_quantity

    out: dict[str, float] = {}
    problems = []
    for text in texts:
        name, sep, value = text.partition("=")
        if not sep or not name.strip():
            problems.append(f"--lock {text!r}: expected JOINT=VALUE, e.g. --lock finger_joint=0.02")
            continue
        try:
            out[name.strip()] = parse_quantity(value).value
        except QuantityError as exc:
            problems.append(f"--lock {text!r}: cannot read {value!r} as a number: {exc}")
    if problems:
        raise InputError([Diagnostic(file, 1, 1, "--lock", p) for p in problems])
    return out


def load_robot_file(
    path: str | Path,
    display_name: str | None = None,
    tip: str | None = None,
    lock: Mapping[str, float] | None = None,
    fallback_name: str | None = None,
) -> LoadResult:
    """Read a URDF or robot YAML file; raise :class:`InputError` listing every problem.

    ``fallback_name`` (the command line's ``--prefix``) names a URDF robot whose
    ``<robot name>`` is not a C identifier.
    """
    from .assemble import Options
    from .files import read_input

    path = Path(path)
    name = display_name or str(path)
    data = read_input(path, name, "the robot file")
    lock = dict(lock or {})
    if is_urdf(path, data):
        from .urdf import parse_urdf

        options = Options(tip=tip, lock=lock)
        return parse_urdf(data, name, options, fallback_name)
    from .load import parse_robot

    return parse_robot(data, name, tip=tip, lock=lock)
