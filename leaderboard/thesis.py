"""The thesis' own numbers and chapters, from the one data file ``leaderboard/thesis.json``.

A table row gets the thesis' number where the file has one for (table, row): the table is the
leaderboard's (a benchmark dataset, or ``train->test``), the row a record label. Each number is the
text the thesis prints (its scale and units, ``metric``) with the table it comes from (``source``).
The chapters map benchmark datasets (a table's training dataset) to the thesis chapter and its
write-up page in ``leaderboard/``: by dataset, not recipe, since chapters 4 and 5 both use MCMS.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cache
from pathlib import Path

DATA = Path(__file__).with_name("thesis.json")


@dataclass(frozen=True)
class ThesisNumber:
    table: str
    row: str
    metric: str  # what the thesis measures, in its units and scale
    source: str  # "Table 3.1, DA, Max"
    ic: str | None = None
    cc: str | None = None
    all: str | None = None  # a table without IC / CC (Pascal1D)

    @property
    def text(self) -> str:
        """``IC / CC`` (or the one number) as the thesis prints them."""
        if self.all is not None:
            return self.all
        return f"{self.ic or '—'} / {self.cc or '—'}"


@dataclass(frozen=True)
class Chapter:
    chapter: int
    title: str
    page: str  # the write-up, a file in leaderboard/
    datasets: tuple[str, ...]  # benchmark dataset names (the training dataset of a table)


@cache
def _data() -> tuple[tuple[Chapter, ...], dict[tuple[str, str], ThesisNumber]]:
    raw = json.loads(DATA.read_text(encoding="utf-8"))
    chapters = tuple(Chapter(c["chapter"], c["title"], c["page"], tuple(c["datasets"]))
                     for c in raw["chapters"])
    numbers: dict[tuple[str, str], ThesisNumber] = {}
    for entry in raw["numbers"]:
        number = ThesisNumber(**entry)
        key = (number.table, number.row)
        if key in numbers:
            raise ValueError(f"{DATA.name}: two thesis numbers for {key}")
        if (number.all is None) == (number.ic is None and number.cc is None):
            raise ValueError(f"{DATA.name}: {key} needs either ic / cc or all")
        numbers[key] = number
    return chapters, numbers


def about() -> str:
    return json.loads(DATA.read_text(encoding="utf-8"))["about"]


def chapters() -> tuple[Chapter, ...]:
    return _data()[0]


def chapter_of(table: str) -> Chapter | None:
    """The chapter of a leaderboard table (a benchmark dataset, or ``train->test``: its training one)."""
    dataset = table.split("->", 1)[0]
    return next((c for c in chapters() if dataset in c.datasets), None)


def thesis_number(table: str, row: str) -> ThesisNumber | None:
    return _data()[1].get((table, row))
