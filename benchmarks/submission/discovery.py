"""Object-discovery predictions: a Parquet file of masks as PNG label maps, keyed by sample id.

The file's key-value metadata holds the header's fields as strings (``format``:
``mvsuite-predictions``, ``version``: ``1``, ``kind``: ``discovery``, ``dataset``, ``preset``,
``fingerprint``); its rows are the test images, one each: ``split`` (string), ``sample`` (int64, the
row of the split: `Dataset.get(split, sample)`) and ``mask`` (binary: a PNG, 8- or 16-bit single
channel, of the stored label map's size; 0 the background, every other value one discovered object).

Re-scored are the clustering metrics of the label maps, as the kind scores a method's
(`benchmarks.discovery.evaluate.score`): fg-ARI (the headline) and ARI. What a label map cannot
carry is not re-scored, and the record's ``config.not_rescored`` says so: PSNR and SSIM score the
reconstruction, the slot count the slots with any mass in the soft masks (a label map shows only
those that win a pixel).
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any, ClassVar

import cv2
import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from benchmarks.discovery.evaluate import score
from benchmarks.discovery.images import SplitImages
from benchmarks.discovery.task import LABELS, DiscoveryTask
from benchmarks.metrics import HIGHER_IS_BETTER
from benchmarks.registry import BenchmarkDataset
from benchmarks.submission import Scored
from benchmarks.submission.checks import FORMAT, check_header, check_ids, refuse
from benchmarks.task import TEST_SPLITS, options_of
from generators.dataset import Dataset
from leaderboard.files import write_atomic

HEADER = ("format", "version", "kind", "dataset", "preset", "fingerprint")
COLUMNS = ("split", "sample", "mask")
RESCORED = ("fg_ari", "ari")
NOT_IN_FILE = {
    "psnr": "scores the reconstruction, which a label map does not hold",
    "ssim": "scores the reconstruction, which a label map does not hold",
    "slots": "counts the slots with any mass in the soft masks; a label map shows only those that win a "
             "pixel",
}
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def encode_png(labels: np.ndarray) -> bytes:
    ok, buf = cv2.imencode(".png", np.ascontiguousarray(labels))
    if not ok:
        raise RuntimeError(f"cannot encode a {labels.dtype} {labels.shape} label map as PNG")
    return buf.tobytes()


class DiscoveryPredictions:
    name: ClassVar[str] = "mvsuite-discovery-masks-parquet"
    suffix: ClassVar[str] = ".parquet"

    @staticmethod
    def write(task: Any, dataset: Dataset, path: Path) -> None:
        splits, samples, masks = [], [], []
        for split in TEST_SPLITS:
            if split not in task.predictions:
                continue
            for sample, labels in enumerate(task.predictions[split]):
                splits.append(split)
                samples.append(sample)
                masks.append(encode_png(labels))
        table = pa.table({"split": pa.array(splits, pa.string()), "sample": pa.array(samples, pa.int64()),
                          "mask": pa.array(masks, pa.binary())})
        head = {"format": FORMAT, "version": "1", "kind": "discovery", "dataset": task.bench.name,
                "preset": dataset.card.preset, "fingerprint": dataset.card.fingerprint}
        sink = io.BytesIO()
        pq.write_table(table.replace_schema_metadata(head), sink)
        write_atomic(path, sink.getvalue())

    @staticmethod
    def score(path: Path, bench: BenchmarkDataset, dataset: Dataset, fingerprint: str | None) -> Scored:
        table = _read(path)
        check_header(path, "the Parquet metadata", _header(table), "discovery", bench, dataset, fingerprint)
        splits = [s for s in TEST_SPLITS if s in dataset.splits]
        size = options_of(DiscoveryTask, bench).input_size
        data = {s: SplitImages.load(dataset, s, size) for s in splits}
        keys = list(zip(table.column("split").to_pylist(), table.column("sample").to_pylist(), strict=True))
        check_ids(path, keys, ((s, i) for s in splits for i in range(len(data[s]))), "(split, sample)")
        pngs = dict(zip(keys, table.column("mask").to_pylist(), strict=True))
        names = tuple(m for m in RESCORED if m in bench.metrics)
        metrics = {}
        for s in splits:
            shape = data[s].masks.shape[1:]
            labels = np.stack([_label_map(path, (s, i), pngs[(s, i)], shape) for i in range(len(data[s]))])
            metrics[s] = score(data[s], labels, None, None, names)
        info = {m: {"higher_is_better": HIGHER_IS_BETTER[m], "label": LABELS[m]} for m in names}
        return Scored(metrics, info,
                      not_rescored={m: why for m, why in NOT_IN_FILE.items() if m in bench.metrics})


def _read(path: Path) -> pa.Table:
    try:
        table = pq.read_table(path)
    except (pa.ArrowException, OSError):
        raise refuse(path, "not a Parquet file (docs/submit.md)") from None
    if set(table.column_names) != set(COLUMNS):
        raise refuse(path, f"expected exactly the columns {', '.join(COLUMNS)}, got "
                           f"{', '.join(table.column_names) or 'none'}")
    types = {c: table.schema.field(c).type for c in COLUMNS}
    if not (pa.types.is_string(types["split"]) or pa.types.is_large_string(types["split"])):
        raise refuse(path, f"column split must be strings, is {types['split']}")
    if not pa.types.is_integer(types["sample"]):
        raise refuse(path, f"column sample must be integers, is {types['sample']}")
    if not (pa.types.is_binary(types["mask"]) or pa.types.is_large_binary(types["mask"])):
        raise refuse(path, f"column mask must be binary (PNG bytes), is {types['mask']}")
    for c in COLUMNS:
        if table.column(c).null_count:
            raise refuse(path, f"column {c} has {table.column(c).null_count} empty (null) values")
    return table


def _header(table: pa.Table) -> dict[str, Any] | None:
    meta = {k.decode("utf-8", "replace"): v for k, v in (table.schema.metadata or {}).items()}
    head: dict[str, Any] = {k: v.decode("utf-8", "replace") for k, v in meta.items() if k in HEADER}
    if not head:
        return None
    head["version"] = int(head["version"]) if head.get("version", "").isdigit() else head.get("version")
    return head


def _label_map(path: Path, key: tuple[str, int], png: bytes, shape: tuple[int, ...]) -> np.ndarray:
    where = f"({key[0]}, {key[1]}) mask"
    if not png.startswith(PNG_SIGNATURE):
        raise refuse(path, f"{where} is not a PNG")
    level = cv2.getLogLevel()
    cv2.setLogLevel(0)  # a broken PNG is a refusal of one line, not OpenCV's warnings on stderr
    try:
        labels = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_UNCHANGED)
    finally:
        cv2.setLogLevel(level)
    if labels is None:
        raise refuse(path, f"{where} is not a readable PNG")
    if labels.ndim != 2 or labels.dtype not in (np.uint8, np.uint16):
        channels = labels.shape[2] if labels.ndim == 3 else 1
        raise refuse(path, f"{where}: expected a single-channel 8- or 16-bit label map, got {channels} "
                           f"channel(s) of {labels.dtype}")
    if labels.shape != tuple(shape):
        raise refuse(path, f"{where}: expected a {shape[1]}x{shape[0]} label map, got "
                           f"{labels.shape[1]}x{labels.shape[0]}")
    return labels
