"""Pascal1D: the thesis' 65 objects, the label range, and the label against a re-rendering."""

from __future__ import annotations

import numpy as np
import pytest

from generators.datasets import turntable
from generators.datasets.pascal1d import Pascal1D, Pascal1DConfig, pascal_splits
from generators.datasets.shapenet1d import ELEVATION
from generators.errors import UsageError
from generators.rotations import rot_z
from tests.generators.test_shapenet1d import assert_same_image, check_objects_in_one_split, make, rerender


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    config = Pascal1DConfig.preset("tiny")
    return config, make(Pascal1D(), config, tmp_path_factory, "pascal1d")


def test_paper_preset_has_the_thesis_numbers():
    config = Pascal1DConfig.preset("paper")
    splits = pascal_splits(config)
    assert len(config.categories) == 10 and config.views == 100 and config.size == 128
    assert len(splits["train"]) == 50 and len(splits["test_ic"]) == 15 and len(splits["val_ic"]) == 10
    assert "test_cc" not in splits
    thesis = splits["train"] + splits["test_ic"]
    assert len(set(thesis)) == 65 and {c for c, _ in thesis} == set(config.categories)
    assert all(sum(1 for c, _ in splits["train"] if c == cat) == 5 for cat in config.categories)


@pytest.mark.parametrize("override", [{"train_objects": 0}, {"size": 4}, {"categories": ("unicorn",)}])
def test_bad_configs_are_usage_errors(override):
    with pytest.raises(UsageError):
        Pascal1DConfig.preset("tiny", **override)


def test_schema_counts_and_splits(made):
    config, ds = made
    assert set(ds.splits) == {"train", "val_ic", "test_ic"}
    seen = check_objects_in_one_split(ds, config.views)
    assert len(seen) == config.train_objects + config.test_objects + config.val_objects


def test_label_is_the_relative_azimuth_scaled_to_0_10(made):
    config, ds = made
    assert ds.card.labels == {"azimuth_norm": {"range": [0.0, 10.0], "period": 10.0}}
    for split in ds.splits:
        for row in ds.iter_rows(split):
            assert 0 <= row["azimuth_norm"] < 10
            assert row["azimuth_norm"] == pytest.approx(row["azimuth"] / (2 * np.pi) * 10, abs=1e-12)
            np.testing.assert_allclose(row["canonical_R"].T @ row["R"], rot_z(row["azimuth"]), atol=1e-9)
            frame = rerender(row, config, ELEVATION, row["canonical_R"] @ rot_z(row["azimuth"]))
            assert_same_image(turntable.grey(frame.rgb), row["image"])
