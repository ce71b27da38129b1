"""Training losses of Sec. 4.5.3: focal loss on the segmentation, L1 on the keypoint offsets.

The total is ``seg_weight`` * focal + ``kp_weight`` * L1 (2.5 and 1.0 in the thesis). Both follow
FFB6D's implementations, which the thesis trains with: the focal loss with gamma = 2 and no alpha
balancing, averaged over all target points; the L1 loss per keypoint as the sum over x, y, z of
|predicted - true offset| averaged over the image's points on the object (metres), then averaged
over keypoints and over the images that have such points.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F

from baselines.api import float32


@float32
def focal_loss(logits: torch.Tensor, seg: torch.Tensor, gamma: float = 2.0) -> torch.Tensor:
    """Binary focal loss (Lin et al., 2017), -(1 - p_t)^gamma log p_t, mean over all entries."""
    log_p = F.logsigmoid(torch.where(seg > 0.5, logits, -logits))  # log p_t
    return (-((1 - log_p.exp()) ** gamma) * log_p).mean()


@float32
def offset_errors(pred: torch.Tensor, true: torch.Tensor) -> torch.Tensor:
    """L1 error (R,) of each row's offsets (R, 9, 3): sum over xyz, mean over the keypoints."""
    return (pred - true).abs().sum(-1).mean(-1)


def per_image_mean(values: torch.Tensor, image: torch.Tensor, images: int) -> torch.Tensor:
    """Mean (images,) of row values (R,) by their image (R,) < images; NaN for an image with no row."""
    total = values.new_zeros(images).index_add(0, image, values)
    count = values.new_zeros(images).index_add(0, image, torch.ones_like(values))
    return total / count


@float32
def offset_l1(pred: torch.Tensor, true: torch.Tensor, image: torch.Tensor, images: int) -> torch.Tensor:
    """Mean per-image L1 offset loss of rows (R, 9, 3) that lie on the object, row i in image[i] < images."""
    means = per_image_mean(offset_errors(pred, true), image, images)
    seen = ~means.isnan()
    if not bool(seen.any()):
        return pred.sum() * 0.0  # no point on the object anywhere: nothing to learn, graph kept
    return means[seen].mean()
