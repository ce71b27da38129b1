"""Print the README's CLI reference: the --help of every mvgen and mvbench command.

Run `python scripts/cli_reference.py --write` after changing a CLI; a test keeps README in sync.
"""

from __future__ import annotations

import os
import re
import sys
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"
START, END = "<!-- cli-reference:start -->", "<!-- cli-reference:end -->"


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
    for argv in ([], ["run"], ["report"], ["perf"]):
        blocks.append((" ".join(["mvbench", *argv]), _help(mvbench, argv)))
    body = "\n\n".join(f"### `{title}`\n\n```text\n{text}\n```" for title, text in blocks)
    return f"{START}\n{body}\n{END}"


def current() -> str:
    match = re.search(re.escape(START) + ".*?" + re.escape(END), README.read_text(), re.S)
    return match.group(0) if match else ""


if __name__ == "__main__":
    if "--write" in sys.argv:
        text = README.read_text()
        old = current()
        README.write_text(text.replace(old, reference()) if old else f"{text}\n{reference()}\n")
    else:
        print(reference())
