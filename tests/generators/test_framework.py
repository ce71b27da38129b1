"""Determinism, resume after kill -9, refusing other configs, executors and URIs."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from generators.errors import UsageError
from generators.framework import RUN_FILE, make_dataset
from generators.recipe import shard_rng
from tests.conftest import ROOT, TOY_REF
from tests.generators.toy_recipe import Toy, ToyConfig, ToyWithFiles


def _files(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def _shard_bytes(root: Path) -> dict[str, bytes]:
    return {k: v for k, v in _files(root).items() if k.startswith("data/")}


def _make(out, workers=1, seed=0, **kwargs):
    return make_dataset(Toy(), ToyConfig.preset("tiny"), str(out), seed=seed, preset="tiny",
                        workers=workers, **kwargs)


def test_identical_bytes_across_runs_and_worker_counts(tmp_path, toy_dataset):
    _make(tmp_path / "pool", workers=2)
    assert _shard_bytes(tmp_path / "pool") == _shard_bytes(toy_dataset)
    assert _files(tmp_path / "pool") == _files(toy_dataset)


def test_identical_bytes_on_ray(tmp_path, toy_dataset):
    pytest.importorskip("ray")
    _make(tmp_path / "ray", workers=2, executor="ray")
    assert _files(tmp_path / "ray") == _files(toy_dataset)


def test_seed_changes_content_and_shards_are_independent_streams(tmp_path, toy_dataset):
    _make(tmp_path / "s1", seed=1)
    assert _shard_bytes(tmp_path / "s1") != _shard_bytes(toy_dataset)
    a, b = shard_rng(0, 0).random(4), shard_rng(0, 1).random(4)
    assert (a != b).all() and (shard_rng(0, 0).random(4) == a).all()


def test_pyarrow_fs_uri_output(tmp_path, toy_dataset):
    _make(f"file://{tmp_path / 'uri'}")
    assert _files(tmp_path / "uri") == _files(toy_dataset)


def test_rerun_is_a_no_op_and_a_corrupt_shard_is_remade(tmp_path, toy_dataset):
    out = tmp_path / "d"
    first = _make(out)
    again = _make(out)
    assert again.made == 0 and again.reused == len(first.card.shards)
    victim = out / first.card.shards[1].file
    data = bytearray(victim.read_bytes())
    data[100] ^= 0xFF
    victim.write_bytes(bytes(data))
    fixed = _make(out)
    assert fixed.made == 1
    assert _files(out) == _files(toy_dataset)


def test_files_beside_the_shards_are_made_listed_fingerprinted_and_resumed(tmp_path, toy_dataset):
    from generators.card import fingerprint
    from generators.dataset import open_dataset
    from generators.verify import verify_dataset

    config = ToyConfig.preset("tiny")
    one = make_dataset(ToyWithFiles(), config, str(tmp_path / "one"), preset="tiny", workers=1)
    make_dataset(ToyWithFiles(), config, str(tmp_path / "two"), preset="tiny", workers=2)
    assert _files(tmp_path / "one") == _files(tmp_path / "two")
    card = one.card
    assert len(card.files) == 5 * config.objects_per_category
    assert card.files[0].file == "assets/colours/disc-0.txt"
    assert card.labels == {"centre": {"unit": "pixels", "range": [0, 32]}}
    assert card.fingerprint == fingerprint(card.shards, card.files) != fingerprint(card.shards)
    assert _shard_bytes(tmp_path / "one").keys() == _shard_bytes(toy_dataset).keys()
    ds = open_dataset(tmp_path / "one")
    assert ds.card == card and ds.file("assets/colours/bar-3.txt").startswith(b"(")
    with pytest.raises(UsageError, match="no file"):
        ds.file("data/train-00000-of-00004.parquet")
    again = make_dataset(ToyWithFiles(), config, str(tmp_path / "one"), preset="tiny", workers=1)
    assert again.made == 0 and again.card == card
    victim = tmp_path / "one" / card.files[3].file
    victim.write_bytes(b"spoilt\n")
    (tmp_path / "one" / "assets" / "colours" / "extra.txt").write_text("stray")
    assert verify_dataset(str(tmp_path / "one")) == [
        "assets/colours/extra.txt: not listed in dataset.json",
        f"{card.files[3].file}: sha256 differs from the card (7 bytes, the card says {card.files[3].bytes})"]
    (tmp_path / "one" / "assets" / "colours" / "extra.txt").unlink()
    make_dataset(ToyWithFiles(), config, str(tmp_path / "one"), preset="tiny", workers=1)
    assert _files(tmp_path / "one") == _files(tmp_path / "two")


def test_a_card_without_files_or_labels_reads_with_both_empty(toy_dataset):
    from generators.card import DatasetCard

    data = json.loads((toy_dataset / "dataset.json").read_text())
    del data["files"], data["labels"]
    card = DatasetCard.from_json(json.dumps(data))
    assert card.files == [] and card.labels == {} and card.fingerprint == data["fingerprint"]


def test_other_config_is_refused_unless_overwrite(tmp_path, toy_dataset):
    out = tmp_path / "d"
    _make(out)
    before = _files(out)
    other = ToyConfig.preset("tiny", image_size=24)
    with pytest.raises(UsageError, match="different config.*image_size"):
        make_dataset(Toy(), other, str(out), preset="tiny", workers=1)
    assert _files(out) == before
    make_dataset(Toy(), other, str(out), preset="tiny", workers=1, overwrite=True)
    assert json.loads((out / "dataset.json").read_text())["config"]["image_size"] == 24
    with pytest.raises(UsageError, match="different config.*seed"):
        make_dataset(Toy(), other, str(out), seed=3, preset="tiny", workers=1)


def test_foreign_folder_is_refused(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(UsageError, match="not empty"):
        _make(tmp_path)
    assert sorted(os.listdir(tmp_path)) == ["notes.txt"]


@pytest.mark.parametrize("workers", [1, 2])
def test_kill_minus_nine_then_resume_gives_the_uninterrupted_files(tmp_path, workers):
    args = [sys.executable, "-m", "generators.cli", "make", TOY_REF, "--preset", "tiny",
            "--delay", "0.04", "--workers", str(workers), "--quiet"]
    reference = tmp_path / "reference"
    subprocess.run([*args, "--out", str(reference)], cwd=ROOT, check=True, timeout=120)

    out = tmp_path / "killed"
    proc = subprocess.Popen([*args, "--out", str(out)], cwd=ROOT, start_new_session=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        finished = list((out / "data").glob("*.parquet")) if (out / "data").exists() else []
        if len(finished) >= 2:
            break
        time.sleep(0.01)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert (out / RUN_FILE).exists() and not (out / "dataset.json").exists()
    assert len(list((out / "data").glob("*.parquet"))) < 5

    done = subprocess.run([*args, "--out", str(out)], cwd=ROOT, timeout=120)
    assert done.returncode == 0
    assert _files(out) == _files(reference)
