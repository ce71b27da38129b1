import numpy as np
import pytest

from benchmarks.metrics.positions import pixel_error


def test_pixel_error_is_euclidean():
    assert pixel_error([3, 4], [0, 0]) == pytest.approx(5)
    np.testing.assert_allclose(pixel_error([[1, 1], [10, 10]], [[1, 1], [13, 14]]), [0, 5])
    with pytest.raises(ValueError):
        pixel_error([1, 2, 3], [1, 2, 3])


def test_squared_error_per_sample_and_its_mean_is_the_mse():
    from benchmarks.metrics import METRICS

    se = METRICS.get("mse")
    assert se([[1.0], [3.0]], [[0.0], [1.0]]).tolist() == [1.0, 4.0]
    assert se([[1.0, 2.0]], [[0.0, 0.0]]).tolist() == [5.0]
