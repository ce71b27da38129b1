"""Print the CLI reference (docs/cli.md): the --help of every mvgen and mvbench command.

Run `python scripts/cli_reference.py --write` after changing a CLI; a test keeps docs/cli.md in sync.
"""

from __future__ import annotations

import os
import re
import sys
from pathlib import Path

PAGE = Path(__file__).resolve().parents[1] / "docs" / "cli.md"
START, END = "<!-- cli-reference:start -->", "<!-- cli-reference:end -->"
HEADER = """# CLI reference

The `--help` of every `mvgen` and `mvbench` command, as the code prints it. After changing a CLI,
refresh this page with `.venv/bin/python scripts/cli_reference.py --write`; a test
(`tests/test_docs.py`) fails while it is out of date.
"""


def _help(parser, argv: list[str]) -> str:
    import argparse

    node = parser
    for word in argv:
        sub = next(a for a in node._actions if isinstance(a, argparse._SubParsersAction))
        node = sub.choices[word]
    return node.format_help().rstrip()


def reference() -> str:
    os.environ["COLUMNS"] = "100"
    from benchmarks.cli import build_parser as mvbench_parser
    from generators.cli import build_parser as mvgen_parser

    blocks = []
    mvgen = mvgen_parser([])
    for argv in ([], ["list"], ["make"], ["info"], ["verify"], ["preview"], ["assets"],
                 ["assets", "list"], ["assets", "preview"], ["export"], ["export", "assets"],
                 ["export", "bop"]):
        try:
            text = _help(mvgen, argv)
        except (KeyError, StopIteration):
            continue
        blocks.append((" ".join(["mvgen", *argv]), text))
    mvbench = mvbench_parser()
    for argv in ([], ["run"], ["report"], ["submit"], ["sweep"], ["perf"]):
        blocks.append((" ".join(["mvbench", *argv]), _help(mvbench, argv)))
    body = "\n\n".join(f"### `{title}`\n\n```text\n{text}\n```" for title, text in blocks)
    return f"{START}\n{body}\n{END}"


def current() -> str:
    """The reference block of docs/cli.md as it stands ("" if there is none)."""
    text = PAGE.read_text() if PAGE.exists() else ""
    match = re.search(re.escape(START) + ".*?" + re.escape(END), text, re.S)
    return match.group(0) if match else ""


def write() -> None:
    text = PAGE.read_text() if PAGE.exists() else HEADER
    old = current()
    PAGE.parent.mkdir(exist_ok=True)
    PAGE.write_text(text.replace(old, reference()) if old else f"{text}\n{reference()}\n")


if __name__ == "__main__":
    if "--write" in sys.argv:
        write()
    else:
        print(reference())
