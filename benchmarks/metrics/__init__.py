"""Metrics: plain functions over numpy arrays (array-likes, CPU torch tensors included).

``METRICS`` maps the names used in result records and tables to those functions, as lazy
``"module:attr"`` references, so importing this package imports neither torch nor scikit-learn.
``HIGHER_IS_BETTER`` says, for each name, which way is better: it is read from
``leaderboard.metrics``, the one declaration of each metric's direction and valid range, which the
leaderboard checks records against. A new metric is declared there first.

Errors and losses return one value per sample (a table reports their mean over a split);
accuracies and rates return a fraction over the samples given. Units: metres, pixels, and
degrees where a name says ``_deg`` (tables only; functions elsewhere use radians).

- ``pose``: ADD, ADD-S, ADD(-S) accuracies, rotation and translation errors, n° m cm accuracy,
  the keypoint-offset L1 error.
- ``angles``: the thesis' azimuth error, cosine-sine and quaternion losses, quaternions.
- ``positions``: pixel error. ``clustering``: ARI, fg-ARI and clustering indices.
- ``images``: PSNR, SSIM. ``slots``: the slot count of discovery predictions.
- ``grasping``: grasp error rate and grasp accuracy. ``latency``: seconds per query.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from generators.registry import Registry
from leaderboard.metrics import METRICS as DECLARED

METRICS: Registry[Callable[..., Any]] = Registry("metric")

_PACKAGE = "benchmarks.metrics"

# name -> module:function (direction and range: leaderboard.metrics)
_TABLE: dict[str, str] = {
    # pose (metres; accuracies are fractions)
    "add": "pose:add",
    "add_s": "pose:add_s",
    "add_or_add_s": "pose:add_or_adds",
    "add_acc_0.1": "pose:add_s_acc_01",  # the same thresholding, on ADD errors
    "add_s_acc_0.1": "pose:add_s_acc_01",
    "add_or_add_s_acc_0.1": "pose:add_s_acc_01",  # on ADD(-S) errors
    "kp_l1": "pose:keypoint_offset_l1",
    "add_or_add_s_acc_0.3": "pose:add_s_acc_03",  # on ADD(-S) errors
    "add_acc_0.3": "pose:add_s_acc_03",  # on ADD errors (Table 5.2's ADD-0.3d)
    "add_s_acc_0.3": "pose:add_s_acc_03",  # on ADD-S errors (Table 5.2's ADDs-0.3d)
    "rot_err_deg": "pose:rotation_error_deg",
    "trans_err": "pose:translation_error",
    "5deg2cm": "pose:accuracy_5deg_2cm",
    "5deg5cm": "pose:accuracy_5deg_5cm",
    "10deg5cm": "pose:accuracy_10deg_5cm",
    # angles
    "angular_err_deg": "angles:angular_error_deg",
    "cos_sin_loss": "angles:cos_sin_loss",
    "quat_loss": "angles:quaternion_loss",
    # positions (pixels)
    "pixel_err": "positions:pixel_error",
    # plain regression (Pascal1D's normalised azimuth)
    "mse": "regression:squared_error",
    # segmentation and clustering
    "ari": "clustering:ari",
    "fg_ari": "clustering:fg_ari",
    "cluster_ari": "clustering:cluster_ari",
    "mutual_info": "clustering:mutual_information",
    "silhouette": "clustering:silhouette",
    "calinski_harabasz": "clustering:calinski_harabasz",
    "davies_bouldin": "clustering:davies_bouldin",
    # object discovery: the slots a model used per image
    "slots": "slots:slot_count",
    # images
    "psnr": "images:psnr",
    "ssim": "images:ssim",
    # grasping
    "grasp_error_rate": "grasping:grasp_error_rate",
    "grasp_accuracy": "grasping:grasp_accuracy",
    "grasp_accuracy_accumulated": "grasping:grasp_accuracy",  # the closed loop with an accumulated context
    "grasp_accuracy_cross": "grasping:grasp_accuracy",  # the closed loop executed in another simulator
    "grasp_accuracy_cross_accumulated": "grasping:grasp_accuracy",
    # latency per query image, seconds (few-shot pose: in all and per stage)
    "latency_s": "latency:mean_seconds",
    "latency_segmentation_s": "latency:mean_seconds",
    "latency_adaptation_s": "latency:mean_seconds",
    "latency_registration_s": "latency:mean_seconds",
    "latency_refinement_s": "latency:mean_seconds",
}

# a KeyError here is a metric without a declared direction and range
HIGHER_IS_BETTER: dict[str, bool] = {name: DECLARED[name].higher_is_better for name in _TABLE}

for _name, _reference in _TABLE.items():
    METRICS.register(_name, f"{_PACKAGE}.{_reference}")
del _name, _reference
