"""Alpha compositing of a rendering over a background photograph.

A renderer draws the objects over black, so its colour is premultiplied by its coverage (alpha).
`composite` puts that over a background and also returns the object layer with straight alpha,
which a loader can composite onto new backgrounds later (domain randomisation).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from generators.scene import Frame

BLACK = (0.0, 0.0, 0.0)  # the scene background to render a layer for `composite` over


def coverage(frame: Frame) -> np.ndarray:
    """uint8 coverage of the objects (255 inside), from the renderer's alpha or else its depth."""
    if frame.alpha is not None:
        return frame.alpha
    return np.where(frame.depth > 0, 255, 0).astype(np.uint8)


def composite(rgb_on_black: np.ndarray, alpha: np.ndarray, background: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray]:
    """The image over ``background`` and the object layer (straight-alpha RGBA) of a rendering over
    black, whose colour is premultiplied by its coverage."""
    a = alpha.astype(np.float32)[..., None] / 255.0
    premultiplied = rgb_on_black.astype(np.float32)
    image = np.clip(premultiplied + background.astype(np.float32) * (1.0 - a) + 0.5, 0, 255).astype(np.uint8)
    straight = np.where(a > 0, premultiplied / np.maximum(a, 1e-6), 0.0)
    rgba = np.concatenate([np.clip(straight + 0.5, 0, 255).astype(np.uint8), alpha[..., None]], -1)
    return image, rgba
