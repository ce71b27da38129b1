import numpy as np
import pytest
import torch

from benchmarks.regression.episodes import Episode, TrainEpisodes, draw_episode, eval_batches
from benchmarks.regression.hooks import TaskAugmentation
from benchmarks.sampling import train_loader
from benchmarks.task_index import TaskIndex
from generators.dataset import open_dataset
from generators.errors import UsageError


@pytest.fixture(scope="module")
def index(toy_dataset):
    return TaskIndex(open_dataset(toy_dataset), "train", ["image"], "centre")


def test_tasks_are_objects(index):
    assert len(index) == 8  # 4 categories x 2 training objects
    assert all(len(rows) == 3 for rows in index.tasks)
    assert index.labels.shape == (24, 2)
    x = index.inputs_of(np.array([0, 1]))
    assert x.shape == (2, 3, 32, 32) and x.dtype == np.float32 and 0 <= x.min() and x.max() <= 1


def test_batches_are_a_function_of_seed_and_step(index):
    a = TrainEpisodes(index, seed=3, steps=6, tasks_per_batch=4, context_range=(1, 2), targets=1)
    b = TrainEpisodes(index, seed=3, steps=6, tasks_per_batch=4, context_range=(1, 2), targets=1, start=4)
    assert len(b) == 2
    for field in ("context_x", "context_y", "target_x", "target_y"):
        assert torch.equal(getattr(a[4], field), getattr(b[0], field))
    other = TrainEpisodes(index, seed=4, steps=6, tasks_per_batch=4, context_range=(1, 2), targets=1)
    assert not torch.equal(a[0].context_y, other[0].context_y) or not torch.equal(
        a[1].context_y, other[1].context_y
    )
    many = TrainEpisodes(index, seed=3, steps=20, tasks_per_batch=4, context_range=(1, 2), targets=1)
    ks = {many[i].context_x.shape[1] for i in range(20)}
    assert ks <= {1, 2} and len(ks) == 2  # K drawn per batch from the range


def test_dataloader_workers_give_the_same_batches(index):
    episodes = TrainEpisodes(index, seed=0, steps=4, tasks_per_batch=3, context_range=(1, 2), targets=1)
    serial = [b.context_y for b in train_loader(episodes, workers=0)]
    parallel = [b.context_y for b in train_loader(episodes, workers=2)]
    assert all(torch.equal(s, p) for s, p in zip(serial, parallel, strict=True))


def test_context_and_target_rows_are_disjoint(index):
    rng = np.random.default_rng(0)
    ep = draw_episode(index, [0, 1], k=2, t=1, rng=rng)
    for task in range(2):
        context = {tuple(v) for v in ep.context_y[task]}
        assert tuple(ep.target_y[task, 0]) not in context


def test_eval_episodes_cover_every_task_and_are_fixed(toy_dataset):
    index = TaskIndex(open_dataset(toy_dataset), "test_cc", ["image"], "centre")
    first = list(eval_batches(index, k=2, targets=1, tasks_per_batch=3))
    again = list(eval_batches(index, k=2, targets=1, tasks_per_batch=3))
    assert sum(b.context_x.shape[0] for b in first) == len(index) == 4
    assert all(torch.equal(a.target_y, b.target_y) for a, b in zip(first, again, strict=True))


def test_further_eval_draws_follow_the_first_and_differ_from_it(toy_dataset):
    index = TaskIndex(open_dataset(toy_dataset), "test_cc", ["image"], "centre")
    one = list(eval_batches(index, k=2, targets=1, tasks_per_batch=4))
    three = list(eval_batches(index, k=2, targets=1, tasks_per_batch=4, draws=3))
    assert len(one) == 1 and len(three) == 3
    assert torch.equal(one[0].context_y, three[0].context_y)  # draw 0 is the one-draw protocol
    assert torch.equal(one[0].target_y, three[0].target_y)
    assert not torch.equal(three[1].context_y, three[2].context_y)
    again = list(eval_batches(index, k=2, targets=1, tasks_per_batch=4, draws=3))
    assert all(torch.equal(a.target_y, b.target_y) for a, b in zip(three, again, strict=True))


def test_task_augmentation_shifts_context_and_target_together():
    y = np.zeros((3, 2, 1), np.float32)
    ep = Episode(
        np.zeros((3, 2, 1, 2, 2)), y.copy(), np.zeros((3, 1, 1, 2, 2)), np.zeros((3, 1, 1), np.float32)
    )
    TaskAugmentation(offsets=((0.5,), (1.0,), (1.5,)), period=1.25)(ep, np.random.default_rng(1), 0)
    for task in range(3):
        assert np.all(ep.context_y[task] == ep.target_y[task, 0])
        assert float(ep.context_y[task, 0, 0]) in {0.5, 1.0, 0.25}  # 1.5 wraps at 1.25


def test_decode_cache_does_not_change_pixels(toy_dataset):
    ds = open_dataset(toy_dataset)
    cached = TaskIndex(ds, "train", ["image"], "centre")
    uncached = TaskIndex(ds, "train", ["image"], "centre", cache_bytes=0)
    rows = np.array([[0, 5, 5], [23, 1, 0]])
    first = cached.inputs_of(rows)
    assert np.array_equal(first, cached.inputs_of(rows)) and np.array_equal(first, uncached.inputs_of(rows))
    assert uncached._cached_bytes == 0 and cached._cached_bytes > 0
    direct = ds.get("train", 5, ["image"])["image"].transpose(2, 0, 1) / 255.0
    assert np.allclose(first[0, 1], direct)


def test_domain_randomisation_changes_a_rows_background_only_at_period_boundaries():
    from benchmarks.regression.hooks import DomainRandomization

    layer = np.zeros((1, 2, 4, 8, 8), np.float32)
    layer[..., :3, 2:6, 2:6] = 0.5  # an opaque grey square (straight alpha) on a transparent layer
    layer[..., 3, 2:6, 2:6] = 1.0

    def run(hook, step, rows):
        ep = Episode(layer.copy(), np.zeros((1, 2, 1), np.float32), layer[:, :1].copy(),
                     np.zeros((1, 1, 1)), rows=np.array([rows]))
        hook(ep, np.random.default_rng(step), step)
        return ep

    dr = DomainRandomization(every=10, bank=16)
    a, b, c = run(dr, 0, [5, 7, 9]), run(dr, 9, [7, 5, 3]), run(dr, 10, [5, 7, 9])
    assert a.context_x.shape == (1, 2, 3, 8, 8) and a.target_x.shape == (1, 1, 3, 8, 8)
    assert np.allclose(a.context_x[..., 2:6, 2:6], 0.5)  # the object is kept
    # within a period a row keeps its background wherever a batch puts it ...
    assert np.array_equal(a.context_x[0, 0], b.context_x[0, 1]) and np.array_equal(a.context_x[0, 1],
                                                                                      b.context_x[0, 0])
    # ... each row has its own, and the next period redraws them all
    assert not np.array_equal(a.context_x[0, 0, :, 0, 0], a.context_x[0, 1, :, 0, 0])
    assert all(not np.array_equal(a.context_x[0, i, :, 0, 0], c.context_x[0, i, :, 0, 0]) for i in range(2))
    # a function of (seed, period, row) only: a fresh hook (another DataLoader worker) agrees
    assert np.array_equal(run(DomainRandomization(every=10, bank=16), 3, [5, 7, 9]).context_x, a.context_x)
    with pytest.raises(ValueError, match="row numbers"):
        dr(Episode(layer.copy(), np.zeros((1, 2, 1)), layer.copy(), np.zeros((1, 2, 1))),
           np.random.default_rng(0), 0)


def test_float_map_columns_load_as_stored_metres_beside_images(toy_dataset):
    ds = open_dataset(toy_dataset)
    both = TaskIndex(ds, "train", ["image", "depth"], "centre")
    depth_only = TaskIndex(ds, "train", ["depth"], "centre", cache_bytes=0)
    rows = np.array([[0, 4], [7, 2]])
    x, d = both.inputs_of(rows), depth_only.inputs_of(rows)
    assert x.shape == (2, 2, 4, 32, 32) and d.shape == (2, 2, 1, 32, 32) and d.dtype == np.float32
    direct = ds.get("train", 7, ["depth"])["depth"]  # EXR, metres, not scaled to [0, 1]
    assert direct.max() > 0 and len(np.unique(direct)) > 1
    assert np.array_equal(d[1, 0, 0], direct) and np.array_equal(x[1, 0, 3], direct)
    assert np.array_equal(x[..., :3, :, :], both.inputs_of(rows)[..., :3, :, :])
    with pytest.raises(UsageError, match="not an image or float-map column"):
        TaskIndex(ds, "train", ["centre"], "centre")
