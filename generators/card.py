"""The dataset card (``dataset.json``): a typed, versioned record of what a dataset holds.

The card stores the full resolved config and seed, the columns, every shard's checksum and row
count, the files beside the shards (``assets/``, each with its checksum), the label conventions
of the recipe (`Recipe.label_conventions`), and the fingerprint: sha256 over the checksums of the
shards and files, which a result record cites (a dataset without files: of its shards alone). A
card without ``files`` or ``labels`` reads with both empty.
"""

from __future__ import annotations

import hashlib
import json
import platform
from collections.abc import Sequence
from dataclasses import dataclass, field
from importlib import metadata
from typing import Any

from generators.shards import ShardInfo

FORMAT_VERSION = 1
CARD_FILE = "dataset.json"
CROISSANT_FILE = "croissant.json"
_SOFTWARE = ("mvsuite", "numpy", "pyarrow", "opencv-python-headless", "OpenEXR")


@dataclass(frozen=True)
class FileInfo:
    """What the card records of one file beside the shards."""

    file: str
    bytes: int
    sha256: str

    def to_dict(self) -> dict[str, Any]:
        return {"file": self.file, "bytes": self.bytes, "sha256": self.sha256}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> FileInfo:
        return cls(**data)


def fingerprint(shards: Sequence[ShardInfo], files: Sequence[FileInfo] = ()) -> str:
    entries = sorted([*shards, *files], key=lambda s: s.file)
    lines = "".join(f"{s.file} {s.sha256}\n" for s in entries)
    return hashlib.sha256(lines.encode()).hexdigest()


def software_versions() -> dict[str, str]:
    versions = {"python": platform.python_version()}
    for name in _SOFTWARE:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions


@dataclass(frozen=True)
class DatasetCard:
    name: str
    description: str
    recipe: str
    recipe_ref: str
    recipe_version: str
    preset: str | None
    seed: int
    config: dict[str, Any]
    features: dict[str, dict[str, Any]]
    shards: list[ShardInfo]
    files: list[FileInfo] = field(default_factory=list)
    labels: dict[str, dict[str, Any]] = field(default_factory=dict)  # `Recipe.label_conventions`
    software: dict[str, str] = field(default_factory=software_versions)
    format_version: int = FORMAT_VERSION

    @property
    def fingerprint(self) -> str:
        return fingerprint(self.shards, self.files)

    @property
    def rows(self) -> int:
        return sum(s.rows for s in self.shards)

    def splits(self) -> dict[str, dict[str, Any]]:
        """Per split: rows, shards, bytes and rows per category, in plan order."""
        out: dict[str, dict[str, Any]] = {}
        for s in self.shards:
            entry = out.setdefault(s.split, {"rows": 0, "shards": 0, "bytes": 0, "categories": {}})
            entry["rows"] += s.rows
            entry["shards"] += 1
            entry["bytes"] += s.bytes
            for cat, n in s.categories.items():
                entry["categories"][cat] = entry["categories"].get(cat, 0) + n
            if s.totals:
                sums = entry.setdefault("totals", {})
                for name, n in s.totals.items():
                    sums[name] = sums.get(name, 0) + n
        for entry in out.values():
            entry["categories"] = dict(sorted(entry["categories"].items()))
        return out

    def to_json(self) -> str:
        data = {
            "format_version": self.format_version,
            "name": self.name,
            "description": self.description,
            "recipe": self.recipe,
            "recipe_ref": self.recipe_ref,
            "recipe_version": self.recipe_version,
            "preset": self.preset,
            "seed": self.seed,
            "config": self.config,
            "fingerprint": self.fingerprint,
            "rows": self.rows,
            "splits": self.splits(),
            "features": self.features,
            "labels": self.labels,
            "shards": [s.to_dict() for s in self.shards],
            "files": [f.to_dict() for f in self.files],
            "software": self.software,
        }
        return json.dumps(data, indent=2) + "\n"

    @classmethod
    def from_json(cls, text: str) -> DatasetCard:
        data = json.loads(text)
        if not isinstance(data, dict):
            raise ValueError("not a JSON object")
        if data.get("format_version") != FORMAT_VERSION:
            raise ValueError(f"unsupported card format {data.get('format_version')!r}")
        try:
            card = cls(
                name=data["name"], description=data["description"], recipe=data["recipe"],
                recipe_ref=data["recipe_ref"], recipe_version=data["recipe_version"],
                preset=data["preset"], seed=data["seed"], config=data["config"],
                features=data["features"], shards=[ShardInfo.from_dict(s) for s in data["shards"]],
                files=[FileInfo.from_dict(f) for f in data.get("files", [])], labels=data.get("labels", {}),
                software=data["software"],
            )
            fingerprint = card.fingerprint
        except KeyError as exc:
            raise ValueError(f"no field {exc.args[0]!r}") from exc
        except (TypeError, AttributeError) as exc:
            raise ValueError(f"a field of the wrong type ({exc})") from exc
        if fingerprint != data.get("fingerprint"):
            raise ValueError("card fingerprint does not match its shard checksums")
        return card


def human_bytes(n: float) -> str:
    for unit in ("B", "KB", "MB", "GB"):
        if n < 1024 or unit == "GB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1024
    return f"{n:.1f} TB"


def summary(card: DatasetCard) -> str:
    """The text of ``mvgen info``: counts per split and category, sizes, columns and config."""
    splits = card.splits()
    total = sum(s["bytes"] for s in splits.values())
    lines = [
        f"{card.name}  (recipe {card.recipe} v{card.recipe_version}, preset {card.preset}, seed {card.seed})",
        f"  {card.description}",
        f"fingerprint {card.fingerprint}",
        f"{card.rows} samples in {len(card.shards)} shards, {human_bytes(total)}"
        + (f"; {len(card.files)} files beside them, {human_bytes(sum(f.bytes for f in card.files))}"
           if card.files else ""),
        "",
        f"{'split':<9} {'rows':>7} {'shards':>6} {'size':>9}  categories",
    ]
    for name, s in splits.items():
        cats = ", ".join(f"{c} {n}" for c, n in s["categories"].items()) or "-"
        lines.append(f"{name:<9} {s['rows']:>7} {s['shards']:>6} {human_bytes(s['bytes']):>9}  {cats}")
        if s.get("totals"):
            lines.append(" " * 10 + "totals: " + ", ".join(f"{k} {v}" for k, v in s["totals"].items()))
    lines += ["", "columns: " + ", ".join(f"{n} ({f['kind']})" for n, f in card.features.items()),
              "config: " + ", ".join(f"{k}={v}" for k, v in card.config.items())]
    return "\n".join(lines)
