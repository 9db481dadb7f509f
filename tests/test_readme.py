"""Every command output the README quotes is the command's real output (issue 19).

The README marks what it quotes, in HTML comments a reader of the rendered page does not
see:

``<!-- file: myarm.yaml -->``
    the fenced block below is a file the following commands read (written into a scratch
    folder, beside a link to the repository's ``robots/``);
``<!-- output: dyngen validate myarm.yaml; in myarm.yaml replace 'A' by 'B' -->``
    the fenced block below is exactly what the command prints (stdout and stderr, in
    order), run in that folder, after the optional replacements in the files; a line
    ``...`` stands for any number of lines; ``; times vary`` compares a benchmark table
    without its time column (``python bench/...`` runs the repository's script);
``<!-- not command output: why -->``
    the fenced block below is something else (a diagram, a timed benchmark run).

Every unlabelled fenced block (no language) must carry one of these, so a new quoted
output cannot slip in untested.
"""

from __future__ import annotations

import re
import shlex
import textwrap
from dataclasses import dataclass

import pytest
from click.testing import CliRunner
from conftest import ROOT

from dyngen.cli import main

README = (ROOT / "README.md").read_text(encoding="utf-8")
_MARKED_BLOCK = re.compile(
    r"^(?P<indent>[ ]*)<!-- (?P<kind>file|output|not command output): (?P<what>.*?) -->\n"
    r"(?P=indent)```[a-z]*\n(?P<body>.*?)^(?P=indent)```$",
    re.M | re.S,
)
_TIME = re.compile(r"^(\S+\s+\d+\s+)\d+\.\d+(?= )")
_REPLACE = re.compile(r"in (?P<file>\S+) replace '(?P<old>[^']*)' by '(?P<new>[^']*)'")


@dataclass(frozen=True)
class Quoted:
    command: str
    replacements: tuple[tuple[str, str, str], ...]  # (file, old, new)
    times_vary: bool
    expected: tuple[str, ...]
    files: dict[str, str]  # the files quoted before it

    def __str__(self) -> str:
        return self.command


def _blocks():
    files: dict[str, str] = {}
    quoted: list[Quoted] = []
    for m in _MARKED_BLOCK.finditer(README):
        body = textwrap.dedent(m.group("body"))
        if m.group("kind") == "file":
            files[m.group("what").strip()] = body
        elif m.group("kind") == "output":
            command, *edits = (part.strip() for part in m.group("what").split(";"))
            replacements = []
            times_vary = "times vary" in edits
            for edit in (e for e in edits if e != "times vary"):
                r = _REPLACE.fullmatch(edit)
                assert r, f"README: cannot read the edit {edit!r} of {command!r}"
                replacements.append((r.group("file"), r.group("old"), r.group("new")))
            quoted.append(
                Quoted(
                    command,
                    tuple(replacements),
                    times_vary,
                    tuple(body.splitlines()),
                    dict(files),
                )
            )
    return quoted


QUOTED = _blocks()


def _matches(lines: list[str], pattern: tuple[str, ...]) -> bool:
    """``pattern`` equals ``lines`` line by line, a ``...`` line matching any run of lines."""
    if not pattern:
        return not lines
    if pattern[0] == "...":
        return any(_matches(lines[k:], pattern[1:]) for k in range(len(lines) + 1))
    return bool(lines) and lines[0] == pattern[0] and _matches(lines[1:], pattern[1:])


def test_the_readme_quotes_outputs():
    """The markers are there (a README without them would pass the test below vacuously)."""
    commands = [q.command for q in QUOTED]
    assert "dyngen validate myarm.yaml" in commands
    assert "dyngen info robots/puma560.yaml --base-parameters" in commands
    assert len(QUOTED) >= 4


def test_every_unlabelled_block_is_marked():
    marked = {m.start("body") for m in _MARKED_BLOCK.finditer(README)}
    lines = README.splitlines(keepends=True)
    offset, inside, unmarked = 0, False, []
    for number, line in enumerate(lines, 1):
        if line.strip().startswith("```"):
            if not inside and line.strip() == "```" and offset + len(line) not in marked:
                unmarked.append(number)
            inside = not inside
        offset += len(line)
    assert unmarked == [], (
        f"README.md lines {unmarked}: a fenced block without a language and no marker"
    )


@pytest.mark.parametrize("quoted", QUOTED, ids=str)
def test_quoted_output_is_the_real_output(quoted, tmp_path, monkeypatch):
    for name, text in quoted.files.items():
        (tmp_path / name).write_text(text)
    for name, old, new in quoted.replacements:
        text = (tmp_path / name).read_text()
        assert text.count(old) >= 1, f"{old!r} is not in {name}"
        (tmp_path / name).write_text(text.replace(old, new, 1))
    (tmp_path / "robots").symlink_to(ROOT / "robots")
    monkeypatch.chdir(tmp_path)
    argv = shlex.split(quoted.command)
    if argv[0] == "python":  # a repository script
        import subprocess
        import sys

        run = subprocess.run(
            [sys.executable, str(ROOT / argv[1]), *argv[2:]],
            capture_output=True,
            text=True,
            timeout=600,
        )
        output = run.stdout + run.stderr
    else:
        assert argv[0] == "dyngen"
        output = CliRunner().invoke(main, argv[1:]).output
    assert "Traceback" not in output, output
    actual = output.splitlines()
    expected = quoted.expected
    if quoted.times_vary:  # the third column, "time s", of a benchmark table
        actual, expected = (
            [_TIME.sub(r"\1<time>", line) for line in x] for x in (actual, expected)
        )
    assert _matches(list(actual), tuple(expected)), (
        "README.md quotes, for `"
        + quoted.command
        + "`:\n"
        + "\n".join(expected)
        + "\n\nbut the command prints:\n"
        + "\n".join(actual)
    )
