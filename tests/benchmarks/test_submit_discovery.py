"""Discovery submissions: a run's saved label maps, submitted, give back its fg-ARI and ARI exactly
(PSNR, SSIM and the slot count cannot come from a label map, and the record says so); the true masks
score one; bad files are refused with one line and exit 2, and nothing is written."""

from __future__ import annotations

import io

import cv2
import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from benchmarks.registry import DATASETS, METHODS
from benchmarks.runner import RunConfig, ensure_dataset, run
from benchmarks.submission.discovery import NOT_IN_FILE, encode_png
from leaderboard.records import load_record
from tests.benchmarks.submit_cli import refused, submit

DATASET = "dsprites"


@pytest.fixture(scope="module")
def home(tmp_path_factory):
    return tmp_path_factory.mktemp("submit-discovery-home")


@pytest.fixture(scope="module")
def discovery_run(home, tmp_path_factory):
    """A two-step slot-attention run on the tiny dsprites, its label maps saved."""
    mp = pytest.MonkeyPatch()
    mp.setenv("MVSUITE_HOME", str(home))
    cfg = RunConfig("slot-attention", DATASET, steps=2, out=str(tmp_path_factory.mktemp("runs")), threads=1,
                    hparams=dict(METHODS.get("slot-attention").smoke), save_predictions=True)
    record = run(cfg, log=lambda m: None)
    mp.undo()
    return record, cfg.predictions_path(".parquet")


def _columns(path) -> tuple[dict[str, list], dict[bytes, bytes]]:
    table = pq.read_table(path)
    return {c: table.column(c).to_pylist() for c in table.column_names}, dict(table.schema.metadata)


def _parquet(columns: dict[str, list], meta: dict | None, types: dict | None = None) -> bytes:
    types = {"split": pa.string(), "sample": pa.int64(), "mask": pa.binary(), **(types or {})}
    table = pa.table({c: pa.array(v, types.get(c)) for c, v in columns.items()})
    sink = io.BytesIO()
    pq.write_table(table.replace_schema_metadata(meta), sink)
    return sink.getvalue()


def _with(columns: dict[str, list], i: int, **change) -> dict[str, list]:
    out = {c: list(v) for c, v in columns.items()}
    for c, v in change.items():
        out[c][i] = v
    return out


def test_submitting_a_discovery_run_gives_its_clustering_scores_exactly(discovery_run, home, tmp_path,
                                                                        monkeypatch, capsys):
    record_path, predictions = discovery_run
    ran = load_record(record_path)
    out = tmp_path / "submitted.json"
    code, captured = submit(monkeypatch, home, capsys, str(predictions), "--dataset", DATASET, "--out",
                            str(out), "--method", "slot-attention")
    assert code == 0, captured.err
    submitted = load_record(out)
    tests = [s for s in ran.metrics if s != "val_ic"]
    assert tests
    assert submitted.metrics == {s: {m: ran.metrics[s][m] for m in ("fg_ari", "ari")} for s in tests}
    assert set(submitted.config["not_rescored"]) == {"psnr", "ssim", "slots"} == set(NOT_IN_FILE)
    assert submitted.metric_info == {m: ran.metric_info[m] for m in ("fg_ari", "ari")}
    assert submitted.submission["format"] == "mvsuite-discovery-masks-parquet"


def test_the_true_masks_score_one_in_8_and_16_bits(discovery_run, home, tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("MVSUITE_HOME", str(home))
    dataset = ensure_dataset(DATASETS.get(DATASET), "tiny", log=lambda m: None)
    columns, meta = _columns(discovery_run[1])
    truth = [np.asarray(dataset.get(s, i)["mask"]) for s, i in zip(columns["split"], columns["sample"],
                                                                       strict=True)]
    for depth, scale in ((np.uint8, 1), (np.uint16, 257)):  # 16 bits: other values, the same objects
        masks = [encode_png(m.astype(depth) * scale) for m in truth]
        path = tmp_path / f"truth-{depth.__name__}.parquet"
        path.write_bytes(_parquet({**columns, "mask": masks}, meta))
        out = tmp_path / f"truth-{depth.__name__}.json"
        code, captured = submit(monkeypatch, home, capsys, str(path), "--dataset", DATASET, "--out", str(out))
        assert code == 0, captured.err
        for values in load_record(out).metrics.values():
            assert values == {"fg_ari": 1.0, "ari": 1.0}


def test_bad_discovery_files_are_refused(discovery_run, home, tmp_path, monkeypatch, capsys):
    columns, meta = _columns(discovery_run[1])
    first = cv2.imdecode(np.frombuffer(columns["mask"][0], np.uint8), cv2.IMREAD_UNCHANGED)
    colour = encode_png(np.stack([first] * 3, -1))
    small = encode_png(first[:-1])
    truncated = columns["mask"][0][:40]
    cut = {c: v[:-1] for c, v in columns.items()}
    twice = {c: [*v, v[-1]] for c, v in columns.items()}
    cases = {
        "fingerprint e": _parquet(columns, {**meta, b"fingerprint": b"e" * 64}),
        "predictions for dataset 'clevr6'": _parquet(columns, {**meta, b"dataset": b"clevr6"}),
        "the Parquet metadata is not a mvsuite-predictions header": _parquet(columns, {}),
        "format version 2 is not supported": _parquet(columns, {**meta, b"version": b"2"}),
        "missing (first:": _parquet(cut, meta),
        "duplicate (split, sample)": _parquet(twice, meta),
        "(test_ic, 10000) is not one of the pinned": _parquet(_with(columns, 0, sample=10_000), meta),
        f"(val_ic, {columns['sample'][0]}) is not one of the pinned": _parquet(
            _with(columns, 0, split="val_ic"), meta),
        "expected a single-channel 8- or 16-bit label map, got 3 channel(s)": _parquet(
            _with(columns, 0, mask=colour), meta),
        f"expected a {first.shape[1]}x{first.shape[0]} label map": _parquet(
            _with(columns, 0, mask=small), meta),
        "mask is not a PNG": _parquet(_with(columns, 0, mask=b"GIF89a not a png"), meta),
        "mask is not a readable PNG": _parquet(_with(columns, 0, mask=truncated), meta),
        "column sample must be integers": _parquet({**columns, "sample": [str(v) for v in columns["sample"]]},
                                                   meta, {"sample": pa.string()}),
        "expected exactly the columns": _parquet({**columns, "slots": [1] * len(columns["mask"])}, meta),
        "empty (null) values": _parquet(_with(columns, 0, mask=None), meta),
        "not a Parquet file": b"split,sample,mask\ntest_ic,0,x\n",
    }
    for expected, content in cases.items():
        err = refused(monkeypatch, home, capsys, tmp_path, content, DATASET, suffix=".parquet")
        assert expected in err, (expected, err)
