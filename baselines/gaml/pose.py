"""From per-point offsets to a pose (Sec. 4.4.3, "Pose Fitting"): vote for each keypoint in the
camera frame (`voting.mean_shift`), then fit the canonical keypoints to the votes (Eq. 4.6,
`rigid.rigid_fit`). Poses are packed as R row-major (9) then t (3)."""

from __future__ import annotations

import torch

from baselines.api import float32
from baselines.gaml.rigid import rigid_fit
from baselines.gaml.voting import mean_shift


def keypoint_diameter(keypoints: torch.Tensor) -> torch.Tensor:
    """Largest distance between two canonical keypoints (..., U, 3) -> (...): the object's size as
    the method sees it (its keypoints span the object: FPS on the surface)."""
    return torch.cdist(keypoints, keypoints).flatten(-2).amax(-1)


def vote_keypoints(points: torch.Tensor, offsets: torch.Tensor, weights: torch.Tensor,
                   bandwidth: float | torch.Tensor, kernel: str = "gaussian") -> torch.Tensor:
    """Points (..., P, 3), offsets (..., P, U, 3), weights (..., P) -> voted keypoints (..., U, 3)."""
    candidates = (points[..., None, :] + offsets).movedim(-2, -3)  # (..., U, P, 3)
    if isinstance(bandwidth, torch.Tensor):
        bandwidth = bandwidth[..., None]  # one per image, shared by its keypoints
    return mean_shift(candidates, weights[..., None, :].expand(candidates.shape[:-1]), bandwidth, kernel)


def pack_pose(rotation: torch.Tensor, translation: torch.Tensor) -> torch.Tensor:
    """R (..., 3, 3) and t (..., 3) -> (..., 12)."""
    return torch.cat([rotation.flatten(-2), translation], -1)


@float32
def pose_from_offsets(points: torch.Tensor, offsets: torch.Tensor, weights: torch.Tensor,
                      keypoints: torch.Tensor, bandwidth: float = 0.1, kernel: str = "gaussian"
                      ) -> torch.Tensor:
    """Poses (..., 12) from seed points (..., P, 3), offsets (..., P, 9, 3), weights (..., P) and the
    canonical keypoints (..., 9, 3); ``bandwidth`` is a fraction of the keypoint diameter."""
    voted = vote_keypoints(points, offsets, weights, bandwidth * keypoint_diameter(keypoints), kernel)
    return pack_pose(*rigid_fit(keypoints, voted))
