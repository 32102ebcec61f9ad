"""Every `gearfaultgen` command in the README's code blocks parses with the installed command line: the subcommand
exists and every flag it uses is one that subcommand accepts (the newcomer path as written; running them is the
job of the walk-through and CLI tests)."""
from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

from gearfaultgen.cli import build_parser

README = Path(__file__).resolve().parents[2] / "README.md"


def _commands() -> list[str]:
    blocks = re.findall(r"```bash\n(.*?)```", README.read_text(), flags=re.S)
    lines = []
    for block in blocks:
        for line in block.splitlines():
            line = line.split(" #")[0].strip()
            if line.startswith("gearfaultgen "):
                lines.append(line.split("|")[0].strip())
    return lines


def test_the_readme_has_commands():
    assert len(_commands()) >= 10


@pytest.mark.parametrize("command", _commands())
def test_readme_command_parses(command):
    parser, _ = build_parser()
    argv = shlex.split(command)[1:]
    argv = [a.replace("*", "run1") for a in argv]  # a shell glob stands for files
    try:
        parser.parse_args(argv)
    except SystemExit as exc:  # argparse's error exit
        pytest.fail(f"README command does not parse: {command!r} (exit {exc.code})")
