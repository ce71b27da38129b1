"""`mvbench run` with generated bad values for every flag and every hyperparameter of every
registered method: exit 2, one line on stderr, nothing written under --out or $MVSUITE_HOME."""

from __future__ import annotations

import contextlib
import io
import json
import os
import tempfile
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from benchmarks.cli import main
from benchmarks.registry import DATASETS, METHODS, methods_for
from generators.registry import resolve

SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _refused(argv: list[str]) -> None:
    """Run ``mvbench run ARGV --quiet`` in a fresh home and out folder and check the refusal."""
    with tempfile.TemporaryDirectory() as tmp:
        home, out = Path(tmp, "home"), Path(tmp, "out")
        previous = os.environ.get("MVSUITE_HOME")
        os.environ["MVSUITE_HOME"] = str(home)
        err = io.StringIO()
        try:
            with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
                code = main(["run", *argv, "--out", str(out), "--quiet"])
        finally:
            if previous is None:
                del os.environ["MVSUITE_HOME"]
            else:
                os.environ["MVSUITE_HOME"] = previous
        lines = err.getvalue().strip().splitlines()
        assert code == 2, (argv, code, lines)
        assert len(lines) == 1 and lines[0].startswith("mvbench: error: "), (argv, lines)
        assert not out.exists() and not home.exists(), argv


def _dataset_of(method: str) -> str:
    return next(d for d in ("toy", *DATASETS.names()) if method in methods_for(d))


def _bad_values(default, rule) -> st.SearchStrategy:
    """JSON texts of values ``default``'s hyperparameter does not take."""
    wrong_type = st.sampled_from(['"abc"', "[1]", "{}", "null"] if default is not None else ['"abc"', "[1]"])
    if isinstance(default, bool):
        return st.one_of(wrong_type, st.sampled_from(["1.5", "2", "0"]))
    if isinstance(default, int | float):
        bad = ["NaN", "Infinity", "-Infinity", "true"]
        if isinstance(default, int):
            bad.append("1.5")
        if rule is not None and rule.low is not None:
            low = rule.low if rule.above else rule.low - (1 if isinstance(default, int) else 1e-3)
            bad.append(json.dumps(int(low) if isinstance(default, int) else low))
        return st.one_of(wrong_type.filter(lambda v: v != "null"), st.sampled_from(bad))
    if isinstance(default, str):
        choices = rule.choices if rule is not None else ()
        return st.sampled_from(["3", "true"] + (['"not-a-choice"'] if choices else []))
    return st.sampled_from(['"abc"', "1.5", "-1"]) if rule is None or rule.kind is int else wrong_type


HPARAMS = [(m, name) for m in METHODS.names() for name in resolve(METHODS.get(m).ref).defaults]


@SETTINGS
@given(st.sampled_from(HPARAMS), st.data())
def test_every_hyperparameter_of_every_method_refuses_bad_values(pair, data):
    method, name = pair
    cls = resolve(METHODS.get(method).ref)
    value = data.draw(_bad_values(cls.defaults[name], cls.rules.get(name)))
    parsed = json.loads(value)
    if cls.rules.get(name) is not None and parsed in cls.rules[name].choices:
        return  # one of the declared extra values: fine
    _refused(["--method", method, "--dataset", _dataset_of(method), "--hparam", f"{name}={value}"])


@SETTINGS
@given(st.sampled_from(METHODS.names()), st.text("abcdefghij_", min_size=1, max_size=12))
def test_unknown_hyperparameters_are_refused(method, name):
    if name in resolve(METHODS.get(method).ref).defaults:
        return
    _refused(["--method", method, "--dataset", _dataset_of(method), "--hparam", f"{name}=1"])


NUMBER_FLAGS = {"--steps": st.integers(max_value=0), "--threads": st.integers(max_value=0),
                "--workers": st.integers(max_value=-1), "--eval-every": st.integers(max_value=-1)}


@SETTINGS
@given(st.sampled_from(sorted(NUMBER_FLAGS)), st.data())
def test_out_of_range_numbers_are_refused(flag, data):
    value = data.draw(NUMBER_FLAGS[flag])
    _refused(["--method", "linear-test", "--dataset", "toy", flag, str(value)])


@SETTINGS
@given(st.one_of(st.integers(max_value=-1).map(str),
                 st.text("ab,;- .", min_size=0, max_size=6),
                 st.integers(min_value=0, max_value=9).map(lambda s: f"{s},{s}")))
def test_bad_seed_lists_are_refused(seeds):
    _refused(["--method", "linear-test", "--dataset", "toy", "--seeds", seeds])


@SETTINGS
@given(st.sampled_from(["--precision", "--preset", "--device", "--dataset", "--eval-dataset", "--method",
                        "--steps", "--threads"]),
       st.text("xyz!?", min_size=1, max_size=5))
def test_nonsense_values_of_choice_and_name_flags_are_refused(flag, value):
    argv = {"--method": "linear-test", "--dataset": "toy"}
    argv[flag] = value
    _refused([w for pair in argv.items() for w in pair])


def test_an_eval_dataset_of_another_kind_is_refused():
    pose = next(d for d in DATASETS.names() if DATASETS.get(d).kind == "pose")
    _refused(["--method", "linear-test", "--dataset", "toy", "--eval-dataset", pose])
