"""A located YAML reader: text → a node tree with line and column marks → checked values.

The document is *composed* with PyYAML's safe loader and never *constructed*, so no tag in
the file can run code and duplicate keys are seen instead of silently overwritten. Every
scalar is read by :mod:`dyngen.quantity` (``1e-3`` is a number, ``pi/2`` exact, where
PyYAML's YAML 1.1 resolver would make ``1e-3`` a string). Every problem goes into a
:class:`~dyngen.errors.Collector` with the line, column and key path (``links[2].com[1]``)
of the node it is about, so that one run reports all of them.

Nothing here knows what document it reads: a schema (:mod:`dyngen.robot_yaml`) calls
:meth:`YamlReader.mapping` with the keys it allows, and the scalar, number and vector
readers with what each value should be (the "what" of every message).
"""

from __future__ import annotations

import difflib
from collections.abc import Callable
from typing import TypeVar

import yaml

from .errors import Collector, InputError
from .quantity import Quantity, QuantityError, parse_quantity

STANDARD_TAGS = frozenset(
    "tag:yaml.org,2002:" + t for t in ("str", "int", "float", "bool", "null", "map", "seq")
)
NULL_TAG = "tag:yaml.org,2002:null"
BOOL_TAG = "tag:yaml.org,2002:bool"
STR_TAG = "tag:yaml.org,2002:str"
MERGE_TAG = "tag:yaml.org,2002:merge"

T = TypeVar("T")


class TooLarge(Exception):
    """More node visits than the reader allows (aliases expanding without bound)."""


def compose(data: bytes | str, diag: Collector, max_bytes: int, kind: str) -> yaml.Node | None:
    """The node tree of a YAML document (None for an empty one).

    Raises :class:`InputError` (with ``diag``'s items) for a file over ``max_bytes`` (``kind``
    names the files in the message, e.g. "robot files"), text that is not UTF-8, and YAML
    syntax errors, each located at the offending character.
    """
    if isinstance(data, str):
        data = data.encode()
    if len(data) > max_bytes:
        diag.error(1, 1, "", f"file is {len(data)} bytes; {kind} are limited to {max_bytes}")
        raise InputError(diag.items)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        column = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        diag.error(
            line,
            column,
            "",
            f"not UTF-8 text (byte 0x{data[exc.start]:02x}: {exc.reason}); save the file as UTF-8",
        )
        raise InputError(diag.items) from exc
    try:
        return yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line, col = (mark.line + 1, mark.column + 1) if mark else (1, 1)
        problem = exc.problem or exc.context or "invalid YAML"
        diag.error(line, col, "", f"YAML syntax error: {problem}")
        raise InputError(diag.items) from exc
    except yaml.reader.ReaderError as exc:
        line = text.count("\n", 0, exc.position) + 1
        column = exc.position - (text.rfind("\n", 0, exc.position) + 1) + 1
        diag.error(
            line,
            column,
            "",
            f"character #x{exc.character:04x} is not allowed in YAML ({exc.reason})",
        )
        raise InputError(diag.items) from exc
    except yaml.YAMLError as exc:
        diag.error(1, 1, "", f"YAML error: {' '.join(str(exc).split())}")
        raise InputError(diag.items) from exc
    except RecursionError as exc:
        diag.error(1, 1, "", "the document is nested too deeply")
        raise InputError(diag.items) from exc


def where(node: yaml.Node) -> tuple[int, int]:
    """(line, column), both from 1, where ``node`` starts."""
    return node.start_mark.line + 1, node.start_mark.column + 1


def describe(node: yaml.Node) -> str:
    """What a node is, for "expected …, got …" messages."""
    if isinstance(node, yaml.MappingNode):
        return "a mapping"
    if isinstance(node, yaml.SequenceNode):
        return f"a list of {len(node.value)}"
    if node.tag == NULL_TAG:
        return "nothing"
    return f"{node.value!r}"


def suggest(key: str, allowed: tuple[str, ...]) -> str:
    """ "; did you mean 'x'?" for a near miss, else the list of what is allowed."""
    close = difflib.get_close_matches(key, allowed, n=1, cutoff=0.6)
    if close:
        return f"; did you mean '{close[0]}'?"
    return f" (expected one of: {', '.join(allowed)})"


class YamlReader:
    """Checked reading of a composed node tree, every problem reported into ``diag``.

    Each reader method returns the value, or None after reporting why it has none; the
    key path of every node visited is recorded in :attr:`locations` (path → line, column),
    for checks made later on the values read (:mod:`dyngen.validation`). ``document``
    names the file in messages ("a robot file"); ``max_nodes`` bounds the node visits,
    aliases counted each time they are read, so an alias "bomb" raises :class:`TooLarge`.
    """

    def __init__(self, diag: Collector, document: str, max_nodes: int):
        self.diag = diag
        self.document = document
        self.max_nodes = max_nodes
        self.visits = 0
        self.locations: dict[str, tuple[int, int]] = {}  # key path → (line, column)

    def visit(self, node: yaml.Node, path: str) -> bool:
        """Count and locate ``node``; False (reported) if it carries a non-standard tag."""
        self.visits += 1
        if self.visits > self.max_nodes:
            raise TooLarge
        self.locations[path] = where(node)  # the value node, visited after its key
        if node.tag not in STANDARD_TAGS:
            self.error(node, path, f"YAML tag {node.tag!r} is not allowed in {self.document}")
            return False
        return True

    def error(self, node: yaml.Node, path: str, message: str) -> None:
        self.diag.error(*where(node), path, message)

    def warning(self, node: yaml.Node, path: str, message: str) -> None:
        self.diag.warning(*where(node), path, message)

    def mapping(
        self,
        node: yaml.Node,
        path: str,
        allowed: tuple[str, ...],
        required: tuple[str, ...],
        what: str,
    ) -> dict[str, yaml.Node] | None:
        """Keys → value nodes of a mapping; reports non-mappings, duplicates, unknown and missing keys."""
        if not self.visit(node, path):
            return None
        if not isinstance(node, yaml.MappingNode):
            self.error(node, path, f"expected a mapping ({what}), got {describe(node)}")
            return None
        entries: dict[str, yaml.Node] = {}
        first_seen: dict[str, yaml.Node] = {}
        for key_node, value_node in node.value:
            key_path = f"{path}.{key_node.value}" if path else str(key_node.value)
            if not isinstance(key_node, yaml.ScalarNode) or key_node.tag == MERGE_TAG:
                self.error(
                    key_node, path, "keys must be plain names (merge keys '<<' are not supported)"
                )
                continue
            if not self.visit(key_node, key_path):  # a tag on a key
                continue
            key = key_node.value
            if key in first_seen:
                line, _ = where(first_seen[key])
                self.error(key_node, key_path, f"duplicate key (first given on line {line})")
                continue
            first_seen[key] = key_node
            if key not in allowed:
                self.error(key_node, key_path, f"unknown key '{key}'{suggest(key, allowed)}")
                continue
            entries[key] = value_node
        for key in required:
            if key not in entries and key not in first_seen:
                self.error(node, f"{path}.{key}" if path else key, f"missing required key '{key}'")
        return entries

    def scalar_text(self, node: yaml.Node, path: str, what: str) -> str | None:
        """The text of a scalar that is neither null nor a boolean."""
        if not self.visit(node, path):
            return None
        if not isinstance(node, yaml.ScalarNode):
            self.error(node, path, f"expected {what}, got {describe(node)}")
            return None
        if node.tag == NULL_TAG:
            self.error(node, path, f"missing value (expected {what})")
            return None
        if node.tag == BOOL_TAG:
            self.error(node, path, f"expected {what}, got the boolean {node.value!r}")
            return None
        return str(node.value)

    def text(self, node: yaml.Node, path: str, what: str) -> str | None:
        """A non-empty scalar's text, stripped."""
        text = self.scalar_text(node, path, what)
        if text is not None and not text.strip():
            self.error(node, path, f"empty {what}")
            return None
        return None if text is None else text.strip()

    def number(self, node: yaml.Node, path: str, what: str = "a number") -> Quantity | None:
        """A number read by :func:`dyngen.quantity.parse_quantity` (``1e-3``, ``-pi/2``)."""
        text = self.scalar_text(node, path, what)
        if text is None:
            return None
        try:
            return parse_quantity(text)
        except QuantityError as exc:
            self.error(
                node,
                path,
                f"cannot read {text!r} as a number: {exc} (expected {what}, e.g. 0.25, 1e-3 or -pi/2)",
            )
            return None

    def numbers(
        self,
        node: yaml.Node,
        path: str,
        count: int,
        what: str,
        item: Callable[[yaml.Node, str, str], T | None],
        shape: str = "",
    ) -> list[T] | None:
        """A list of exactly ``count`` values, each read by ``item(node, path, "a number")``
        (e.g. :meth:`number`); ``shape`` follows "a list of N numbers" in the message (" [x, y, z]")."""
        if not self.visit(node, path):
            return None
        if not isinstance(node, yaml.SequenceNode) or len(node.value) != count:
            got = (
                f"{len(node.value)} elements"
                if isinstance(node, yaml.SequenceNode)
                else describe(node)
            )
            self.error(
                node, path, f"expected {what} as a list of {count} numbers{shape}, got {got}"
            )
            return None
        values = [item(v, f"{path}[{k}]", "a number") for k, v in enumerate(node.value)]
        if any(v is None for v in values):
            return None
        return [v for v in values if v is not None]
