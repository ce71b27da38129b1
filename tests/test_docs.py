"""The documentation: its examples run, its quotes of them are verbatim, its links resolve, and the
CLI reference is the CLI's own help."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "docs" / "examples"
EXTENDING = ROOT / "docs" / "extending.md"
QUOTE = re.compile(r"<!-- example: (\S+) -->\n```python\n(.*?)```\n<!-- end example -->", re.S)


def _quotes() -> dict[str, str]:
    quotes: dict[str, str] = {}
    for path, body in QUOTE.findall(EXTENDING.read_text()):
        assert path not in quotes, f"extending.md quotes {path} twice"
        quotes[path] = body
    return quotes


def test_extending_quotes_every_example_verbatim():
    quotes = _quotes()
    files = {str(p.relative_to(ROOT)) for p in EXAMPLES.glob("*.py")}
    assert not files - set(quotes), (f"extending.md does not quote {sorted(files - set(quotes))}: put "
                                     "each between <!-- example: PATH -->, ```python and ```, "
                                     "<!-- end example -->")
    assert not set(quotes) - files, f"extending.md quotes missing files {sorted(set(quotes) - files)}"
    for path, body in quotes.items():
        assert body == (ROOT / path).read_text(), f"extending.md's copy of {path} differs from the file"


def test_the_example_recipe_makes_a_dataset_whose_labels_match_its_images(tmp_path):
    from docs.examples.recipe_example import Stripes, StripesConfig
    from generators.dataset import open_dataset
    from generators.framework import make_dataset

    config = StripesConfig.preset("tiny", image_size=64)  # at 32 px the angle read back is 16 deg off
    result = make_dataset(Stripes(), config, str(tmp_path / "stripes"), preset="tiny", workers=1)
    assert result.card.name == "stripes-tiny"
    ds = open_dataset(tmp_path / "stripes")
    per_object = config.images_per_object
    assert {s: ds.num_rows(s) for s in ds.splits} == {
        "train": 3 * 2 * per_object, "val_ic": 3 * per_object, "test_ic": 3 * per_object,
        "test_cc": 4 * per_object}
    assert {r["category"] for r in ds.iter_rows("test_cc", ["category"])} == {"beat"}
    assert ds.card.labels["angle"]["period"] == pytest.approx(math.pi)
    # The stripes run across the labelled angle: the image gradient inside the disc points along it
    # (mod pi), read off the structure tensor.
    s = config.image_size
    y, x = (np.mgrid[:s, :s] + 0.5 - s / 2) / (s / 2)
    inside = x**2 + y**2 < 0.75**2
    for split in ds.splits:
        for row in ds.iter_rows(split):
            gy, gx = np.gradient(row["image"].astype(float).sum(-1))
            gx, gy = gx[inside], gy[inside]
            found = 0.5 * math.atan2(2 * (gx * gy).sum(), (gx * gx).sum() - (gy * gy).sum())
            error = abs((found - row["angle"] + math.pi / 2) % math.pi - math.pi / 2)
            assert 0 <= row["angle"] < math.pi and error < math.radians(10), (split, row["angle"], found)


def test_the_example_recipe_refuses_a_bad_config():
    from docs.examples.recipe_example import StripesConfig
    from generators.errors import UsageError

    with pytest.raises(UsageError, match="unknown category 'zigzag'"):
        StripesConfig(test_categories=("zigzag",))
    with pytest.raises(UsageError, match="--image-size"):
        StripesConfig.preset("tiny", image_size=8)


@pytest.fixture
def kernel_regression_on_toy():
    """The example method registered on the test-only `toy` benchmark, for one test."""
    from benchmarks.registry import METHODS
    from docs.examples.method_registration import register

    register(datasets=("toy",))
    yield METHODS.get("kernel-regression")
    METHODS.unregister("kernel-regression")


def test_the_example_method_trains_and_evaluates_through_the_runner(kernel_regression_on_toy, tmp_path,
                                                                    monkeypatch):
    import json

    from benchmarks.runner import RunConfig, run

    monkeypatch.setenv("MVSUITE_HOME", str(tmp_path / "home"))
    entry = kernel_regression_on_toy
    cfg = RunConfig("kernel-regression", "toy", steps=4, eval_every=2, out=str(tmp_path / "runs"),
                    hparams=dict(entry.smoke))
    record = json.loads(run(cfg, log=lambda m: None).read_text())
    assert record["method"] == "kernel-regression" and record["config"]["best_step"] in (2, 4)
    for split in ("val_ic", "test_ic", "test_cc"):
        assert math.isfinite(record["metrics"][split]["pixel_err"])


def test_the_example_method_predicts_from_its_context_and_checkpoints():
    import torch

    from baselines.api import Batch, TaskSpec
    from docs.examples.method_example import KernelRegression

    torch.manual_seed(0)
    spec = TaskSpec(input_shape=(3, 16, 16), label_dim=2)
    batch = Batch(torch.rand(2, 5, 3, 16, 16), torch.rand(2, 5, 2), torch.rand(2, 3, 3, 16, 16),
                  torch.rand(2, 3, 2))
    method = KernelRegression(spec, {"dim": 8})
    before = method.predict(batch)
    assert before.shape == batch.target_y.shape
    # a softmax-weighted mean of the context labels lies within their range, task by task
    low, high = batch.context_y.min(1, keepdim=True).values, batch.context_y.max(1, keepdim=True).values
    assert bool(((before >= low - 1e-6) & (before <= high + 1e-6)).all())
    assert math.isfinite(method.train_step(batch)["loss"])
    copy = KernelRegression(spec, {"dim": 8}, seed=1)
    copy.load_state_dict(method.state_dict())
    assert torch.equal(copy.predict(batch), method.predict(batch))
    with pytest.raises(ValueError, match="vector labels"):
        KernelRegression(TaskSpec((3, 16, 16), 1, label_kind="angle"))


def test_the_example_registration_names_vector_label_datasets():
    from benchmarks.registry import DATASETS

    register_source = (EXAMPLES / "method_registration.py").read_text()
    default = re.search(r"datasets: tuple\[str, \.\.\.\] = \(([^)]*)\)", register_source).group(1)
    for name in re.findall(r'"([^"]+)"', default):
        assert DATASETS.get(name).label_kind == "vector", name


LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)|^\[[^\]]+\]:\s*(\S+)", re.M)
FENCE = re.compile(r"^```.*?^```", re.S | re.M)


def _pages() -> list[Path]:
    return [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")),
            ROOT / "leaderboard" / "chapter3.md", ROOT / "leaderboard" / "chapter4.md"]


def _anchors(page: Path) -> set[str]:
    """GitHub's anchors of a page's headings: lower case, punctuation dropped, spaces to hyphens."""
    headings = re.findall(r"^#+ (.+)$", FENCE.sub("", page.read_text()), re.M)
    return {re.sub(r"[^\w\- ]", "", h.strip().lower()).replace(" ", "-") for h in headings}


@pytest.mark.parametrize("page", _pages(), ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_resolve_to_files_in_the_repo(page):
    text = FENCE.sub("", page.read_text())
    targets = [a or b for a, b in LINK.findall(text)]
    assert targets or page.name == "cli.md", f"{page.name} links nowhere: is the pattern right?"
    for target in targets:
        if re.match(r"[a-z][a-z0-9+.-]*:", target):
            continue  # a URL
        file, _, anchor = target.partition("#")
        path = (page.parent / file).resolve() if file else page
        assert path.is_relative_to(ROOT) and path.exists(), f"{page.name}: broken link {target}"
        if anchor and path.suffix == ".md":
            assert anchor in _anchors(path), f"{page.name}: no heading for {target}"


def test_cli_reference_is_current():
    from scripts.cli_reference import current, reference

    assert current() == reference(), "run: .venv/bin/python scripts/cli_reference.py --write"
