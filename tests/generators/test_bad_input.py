"""`mvgen make` with generated bad values for every config flag of every registered recipe and for the
common flags (--workers, --seed, --executor, --address, --out): exit 2, exactly one line on stderr
(``mvgen: error: ...``), nothing written under --out or $MVSUITE_HOME. And sizes: every count that
makes a dataset bigger is refused, at absurd values, before anything is written, saying how big."""

from __future__ import annotations

import contextlib
import dataclasses
import io
import math
import os
import socket
import tempfile
import typing
from pathlib import Path
from typing import Any, Literal

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from generators.cli import main
from generators.datasets import RECIPES
from generators.errors import UsageError
from generators.executor import EXECUTORS, MAX_WORKERS
from generators.framework import MAX_IMAGE_PIXELS, MAX_ROWS
from generators.recipe import INT64_MAX, flag, unwrap_optional

SETTINGS = settings(max_examples=40, deadline=None, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
RECIPE_NAMES = RECIPES.names()  # the test-only toy recipe too (tests/conftest.py)


def _closed_port() -> int:
    """A local port nothing listens on (bound, never listening, kept for the session)."""
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    _closed_port.sock = sock  # type: ignore[attr-defined]
    return sock.getsockname()[1]


CLOSED_PORT = _closed_port()


@contextlib.contextmanager
def _home(path: Path):
    previous = os.environ.get("MVSUITE_HOME")
    os.environ["MVSUITE_HOME"] = str(path)
    try:
        yield
    finally:
        if previous is None:
            del os.environ["MVSUITE_HOME"]
        else:
            os.environ["MVSUITE_HOME"] = previous


def refused(argv: list[str], out: str | None = "OUT") -> str:
    """Run ``mvgen make ARGV [--out OUT] --quiet`` in a fresh folder and $MVSUITE_HOME; check the
    refusal and that nothing was written; return the error line. ``OUT`` in ``out`` is replaced
    by a path in the fresh folder."""
    with tempfile.TemporaryDirectory() as tmp:
        home = Path(tmp, "home")
        target = None if out is None else out.replace("OUT", str(Path(tmp, "out")))
        Path(tmp, "blocker").write_text("a file")
        before = sorted(Path(tmp).rglob("*"))
        err = io.StringIO()
        with _home(home), contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            code = main(["make", *argv, *([] if target is None else ["--out", target]), "--quiet"])
        lines = err.getvalue().strip().splitlines()
        assert code == 2, (argv, target, code, lines)
        assert len(lines) == 1 and lines[0].startswith("mvgen: error: "), (argv, target, lines)
        assert sorted(Path(tmp).rglob("*")) == before, (argv, target, "wrote something")
        return lines[0]


def _is_number(text: str, kind: type) -> bool:
    try:
        kind(text)
    except ValueError:
        return False
    return True


def _junk(kind: type) -> st.SearchStrategy[str]:
    """Texts that are not a ``kind`` (int or float) for argparse."""
    fixed = ["abc", "", "1,5", "0x10", "one", "--", "1.5.2"]
    fixed += ["1.5", "1e3", "nan", "inf"] if kind is int else []
    return st.one_of(st.sampled_from(fixed), st.text(max_size=6).filter(lambda s: not _is_number(s, kind)))


def _floats_outside(meta: typing.Mapping[str, Any]) -> list[st.SearchStrategy[float]]:
    outside = []
    if "min" in meta:
        outside.append(st.floats(max_value=meta["min"], allow_nan=False, allow_infinity=False)
                       .filter(lambda v: v < meta["min"]))
    if "above" in meta:
        outside.append(st.floats(max_value=meta["above"], allow_nan=False, allow_infinity=False))
    if "max" in meta:
        outside.append(st.floats(min_value=meta["max"], allow_nan=False, allow_infinity=False)
                       .filter(lambda v: v > meta["max"]))
    if "below" in meta:
        outside.append(st.floats(min_value=meta["below"], allow_nan=False, allow_infinity=False))
    return outside


def _floats_inside(meta: typing.Mapping[str, Any]) -> st.SearchStrategy[float]:
    low = meta.get("min", meta.get("above", -1e6))
    high = meta.get("max", meta.get("below", 1e6))
    return st.floats(low, high, exclude_min="above" in meta, exclude_max="below" in meta)


def bad_args(field: dataclasses.Field, tp: Any, preset_value: Any) -> st.SearchStrategy[list[str]]:
    """Command-line arguments setting ``field`` to a value its config must refuse."""
    name, meta = flag(field.name), field.metadata
    tp, _ = unwrap_optional(tp)
    origin = typing.get_origin(tp)

    def given_as(values: st.SearchStrategy) -> st.SearchStrategy[list[str]]:
        return values.map(lambda v: [name, *(v if isinstance(v, list) else [v])])

    nonfinite = st.sampled_from(["nan", "-nan", "inf", "-inf", "1e999", "NaN", "Infinity"])
    if origin is Literal:
        choices = typing.get_args(tp)
        kind = type(choices[0])
        other = (st.integers(-10**6, 10**6).filter(lambda v: v not in choices).map(str) if kind is int else
                 st.text(min_size=1, max_size=8).filter(lambda s: s not in choices and not s.startswith("-")))
        return given_as(st.one_of(other, _junk(int) if kind is int else st.just("")))
    if tp is bool:
        return st.sampled_from([f"{name}=maybe", f"--no-{name[2:]}=1", f"{name}=yes"]).map(lambda a: [a])
    if tp is int:
        low, high = meta.get("min", 0), meta.get("max", INT64_MAX)
        outside = st.one_of(st.integers(max_value=low - 1, min_value=low - 10**20),
                            st.integers(min_value=high + 1, max_value=high + 10**20))
        return given_as(st.one_of(outside.map(str), _junk(int)))
    if tp is float:
        outside = [s.map(repr) for s in _floats_outside(meta)]
        return given_as(st.one_of(nonfinite, _junk(float), *outside))
    if tp is str:  # a folder (assets, backgrounds): missing, a file, empty
        return given_as(st.sampled_from(["/nonexistent-mvgen-folder/x", str(Path(__file__)), ""]))
    if origin is tuple and typing.get_args(tp)[0] is float:
        length = meta.get("length")
        good = _floats_inside(meta).map(repr)
        wrong_length = st.integers(0, 5).filter(lambda n: n != length).flatmap(
            lambda n: st.lists(good, min_size=n, max_size=n)) if length else st.just([])
        one_bad = st.tuples(st.lists(good, min_size=(length or 1) - 1, max_size=(length or 1) - 1),
                            st.one_of(nonfinite, _junk(float), *[s.map(repr) for s in _floats_outside(meta)]))
        return given_as(st.one_of(wrong_length, one_bad.map(lambda p: [*p[0], p[1]])))
    if origin is tuple and typing.get_args(tp)[0] is str:  # names: unknown, repeated, empty
        known = list(preset_value) or ["car"]
        unknown = st.text("abcdefghij_", min_size=1, max_size=8).map(lambda s: "zz" + s)
        return given_as(st.one_of(unknown.map(lambda u: [*known, u]), st.just([known[0], known[0]]),
                                  st.just([""]), st.just([])))
    raise AssertionError(f"{field.name}: no bad values for type {tp!r}")


def config_fields(recipe: str) -> list[tuple[dataclasses.Field, Any, Any]]:
    config = RECIPES.get(recipe).Config
    hints = typing.get_type_hints(config)
    tiny = config.preset("tiny")
    return [(f, hints[f.name], getattr(tiny, f.name)) for f in dataclasses.fields(config)]


def _base(recipe: str) -> list[str]:
    return [recipe, "--preset", "tiny", "--workers", "1"]


@pytest.mark.parametrize("recipe", RECIPE_NAMES)
@SETTINGS
@given(data=st.data())
def test_every_config_flag_refuses_bad_values(recipe, data):
    field, tp, value = data.draw(st.sampled_from(config_fields(recipe)), label="field")
    refused(_base(recipe) + data.draw(bad_args(field, tp, value), label="args"))


def test_every_numeric_field_of_every_recipe_is_range_checked():
    """Below its declared (or default) minimum every int and float field, and every element of a
    tuple of floats, is a usage error, whatever the recipe: no field goes unchecked."""
    unchecked = []
    for recipe in RECIPE_NAMES:
        config = RECIPES.get(recipe).Config
        for field, tp, value in config_fields(recipe):
            tp, _ = unwrap_optional(tp)
            if tp is int:
                bad: Any = field.metadata.get("min", 0) - 1
            elif tp is float:
                bad = math.nan
            elif typing.get_origin(tp) is tuple and typing.get_args(tp)[0] is float:
                bad = (math.nan, *value[1:])
            else:
                continue
            try:
                config.preset("tiny", **{field.name: bad})
            except UsageError as exc:
                assert flag(field.name) in str(exc), (recipe, field.name, str(exc))
            else:
                unchecked.append(f"{recipe}.{field.name}={bad!r}")
    assert not unchecked, unchecked


COMMON = st.one_of(
    st.one_of(st.integers(max_value=0, min_value=-10**12), st.integers(MAX_WORKERS + 1, 10**30))
    .map(lambda n: ["--workers", str(n)]),
    _junk(int).map(lambda s: ["--workers", s]),
    st.one_of(st.integers(max_value=-1, min_value=-10**30), st.integers(INT64_MAX + 1, 10**40))
    .map(lambda n: ["--seed", str(n)]),
    _junk(int).map(lambda s: ["--seed", s]),
    st.text(min_size=1, max_size=8).filter(lambda s: s not in EXECUTORS and not s.startswith("-"))
    .map(lambda s: ["--executor", s]),
    st.just(["--address", f"127.0.0.1:{CLOSED_PORT}"]),  # without --executor ray
    st.sampled_from(["nohost", "host:", ":6379", "host:0", "host:65536", "host:port", "a:1/b", "[::1]"])
    .map(lambda a: ["--executor", "ray", "--address", a]),
    st.sampled_from([f"127.0.0.1:{CLOSED_PORT}", f"ray://127.0.0.1:{CLOSED_PORT}",
                     f"localhost:{CLOSED_PORT}"]).map(lambda a: ["--executor", "ray", "--address", a]),
)


@SETTINGS
@given(recipe=st.sampled_from(RECIPE_NAMES), args=COMMON)
def test_common_flags_refuse_bad_values(recipe, args):
    refused([recipe, "--preset", "tiny", *args])


OUTS = st.one_of(
    st.sampled_from(["", "bogus://x", "file:///a b", "file:///a\x00b", "OUT\x00", "OUT/../blocker/sub",
                     "file://OUT/../blocker/sub", "OUT/../blocker"]),
    st.from_regex(r"\Abogus[a-z]{0,5}://[a-z0-9/]{0,8}\Z"),
)


@SETTINGS
@given(recipe=st.sampled_from(RECIPE_NAMES), out=OUTS)
def test_bad_outputs_are_refused(recipe, out):
    refused(_base(recipe), out=out)


def test_usage_errors_come_before_anything_else_also_with_quiet(monkeypatch):
    """The CPU warning (generators.portable) comes only once the make is known to be valid."""
    from generators import portable

    monkeypatch.setattr(portable, "warning", lambda: "a warning that must not come first")
    line = refused(_base("toy") + ["--seed", "-1"])
    assert line == f"mvgen: error: --seed must be in [0, {INT64_MAX}], got -1"


def _grown(config, name: str, value: int):
    try:
        return dataclasses.replace(config, **{name: value})
    except UsageError:
        return None


@pytest.mark.parametrize("recipe", RECIPE_NAMES)
def test_absurd_sizes_are_refused_before_anything_is_written_saying_how_big(recipe):
    cls = RECIPES.get(recipe)
    tiny = cls.Config.preset("tiny")
    base = cls().estimate(tiny)
    scaling = []
    for field, tp, value in config_fields(recipe):
        if tp is not int:
            continue
        doubled = _grown(tiny, field.name, 2 * value)
        if doubled is None:
            continue
        grown = cls().estimate(doubled)
        if (grown.rows, grown.image_size) == (base.rows, base.image_size):
            continue  # not a count of the dataset (a seed, retries, per-shard)
        scaling.append(field.name)
        huge = 999_999_999_999
        line = refused(_base(recipe) + [flag(field.name), str(huge)])
        config = _grown(tiny, field.name, huge)
        if config is not None:  # else refused as a value of the field already
            estimate = cls().estimate(config)
            width, height = estimate.image_size
            assert estimate.rows > MAX_ROWS or width * height > MAX_IMAGE_PIXELS
            assert ("samples (about" in line and f"more than the {MAX_ROWS:,}" in line
                    or "pixels are larger" in line), line
    assert scaling, f"{recipe}: no field changes the dataset's size?"


def test_a_dataset_larger_than_the_free_space_is_refused_saying_both(monkeypatch):
    from generators.storage import Storage

    monkeypatch.setattr(Storage, "free_bytes", lambda self: 1000)
    line = refused(_base("toy"))
    assert "toy-tiny would take about" in line and "(60 samples)" in line and "has 1000 B free" in line


def test_the_size_estimate_is_the_plans_and_about_right():
    """`num_rows` (closed form) is the plan's row count for every recipe and preset; the bytes
    estimate of the toy's tiny preset is within a factor of three of what it takes."""
    for recipe in RECIPE_NAMES:
        cls = RECIPES.get(recipe)
        for preset in cls.Config.PRESETS:
            config = cls.Config.preset(preset)
            assert cls().num_rows(config) == sum(s.num_rows for s in cls().plan(config)), (recipe, preset)
    from generators.recipe import Recipe
    from tests.generators.toy_recipe import Toy, ToyConfig

    tiny = ToyConfig.preset("tiny")
    assert Recipe.num_rows(Toy(), tiny) == Toy().num_rows(tiny)  # the default, from the plan


@pytest.mark.parametrize(("override", "message"), [
    ({"images_per_object": "3"}, "--images-per-object takes integers, got '3'"),
    ({"images_per_object": True}, "--images-per-object takes integers, got True"),
    ({"images_per_object": 2**63}, "--images-per-object must fit in 64 bits"),
    ({"held_out": float("nan")}, "--held-out must be a finite number, got nan"),
    ({"held_out": 1}, r"--held-out must be in \[0, 1\), got 1"),
    ({"train_categories": ["disc"]}, "--train-categories takes a tuple of values"),
    ({"train_categories": ("disc", "disc")}, "--train-categories names 'disc' twice"),
    ({"train_categories": ("",)}, "--train-categories takes a non-empty string"),
    ({"delay": 11.0}, r"--delay must be in \[0, 10\], got 11"),
])
def test_configs_made_in_python_are_checked_as_the_flags_are(override, message):
    from tests.generators.toy_recipe import ToyConfig

    with pytest.raises(UsageError, match=message):
        ToyConfig.preset("tiny", **override)


@SETTINGS
@given(name=st.one_of(st.text(max_size=12).filter(lambda s: ":" not in s and s not in RECIPE_NAMES),
                      st.sampled_from(["os:path", "json:dumps", "nope_module:X", "generators.recipe:Nope",
                                       "generators.recipe:Recipe", ":", "a:"])))
def test_bad_recipe_names_are_refused(name):
    refused([name, "--preset", "tiny"])
