"""``gaml`` / ``vanilla-ml`` and ``ffb6d-lite``: keypoint-voting 6D pose methods on `PoseBatch`es.

`GAML` (thesis ch. 4): the context's features and labels give z_kp and z_seg (Eq. 4.1-4.3); the
target points are segmented (Eq. 4.4), the points on the object vote for the 9 keypoints through
predicted offsets (Eq. 4.5, or the GNN of Eq. 4.7-4.9 when ``decoder="gaml"``), and the canonical
keypoints are fitted to the votes (Eq. 4.6). Extractor and decoders train end to end on the
targets' focal + L1 loss (Sec. 4.5.3); the offset decoder trains on the ground-truth object
points (as FFB6D, whose offset loss is masked by the labels), at prediction it runs on the points
segmented as the object (sigmoid > 0.5). For speed, a step trains the offsets of at most
``kp_points`` object points per target image, drawn uniformly (seeded, and checkpointed): an
unbiased estimate of each image's mean offset loss at a fraction of the GNN's cost, which grows
with points x keypoints x neighbours. The segmentation loss always covers every point.

`FFB6DLite`: the same extractor and widths without the context: segmentation from the point
feature alone and 9 x 3 offsets per point (`decoders.DirectOffsets`). Having no context to
exploit, it trains on every image of a batch, context and target alike (the conventional
instance-level recipe over all training objects); at prediction it ignores the context.

Prediction: (B, T, 12), R row-major then t, object to camera. Voting weights are 1 on the points
segmented as the object and 0 elsewhere; an image where no point is segmented votes with every
point, weighted by its probability (so a pose is always returned and the likeliest points
dominate). Only the ``vote_points`` most probable of them vote (FFB6D lets every object point
vote; on a CPU the offsets and the mean shift of a few hundred points per image cost more than
they add). The mean-shift bandwidth is ``vote_bandwidth`` times the keypoint diameter, so one
setting serves objects of any size (as ADD-0.1d is relative to the diameter).
"""

from __future__ import annotations

from typing import Any, ClassVar

import torch

from baselines.api import KEYPOINTS, Method, PoseBatch, TaskSpec, to_float32
from baselines.gaml.losses import focal_loss, offset_errors, offset_l1, per_image_mean
from baselines.gaml.network import DECODERS, PoseNetwork
from baselines.gaml.pose import pose_from_offsets
from baselines.gaml.voting import KERNELS
from baselines.hyperparameters import AT_LEAST_ONE, NON_NEGATIVE, POSITIVE, Rule

COMMON: dict[str, Any] = {
    "hidden": 128,  # width of the encoder and decoder FC layers (Table 4.7)
    "feature_dim": 64,  # per-point feature of the extractor
    "width": 16,  # channels of the CNN's first stage (then 2x, 4x)
    "point_width": 64,  # PointNet hidden width
    "length_scale": 0.1,  # metres: lengths enter the networks divided by it, offsets leave multiplied
    "lr": 1e-3,  # Adam
    "half_life": 0,  # steps over which the learning rate halves (exponential decay); 0: constant
    "seg_weight": 2.5,  # Sec. 4.5.3
    "kp_weight": 1.0,  # Sec. 4.5.3
    "focal_gamma": 2.0,
    "kp_points": 32,  # object points per target image whose offsets train a step (random; 0: all)
    "vote_points": 64,  # the most probable object points per target image that vote (0: all)
    "vote_kernel": "gaussian",  # gaussian | flat
    "vote_bandwidth": 0.1,  # mean-shift bandwidth as a fraction of the keypoint diameter
}


class KeypointPoseMethod(Method):
    """Training and prediction shared by GAML and FFB6DLite; subclasses say whether context is used."""

    rules: ClassVar[dict[str, Rule]] = {
        "decoder": Rule(choices=DECODERS), "neighbours": AT_LEAST_ONE, "hidden": AT_LEAST_ONE,
        "feature_dim": AT_LEAST_ONE, "width": AT_LEAST_ONE, "point_width": AT_LEAST_ONE,
        "length_scale": POSITIVE, "lr": POSITIVE, "half_life": NON_NEGATIVE, "seg_weight": NON_NEGATIVE,
        "kp_weight": NON_NEGATIVE,
        "focal_gamma": NON_NEGATIVE, "kp_points": NON_NEGATIVE, "vote_points": NON_NEGATIVE,
        "vote_kernel": Rule(choices=KERNELS), "vote_bandwidth": POSITIVE,
    }

    contextual: ClassVar[bool]

    def __init__(self, spec: TaskSpec | None = None, hparams: dict[str, Any] | None = None, seed: int = 0,
                 device: str = "cpu", precision: str = "fp32") -> None:
        spec = spec or TaskSpec((3, 0, 0), 12)
        super().__init__(spec, hparams, seed, device, precision)
        hp = self.hparams  # checked against `rules` by Method
        decoder = hp["decoder"] if self.contextual else None
        if spec.input_shape[0] != 3:
            raise ValueError(f"{self.name} takes RGB images (3 channels), got {spec.input_shape[0]}")
        # The initial weights are a function of the seed alone; the global RNG is left as found.
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(seed)
            self.net = PoseNetwork(decoder, hp.get("neighbours", 8), hp["hidden"], hp["feature_dim"],
                                   hp["width"], hp["point_width"], hp["length_scale"]).to(self.device)
        self.opt = torch.optim.Adam(self.net.parameters(), lr=hp["lr"])
        self.generator = torch.Generator().manual_seed(seed)  # the kp_points draws
        self.steps = 0

    def _all_features(self, batch: PoseBatch) -> torch.Tensor:
        """Per-point features (B, K + T, M, F) of the context images, then the targets: one pass."""
        return self.net.features(torch.cat([batch.context_rgb, batch.target_rgb], 1),
                                 torch.cat([batch.context_points, batch.target_points], 1),
                                 torch.cat([batch.context_pixels, batch.target_pixels], 1))

    def _training_set(self, batch: PoseBatch
                      ) -> tuple[torch.Tensor, torch.Tensor | None, torch.Tensor, torch.Tensor]:
        """Features (B, N, M, F) of the images trained on, z_kp, and their seg and offset labels."""
        raise NotImplementedError

    def _prediction_set(self, batch: PoseBatch) -> tuple[torch.Tensor, torch.Tensor | None]:
        """Features (B, T, M, F) of the targets and z_kp."""
        raise NotImplementedError

    def train_step(self, batch: PoseBatch) -> dict[str, float]:
        batch = batch.to(self.device)
        hp = self.hparams
        self.net.train()
        with self.autocast():  # the losses run in float32 (baselines.api.float32)
            features, z_kp, seg, offsets = self._training_set(batch)
            seg_loss = focal_loss(self.net.segment(features, z_kp), seg, hp["focal_gamma"])
            on = self._offset_points(seg > 0.5)
            b, n = seg.shape[:2]
            image = torch.arange(b * n, device=seg.device).view(b, n, 1).expand(seg.shape)[on]
            pred = self.net.offsets(features, on, z_kp, batch.keypoints)
            kp_loss = offset_l1(pred, offsets[on], image, b * n)
        loss = hp["seg_weight"] * seg_loss + hp["kp_weight"] * kp_loss
        self.opt.zero_grad(set_to_none=True)
        loss.backward()
        for group in self.opt.param_groups:
            group["lr"] = self.learning_rate()
        self.opt.step()
        self.steps += 1
        return {"loss": float(loss.detach()), "seg_loss": float(seg_loss.detach()),
                "kp_loss": float(kp_loss.detach())}

    def learning_rate(self) -> float:
        """The step's learning rate: ``lr``, halved every ``half_life`` steps already taken (a function
        of the step count alone, which the checkpoint keeps, so a resumed run goes on as it was)."""
        hp = self.hparams
        return hp["lr"] * 0.5 ** (self.steps / hp["half_life"]) if hp["half_life"] else hp["lr"]

    def _offset_points(self, on: torch.Tensor) -> torch.Tensor:
        """At most ``kp_points`` of each image's object points (B, N, M), drawn uniformly."""
        keep = self.hparams["kp_points"]
        if not keep or keep >= on.shape[-1]:
            return on
        score = torch.rand(on.shape, generator=self.generator).to(on.device)
        score = score.masked_fill(~on, 2.0)  # object points first
        chosen = torch.zeros_like(on).scatter_(-1, score.topk(keep, -1, largest=False).indices, True)
        return chosen & on

    @torch.no_grad()
    def predict(self, batch: PoseBatch) -> torch.Tensor:
        """Poses (B, T, 12): R row-major, then t (metres)."""
        return self.predict_with_offset_error(batch)[0]

    @torch.no_grad()
    def predict_with_offset_error(self, batch: PoseBatch) -> tuple[torch.Tensor, torch.Tensor]:
        """Poses (B, T, 12) and each target's keypoint-offset L1 error (B, T), NaN for an image with no
        point on the object: the training loss's L1 (sum over xyz, mean over the 9 keypoints) of
        the offsets predicted at the object's true points, averaged over them (metres); the thesis'
        "L1 Loss" columns (Tables 4.3, 4.4, 4.6), which measure the offsets apart from segmentation
        and voting."""
        batch = batch.to(self.device)
        self.net.eval()
        with self.autocast():
            features, z_kp = self._prediction_set(batch)
            logits = self.net.segment(features, z_kp)
        prob = torch.sigmoid(to_float32(logits))  # (B, T, M)
        selected = prob > 0.5
        nothing = ~selected.any(-1, keepdim=True)  # fall back to every point, weighted by prob
        weights = torch.where(nothing, prob, selected.to(prob.dtype))
        keep = self.hparams["vote_points"]
        if keep and keep < prob.shape[-1]:
            weights = weights * torch.zeros_like(selected).scatter_(-1, prob.topk(keep, -1).indices, True)
        run = weights > 0  # the voting points
        on = batch.target_seg > 0.5  # the object's true points, for the offset error
        needed = run | on  # one decoder pass for both: a point's offsets do not depend on the others
        offsets = prob.new_zeros(*prob.shape, KEYPOINTS, 3)
        with self.autocast():
            offsets[needed] = to_float32(self.net.offsets(features, needed, z_kp, batch.keypoints))
        keypoints = batch.keypoints[:, None].expand(*prob.shape[:2], KEYPOINTS, 3)
        poses = pose_from_offsets(batch.target_points, offsets * run[..., None, None], weights, keypoints,
                                  self.hparams["vote_bandwidth"], self.hparams["vote_kernel"])
        b, t = on.shape[:2]
        image = torch.arange(b * t, device=on.device).view(b, t, 1).expand(on.shape)[on]
        error = per_image_mean(offset_errors(offsets[on], batch.target_offsets[on]), image, b * t)
        return poses, error.view(b, t)

    def state_dict(self) -> dict[str, Any]:
        return {"net": self.net.state_dict(), "opt": self.opt.state_dict(), "steps": self.steps,
                "generator": self.generator.get_state()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.net.load_state_dict(state["net"])
        self.opt.load_state_dict(state["opt"])
        self.steps = int(state["steps"])
        self.generator.set_state(state["generator"])


class GAML(KeypointPoseMethod):
    """The meta-learner; ``decoder="vanilla-ml"`` is the thesis' Vanilla-ML."""

    name = "gaml"
    version = "1.0.0"
    contextual = True
    defaults: ClassVar[dict[str, Any]] = {
        "decoder": "gaml",  # gaml (GNN, Eq. 4.7-4.9) | vanilla-ml (MLP, Eq. 4.5)
        "neighbours": 8,  # k of the keypoint graph (Sec. 4.5.3); 3 is Table 4.8's ablation
        **COMMON,
    }

    def _features_and_latent(self, batch: PoseBatch) -> tuple[torch.Tensor, torch.Tensor | None]:
        k = batch.context_rgb.shape[1]
        features = self._all_features(batch)
        z_kp = self.net.latent(features[:, :k], batch.context_offsets, batch.context_seg)
        return features[:, k:], z_kp

    def _training_set(self, batch: PoseBatch
                      ) -> tuple[torch.Tensor, torch.Tensor | None, torch.Tensor, torch.Tensor]:
        return (*self._features_and_latent(batch), batch.target_seg, batch.target_offsets)

    def _prediction_set(self, batch: PoseBatch) -> tuple[torch.Tensor, torch.Tensor | None]:
        return self._features_and_latent(batch)


class FFB6DLite(KeypointPoseMethod):
    """The context-free, instance-level baseline: trains on all images, ignores the context."""

    name = "ffb6d-lite"
    version = "1.0.0"
    contextual = False
    defaults: ClassVar[dict[str, Any]] = dict(COMMON)

    def _training_set(self, batch: PoseBatch
                      ) -> tuple[torch.Tensor, torch.Tensor | None, torch.Tensor, torch.Tensor]:
        return (self._all_features(batch), None, torch.cat([batch.context_seg, batch.target_seg], 1),
                torch.cat([batch.context_offsets, batch.target_offsets], 1))

    def _prediction_set(self, batch: PoseBatch) -> tuple[torch.Tensor, torch.Tensor | None]:
        return self.net.features(batch.target_rgb, batch.target_points, batch.target_pixels), None
