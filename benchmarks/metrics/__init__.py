"""Metrics: plain functions over numpy arrays (array-likes, CPU torch tensors included).

``METRICS`` maps the names used in result records and tables to those functions, as lazy
``"module:attr"`` references, so importing this package imports neither torch nor scikit-learn.
``HIGHER_IS_BETTER`` says, for each name, which way is better.

Errors and losses return one value per sample (a table reports their mean over a split);
accuracies and rates return a fraction over the samples given. Units: metres, pixels, and
degrees where a name says ``_deg`` (tables only; functions elsewhere use radians).

- ``pose``: ADD, ADD-S, ADD(-S) accuracies, rotation and translation errors, n° m cm accuracy,
  the keypoint-offset L1 error.
- ``angles``: the thesis' azimuth error, cosine-sine and quaternion losses, quaternions.
- ``positions``: pixel error. ``clustering``: ARI, fg-ARI and clustering indices.
- ``images``: PSNR, SSIM. ``grasping``: grasp error rate and grasp accuracy.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from generators.registry import Registry

METRICS: Registry[Callable[..., Any]] = Registry("metric")

_PACKAGE = "benchmarks.metrics"

# name -> (module:function, higher is better)
_TABLE: dict[str, tuple[str, bool]] = {
    # pose (metres; accuracies are fractions)
    "add": ("pose:add", False),
    "add_s": ("pose:add_s", False),
    "add_or_add_s": ("pose:add_or_adds", False),
    "add_acc_0.1": ("pose:add_s_acc_01", True),  # the same thresholding, on ADD errors
    "add_s_acc_0.1": ("pose:add_s_acc_01", True),
    "add_or_add_s_acc_0.1": ("pose:add_s_acc_01", True),  # on ADD(-S) errors
    "kp_l1": ("pose:keypoint_offset_l1", False),
    "add_s_acc_0.3": ("pose:add_s_acc_03", True),
    "rot_err_deg": ("pose:rotation_error_deg", False),
    "trans_err": ("pose:translation_error", False),
    "5deg2cm": ("pose:accuracy_5deg_2cm", True),
    "5deg5cm": ("pose:accuracy_5deg_5cm", True),
    "10deg5cm": ("pose:accuracy_10deg_5cm", True),
    # angles
    "angular_err_deg": ("angles:angular_error_deg", False),
    "cos_sin_loss": ("angles:cos_sin_loss", False),
    "quat_loss": ("angles:quaternion_loss", False),
    # positions (pixels)
    "pixel_err": ("positions:pixel_error", False),
    # plain regression (Pascal1D's normalised azimuth)
    "mse": ("regression:squared_error", False),
    # segmentation and clustering
    "ari": ("clustering:ari", True),
    "fg_ari": ("clustering:fg_ari", True),
    "cluster_ari": ("clustering:cluster_ari", True),
    "mutual_info": ("clustering:mutual_information", True),
    "silhouette": ("clustering:silhouette", True),
    "calinski_harabasz": ("clustering:calinski_harabasz", True),
    "davies_bouldin": ("clustering:davies_bouldin", False),
    # images
    "psnr": ("images:psnr", True),
    "ssim": ("images:ssim", True),
    # grasping
    "grasp_error_rate": ("grasping:grasp_error_rate", False),
    "grasp_accuracy": ("grasping:grasp_accuracy", True),
}

HIGHER_IS_BETTER: dict[str, bool] = {name: higher for name, (_, higher) in _TABLE.items()}

for _name, (_reference, _) in _TABLE.items():
    METRICS.register(_name, f"{_PACKAGE}.{_reference}")
del _name, _reference
