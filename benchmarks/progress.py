"""The training progress bar: steps, steps per second and the latest losses (rich)."""

from __future__ import annotations

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn


class TrainProgress:
    def __init__(self, label: str, quiet: bool = False) -> None:
        console = Console(stderr=True)
        self._bar = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                             TextColumn("steps · {task.fields[losses]}"), TimeElapsedColumn(),
                             console=console, disable=quiet or not console.is_terminal)
        self._label, self._task, self._val = label, None, ""

    def start(self, total: int, done: int) -> None:
        self._bar.start()
        self._task = self._bar.add_task(self._label, total=total, completed=done, losses="")

    def advance(self, losses: dict[str, float]) -> None:
        text = " ".join(f"{k} {v:.4g}" for k, v in losses.items())
        self._bar.update(self._task, advance=1, losses=text + self._val)

    def validated(self, step: int, score: float) -> None:  # noqa: ARG002  (the bar shows the step)
        """The headline on val_ic after a validation, shown after the losses."""
        self._val = f" · val {score:.4g}"

    def stop(self) -> None:
        self._bar.stop()
