"""The object-discovery kind (benchmarks/discovery) with the slot hosts on the tiny presets: every
(method, init, dataset) trains and is scored, the scores of known predictions, clevr6 -> clevr10,
and the command line's usage errors."""

import json

import numpy as np
import pytest
import torch

from baselines.api import DiscoveryPrediction, Method, TaskSpec
from baselines.hyperparameters import Rule
from benchmarks import cli
from benchmarks.discovery.episodes import TrainImages
from benchmarks.discovery.evaluate import PSNR_CAP, evaluate
from benchmarks.registry import DATASETS, METHODS
from benchmarks.runner import RunConfig, ensure_dataset, run
from benchmarks.task import TASKS
from generators.registry import resolve

DISCOVERY = ("dsprites", "clevr6", "chairs")
CASES = [(m, init, d) for m in ("slot-attention", "iodine") for init in METHODS.get(m).variants["init"]
         for d in DISCOVERY]
_TASKS: dict = {}


@pytest.fixture(autouse=True)
def one_thread():
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


def task_of(name: str):
    """The kind's task on a tiny set, opened once per session (datasets are made once per session)."""
    if name not in _TASKS:
        bench = DATASETS.get(name)
        cls = TASKS.get(bench.kind)
        _TASKS[name] = cls(bench, ensure_dataset(bench, "tiny", log=lambda m: None),
                           cls.plan(bench, {}, 1, {}, {}, "tiny", None))
    return _TASKS[name]


@pytest.mark.parametrize("method,init,dataset", CASES)
def test_every_method_init_and_dataset_trains_and_is_scored(method, init, dataset):
    entry, bench = METHODS.get(method), DATASETS.get(dataset)
    task = task_of(dataset)
    cls = resolve(entry.ref)
    plan = TASKS.get(bench.kind).plan(bench, {}, 2, cls.defaults, {"init": init}, "tiny", None)
    assert plan.hparams == {"slots": bench.options["slots"]}  # the dataset's K
    torch.manual_seed(0)
    model = cls(task.spec, {**entry.smoke, **plan.hparams, "init": init, "iterations": 2})
    for batch in TrainImages(task.data["train"], 0, 2, 0, 4):  # 2 steps of 4 images
        assert np.isfinite(model.train_step(batch)["loss"])
    scores = task.evaluate(model, "val_ic", "cpu")
    assert set(scores) == set(bench.metrics) and all(np.isfinite(v) for v in scores.values())
    assert -1 <= scores["fg_ari"] <= 1 and 0 <= scores["ssim"] <= 1 and scores["psnr"] > 0
    if init.startswith("meanshift"):
        assert 1 <= scores["slots"] <= entry.smoke["seeds"]
    else:
        assert scores["slots"] == bench.options["slots"]
    assert task.predictions["val_ic"].shape == task.data["val_ic"].masks.shape


class Oracle(Method):
    """Predicts the true label maps (one slot per label) and the image itself, or one slot for all."""

    name, version, defaults = "oracle", "0", {}

    def __init__(self, data, one_slot=False):
        super().__init__(TaskSpec((3, 64, 64), 0))
        self.data, self.one_slot, self.seen = data, one_slot, 0

    def predict(self, batch):
        n, size = len(batch.images), batch.images.shape[-2:]
        labels = torch.from_numpy(self.data.masks[self.seen:self.seen + n].astype(np.int64))
        self.seen += n
        masks = torch.nn.functional.one_hot(labels * (not self.one_slot), 11).permute(0, 3, 1, 2).float()
        masks = torch.nn.functional.interpolate(masks, size=tuple(size), mode="nearest")
        return DiscoveryPrediction(batch.images, masks, torch.full((n,), 11))


@pytest.mark.parametrize("dataset", ["dsprites", "clevr6"])
def test_the_true_masks_score_one_and_a_single_slot_zero(dataset):
    data = task_of(dataset).data["val_ic"]
    metrics = ("fg_ari", "ari", "psnr", "ssim", "slots")
    perfect, _ = evaluate(Oracle(data), data, "cpu", metrics)
    # clevr's masks are predicted at 64 px and upsampled to the stored 128: object edges move a little
    low = 1.0 if dataset == "dsprites" else 0.9
    assert perfect["fg_ari"] >= low and perfect["ari"] >= low
    assert perfect["psnr"] == PSNR_CAP and perfect["ssim"] == pytest.approx(1.0)
    # the one-hot stack's non-empty masks: one per label present
    assert perfect["slots"] == pytest.approx(np.mean([len(np.unique(m)) for m in data.masks]))
    single, _ = evaluate(Oracle(data, one_slot=True), data, "cpu", metrics)
    assert single["fg_ari"] == 0.0 and single["ari"] == 0.0 and single["slots"] == 1


@pytest.mark.parametrize("init,slots", [("pw", 11), ("kmeans", 7), ("random", 11)])
def test_clevr6_models_are_scored_on_clevr10_with_its_slot_count(init, slots, tmp_path):
    entry = METHODS.get("slot-attention")
    cfg = RunConfig("slot-attention", "clevr6", steps=1, out=str(tmp_path), eval_dataset="clevr10",
                    hparams={**entry.smoke, "init": init})
    record = json.loads(run(cfg, log=lambda m: None).read_text())
    assert record["eval_dataset"]["dataset"] == "clevr10" and record["config"]["test_slots"] == 11
    assert record["metrics"]["val_ic"]["slots"] == 7  # validation stays on clevr6, with its K
    assert record["metrics"]["test_ic"]["slots"] == slots  # kmeans' weights fix K = 7
    assert record["curves"]["iterations_fg_ari"]["x"] == [1, 3, 7]


def test_the_issue_command_runs_and_records_every_metric(tmp_path, capsys):
    rc = cli.main(["run", "--method", "slot-attention", "--dataset", "dsprites", "--hparam", "init=meanshift",
                   "--steps", "2", "--out", str(tmp_path), "--quiet"])
    assert rc == 0
    record = json.loads(next(tmp_path.rglob("seed-0.json")).read_text())
    assert record["label"] == "slot-attention (meanshift)" and record["headline"] == "fg_ari"
    assert set(record["metrics"]["test_ic"]) == {"fg_ari", "ari", "psnr", "ssim", "slots"}
    assert record["config"]["slots"] == 5 and record["config"]["threads"] == 1


@pytest.mark.parametrize("args,says", [
    (["--method", "slot-attention", "--hparam", "init=spectral"],
     "takes one of 'random', 'kmeans', 'kmeans-direct', 'kmeans-shared', 'pw', 'meanshift', "
     "'meanshift-direct'"),
    (["--method", "iodine", "--hparam", "init=kmeans-direct"], "two Gaussian parameters"),
    (["--method", "iodine", "--hparam", "init=meanshift-direct"], "two Gaussian parameters"),
    (["--method", "slot-attention", "--dataset", "clevr10"], "clevr10 is a test-only set"),
])
def test_usage_errors_are_one_line_exit_2_and_write_nothing(args, says, tmp_path, capsys):
    dataset = [] if "--dataset" in args else ["--dataset", "dsprites"]
    assert cli.main(["run", *args, *dataset, "--out", str(tmp_path / "runs")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and says in err
    assert not (tmp_path / "runs").exists()


def test_mvbench_list_shows_the_method_by_init_matrix(capsys):
    cli.main(["list"])
    out = capsys.readouterr().out.split("--hparam init=")[1].splitlines()
    header, rows = out[1].split(), {line.split()[0]: line.split()[1:] for line in out[2:] if line.strip()}
    assert header[1:] == list(METHODS.get("slot-attention").variants["init"])
    assert rows["slot-attention"] == ["x"] * 7
    assert rows["iodine"] == ["x", "x", "-", "x", "x", "x", "-"]


@pytest.mark.parametrize("method", ["slot-attention", "iodine"])
def test_the_listed_inits_are_the_ones_the_method_takes(method):
    entry = METHODS.get(method)
    rule = resolve(entry.ref).rules["init"]
    assert isinstance(rule, Rule) and tuple(entry.variants["init"]) == rule.choices
