"""`scripts/chapter5_tables.py`: the chapter-5 tables over the seeds published, mean ± sample
standard deviation, the mean alone for one seed, and the segmentor's selected step by seed."""

from __future__ import annotations

from leaderboard.records import write_record
from scripts.chapter5_tables import cost_table, load, main_table, seed_table, toy_table
from tests.leaderboard.factory import make_record

INFO = {"add_or_add_s_acc_0.1": {"higher_is_better": True, "label": "ADD(-S)-0.1d"},
        "add_or_add_s": {"higher_is_better": False, "label": "ADD(-S) (m)"},
        "latency_s": {"higher_is_better": False, "label": "latency (s)"},
        "ari": {"higher_is_better": True, "label": "ARI"}}


def _record(dataset: str, seed: int, ic: float, cc: float, eval_seconds: float = 1.25, **config):
    metrics = {s: {"add_or_add_s_acc_0.1": v, "add_or_add_s": 0.1, "latency_s": 1.0, "ari": 0.5}
               for s, v in (("test_ic", ic), ("test_cc", cc))}
    return make_record("sa6d", seed, dataset=dataset, preset="small", headline="add_or_add_s_acc_0.1",
                       metric_info=INFO, metrics=metrics, label="sa6d", config={"best_step": 600, **config},
                       eval_seconds=eval_seconds)


def test_cells_are_the_mean_and_sample_sd_over_the_seeds(tmp_path):
    runs = [("fewshot-pbr", 0, 0.10, 0.20, {}), ("fewshot-pbr", 1, 0.20, 0.20, {}),
            ("fewshot-occlusion", 0, 0.05, 0.0, {})]
    for dataset, seed, ic, cc, config in runs:
        write_record(_record(dataset, seed, ic, cc, **config),
                     tmp_path / f"sa6d--{dataset}-small--seed-{seed}.json")
    row = next(line for line in main_table(load(tmp_path, "small")) if line.startswith("| sa6d |"))
    # pbr IC: 10 and 20 -> 15 ± 7.1 (n - 1); CC: 20 ± 0.0; occlusion one seed: the mean alone
    assert row.startswith("| sa6d | 15.0 ± 7.1 | 20.0 ± 0.0 | 5.0 | 0.0 | 62 | 35 |"), row
    assert row.endswith("| 0,1; 0 |")


def test_the_seed_table_names_the_cached_segmentor_s_own_step(tmp_path):
    runs = [(0, {"segmentor_cached": False, "best_step": 2400}),
            (1, {"segmentor_cached": True, "segmentor_step": 6000}), (2, {"segmentor_cached": True})]
    for seed, config in runs:
        write_record(_record("fewshot-pbr", seed, 0.1, 0.1, **config),
                     tmp_path / f"sa6d--fewshot-pbr-small--seed-{seed}.json")
    steps = [line.rsplit("|", 2)[1].strip() for line in seed_table(load(tmp_path, "small"))[2:]]
    assert steps == ["2400; –", "6000 (cached); –", "cached; –"]


def test_the_cost_table_is_one_seed_s(tmp_path):
    for seed, seconds in ((0, 231.4), (1, 99.0)):
        write_record(_record("fewshot-pbr", seed, 0.1, 0.1, eval_seconds=seconds),
                     tmp_path / f"sa6d--fewshot-pbr-small--seed-{seed}.json")
    assert cost_table(load(tmp_path, "small"), 1)[2:] == ["| sa6d | 99 / – | 1.00 / – |"]


def test_the_toy_table_has_table_5_2_s_columns_beside_the_thesis(tmp_path):
    toy = ("add_acc_0.1", "add_acc_0.3", "add_s_acc_0.1", "add_s_acc_0.3")
    info = {**INFO, **{m: {"higher_is_better": True, "label": m} for m in toy}}
    for seed, add in ((0, 0.25), (1, 0.75)):
        scores = {"add_or_add_s_acc_0.1": 0.5, "add_or_add_s": 0.1, "latency_s": 1.0, "ari": 0.5,
                  **dict(zip(toy, (add, 1.0, add, 1.0), strict=True))}
        record = make_record("sa6d", seed, dataset="fewshot-toy", preset="small",
                             headline="add_or_add_s_acc_0.1", metric_info=info,
                             metrics={"test_ic": scores, "test_cc": dict(scores)}, label="sa6d",
                             config={"best_step": 600})
        write_record(record, tmp_path / f"sa6d--fewshot-toy-small--seed-{seed}.json")
    records = load(tmp_path, "small")
    row = next(line for line in toy_table(records) if line.startswith("| sa6d |"))
    assert row == ("| sa6d | 50.0 ± 35.4 / 50.0 ± 35.4 | 100.0 ± 0.0 / 100.0 ± 0.0 "
                   "| 50.0 ± 35.4 / 50.0 ± 35.4 | 100.0 ± 0.0 / 100.0 ± 0.0 | 56 | 0.50 ± 0.00 | 0,1 |")
    # the toy set is not one of Table 5.1's
    main = next(line for line in main_table(records) if line.startswith("| sa6d |"))
    assert main.startswith("| sa6d | – |")
