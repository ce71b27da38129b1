"""A damaged file never survives into a dataset, and the readers refuse one in one line: a byte
flipped (or a file cut short, removed, or its journal record spoilt) in any shard or file beside
the shards, at any point of a make or a resume, is remade by the resume, reported by verify, and
refused by info, preview and export. And what a make must not do: delete files that are not its own
(--overwrite), leave output after a usage error, or print tracebacks when interrupted."""

from __future__ import annotations

import contextlib
import io
import json
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from unittest import mock

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from generators import framework
from generators.cli import main
from generators.errors import UsageError
from generators.framework import JOURNAL_DIR, RUN_FILE, make_dataset
from generators.verify import verify_dataset
from tests.conftest import ROOT, TOY_REF
from tests.generators.toy_recipe import Toy, ToyConfig, ToyWithFiles

SETTINGS = settings(max_examples=12, deadline=None, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
CONFIG = ToyConfig.preset("tiny")
TASKS = 5 + 2  # the toy's 5 shards, then its 20 files in tasks of 16


def _files(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def _make(out: Path, recipe=None, **kwargs):
    return make_dataset(recipe or ToyWithFiles(), CONFIG, str(out), preset="tiny", workers=1, **kwargs)


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("reference") / "toy-files"
    _make(out)
    return out


@contextlib.contextmanager
def _interrupted_after(tasks: int):
    """Ctrl-C arrives as task number ``tasks`` (0-based, in order: workers=1) starts."""
    real, calls = framework.build, []

    def build(task):
        calls.append(task)
        if len(calls) > tasks:
            raise KeyboardInterrupt
        return real(task)

    with mock.patch.object(framework, "build", build):
        yield


def _flip(path: Path, offset: int) -> None:
    data = bytearray(path.read_bytes())
    data[offset % len(data)] ^= 0x01
    path.write_bytes(bytes(data))


def _finished(out: Path) -> list[str]:
    """The shards and files that the interrupted make recorded as finished."""
    names = []
    for record in (out / JOURNAL_DIR).glob("*.json"):
        entries = json.loads(record.read_text())
        names += [e["file"] for e in entries["shards"] + entries["files"]]
    return sorted(names)


DAMAGE = st.sampled_from(["flip", "truncate", "delete", "spoil record", "drop record", "stray shard"])


@SETTINGS
@given(done=st.integers(1, TASKS - 1), damage=DAMAGE, pick=st.integers(0, 10**6),
       offset=st.integers(0, 10**9))
def test_a_resume_remakes_whatever_was_damaged_after_the_interruption(reference, done, damage, pick, offset):
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp, "d")
        with _interrupted_after(done), pytest.raises(KeyboardInterrupt):
            _make(out)
        assert (out / RUN_FILE).exists() and not (out / "dataset.json").exists()
        finished = _finished(out)
        assert finished, "nothing recorded as finished"
        victim = out / finished[pick % len(finished)]
        records = sorted((out / JOURNAL_DIR).glob("*.json"))
        if damage == "flip":
            _flip(victim, offset)
        elif damage == "truncate":
            victim.write_bytes(victim.read_bytes()[: offset % victim.stat().st_size])
        elif damage == "delete":
            victim.unlink()
        elif damage == "spoil record":
            records[pick % len(records)].write_text('{"identity": ')
        elif damage == "drop record":
            records[pick % len(records)].unlink()
        else:  # a shard file present that no record vouches for (killed between rename and record)
            stray = out / "data" / "test_cc-00000-of-00001.parquet"
            if not stray.exists():
                stray.write_bytes((reference / "data" / "train-00000-of-00002.parquet").read_bytes())
        result = _make(out)
        assert _files(out) == _files(reference), (done, damage)
        assert result.card.fingerprint == json.loads((reference / "dataset.json").read_text())["fingerprint"]


def _cli(*argv: str) -> tuple[int, list[str]]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(list(argv))
    return code, err.getvalue().strip().splitlines()


def _refused(*argv: str) -> str:
    code, lines = _cli(*argv)
    assert code == 2 and len(lines) == 1 and lines[0].startswith("mvgen: error: "), (argv, code, lines)
    return lines[0]


@SETTINGS
@given(pick=st.integers(0, 10**6), offset=st.integers(0, 10**9))
def test_a_byte_flipped_in_a_finished_dataset_is_reported_refused_and_remade(reference, pick, offset):
    card = json.loads((reference / "dataset.json").read_text())
    listed = [s["file"] for s in card["shards"]] + [f["file"] for f in card["files"]]
    name = listed[pick % len(listed)]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp, "d")
        shutil.copytree(reference, out)
        _flip(out / name, offset)
        assert verify_dataset(str(out)) == [f"{name}: sha256 differs from the card"]
        assert f"{out} is damaged: {name}: sha256 differs" in _refused("info", str(out))
        sheet = Path(tmp, "sheet.png")
        if name.startswith("data/"):  # a preview reads shards only
            assert name in _refused("preview", str(out), "--out", str(sheet))
        assert not sheet.exists()
        assert _make(out).made == (1 if name.startswith("data/") else 0)
        assert _files(out) == _files(reference)


def test_readers_refuse_a_missing_or_cut_shard_and_a_spoilt_card_in_one_line(reference, tmp_path):
    out = tmp_path / "d"
    shutil.copytree(reference, out)
    shard = out / "data" / "val_ic-00000-of-00001.parquet"
    shard.write_bytes(shard.read_bytes()[:1000])
    cut = "data/val_ic-00000-of-00001.parquet: sha256 differs from the card (1000 bytes"
    assert cut in _refused("info", str(out))
    assert cut in _refused("preview", str(out), "--out", str(tmp_path / "a.png"), "--split", "val_ic")
    shard.unlink()
    assert "val_ic-00000-of-00001.parquet: missing; see: mvgen verify" in _refused("info", str(out))
    # a split without damage previews fine
    assert _cli("preview", str(out), "--out", str(tmp_path / "a.png"), "--split", "train")[0] == 0
    card = out / "dataset.json"
    text = card.read_text()
    path, png, bop = str(out), str(tmp_path / "b.png"), str(tmp_path / "bop")
    for spoilt in (text[: len(text) // 2], "[]", "{}", text.replace('"shards": [', '"shards": [7, ')):
        card.write_text(spoilt)
        for argv in (["info", path], ["verify", path], ["preview", path, "--out", png],
                     ["export", "bop", path, "--out", bop]):
            assert "dataset.json is not a valid card" in _refused(*argv), (spoilt[:20], argv)
    assert not Path(png).exists() and not Path(bop).exists()


def test_overwrite_removes_only_what_the_dataset_there_holds(reference, tmp_path):
    out = tmp_path / "d"
    shutil.copytree(reference, out)
    (out / "data" / "mine.csv").write_text("a,b\n")
    (out / "assets" / "colours" / "notes.txt").write_text("mine")
    (out / "README.md").write_text("mine")
    other = ToyConfig.preset("tiny", image_size=24, objects_per_category=2)
    with pytest.raises(UsageError, match="different config"):
        make_dataset(Toy(), other, str(out), preset="tiny", workers=1)
    result = make_dataset(Toy(), other, str(out), preset="tiny", workers=1, overwrite=True)
    assert result.foreign == ("README.md", "assets/colours/notes.txt", "data/mine.csv")
    assert "also holds 3 file(s) mvgen did not make" in result.warnings()[0]
    kept = {name for name in _files(out) if not name.startswith("data/") or name == "data/mine.csv"}
    assert kept == {"README.md", "assets/colours/notes.txt", "data/mine.csv", "dataset.json",
                    "croissant.json"}
    assert sorted(p.name for p in (out / "data").iterdir()) == sorted(
        ["mine.csv", *(Path(s.file).name for s in result.card.shards)])
    assert verify_dataset(str(out)) == ["data/mine.csv: not listed in dataset.json"]


def test_overwrite_of_an_unfinished_make_removes_what_it_planned_and_recorded(tmp_path):
    out = tmp_path / "d"
    with _interrupted_after(6), pytest.raises(KeyboardInterrupt):
        _make(out)
    (out / "data" / "mine.csv").write_text("a,b\n")
    unrecorded = out / "assets" / "colours" / "disc-3.txt"  # planned, never recorded
    unrecorded.parent.mkdir(parents=True, exist_ok=True)
    unrecorded.write_text("half")
    result = make_dataset(Toy(), CONFIG, str(out), preset="tiny", workers=1, overwrite=True)
    assert result.foreign == ("data/mine.csv",)
    assert not (out / "assets").exists() and not (out / JOURNAL_DIR).exists()


def test_overwrite_into_a_folder_without_a_dataset_deletes_nothing(tmp_path):
    out = tmp_path / "d"
    (out / "data").mkdir(parents=True)
    (out / "data" / "mine.csv").write_text("a,b\n")
    with pytest.raises(UsageError, match="not empty and holds no mvgen dataset"):
        make_dataset(Toy(), CONFIG, str(out), preset="tiny", workers=1)
    assert make_dataset(Toy(), CONFIG, str(out), preset="tiny", workers=1, overwrite=True).foreign == (
        "data/mine.csv",)
    assert (out / "data" / "mine.csv").read_text() == "a,b\n"


def test_a_usage_error_found_while_making_leaves_nothing(tmp_path):
    out = tmp_path / "new" / "d"
    real = Toy.make_shard

    def unplaceable(self, config, spec, rng):
        if spec.index == 2:
            raise UsageError("cannot place the objects (as a recipe might find)")
        return real(self, config, spec, rng)

    with mock.patch.object(Toy, "make_shard", unplaceable), pytest.raises(UsageError, match="cannot place"):
        make_dataset(Toy(), CONFIG, str(out), preset="tiny", workers=1)
    assert not (tmp_path / "new").exists()


@pytest.mark.parametrize(("sig", "workers"), [(signal.SIGINT, 2), (signal.SIGTERM, 1)],
                         ids=["sigint-pool", "sigterm-in-process"])
def test_an_interrupt_ends_in_one_line_and_the_rerun_finishes_the_same_files(tmp_path, sig, workers):
    args = [sys.executable, "-m", "generators.cli", "make", TOY_REF, "--preset", "tiny", "--delay", "0.1",
            "--workers", str(workers), "--quiet", "--out"]
    reference = tmp_path / "reference"
    subprocess.run([*args, str(reference)], cwd=ROOT, check=True, timeout=120)
    out = tmp_path / "stopped"
    proc = subprocess.Popen([*args, str(out)], cwd=ROOT, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and len(list((out / JOURNAL_DIR).glob("*.json"))) < 1:
        time.sleep(0.01)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    lines = [line for line in err.strip().splitlines() if not line.startswith("mvgen: warning:")]
    assert proc.returncode == 130, err
    assert lines == ["mvgen: interrupted; rerun the same command to resume"], err
    assert (out / RUN_FILE).exists() and not (out / "dataset.json").exists()
    done = subprocess.run([*args, str(out)], cwd=ROOT, timeout=120, capture_output=True, text=True)
    assert done.returncode == 0 and "Traceback" not in done.stderr, done.stderr
    assert _files(out) == _files(reference)


def test_a_ray_address_that_does_not_answer_fails_in_seconds(monkeypatch, tmp_path):
    pytest.importorskip("ray")
    from generators import executor

    monkeypatch.setattr(executor, "RAY_PROBE_SECONDS", 0.5)
    started = time.monotonic()
    line = _refused("make", "toy", "--preset", "tiny", "--executor", "ray", "--address", "192.0.2.1:6379",
                    "--out", str(tmp_path / "d"))
    assert "no Ray cluster at 192.0.2.1:6379" in line and time.monotonic() - started < 30
    assert not (tmp_path / "d").exists()
