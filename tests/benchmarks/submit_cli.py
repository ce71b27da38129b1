"""`mvbench submit` as the submission tests call it: its exit code and output, and a refusal's checks."""

from __future__ import annotations

from pathlib import Path

from benchmarks.cli import main


def submit(monkeypatch, home, capsys, *args):
    monkeypatch.setenv("MVSUITE_HOME", str(home))
    code = main(["submit", *args])
    return code, capsys.readouterr()


def refused(monkeypatch, home, capsys, tmp_path: Path, content: str | bytes, dataset: str, *extra: str,
            suffix: str = ".jsonl") -> str:
    """The one line of a refusal of ``content`` as a predictions file; asserts exit 2 and nothing written."""
    bad = tmp_path / f"bad{suffix}"
    if isinstance(content, bytes):
        bad.write_bytes(content)
    else:
        bad.write_text(content)
    out = tmp_path / "out" / "record.json"
    code, captured = submit(monkeypatch, home, capsys, str(bad), "--dataset", dataset, "--out", str(out),
                            *extra)
    assert code == 2 and captured.err.count("\n") == 1, captured.err
    assert not (tmp_path / "out").exists()  # nothing written
    return captured.err
