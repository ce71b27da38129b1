"""``mvgen``: list, make, inspect, verify, preview and export datasets.

``mvgen list`` imports the recipe modules but never torch or bpy (recipes import those lazily).
``mvgen make`` checks everything (flags, sizes, output, executor) before it writes or prints anything
else, so a usage error is the first and only line on stderr. ``info``, ``preview`` and ``export``
first check the files they read against the card, and refuse a damaged dataset in one line.
"""

from __future__ import annotations

import argparse
import contextlib
import signal
import sys
from collections.abc import Iterator
from pathlib import Path

from generators import portable
from generators.cli_support import (
    HOME_ENV,
    UsageParser,
    default_dataset_dir,
    importable_working_dir,
    recipe_class,
)
from generators.errors import UsageError


def cmd_list(args: argparse.Namespace) -> int:
    from generators.datasets import RECIPES

    names = RECIPES.names()
    if not names:
        print("no recipes registered (a recipe outside mvsuite: mvgen make package.module:Class)")
    for name in names:
        cls = RECIPES.get(name)
        print(f"{name:<12} v{cls.version:<7} {cls.description}  [presets: {', '.join(cls.Config.PRESETS)}]")
    return 0


def cmd_make(args: argparse.Namespace) -> int:
    from generators.config_flags import overrides_from_args
    from generators.framework import prepare_make
    from generators.progress import ShardProgress

    # a name argparse took for the recipe but the flag pass did not resolve ("-"): resolved here
    recipe = (args.recipe_cls or recipe_class(args.recipe))()
    config = recipe.Config.preset(args.preset, **overrides_from_args(args, recipe.Config))
    out = args.out if args.out is not None else default_dataset_dir(recipe.dirname(config, args.preset))
    make = prepare_make(recipe, config, out, seed=args.seed, preset=args.preset, executor=args.executor,
                        workers=args.workers, address=args.address, overwrite=args.overwrite)
    if warning := portable.warning():
        print(f"mvgen: warning: {warning}", file=sys.stderr)
    with _terminate_as_interrupt():
        result = make.run(ShardProgress(f"mvgen {recipe.name}", quiet=args.quiet))
    for warning in result.warnings():
        print(f"mvgen: warning: {warning}", file=sys.stderr)
    if not args.quiet:
        print(result.summary())
    return 0


@contextlib.contextmanager
def _terminate_as_interrupt() -> Iterator[None]:
    """SIGTERM (a scheduler's or `kill`'s) stops a make as Ctrl-C does: workers stopped, the
    journal kept, resumable by the same command."""
    def interrupt(signum: int, frame: object) -> None:
        raise KeyboardInterrupt

    try:
        previous = signal.signal(signal.SIGTERM, interrupt)
    except ValueError:  # not the main thread: leave SIGTERM alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def cmd_info(args: argparse.Namespace) -> int:
    from generators.card import summary
    from generators.dataset import open_dataset
    from generators.preview import recipe_of
    from generators.verify import require_intact

    dataset = open_dataset(args.path)
    require_intact(dataset)
    print("\n".join([summary(dataset.card), *recipe_of(dataset).info(dataset)]))
    return 0


def cmd_verify(args: argparse.Namespace) -> int:
    from generators.verify import verify_dataset

    problems = verify_dataset(args.path)
    for line in problems:
        print(f"BAD {line}")
    if problems:
        return 1
    from generators.dataset import open_dataset

    card = open_dataset(args.path).card
    files = f" and {len(card.files)} files" if card.files else ""
    print(f"OK {len(card.shards)} shards{files}, {card.rows} samples, fingerprint {card.fingerprint}")
    return 0


def cmd_preview(args: argparse.Namespace) -> int:
    from generators.dataset import open_dataset
    from generators.media import encode_png
    from generators.preview import contact_sheet

    sheet = contact_sheet(open_dataset(args.path), n=args.n, column=args.column, split=args.split)
    _write_png(args.out, encode_png(sheet))
    print(f"wrote {args.out} ({sheet.shape[1]}x{sheet.shape[0]})")
    return 0


def cmd_assets_list(args: argparse.Namespace) -> int:
    from assets.procedural import CATEGORIES, category_spec

    for name in CATEGORIES:
        spec = category_spec(name)
        low, high = spec.size_range
        print(f"{name:<12} {low:g}-{high:g} m along {spec.size_axis}")
    return 0


def cmd_assets_preview(args: argparse.Namespace) -> int:
    from assets.procedural import CATEGORIES
    from assets.procedural.preview import contact_sheet
    from generators.media import encode_png

    if args.category not in CATEGORIES:
        raise UsageError(f"unknown category {args.category!r} (see: mvgen assets list)")
    if not 1 <= args.n <= 400:
        raise UsageError(f"--n must be between 1 and 400, got {args.n}")
    if not 16 <= args.size <= 1024:
        raise UsageError(f"--size must be between 16 and 1024 pixels, got {args.size}")
    if not 0 <= args.seed < 2**63:
        raise UsageError(f"--seed must be in [0, 2**63), got {args.seed}")
    sheet = contact_sheet(args.category, n=args.n, seed=args.seed, size=args.size)
    _write_png(args.out, encode_png(sheet))
    print(f"wrote {args.out} ({args.n} {args.category} instances)")
    return 0


def cmd_export_assets(args: argparse.Namespace) -> int:
    from generators.dataset import open_dataset
    from generators.physics.export import export_assets

    count = export_assets(open_dataset(args.path), args.out)  # from the card's config: reads no shard
    print(f"wrote {count} object files under {args.out}")
    return 0


def cmd_export_bop(args: argparse.Namespace) -> int:
    from generators.bop import export_bop
    from generators.dataset import open_dataset
    from generators.progress import ItemProgress

    dataset = open_dataset(args.path)
    total = sum(dataset.num_rows(s) for s in (args.split or dataset.splits) if s in dataset.splits)
    progress = ItemProgress("mvgen export bop", "images", quiet=args.quiet)
    progress.start(total)
    try:
        done = export_bop(dataset, args.out, args.split, progress=progress.advance)
    finally:
        progress.stop()
    if not args.quiet:
        print(f"wrote {done.images} images in {done.scenes} scenes and {done.models} models under {args.out}")
    return 0


def _write_png(path: str, data: bytes) -> None:
    target = Path(path)
    if not target.parent.is_dir():
        raise UsageError(f"cannot write {path}: no folder {target.parent}")
    tmp = target.with_name(f".tmp-{target.name}")
    try:
        tmp.write_bytes(data)
        tmp.replace(target)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise UsageError(f"cannot write {path}: {exc.strerror}") from exc


def build_parser(argv: list[str]) -> argparse.ArgumentParser:
    from generators.executor import EXECUTORS
    from generators.recipe import PRESETS

    parser = UsageParser(prog="mvgen",
                     description="Generate synthetic datasets for meta-learning in robotic vision.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=UsageParser)

    p = sub.add_parser("list", help="recipes with one-line descriptions and presets")
    p.set_defaults(func=cmd_list)

    p = sub.add_parser("make", help="generate a dataset (resumes an interrupted run)")
    p.add_argument("recipe", help="a recipe name from `mvgen list`, or package.module:Class")
    p.add_argument("--preset", default="small", choices=PRESETS, help="size preset (default: small)")
    p.add_argument("--out", help=f"dataset root (default: ${HOME_ENV}/datasets/<recipe>-<variant>-<preset>)")
    p.add_argument("--seed", type=int, default=0, help="dataset seed (default: 0)")
    p.add_argument("--workers", type=int, help="parallel shard tasks (default: all cores)")
    p.add_argument("--executor", default="local", choices=EXECUTORS, help="local process pool or Ray")
    p.add_argument("--address", help="Ray cluster address (with --executor ray)")
    p.add_argument("--overwrite", action="store_true", help="replace a dataset made with another config")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    p.set_defaults(func=cmd_make, recipe_cls=None)
    # The recipe's config fields become flags of `make`, so `mvgen make RECIPE --help` lists them.
    if len(argv) >= 2 and argv[0] == "make" and not argv[1].startswith("-"):
        from generators.config_flags import add_config_arguments

        cls = recipe_class(argv[1])
        add_config_arguments(p, cls.Config)
        p.set_defaults(recipe_cls=cls)

    p = sub.add_parser("info", help="card summary: counts per split and category, sizes, config")
    p.add_argument("path")
    p.set_defaults(func=cmd_info)

    p = sub.add_parser("verify", help="check checksums, schema and row counts (exit 1 if bad)")
    p.add_argument("path")
    p.set_defaults(func=cmd_verify)

    p = sub.add_parser("preview", help="a contact sheet of samples with their labels")
    p.add_argument("path")
    p.add_argument("--out", required=True, help="PNG file to write")
    p.add_argument("--n", type=int, default=16, help="number of samples (default: 16)")
    p.add_argument("--column", help="image column (default: the first)")
    p.add_argument("--split", help="only this split")
    p.set_defaults(func=cmd_preview)

    assets = sub.add_parser("assets", help="the procedural object library")
    asub = assets.add_subparsers(dest="assets_command", required=True, parser_class=UsageParser)
    p = asub.add_parser("list", help="categories with their real-world size ranges")
    p.set_defaults(func=cmd_assets_list)
    p = asub.add_parser("preview", help="a contact sheet of instances of one category")
    p.add_argument("--category", required=True)
    p.add_argument("--n", type=int, default=16, help="instances 0..n-1 (default: 16)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--size", type=int, default=128, help="tile size in pixels (default: 128)")
    p.add_argument("--out", required=True, help="PNG file to write")
    p.set_defaults(func=cmd_assets_preview)

    export = sub.add_parser("export", help="write a dataset out as files for other tools")
    esub = export.add_subparsers(dest="export_command", required=True, parser_class=UsageParser)
    p = esub.add_parser("assets", help="the URDF (letters) or MJCF (bottles) file of every object")
    p.add_argument("path", help="a letters or bottles dataset")
    p.add_argument("--out", required=True, help="folder to create: <split>/<category>/<file>")
    p.set_defaults(func=cmd_export_assets)
    p = esub.add_parser("bop", help="an mcms dataset in the BOP layout (bop_toolkit), poses in mm")
    p.add_argument("path", help="an mcms dataset")
    p.add_argument("--out", required=True, help="folder to create (its name is the BOP dataset name)")
    p.add_argument("--split", action="append", help="only this split (repeatable; default: all)")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    p.set_defaults(func=cmd_export_bop)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    importable_working_dir()
    try:
        args = build_parser(argv).parse_args(argv)
        return args.func(args)
    except UsageError as exc:
        print(f"mvgen: error: {exc}", file=sys.stderr)
        return 2
    except ValueError as exc:
        from assets.procedural.errors import AssetError

        if not isinstance(exc, AssetError):
            raise
        print(f"mvgen: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("mvgen: interrupted; rerun the same command to resume", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
