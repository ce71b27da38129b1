"""The image encoder's pooled grid: what it keeps of where an object is."""

import pytest
import torch

from baselines.encoders import ConvEncoder


def _square(at: int, size: int = 128) -> torch.Tensor:
    """A grey image, black but for a 6 x 6 white square whose corner is at (at, at)."""
    image = torch.zeros(1, 1, size, size)
    image[..., at:at + 6, at:at + 6] = 1.0
    return image


@pytest.mark.parametrize("pool", [1, 2, 4, 8])
def test_the_linear_layer_reads_the_whole_pooled_grid(pool):
    encoder = ConvEncoder(1, dim=16, width=4, pool=pool)
    assert encoder.head.in_features == 16 * pool * pool  # 4 blocks: 4, 8, 16, 16 channels
    assert encoder(torch.rand(3, 1, 128, 128)).shape == (3, 16)


@pytest.mark.parametrize("pool, tells_apart", [(1, False), (2, False), (8, True)])
def test_a_coarse_grid_cannot_tell_where_an_object_is_within_a_cell(pool, tells_apart):
    # 16 px is the encoder's total stride: the square moves one cell of the 8 x 8 map and stays in
    # the same quarter of the image, away from the borders, so convolution and ReLU only move its
    # response and an average over that quarter (pool 2) or the image (pool 1) cannot see the shift.
    torch.manual_seed(0)
    encoder = ConvEncoder(1, dim=32, width=8, pool=pool)
    with torch.no_grad():
        a, b = encoder(_square(24)), encoder(_square(40))
    assert torch.allclose(a, b, atol=1e-5) is not tells_apart
    if tells_apart:
        assert (a - b).abs().max() > 1e-3


def test_pool_must_be_positive():
    with pytest.raises(ValueError, match="pool must be >= 1"):
        ConvEncoder(1, pool=0)
