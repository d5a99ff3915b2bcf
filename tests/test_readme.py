"""Every console example in the README prints what the README shows.

Each ```console block is a list of ``$ ridecomfort ...`` commands, each followed by the lines it
prints on stdout (progress bars on stderr are not compared). The commands run as written, in a scratch directory that has the
repository's ``examples/`` beside it, so relative paths in the README work unchanged.

Matching rules, so the README can stay readable:
- a line that is only ``...`` (optionally followed by a parenthetical remark) stands for any number
  of printed lines;
- a line ending in ``...`` matches any printed line that starts with the text before it;
- run times and rates (``in 0.5 s``, ``(538 configuration-speeds/s)``, ``~30 s``) are not compared.
"""
from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"

VOLATILE = (re.compile(r"\bin \d+(\.\d+)? s\b"),
            re.compile(r"\(\d[\d ]* configuration-speeds/s\)"),
            re.compile(r"\(\d+/s\)"))
ELLIPSIS = re.compile(r"^\s*\.\.\.(\s+\(.*\))?\s*$")


def console_examples(text: str) -> list[tuple[str, list[str]]]:
    """(command, expected lines) for every ``$ `` line of every ```console block."""
    examples = []
    for block in re.findall(r"```console\n(.*?)```", text, flags=re.S):
        for chunk in re.split(r"^\$ ", block, flags=re.M)[1:]:
            command, *lines = chunk.rstrip("\n").split("\n")
            examples.append((command.strip(), lines))
    return examples


def _normalise(line: str) -> str:
    for pattern in VOLATILE:
        line = pattern.sub("<volatile>", line)
    return line.rstrip()


def _line_matches(expected: str, actual: str) -> bool:
    expected, actual = _normalise(expected), _normalise(actual)
    if expected.endswith("..."):
        return actual.startswith(expected[:-3].rstrip())
    return expected == actual


def match_output(expected: list[str], actual: list[str]) -> str | None:
    """None if ``actual`` matches ``expected`` under the rules above, else the first mismatch."""
    def match(i: int, j: int) -> bool:
        if i == len(expected):
            return j == len(actual)
        if ELLIPSIS.match(expected[i]):
            return any(match(i + 1, k) for k in range(j, len(actual) + 1))
        return j < len(actual) and _line_matches(expected[i], actual[j]) and match(i + 1, j + 1)

    if match(0, 0):
        return None
    for i, line in enumerate(expected):      # report the first expected line not found in order
        if not ELLIPSIS.match(line) and not any(_line_matches(line, a) for a in actual):
            return f"README line {line!r} not printed"
    return "lines printed in another order or extra lines printed"


EXAMPLES = console_examples(README.read_text(encoding="utf-8"))


def test_readme_has_console_examples():
    verbs = {shlex.split(cmd)[1] for cmd, _ in EXAMPLES}
    assert {"evaluate", "study", "simulate", "assess", "verify", "sweep"} <= verbs


def test_matching_rules_reject_a_changed_digit():
    printed = ["  seat_vertical_wrms 0.1889 m/s^2", "  other line", "done in 0.4 s"]
    assert match_output(["  seat_vertical_wrms 0.1889 m/s^2", "...", "done in 3.2 s"], printed) is None
    assert match_output(["  seat_vertical_wrms 0.1888 m/s^2", "...", "done in 3.2 s"], printed)
    assert match_output(["  seat_vertical_wrms 0.1889 m/s^2", "done in 3.2 s"], printed)
    assert match_output(["  seat_vertical_wrms 0.18...", "  other line", "done in 0 s"], printed) is None


@pytest.mark.parametrize("command,expected", EXAMPLES, ids=[c[:60] for c, _ in EXAMPLES])
def test_console_example_prints_what_the_readme_shows(command, expected, tmp_path):
    argv = shlex.split(command)
    assert argv[0] == "ridecomfort"
    if argv[1] == "verify":
        pytest.importorskip("exudyn")
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    # the checkout's own package, whatever the working directory (a relative PYTHONPATH breaks)
    path = os.pathsep.join([str(ROOT / "src"), *filter(None, [os.environ.get("PYTHONPATH")])])
    env = {**os.environ, "COLUMNS": "200", "PYTHONPATH": path}
    proc = subprocess.run([sys.executable, "-m", "ridecomfort", *argv[1:]], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300, env=env)
    assert proc.returncode == 0, proc.stderr
    printed = proc.stdout.rstrip("\n").split("\n")
    problem = match_output(expected, printed)
    assert problem is None, f"{problem}\n--- printed:\n" + "\n".join(printed)
