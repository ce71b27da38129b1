"""Making a dataset: check, plan, seed, build shards on an executor, resume, and write the card.

A make has two steps. `prepare_make` finds every mistake in its arguments (seed, executor, Ray
address, output location, the dataset's size against the free space, what the folder holds) and
writes nothing; `Make.run` claims the folder and makes the dataset. `make_dataset` does both.

A shard is a pure function of (recipe version, config, seed, shard index). Each one is written
atomically, and as each task finishes the make records what it wrote (path, sha256, rows) in its
journal (`JOURNAL_DIR`: one small record per task, each written atomically). A rerun with the same
arguments keeps a file only if its sha256 is the one recorded when it was finished (in the journal,
or in the card of a finished make of the same arguments), remakes every other, and ends with exactly
the files an uninterrupted run makes: a file damaged after an interruption is remade, not adopted.
The files a recipe puts beside its shards (`Recipe.files`, under ``assets/``) are made on the same
executor, a few per task, and resumed the same way. The card and Croissant metadata are written
last; then the run file and the journal are removed.

``overwrite`` replaces a dataset made with other arguments by removing only what is known to be
its own: the files its card lists, the files its unfinished make planned (its run file) or
recorded (its journal), files named as shards under ``data/``, its card, run file, journal and
temporaries. Anything else stays, and `MakeResult.foreign` names it.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import re
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

from generators.card import CARD_FILE, CROISSANT_FILE, DatasetCard, FileInfo, human_bytes
from generators.croissant import croissant_json
from generators.errors import UsageError
from generators.executor import check_executor, probe_ray, run_tasks
from generators.features import Feature, to_dict
from generators.recipe import (
    INT64_MAX,
    FileSpec,
    Recipe,
    RecipeConfig,
    ShardSpec,
    SizeEstimate,
    flag,
    number_shards,
    shard_rng,
)
from generators.registry import reference_of, resolve
from generators.shards import ShardInfo, file_sha256, write_shard
from generators.storage import TMP_PREFIX, Storage

RUN_FILE = ".mvgen-run.json"  # present while a make is unfinished: its identity and planned files
JOURNAL_DIR = ".mvgen-journal"  # present while a make is unfinished: what each finished task wrote
FILES_DIR = "assets"  # where the files beside the shards live
FILES_PER_TASK = 16
# Bounds on one dataset, beyond which its plan alone would take minutes and gigabytes: samples (23
# times the largest paper preset, Distractor's 432,000) and shard files.
MAX_ROWS = 10_000_000
MAX_SHARDS = 100_000
MAX_IMAGE_SIDE = 4096
MAX_IMAGE_PIXELS = MAX_IMAGE_SIDE**2  # per image; the paper presets' largest is 640 x 480
_IDENTITY_KEYS = ("recipe", "recipe_version", "config", "seed")
_OURS = {"data", FILES_DIR, CARD_FILE, CROISSANT_FILE, RUN_FILE, JOURNAL_DIR}
_SPLIT_NAME = re.compile(r"^[a-z][a-z0-9_]*$")
_SHARD_NAME = re.compile(r"^data/[a-z][a-z0-9_]*-\d{5}-of-\d{5}\.parquet$")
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
    foreign: tuple[str, ...] = ()  # what the folder holds that mvgen did not make (kept)

    def summary(self) -> str:
        rows_made = self.card.rows
        rate = rows_made / self.seconds if self.seconds > 0 else 0.0
        return (f"{self.card.name}: {len(self.card.shards)} shards ({self.made} made, "
                f"{self.reused} verified and kept), {rows_made} samples in {self.seconds:.1f} s "
                f"({rate:.1f} samples/s) -> {self.location}  fingerprint {self.card.fingerprint[:12]}")

    def warnings(self) -> list[str]:
        if not self.foreign:
            return []
        more = len(self.foreign) - 3
        names = ", ".join(self.foreign[:3]) + (f" and {more} more" if more > 0 else "")
        return [f"{self.location} also holds {len(self.foreign)} file(s) mvgen did not make, left as "
                f"they were: {names} (mvgen verify lists those under data/ and {FILES_DIR}/)"]


def identity(recipe: Recipe, config: RecipeConfig, seed: int) -> dict[str, Any]:
    return {"recipe": recipe.name, "recipe_version": recipe.version,
            "config": config.to_dict(), "seed": seed}


def _digest(data: dict[str, Any]) -> str:
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


def _differences(old: dict[str, Any], new: dict[str, Any]) -> list[str]:
    diff = [k for k in ("recipe", "recipe_version", "seed") if old.get(k) != new.get(k)]
    old_config = old["config"] if isinstance(old.get("config"), dict) else {}
    keys = sorted(set(old_config) | set(new["config"]))
    return diff + [k for k in keys if old_config.get(k) != new["config"].get(k)]


def _ours(name: str) -> bool:
    """Whether ``name`` is a path a make writes (and so one a card or journal may name)."""
    return bool(_SHARD_NAME.match(name) or _FILE_NAME.match(name))


@dataclass(frozen=True)
class Previous:
    """What an output folder holds of an earlier make, read before anything is written."""

    identity: dict[str, Any] | None = None  # of the dataset there; None: no dataset
    card: DatasetCard | None = None  # its card, if it is finished and the card reads
    planned: tuple[str, ...] = ()  # what its unfinished make planned (its run file)
    unreadable: str | None = None  # why its run file, or its card, does not read


def _read_json(storage: Storage, name: str) -> dict[str, Any]:
    data = json.loads(storage.read_bytes(name))
    if not isinstance(data, dict) or not all(k in data for k in _IDENTITY_KEYS):
        raise ValueError("not an mvgen record")
    return data


def read_previous(storage: Storage) -> Previous:
    run: dict[str, Any] | None = None
    if storage.exists(RUN_FILE):
        try:
            run = _read_json(storage, RUN_FILE)
        except (OSError, ValueError) as exc:
            return Previous(unreadable=f"{RUN_FILE} does not read ({exc})")
    card = problem = None
    if storage.exists(CARD_FILE):
        try:
            card = DatasetCard.from_json(storage.read_bytes(CARD_FILE).decode())
        except (OSError, ValueError, KeyError, TypeError, AttributeError) as exc:
            problem = f"{CARD_FILE} does not read ({exc})"
    if run is not None:
        planned = run.get("planned", [])
        planned = tuple(n for n in planned if isinstance(n, str)) if isinstance(planned, list) else ()
        return Previous({k: run[k] for k in _IDENTITY_KEYS}, card, planned)
    if card is not None:
        return Previous({"recipe": card.recipe, "recipe_version": card.recipe_version,
                         "config": card.config, "seed": card.seed}, card)
    return Previous(unreadable=problem)


def _journal(storage: Storage) -> list[dict[str, Any]]:
    """The records of the journal that read (one whose write was cut off was never renamed)."""
    records = []
    for name in storage.listdir(JOURNAL_DIR):
        if name.startswith(TMP_PREFIX) or not name.endswith(".json"):
            continue
        try:
            record = json.loads(storage.read_bytes(f"{JOURNAL_DIR}/{name}"))
        except (OSError, ValueError):
            continue
        if isinstance(record, dict):
            records.append(record)
    return records


def _record(storage: Storage, digest: str, shards: list[ShardInfo] = (), files: list[FileInfo] = ()) -> None:
    """Journal what one task wrote, atomically, before the make counts it as done."""
    first = (shards or files)[0].file
    data = {"identity": digest, "shards": [s.to_dict() for s in shards],
            "files": [f.to_dict() for f in files]}
    storage.makedirs(JOURNAL_DIR)  # also after a concurrent make of the same dataset removed it
    storage.write_bytes(f"{JOURNAL_DIR}/{hashlib.sha256(first.encode()).hexdigest()[:20]}.json",
                        json.dumps(data, sort_keys=True).encode())


def _recorded(storage: Storage, previous: Previous, ident: dict[str, Any]) -> dict[str, ShardInfo | FileInfo]:
    """What was recorded of each file of this make when it was finished: the card of a finished
    make of the same arguments, and the journal of an interrupted one."""
    known: dict[str, ShardInfo | FileInfo] = {}
    card = previous.card
    if card is not None and (card.recipe, card.recipe_version, card.config, card.seed) == tuple(
            ident[k] for k in _IDENTITY_KEYS):
        known.update((s.file, s) for s in [*card.shards, *card.files])
    digest = _digest(ident)
    for record in _journal(storage):
        if record.get("identity") != digest:
            continue
        try:
            known.update((s["file"], ShardInfo.from_dict(s)) for s in record.get("shards", []))
            known.update((f["file"], FileInfo.from_dict(f)) for f in record.get("files", []))
        except (TypeError, KeyError, AttributeError):
            continue
    return known


def _owned(storage: Storage, previous: Previous) -> set[str]:
    """The files an earlier make is known to have written or planned (see the module docstring)."""
    names = set(previous.planned)
    if previous.card is not None:
        names |= {s.file for s in [*previous.card.shards, *previous.card.files]}
    for record in _journal(storage):
        for entry in [*record.get("shards", []), *record.get("files", [])]:
            if isinstance(entry, dict) and isinstance(entry.get("file"), str):
                names.add(entry["file"])
    names |= set(storage.walk("data")[0])
    return {n for n in names if _ours(n)}


def _remove(storage: Storage, names: set[str]) -> None:
    """Delete ``names``, the make's own bookkeeping and temporaries, and the folders under data/
    and assets/ this leaves empty."""
    for name in sorted(names) + [CARD_FILE, CROISSANT_FILE, JOURNAL_DIR, RUN_FILE]:
        storage.delete(name)
    storage.remove_temporaries("")
    for top in ("data", FILES_DIR):
        files, folders = storage.walk(top)
        for name in files:
            if name.rpartition("/")[2].startswith(TMP_PREFIX):
                storage.delete(name)
        for folder in sorted(folders, key=lambda f: -f.count("/")) + [top]:
            if storage.exists(folder) and not storage.listdir(folder):
                storage.delete(folder)


def _foreign(storage: Storage, planned: set[str]) -> list[str]:
    """What the folder holds besides a make's files: names at its top other than mvgen's, and
    files under data/ and assets/ other than ``planned`` (and temporaries)."""
    top = [n for n in storage.listdir("") if n not in _OURS and not n.startswith(TMP_PREFIX)]
    inner = [name for folder in ("data", FILES_DIR) for name in storage.walk(folder)[0]
             if name not in planned and not name.rpartition("/")[2].startswith(TMP_PREFIX)]
    return sorted(top + inner)


def check_seed(seed: int) -> None:
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= INT64_MAX:
        raise UsageError(f"--seed must be in [0, {INT64_MAX}], got {seed}")


def check_size(name: str, estimate: SizeEstimate) -> None:
    """Refuse a dataset too big to make at all: images over `MAX_IMAGE_PIXELS`, more than
    `MAX_ROWS` samples, or none."""
    width, height = estimate.image_size
    if width * height > MAX_IMAGE_PIXELS:
        raise UsageError(f"{name}: images of {width}x{height} pixels are larger than the "
                         f"{MAX_IMAGE_PIXELS:,} pixels ({MAX_IMAGE_SIDE}x{MAX_IMAGE_SIDE}) mvgen makes")
    if estimate.rows == 0:
        raise UsageError(f"{name}: this config plans no samples")
    if estimate.rows > MAX_ROWS:
        raise UsageError(f"{name} would hold {estimate.rows:,} samples (about "
                         f"{human_bytes(estimate.bytes)}), more than the {MAX_ROWS:,} of one mvgen dataset")


def check_space(name: str, estimate: SizeEstimate, storage: Storage, reusable: int) -> None:
    """Refuse a dataset that would not fit in the free space of local storage (plus ``reusable``,
    the bytes of an earlier make there that this one keeps or replaces)."""
    free = storage.free_bytes()
    if free is not None and estimate.bytes > free + reusable:
        held = f" (and {human_bytes(reusable)} in the dataset there)" if reusable else ""
        raise UsageError(f"{name} would take about {human_bytes(estimate.bytes)} ({estimate.rows:,} "
                         f"samples), and {storage.location} has {human_bytes(free)} free{held}")


def _plan(recipe: Recipe, config: RecipeConfig, rows: int) -> list[ShardSpec]:
    specs = number_shards(recipe.plan(config))
    for spec in specs:
        if not _SPLIT_NAME.match(spec.split):
            raise ValueError(f"{recipe.name}: bad split name {spec.split!r}")
    if sum(spec.num_rows for spec in specs) != rows:
        raise ValueError(f"{recipe.name}: num_rows says {rows}, the plan holds "
                         f"{sum(spec.num_rows for spec in specs)}")
    if len(specs) > MAX_SHARDS:
        per_shard = [flag(f.name) for f in dataclasses.fields(config) if f.name.endswith("_per_shard")]
        hint = f"; raise {per_shard[0]}" if per_shard else ""
        raise UsageError(f"{recipe.name}: this config plans {len(specs):,} shards, more than the "
                         f"{MAX_SHARDS:,} of one mvgen dataset{hint}")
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


def _inspect(storage: Storage, ident: dict[str, Any], overwrite: bool) -> tuple[Previous, int]:
    """What the folder holds (read only): the earlier make, and the bytes of its files. Refuses a
    folder holding something else, unless ``overwrite``."""
    if not storage.exists(""):
        return Previous(), 0
    previous = read_previous(storage)
    if previous.unreadable and not overwrite:
        raise UsageError(f"{storage.location}: {previous.unreadable}; pass --overwrite to replace the "
                         "dataset there, or choose another --out")
    if previous.identity is None and previous.unreadable is None:
        foreign = _foreign(storage, set())
        if foreign and not overwrite:
            raise UsageError(f"{storage.location} is not empty and holds no mvgen dataset "
                             f"({foreign[0]}); choose an empty --out")
    elif previous.identity is not None and previous.identity != ident and not overwrite:
        raise UsageError(f"{storage.location} holds a dataset made with a different config "
                         f"(differs in: {', '.join(_differences(previous.identity, ident))}); "
                         "pass --overwrite or choose another --out")
    mvgen = previous.identity is not None or previous.unreadable is not None
    reusable = storage.bytes_under("data") + storage.bytes_under(FILES_DIR) if mvgen else 0
    return previous, reusable


@dataclass
class Make:
    """A make that passed every check and has written nothing yet (`prepare_make`)."""

    recipe: Recipe
    config: RecipeConfig
    storage: Storage
    seed: int
    preset: str | None
    executor: str
    workers: int | None
    address: str | None
    ident: dict[str, Any]
    features: dict[str, Feature]
    specs: list[ShardSpec]
    file_specs: list[FileSpec]
    previous: Previous
    existed: Path | None  # the nearest folder at or above the root that existed (local storage)
    foreign: tuple[str, ...] = ()

    @property
    def planned(self) -> set[str]:
        """Every file this make may write beside its bookkeeping: its shards and files."""
        return {spec.filename for spec in self.specs} | {spec.name for spec in self.file_specs}

    def _claim(self) -> None:
        """Replace another dataset if there is one (`prepare_make` refused it without overwrite)
        and mark the folder as being made: its identity and every file this make may write."""
        storage, previous = self.storage, self.previous
        storage.check_writable()
        if previous.unreadable is not None or (previous.identity not in (None, self.ident)):
            _remove(storage, _owned(storage, previous))
        run = {**self.ident, "planned": sorted(self.planned)}
        storage.write_bytes(RUN_FILE, (json.dumps(run, indent=2) + "\n").encode())
        self.foreign = tuple(_foreign(storage, self.planned))

    def _kept(self, known: dict[str, ShardInfo | FileInfo], name: str, kind: type) -> bool:
        """Whether file ``name`` is what was recorded when it was finished; if not, it is deleted."""
        info = known.get(name)
        if not self.storage.exists(name):
            return False
        if (isinstance(info, kind) and self.storage.size(name) == info.bytes
                and file_sha256(self.storage, name) == info.sha256):
            return True
        self.storage.delete(name)
        return False

    def _abandon(self) -> None:
        """After a usage error that a recipe found while making (e.g. objects that cannot be
        placed), remove what this unfinished make wrote: rerunning it would fail the same way."""
        finished_before = self.previous.card is not None and self.previous.identity == self.ident
        if finished_before:
            return
        _remove(self.storage, self.planned)
        if self.existed is not None:
            self.storage.remove_empty_folders(self.existed)
        elif not self.storage.listdir(""):
            self.storage.delete("")

    def run(self, progress: Progress | None = None) -> MakeResult:
        started = time.perf_counter()
        storage, recipe, config = self.storage, self.recipe, self.config
        self._claim()
        planned = {spec.filename: (spec.split, spec.num_rows) for spec in self.specs}
        known = {name: info for name, info in _recorded(storage, self.previous, self.ident).items()
                 if not isinstance(info, ShardInfo) or planned.get(name) == (info.split, info.rows)}
        storage.makedirs("data")
        folders = sorted({spec.name.rpartition("/")[0] for spec in self.file_specs})
        for folder in ["data", JOURNAL_DIR, *folders]:
            if storage.exists(folder):
                storage.remove_temporaries(folder)

        meta = {"identity": _digest(self.ident)}
        finished = {spec.filename: known[spec.filename] for spec in self.specs
                    if self._kept(known, spec.filename, ShardInfo)}
        files = {spec.name: known[spec.name] for spec in self.file_specs
                 if self._kept(known, spec.name, FileInfo)}
        reused = len(finished)
        ref = reference_of(type(recipe))
        tasks: list[ShardTask | FileTask] = [
            ShardTask(ref, config, self.seed, spec, storage.location, {**meta, "shard": spec.index})
            for spec in self.specs if spec.filename not in finished]
        missing = tuple(spec for spec in self.file_specs if spec.name not in files)
        tasks += [FileTask(ref, config, missing[i:i + FILES_PER_TASK], storage.location)
                  for i in range(0, len(missing), FILES_PER_TASK)]

        def on_done(result: ShardInfo | list[FileInfo]) -> None:
            if isinstance(result, list):
                _record(storage, meta["identity"], files=result)
                files.update((info.file, info) for info in result)
                return
            _record(storage, meta["identity"], shards=[result])
            finished[result.file] = result
            if progress is not None:
                progress.advance(result.rows)

        if progress is not None:
            progress.start(len(self.specs), reused)
        try:
            run_tasks(build, tasks, on_done, self.executor, self.workers, self.address)
        except UsageError:
            self._abandon()
            raise
        finally:
            if progress is not None:
                progress.stop()

        card = DatasetCard(
            name=recipe.dirname(config, self.preset),
            description=recipe.description, recipe=recipe.name, recipe_ref=ref,
            recipe_version=recipe.version, preset=self.preset, seed=self.seed, config=config.to_dict(),
            features={name: to_dict(f) for name, f in self.features.items()},
            shards=[finished[spec.filename] for spec in self.specs],
            files=[files[spec.name] for spec in self.file_specs],
            labels=recipe.label_conventions(config),
        )
        storage.write_bytes(CROISSANT_FILE, croissant_json(card).encode())
        storage.write_bytes(CARD_FILE, card.to_json().encode())
        storage.delete(JOURNAL_DIR)
        storage.delete(RUN_FILE)
        made = sum(isinstance(task, ShardTask) for task in tasks)
        return MakeResult(card, storage.location, made, reused, time.perf_counter() - started, self.foreign)


def prepare_make(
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
) -> Make:
    """Every check of a make, in the order a user would fix them, before anything is written."""
    check_seed(seed)
    check_executor(executor, workers, address)
    storage = Storage(out)
    storage.check_can_write()
    name = recipe.dirname(config, preset)
    estimate = recipe.estimate(config)
    check_size(name, estimate)
    ident = identity(recipe, config, seed)
    specs = _plan(recipe, config, estimate.rows)
    file_specs = _file_specs(recipe, config)
    try:
        previous, reusable = _inspect(storage, ident, overwrite)
    except OSError as exc:
        raise UsageError(f"cannot read {storage.location!r}: {exc}") from exc
    check_space(name, estimate, storage, reusable)
    if executor == "ray":
        probe_ray(address)
    existed = storage.nearest_existing() if storage.local else None
    return Make(recipe, config, storage, seed, preset, executor, workers, address, ident,
                recipe.features(config), specs, file_specs, previous, existed)


def make_dataset(recipe: Recipe, config: RecipeConfig, out: str, *, progress: Progress | None = None,
                 **options: Any) -> MakeResult:
    """`prepare_make` (``options``: its seed, preset, executor, workers, address, overwrite), then
    `Make.run`."""
    return prepare_make(recipe, config, out, **options).run(progress)
