"""The protocol every baseline implements, and the batch types of every task kind: tensors in,
tensors out.

A method is built from a `TaskSpec` (input shape and label layout), its hyperparameters and a
seed; the runner calls ``train_step`` on training batches, ``predict`` on evaluation batches and
``state_dict`` / ``load_state_dict`` to checkpoint. The optional hooks the analyses use
(``predict_context_sizes``, ``task_representation``, ``predict_with_offset_error``) are declared on
`Method` with a default that every method has. Nothing here knows about files or datasets.

Precision (``PRECISIONS``): a method built with ``precision="bf16"`` runs its forward passes in
`Method.autocast` (bfloat16 autocast: convolutions and matrix products in bfloat16, parameters and
optimiser state float32) and computes what needs float32 (losses, decoding, geometry) in functions
marked `float32`; with ``"fp32"`` both are no-ops, so fp32 results do not depend on them.

Batch types, one per task kind: `Batch` (image regression: images and label vectors),
`PoseBatch` (6D pose: RGB-D images as seed points with keypoint offsets), `GraspBatch`
(grasping: depth crops, grasp depths and binary outcomes) and `DiscoveryBatch` (object discovery:
images alone; its methods predict a `DiscoveryPrediction`).
"""

from __future__ import annotations

import contextlib
import functools
from collections.abc import Callable
from dataclasses import dataclass, fields
from typing import Any, ClassVar, TypeVar

import torch
from torch import Tensor

from baselines import hyperparameters
from baselines.hyperparameters import Rule

LABEL_KINDS = ("vector", "angle", "quaternion", "binary")
PRECISIONS = ("fp32", "bf16")  # what a method computes in: float32, or bfloat16 autocast
_HALF = (torch.bfloat16, torch.float16)
_Fn = TypeVar("_Fn", bound=Callable[..., Any])


def float32(fn: _Fn) -> _Fn:
    """Run ``fn`` in float32: its bfloat16 (or float16) tensor arguments cast to float32, and, inside
    a method's autocast region, autocast off on the device of its first tensor argument.

    For the parts whose numerics need float32 under ``precision="bf16"``: losses (a reduction over
    many terms, NT-Xent's logits at temperature 0.07), label decoding (bfloat16 holds an angle near
    2 pi in steps of 1.8 degrees), attention logits, the Gaussian posterior, and pose fitting
    (mean-shift distances by a matrix product, which autocast would run in bfloat16). With float32 arguments
    outside autocast (fp32) it calls ``fn`` with the very same arguments, so fp32 results are unchanged.
    """

    @functools.wraps(fn)
    def run(*args: Any, **kwargs: Any) -> Any:
        args = tuple(to_float32(a) for a in args)
        kwargs = {k: to_float32(v) for k, v in kwargs.items()}
        device = next((a.device.type for a in (*args, *kwargs.values()) if isinstance(a, Tensor)), "cpu")
        if not torch.is_autocast_enabled(device):
            return fn(*args, **kwargs)
        with torch.autocast(device, enabled=False):
            return fn(*args, **kwargs)

    return run  # type: ignore[return-value]


def to_float32(value: Any) -> Any:
    """A bfloat16 or float16 tensor as float32; anything else (float64 included) as it is."""
    return value.float() if isinstance(value, Tensor) and value.dtype in _HALF else value


@dataclass
class Batch:
    """A batch of B tasks, each with K context and T target samples."""

    context_x: torch.Tensor  # (B, K, C, H, W) float32 in [0, 1]
    context_y: torch.Tensor  # (B, K, D)
    target_x: torch.Tensor  # (B, T, C, H, W)
    target_y: torch.Tensor  # (B, T, D)

    def to(self, device: torch.device | str) -> Batch:
        return Batch(*(t.to(device) for t in (self.context_x, self.context_y, self.target_x, self.target_y)))


KEYPOINTS = 9  # 8 farthest-point samples + the centre (Sec. 4.5.3)


@dataclass
class PoseBatch:
    context_rgb: Tensor  # (B, K, 3, H, W) float32 in [0, 1]
    context_points: Tensor  # (B, K, M, 3) float32, camera frame, metres
    context_pixels: Tensor  # (B, K, M) int64, flat pixel index v * W + u of each point
    context_seg: Tensor  # (B, K, M) float32 in {0, 1}: the point lies on the queried object
    context_offsets: Tensor  # (B, K, M, 9, 3) float32: keypoint u (camera frame) minus the point
    target_rgb: Tensor  # (B, T, 3, H, W)
    target_points: Tensor  # (B, T, M, 3)
    target_pixels: Tensor  # (B, T, M)
    target_seg: Tensor  # (B, T, M) ground truth, training only
    target_offsets: Tensor  # (B, T, M, 9, 3) ground truth, training only
    keypoints: Tensor  # (B, 9, 3) canonical keypoints of the queried object, object frame, metres
    target_R: Tensor  # (B, T, 3, 3) object-to-camera rotation, training diagnostics only
    target_t: Tensor  # (B, T, 3)

    def __post_init__(self) -> None:
        b, k, m = self.context_points.shape[:3]
        t = self.target_points.shape[1]
        h, w = self.context_rgb.shape[-2:]
        expected = {
            "context_rgb": (b, k, 3, h, w), "context_points": (b, k, m, 3), "context_pixels": (b, k, m),
            "context_seg": (b, k, m), "context_offsets": (b, k, m, KEYPOINTS, 3),
            "target_rgb": (b, t, 3, h, w), "target_points": (b, t, m, 3), "target_pixels": (b, t, m),
            "target_seg": (b, t, m), "target_offsets": (b, t, m, KEYPOINTS, 3),
            "keypoints": (b, KEYPOINTS, 3), "target_R": (b, t, 3, 3), "target_t": (b, t, 3),
        }
        for name, shape in expected.items():
            if tuple(getattr(self, name).shape) != shape:
                raise ValueError(f"PoseBatch.{name} has shape {tuple(getattr(self, name).shape)}, "
                                 f"expected {shape} (B={b}, K={k}, T={t}, M={m}, H={h}, W={w})")

    def to(self, device: torch.device | str) -> PoseBatch:
        return PoseBatch(**{f.name: getattr(self, f.name).to(device) for f in fields(self)})


@dataclass
class GraspBatch:
    """B objects, each with K labelled context grasps and T target grasps (the grasp kind)."""

    context_depth: Tensor  # (B, K, 1, 32, 32) float32: the GQ-CNN crop, camera z in metres
    context_z: Tensor  # (B, K, 1) float32: the grasp's fingertip depth, camera z in metres
    context_y: Tensor  # (B, K, 1) float32 in {0, 1}: the trial's outcome
    target_depth: Tensor  # (B, T, 1, 32, 32)
    target_z: Tensor  # (B, T, 1)
    target_y: Tensor  # (B, T, 1) ground truth (training and scoring only)

    def to(self, device: torch.device | str) -> GraspBatch:
        return GraspBatch(**{f.name: getattr(self, f.name).to(device) for f in fields(self)})

    def with_context(self, k: int) -> GraspBatch:
        """The same targets with the first ``k`` context grasps."""
        return GraspBatch(self.context_depth[:, :k], self.context_z[:, :k], self.context_y[:, :k],
                          self.target_depth, self.target_z, self.target_y)


@dataclass
class DiscoveryBatch:
    """B images for object discovery (the discovery kind): no labels, only pixels. ``slots`` and
    ``iterations`` ask for another slot count or number of refinement iterations than training's
    (test time: clevr6 -> clevr10, thesis Table 6.2); None keeps the method's own."""

    images: Tensor  # (B, 3, H, W) float32 in [0, 1]
    slots: int | None = None
    iterations: int | None = None

    def to(self, device: torch.device | str) -> DiscoveryBatch:
        return DiscoveryBatch(self.images.to(device), self.slots, self.iterations)


@dataclass
class DiscoveryPrediction:
    """What a discovery method's ``predict`` returns: the reconstruction and the slots' masks."""

    reconstruction: Tensor  # (B, 3, H, W) float32
    masks: Tensor  # (B, S, H, W) float32, summing to 1 over S; a slot past an image's count is all 0
    slots: Tensor  # (B,) int64: the slots each image used (mean-shift's vary)


@dataclass(frozen=True)
class TaskSpec:
    input_shape: tuple[int, ...]  # (C, H, W)
    label_dim: int
    label_kind: str = "vector"  # vector | angle (radians, periodic) | quaternion (w,x,y,z; q ~ -q) | binary
    label_period: float | None = None  # for angles, e.g. 2*pi


class Method:
    """Base class; subclasses set ``name``, ``version`` and ``defaults`` (hyperparameters)."""

    name: ClassVar[str]
    version: ClassVar[str]
    defaults: ClassVar[dict[str, Any]] = {}
    rules: ClassVar[dict[str, Rule]] = {}  # what each hyperparameter takes (`baselines.hyperparameters`)

    def __init__(self, spec: TaskSpec, hparams: dict[str, Any] | None = None, seed: int = 0,
                 device: str = "cpu", precision: str = "fp32") -> None:
        hyperparameters.check(self.name, self.defaults, self.rules, hparams or {})
        if precision not in PRECISIONS:
            raise ValueError(f"precision must be one of {', '.join(PRECISIONS)}, got {precision!r}")
        self.spec = spec
        self.hparams = {**self.defaults, **(hparams or {})}
        self.seed = seed
        self.device = torch.device(device)
        self.precision = precision

    def autocast(self) -> contextlib.AbstractContextManager:
        """The context a method runs its forward passes in: bfloat16 autocast on its device for
        ``precision="bf16"``, nothing for fp32. Parameters, gradients and optimiser state stay
        float32; the backward pass and the optimiser step run outside it (as torch recommends), and
        the parts that need float32 inside it are marked `float32`. Predictions leave a method in
        float32 whatever its precision."""
        if self.precision == "bf16":
            return torch.autocast(self.device.type, dtype=torch.bfloat16)
        return contextlib.nullcontext()

    @classmethod
    def describe(cls, hparams: dict[str, Any]) -> tuple[list[str], set[str]]:
        """How tables name a configuration: short words for its defining choices (e.g. ``["max",
        "FCL"]``) and the hyperparameters those words account for. Default: no words."""
        return [], set()

    def train_step(self, batch: Batch) -> dict[str, float]:
        raise NotImplementedError

    def predict(self, batch: Batch) -> torch.Tensor:
        """Predicted target labels, shape (B, T, D)."""
        raise NotImplementedError

    # Optional hooks of the evaluation analyses. Every method has them; a method overrides one where
    # it can do better than the default.

    def predict_context_sizes(self, batch: Batch, sizes: list[int]) -> list[torch.Tensor]:
        """`predict` with the first K contexts, for each K in ``sizes`` (the error against context
        size). Default: K by K through `predict`; a method that encodes each image once overrides it."""
        return [self.predict(Batch(batch.context_x[:, :k], batch.context_y[:, :k], batch.target_x,
                                   batch.target_y)) for k in sizes]

    def task_representation(self, batch: Batch) -> torch.Tensor | None:
        """(B, R): one vector per task from its context (the clustering analysis), or None where the
        method has no task representation (the default; the analysis is then skipped)."""
        return None

    def predict_with_offset_error(self, batch: PoseBatch) -> tuple[torch.Tensor, torch.Tensor | None]:
        """6D pose: `predict` and the (B, T) keypoint-offset L1 error of each target image (the
        thesis' "L1 Loss"), or None where the method predicts no offsets (the default)."""
        return self.predict(batch), None

    def state_dict(self) -> dict[str, Any]:
        raise NotImplementedError

    def load_state_dict(self, state: dict[str, Any]) -> None:
        raise NotImplementedError
