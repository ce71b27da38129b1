"""Which published record stands for a sweep's run (`benchmarks.sweep.published`)."""

from types import SimpleNamespace

from benchmarks.sweep.published import _same_run


def _prepared(**hparams):
    defaults = {"references": 0, "lr": 0.01}
    return SimpleNamespace(steps=6000, bench=SimpleNamespace(eval_draws=1),
                           method_class=SimpleNamespace(defaults=defaults),
                           every_hparam={**defaults, **hparams})


def _record(**config):
    return SimpleNamespace(steps=6000, eval_draws=1, config=config)


def test_a_record_of_a_hyperparameter_the_task_resolved_stands_for_the_run_that_asked_the_same():
    # few-shot references=0 ran with the dataset's 20 and recorded both (a fresh clone's sweep)
    record = _record(references=20, references_requested=0, lr=0.01)
    assert _same_run(record, _prepared())
    assert not _same_run(record, _prepared(references=20))
    assert not _same_run(_record(references=5, references_requested=5, lr=0.01), _prepared())


def test_a_record_of_other_steps_or_hyperparameters_does_not_stand_for_the_run():
    assert _same_run(_record(lr=0.01), _prepared())  # a name the record lacks: the method's default
    assert not _same_run(_record(lr=0.02), _prepared())
    assert not _same_run(SimpleNamespace(steps=10, eval_draws=1, config={}), _prepared())
