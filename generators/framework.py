"""Making a dataset: plan, seed, build shards on an executor, resume, and write the card.

A shard is a pure function of (recipe version, config, seed, shard index). Each one is written
atomically, so after a crash or a kill every shard file present is complete; a rerun with the same
arguments verifies those, makes only the missing ones and ends with exactly the files an
uninterrupted run makes. The files a recipe puts beside its shards (`Recipe.files`, under
``assets/``) are made on the same executor, a few per task; a rerun keeps those whose checksum
the card of the same make lists, and makes the others again. The card and Croissant metadata are
written last.
"""

from __future__ import annotations

import hashlib
import json
import re
import time
from dataclasses import dataclass
from typing import Any, Protocol

import pyarrow.parquet as pq

from generators.card import CARD_FILE, CROISSANT_FILE, DatasetCard, FileInfo
from generators.croissant import croissant_json
from generators.errors import UsageError
from generators.executor import check_executor, run_tasks
from generators.features import Feature, to_dict
from generators.recipe import FileSpec, Recipe, RecipeConfig, ShardSpec, number_shards, shard_rng
from generators.registry import reference_of, resolve
from generators.shards import ShardInfo, file_sha256, footer_meta, schema_matches, write_shard
from generators.storage import Storage

RUN_FILE = ".mvgen-run.json"  # present while a make is unfinished; holds its identity
FILES_DIR = "assets"  # where the files beside the shards live
FILES_PER_TASK = 16
_SPLIT_NAME = re.compile(r"^[a-z][a-z0-9_]*$")
_FILE_NAME = re.compile(rf"^{FILES_DIR}(/[A-Za-z0-9_][A-Za-z0-9_.-]*)+$")


class Progress(Protocol):
    def start(self, total: int, done: int) -> None: ...
    def advance(self, rows: int) -> None: ...
    def stop(self) -> None: ...


@dataclass(frozen=True)
class ShardTask:
    """Everything a worker needs to make one shard (picklable, small)."""

    recipe_ref: str
    config: RecipeConfig
    seed: int
    spec: ShardSpec
    location: str
    meta: dict[str, Any]


@dataclass(frozen=True)
class FileTask:
    """A few of the files beside the shards, for one worker (picklable, small)."""

    recipe_ref: str
    config: RecipeConfig
    specs: tuple[FileSpec, ...]
    location: str


def build(task: ShardTask | FileTask) -> ShardInfo | list[FileInfo]:
    """Make and write one shard, or a few files; runs in a worker process or a Ray task."""
    recipe: Recipe = resolve(task.recipe_ref)()
    storage = Storage(task.location)
    if isinstance(task, FileTask):
        return [write_file(storage, spec.name, recipe.make_file(task.config, spec)) for spec in task.specs]
    samples = recipe.make_shard(task.config, task.spec, shard_rng(task.seed, task.spec.index))
    features = recipe.features(task.config)
    return write_shard(storage, task.spec, features, samples, task.meta, recipe.totals)


def write_file(storage: Storage, name: str, data: bytes) -> FileInfo:
    storage.makedirs(name.rpartition("/")[0])
    storage.write_bytes(name, data)
    return FileInfo(name, len(data), hashlib.sha256(data).hexdigest())


@dataclass(frozen=True)
class MakeResult:
    card: DatasetCard
    location: str
    made: int
    reused: int
    seconds: float

    def summary(self) -> str:
        rows_made = self.card.rows
        rate = rows_made / self.seconds if self.seconds > 0 else 0.0
        return (f"{self.card.name}: {len(self.card.shards)} shards ({self.made} made, "
                f"{self.reused} verified and kept), {rows_made} samples in {self.seconds:.1f} s "
                f"({rate:.1f} samples/s) -> {self.location}  fingerprint {self.card.fingerprint[:12]}")


def identity(recipe: Recipe, config: RecipeConfig, seed: int) -> dict[str, Any]:
    return {"recipe": recipe.name, "recipe_version": recipe.version,
            "config": config.to_dict(), "seed": seed}


def _digest(data: dict[str, Any]) -> str:
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


def _existing_identity(storage: Storage) -> dict[str, Any] | None:
    for name in (RUN_FILE, CARD_FILE):
        if storage.exists(name):
            data = json.loads(storage.read_bytes(name))
            return {k: data[k] for k in ("recipe", "recipe_version", "config", "seed")}
    return None


def _differences(old: dict[str, Any], new: dict[str, Any]) -> list[str]:
    diff = [k for k in ("recipe", "recipe_version", "seed") if old.get(k) != new.get(k)]
    keys = sorted(set(old["config"]) | set(new["config"]))
    return diff + [k for k in keys if old["config"].get(k) != new["config"].get(k)]


def _claim(storage: Storage, ident: dict[str, Any], overwrite: bool) -> None:
    """Refuse a folder holding something else (unless overwrite); then mark the make as running."""
    storage.check_writable()
    old = _existing_identity(storage)
    ours = {"data", FILES_DIR, CARD_FILE, CROISSANT_FILE, RUN_FILE}
    if old is None:
        foreign = [n for n in storage.listdir("") if n not in ours]
        if foreign and not overwrite:
            raise UsageError(f"{storage.location} is not empty and holds no mvgen dataset; "
                             "choose an empty --out")
    elif old != ident:
        if not overwrite:
            raise UsageError(f"{storage.location} holds a dataset made with a different config "
                             f"(differs in: {', '.join(_differences(old, ident))}); "
                             "pass --overwrite or choose another --out")
    if overwrite and old != ident:
        for name in (CARD_FILE, CROISSANT_FILE, RUN_FILE, "data", FILES_DIR):
            storage.delete(name)
    storage.write_bytes(RUN_FILE, (json.dumps(ident, indent=2) + "\n").encode())


def verify_shard(
    storage: Storage, spec: ShardSpec, features: dict[str, Feature], meta: dict[str, Any],
    sha256: str | None = None, totals: tuple[str, ...] = (),
) -> ShardInfo | None:
    """The info of a finished shard file if it is whole and belongs to this make, else None."""
    try:
        with storage.open_input(spec.filename) as f:
            parquet = pq.ParquetFile(f)
            footer = parquet.metadata
            if (footer_meta(footer) != meta or footer.num_rows != spec.num_rows
                    or not schema_matches(footer, features)):
                return None
            table = parquet.read(columns=(["category"] if "category" in features else []) + list(totals))
    except (OSError, ValueError):
        return None
    digest = file_sha256(storage, spec.filename)
    if sha256 is not None and digest != sha256:
        return None
    categories: dict[str, int] = {}
    if "category" in features:
        for cat in table.column("category").to_pylist():
            categories[cat] = categories.get(cat, 0) + 1
    sums = {n: int(sum(table.column(n).to_pylist())) for n in totals}
    return ShardInfo(spec.filename, spec.split, footer.num_rows, storage.size(spec.filename),
                     digest, dict(sorted(categories.items())), sums)


def _plan(recipe: Recipe, config: RecipeConfig) -> list[ShardSpec]:
    specs = number_shards(recipe.plan(config))
    if not specs:
        raise UsageError(f"{recipe.name}: this config plans no samples")
    for spec in specs:
        if not _SPLIT_NAME.match(spec.split):
            raise ValueError(f"{recipe.name}: bad split name {spec.split!r}")
    return specs


def _file_specs(recipe: Recipe, config: RecipeConfig) -> list[FileSpec]:
    specs = recipe.files(config)
    names = [spec.name for spec in specs]
    for name in names:
        if not _FILE_NAME.match(name):
            raise ValueError(f"{recipe.name}: bad file name {name!r} (a path under {FILES_DIR}/)")
    if len(set(names)) != len(names):
        raise ValueError(f"{recipe.name}: a file is planned twice")
    return specs


def make_dataset(
    recipe: Recipe,
    config: RecipeConfig,
    out: str,
    *,
    seed: int = 0,
    preset: str | None = None,
    executor: str = "local",
    workers: int | None = None,
    address: str | None = None,
    overwrite: bool = False,
    progress: Progress | None = None,
) -> MakeResult:
    started = time.perf_counter()
    check_executor(executor, workers)
    storage = Storage(out)
    ident = identity(recipe, config, seed)
    features = recipe.features(config)
    specs = _plan(recipe, config)
    file_specs = _file_specs(recipe, config)
    _claim(storage, ident, overwrite)
    meta = {"identity": _digest(ident)}
    known: dict[str, str] = {}
    if storage.exists(CARD_FILE):
        previous = DatasetCard.from_json(storage.read_bytes(CARD_FILE).decode())
        known = {s.file: s.sha256 for s in [*previous.shards, *previous.files]}
    storage.makedirs("data")
    for folder in ["data", *sorted({spec.name.rpartition("/")[0] for spec in file_specs})]:
        if storage.exists(folder):
            storage.remove_temporaries(folder)

    finished: dict[str, ShardInfo] = {}
    for spec in specs:
        shard_meta = {**meta, "shard": spec.index}
        if storage.exists(spec.filename):
            info = verify_shard(storage, spec, features, shard_meta, known.get(spec.filename), recipe.totals)
            if info is not None:
                finished[spec.filename] = info
            else:
                storage.delete(spec.filename)
    reused = len(finished)
    files: dict[str, FileInfo] = {}
    for spec in file_specs:
        sha = known.get(spec.name)
        if sha is not None and storage.exists(spec.name) and file_sha256(storage, spec.name) == sha:
            files[spec.name] = FileInfo(spec.name, storage.size(spec.name), sha)
    ref = reference_of(type(recipe))
    tasks: list[ShardTask | FileTask] = [
        ShardTask(ref, config, seed, spec, storage.location, {**meta, "shard": spec.index})
        for spec in specs if spec.filename not in finished]
    missing = tuple(spec for spec in file_specs if spec.name not in files)
    tasks += [FileTask(ref, config, missing[i:i + FILES_PER_TASK], storage.location)
              for i in range(0, len(missing), FILES_PER_TASK)]

    def on_done(result: ShardInfo | list[FileInfo]) -> None:
        if isinstance(result, list):
            files.update((info.file, info) for info in result)
            return
        finished[result.file] = result
        if progress is not None:
            progress.advance(result.rows)

    if progress is not None:
        progress.start(len(specs), reused)
    try:
        run_tasks(build, tasks, on_done, executor, workers, address)
    finally:
        if progress is not None:
            progress.stop()

    card = DatasetCard(
        name=recipe.dirname(config, preset),
        description=recipe.description, recipe=recipe.name, recipe_ref=ref,
        recipe_version=recipe.version, preset=preset, seed=seed, config=config.to_dict(),
        features={name: to_dict(f) for name, f in features.items()},
        shards=[finished[spec.filename] for spec in specs],
        files=[files[spec.name] for spec in file_specs],
        labels=recipe.label_conventions(config),
    )
    storage.write_bytes(CROISSANT_FILE, croissant_json(card).encode())
    storage.write_bytes(CARD_FILE, card.to_json().encode())
    storage.delete(RUN_FILE)
    made = sum(isinstance(task, ShardTask) for task in tasks)
    return MakeResult(card, storage.location, made, reused, time.perf_counter() - started)
