"""The slot hosts' shared networks (`baselines.slots.networks`) at initialisation."""

import pytest
import torch

from baselines.slots.networks import Encoder, grid


@pytest.mark.usefixtures("one_thread")
def test_the_image_is_not_drowned_by_the_position_embedding_at_initialisation():
    # With torch's default weights four ReLU convolutions shrank the colour of a flat image to about
    # 1/20 of the positional embedding added to it, and Slot Attention learnt only a per-image grey
    # for hundreds of steps on dsprites (issue #28); Glorot weights keep it at about a quarter or more.
    torch.manual_seed(0)
    encoder = Encoder(32, 32)
    colours = torch.rand(64, 3) * 2 - 1  # the hosts feed images in [-1, 1]
    flat = colours[:, :, None, None].expand(-1, -1, 16, 16).contiguous()
    with torch.no_grad():
        colour = encoder.cnn(flat)[:, :, 8, 8].std(0).mean()  # over colours, at one pixel
        position = encoder.position.proj(grid(16, 16)).reshape(-1, 32).std(0).mean()  # over pixels
    assert colour > 0.15 * position
