"""Every registered benchmark dataset and method is consistent: its task kind, metrics, headline,
tiebreak and kind options resolve, and every method's per-dataset defaults name real
hyperparameters."""

import pytest

from benchmarks.metrics import HIGHER_IS_BETTER, METRICS
from benchmarks.registry import DATASETS, METHODS, methods_for
from benchmarks.task import TASKS, options_of
from generators.registry import resolve


@pytest.mark.parametrize("name", DATASETS.names())
def test_every_registered_datasets_metrics_resolve(name):
    bench = DATASETS.get(name)
    assert bench.headline in bench.metrics and (bench.tiebreak is None or bench.tiebreak in bench.metrics)
    for metric in bench.metrics:
        assert callable(METRICS.get(metric)) and isinstance(HIGHER_IS_BETTER[metric], bool), metric
    task = TASKS.get(bench.kind)
    assert callable(task.plan) and isinstance(task.default_threads, int | type(None))
    options_of(task, bench)  # the kind takes every option the dataset gives
    assert methods_for(name), f"no method is registered for {name}"


@pytest.mark.parametrize("name", METHODS.names())
def test_every_registered_methods_defaults_are_its_hyperparameters(name):
    entry = METHODS.get(name)
    method = resolve(entry.ref)
    for dataset, defaults in entry.defaults.items():
        DATASETS.get(dataset)
        assert set(defaults) <= set(method.defaults), (dataset, set(defaults) - set(method.defaults))
    assert set(entry.smoke) <= set(method.defaults)
    for kind in entry.kinds:
        TASKS.get(kind)
