"""What every metric name means to a table: which way is better, and which values it can take.

This is the one declaration of a metric's direction and range. ``benchmarks.metrics`` takes its
``HIGHER_IS_BETTER`` from here (and a test checks that both list the same names), and
:func:`leaderboard.validate.validate` rejects a record whose values fall outside a declared range or
whose ``metric_info`` claims the other direction. A metric that is not declared here is rejected
too: a table cannot say which way is better, or whether a number is possible, for a name nobody
declared, so a new metric (of a new task kind, say) is declared here first.

A range is closed, ``low <= value <= high``, with ``math.inf`` for a side without a bound. It is
the range of the metric itself, which is also the range of any mean of it over samples, tasks or
seeds. Within ``TOLERANCE`` of a finite bound counts as on it: a bounded score computed in floating
point may land an ulp outside (an ARI of 1.0000000000000002). Tables hold finite numbers only, so
NaN and ±inf are rejected for every metric, even where the metric can take them (the PSNR of
identical images is +inf; the ARI of an image without foreground is NaN): the task that averages
such values must decide what to record (cap, skip, or report the count), not the table.

Units: metres, pixels, degrees (tables only), decibels, nats, seconds (latency); ``fraction`` for
accuracies and rates
in [0, 1]; ``score`` for dimensionless scores and losses.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

TOLERANCE = 1e-9
INF = math.inf


@dataclass(frozen=True)
class Metric:
    name: str
    higher_is_better: bool
    low: float
    high: float
    unit: str  # metres | pixels | degrees | decibels | nats | seconds | fraction | score

    def __post_init__(self) -> None:
        if not self.low < self.high:
            raise ValueError(f"metric {self.name!r}: empty range [{self.low}, {self.high}]")

    def contains(self, value: float) -> bool:
        """Whether a finite ``value`` is one the metric can take (within ``TOLERANCE`` of a bound)."""
        return self.low - TOLERANCE <= value <= self.high + TOLERANCE

    @property
    def range_text(self) -> str:
        """``>= 0``, ``in [0, 1]``: the range as a reason states it."""
        if self.high == INF:
            return f">= {_number(self.low)}"
        return f"in [{_number(self.low)}, {_number(self.high)}]"


def _number(x: float) -> str:
    return f"{x:g}" if x != int(x) else str(int(x))


_DECLARED = (
    # pose: ADD, ADD-S, ADD(-S) and the keypoint-offset L1 error in metres; accuracies are fractions
    Metric("add", False, 0, INF, "metres"),
    Metric("add_s", False, 0, INF, "metres"),
    Metric("add_or_add_s", False, 0, INF, "metres"),
    Metric("add_acc_0.1", True, 0, 1, "fraction"),
    Metric("add_s_acc_0.1", True, 0, 1, "fraction"),
    Metric("add_or_add_s_acc_0.1", True, 0, 1, "fraction"),
    Metric("add_or_add_s_acc_0.3", True, 0, 1, "fraction"),
    Metric("add_acc_0.3", True, 0, 1, "fraction"),
    Metric("add_s_acc_0.3", True, 0, 1, "fraction"),
    Metric("kp_l1", False, 0, INF, "metres"),
    Metric("rot_err_deg", False, 0, 180, "degrees"),  # the angle between two rotations
    Metric("trans_err", False, 0, INF, "metres"),
    Metric("5deg2cm", True, 0, 1, "fraction"),
    Metric("5deg5cm", True, 0, 1, "fraction"),
    Metric("10deg5cm", True, 0, 1, "fraction"),
    # angles: the circular distance of two azimuths is at most half a turn
    Metric("angular_err_deg", False, 0, 180, "degrees"),
    Metric("cos_sin_loss", False, 0, 4, "score"),  # the squared chord 2 - 2 cos(y - y*)
    Metric("quat_loss", False, 0, math.sqrt(2), "score"),  # min ||q* -+ q/|q| || of unit quaternions
    # positions and plain regression
    Metric("pixel_err", False, 0, INF, "pixels"),
    Metric("mse", False, 0, INF, "score"),  # squared label units (Pascal1D's normalised azimuth)
    # segmentation and clustering: an adjusted index is 0 by chance and can dip below it
    Metric("ari", True, -1, 1, "score"),
    Metric("fg_ari", True, -1, 1, "score"),
    Metric("cluster_ari", True, -1, 1, "score"),
    Metric("mutual_info", True, 0, INF, "nats"),  # unnormalised: at most the entropy of a labelling
    Metric("silhouette", True, -1, 1, "score"),
    Metric("calinski_harabasz", True, 0, INF, "score"),
    Metric("davies_bouldin", False, 0, INF, "score"),
    # object discovery: the mean number of slots a model used per image (mean-shift's vary; K for most
    # inits). A count, not a score: "higher" only orders the column (clevr10: which inits add slots)
    Metric("slots", True, 0, INF, "score"),
    # images: PSNR >= 0 for pixels within the data range (+inf for identical images: see above)
    Metric("psnr", True, 0, INF, "decibels"),
    Metric("ssim", True, -1, 1, "score"),
    # grasping
    Metric("grasp_error_rate", False, 0, 1, "fraction"),
    Metric("grasp_accuracy", True, 0, 1, "fraction"),
    Metric("grasp_accuracy_accumulated", True, 0, 1, "fraction"),  # closed loop, accumulated context
    Metric("grasp_accuracy_cross", True, 0, 1, "fraction"),  # closed loop executed in another simulator
    Metric("grasp_accuracy_cross_accumulated", True, 0, 1, "fraction"),  # ... with an accumulated context
    # latency per query image (few-shot pose: in all and per stage), wall-clock seconds
    Metric("latency_s", False, 0, INF, "seconds"),
    Metric("latency_segmentation_s", False, 0, INF, "seconds"),
    Metric("latency_adaptation_s", False, 0, INF, "seconds"),
    Metric("latency_registration_s", False, 0, INF, "seconds"),
    Metric("latency_refinement_s", False, 0, INF, "seconds"),
)

METRICS: dict[str, Metric] = {m.name: m for m in _DECLARED}
if len(METRICS) != len(_DECLARED):
    raise ValueError("a metric is declared twice in leaderboard.metrics")
