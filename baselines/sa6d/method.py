"""The few-shot pose methods: `SA6D` (thesis Sec. 5.4) with its ablations, and `Gen6DLike`.

SA6D, per test object: the base segmentor segments the references; a copy adapts to the object
(Eq. 5.1, `adaptation`); the positive segments give the object model and its diameter d (`clouds`).
Per query: the base segments, the one most similar to r* under the adapted copy, its back-projected
cloud; the region proposal registers the model to that cloud (FPFH, RANSAC, FGR: `registration`) and
keeps the translation; the selector picks the initial rotation from the crops s = d f / t_z
(`selector`); ICP refines the pose against the query segment's cloud.

Gen6D's refiner is a network learnt on ShapeNet and GSO renders; none is learnt here. In its place
ICP (SA6D's refinement module) starts from each of the selector's ``hypotheses`` best rotations and
the best fit (Open3D's fitness) stands; the Gen6D-like baseline, RGB only as Gen6D is, keeps its
selector's pose (no refiner at all). Ablations (``ablation``): ``no-rpm`` (the region from the whole-image
detector with the estimated diameter instead of the registration), ``no-rfm`` (no ICP), ``icp-only``
(the global registration's whole pose, then ICP: no selector).

``masks=gt`` is the thesis' GT-mask setting (Table 5.1's rows with the true mask): the benchmark hands
the object's true visible masks of the references and queries over, which stand in for the
segmentor and the adaptation; everything after them is the same. It measures what the segmentation
costs, and is not the protocol (which gives no mask).

``references`` and ``selection`` are the protocol's (read by `benchmarks.fewshot`, which draws the
references): 0 references is the protocol's default, 20 where the objects have them.
"""

from __future__ import annotations

import copy
import time
from typing import Any, ClassVar

import numpy as np
import torch

from baselines.api import Method, TaskSpec
from baselines.hyperparameters import AT_LEAST_ONE, NON_NEGATIVE, POSITIVE, Rule
from baselines.sa6d import adaptation, clouds, registration, selector
from baselines.sa6d.batches import STAGES, FewShotEpisode, FewShotPrediction, SegmentationBatch
from baselines.sa6d.meanshift import vmf_mean_shift
from baselines.sa6d.segmentor import UCNSegmentor, ucn_loss

ABLATIONS = ("none", "no-rpm", "no-rfm", "icp-only")
MASKS = ("predicted", "gt")
SELECTIONS = ("random", "fps")
PROTOCOL: dict[str, Any] = {"references": 0, "selection": "random"}
PROTOCOL_RULES: dict[str, Rule] = {"references": NON_NEGATIVE, "selection": Rule(choices=SELECTIONS)}


def _tensors(rgb: np.ndarray, depth: np.ndarray, K: np.ndarray, device: torch.device
             ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """(N, 3, H, W) RGB in [0, 1], (N, 3, H, W) XYZ and (N, H, W) valid of N images."""
    xyz = np.stack([clouds.xyz_map(d, k) for d, k in zip(depth, K, strict=True)])
    return (torch.from_numpy(rgb).permute(0, 3, 1, 2).float().div(255).to(device),
            torch.from_numpy(xyz).to(device), torch.from_numpy(depth > 0).to(device))


class SA6D(Method):
    name = "sa6d"
    version = "0.1.0"
    defaults: ClassVar[dict[str, Any]] = {
        **PROTOCOL,
        "ablation": "none",
        "masks": "predicted",  # or "gt": the true masks in place of the segmentor (Table 5.1's GT-mask rows)
        "width": 16,  # segmentor channels at full resolution (UCN: two ResNet-34 U-Nets)
        "dim": 16,  # embedding size (UCN: 64)
        "scale": 0.5,  # the segmentor sees the images resized by this (embeddings come back at full size)
        "lr": 1e-3,  # Adam, base segmentor training
        "kappa": 20.0,  # vMF mean-shift concentration
        "tau": 0.07,  # Eq. 5.1
        "positive": "centre",  # a reference's positive segment: under the reprojected centre (the
        # thesis) or "nearest" the centre in 3D (adaptation.positive_segments)
        "adapt_lr": 1e-3,  # Adam, online self-adaptation
        "adapt_layers": "head",  # what adapts: the embedding head (CPU budget) or all (the thesis)
        "stop_loss": 0.01,  # Eq. 5.1 summed over the positive pairs
        "max_iterations": 30,  # self-adaptation iterations at most (0: none, the base segmentor's)
        "voxel": 0.005,  # metres, the object model's grid
        "min_views": 2,  # references a model voxel must be seen in (the density filter)
        "hypotheses": 5,  # the selector's best rotations ICP starts from (the best fit is kept)
    }
    rules: ClassVar[dict[str, Rule]] = {
        **PROTOCOL_RULES, "ablation": Rule(choices=ABLATIONS), "masks": Rule(choices=MASKS),
        "width": AT_LEAST_ONE, "dim": Rule(2),
        "scale": Rule(0.125, 1.0),
        "lr": POSITIVE, "kappa": POSITIVE, "tau": POSITIVE, "adapt_lr": POSITIVE,
        "positive": Rule(choices=adaptation.POSITIVE_RULES),
        "adapt_layers": Rule(choices=("head", "all")), "stop_loss": NON_NEGATIVE,
        "max_iterations": NON_NEGATIVE, "voxel": POSITIVE, "min_views": AT_LEAST_ONE,
        "hypotheses": AT_LEAST_ONE,
    }

    def __init__(self, spec: TaskSpec, hparams: dict[str, Any] | None = None, seed: int = 0,
                 device: str = "cpu", precision: str = "fp32") -> None:
        super().__init__(spec, hparams, seed, device, precision)
        hp = self.hparams
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(seed)
            self.net = UCNSegmentor(hp["width"], hp["dim"], hp["scale"]).to(self.device)
        self.opt = torch.optim.Adam(self.net.parameters(), lr=hp["lr"])
        self.trained_steps = 0  # the segmentor's own steps (a checkpoint's: the step it was saved at)
        self.last_adaptation: dict[str, float] = {}

    @classmethod
    def describe(cls, hparams: dict[str, Any]) -> tuple[list[str], set[str]]:
        words = [] if hparams.get("ablation", "none") == "none" else [hparams["ablation"]]
        words += ["GT masks"] if hparams.get("masks") == "gt" else []
        return words, {"ablation", "masks"}

    def train_step(self, batch: SegmentationBatch) -> dict[str, float]:  # type: ignore[override]
        if batch.pretrained is not None:  # the task found this segmentor in its cache
            self.net.load_state_dict(batch.pretrained)
            return {}
        if len(batch.rgb) == 0:  # the cached segmentor's remaining steps
            return {}
        self.net.train()  # float32 whatever the precision: the cache (benchmarks.fewshot) shares it
        intra, inter = ucn_loss(self.net(batch.rgb, batch.xyz), batch.labels, batch.valid)
        loss = intra + inter
        self.opt.zero_grad()
        loss.backward()
        self.opt.step()
        self.trained_steps += 1
        return {"loss": float(loss.detach()), "intra": float(intra.detach()), "inter": float(inter.detach())}

    @torch.no_grad()
    def segment(self, rgb: torch.Tensor, xyz: torch.Tensor, valid: torch.Tensor
                ) -> tuple[np.ndarray, np.ndarray]:
        """Base-segmentor instances of N images (-1: no depth): (N, h, w) at the network's resolution,
        where mean-shift runs and representations are taken, and (N, H, W) at the images' (nearest)."""
        self.net.eval()
        embeddings = self.net.embed(self.net.features(rgb, xyz))
        low = _nearest(valid.float(), embeddings.shape[-2:]) > 0.5
        segments = np.stack([vmf_mean_shift(e.cpu(), v.cpu(), kappa=self.hparams["kappa"])
                             for e, v in zip(embeddings, low, strict=True)])
        full = _nearest(torch.from_numpy(segments).float(), tuple(rgb.shape[-2:])).long()
        full[~valid.cpu()] = -1
        return segments, full.numpy()

    def adapt_to(self, episode: FewShotEpisode
                 ) -> tuple[np.ndarray, np.ndarray, UCNSegmentor, adaptation.Adapted]:
        """The references' base segments (M, H, W), each one's positive segment id (-1: none), and a
        copy of the segmentor adapted to them by Eq. 5.1 (in eval mode) with the adaptation's result."""
        hp = self.hparams
        rgb, xyz, valid = _tensors(episode.ref_rgb, episode.ref_depth, episode.ref_K, self.device)
        low, segments = self.segment(rgb, xyz, valid)
        positive = adaptation.positive_segments(segments, episode.ref_K, episode.ref_t, hp["positive"],
                                                xyz.cpu().numpy())
        adapted = copy.deepcopy(self.net).train()
        result = adaptation.adapt(adapted, rgb, xyz, torch.from_numpy(low).to(self.device), positive,
                                  hp["tau"], hp["adapt_lr"], hp["stop_loss"], hp["max_iterations"],
                                  hp["adapt_layers"])
        return segments, positive, adapted.eval(), result

    def query_choice(self, episode: FewShotEpisode, i: int, adapted: UCNSegmentor, target: torch.Tensor
                     ) -> tuple[np.ndarray, int, float]:
        """Query i's base segments (H, W), the id of the one most similar to ``target`` (r*) under
        ``adapted`` (-1: none) and the top-1/top-2 confidence."""
        qrgb, qxyz, qvalid = _tensors(episode.query_rgb[i:i + 1], episode.query_depth[i:i + 1],
                                      episode.query_K[i:i + 1], self.device)
        seg_low, seg = self.segment(qrgb, qxyz, qvalid)
        with torch.no_grad():
            chosen, confidence = adaptation.query_segment(adapted.embed(adapted.features(qrgb, qxyz)),
                                                          torch.from_numpy(seg_low).to(self.device), target)
        return seg[0], chosen, confidence

    def predict(self, episode: FewShotEpisode) -> FewShotPrediction:  # type: ignore[override]
        hp = self.hparams
        true_masks = hp["masks"] == "gt"
        if true_masks and (episode.ref_masks is None or episode.query_masks is None):
            raise ValueError("masks=gt needs an episode with the true masks (benchmarks.fewshot gives them)")
        start = time.perf_counter()
        if true_masks:
            masks, result, adapted = episode.ref_masks, None, None
            positives = int(episode.ref_masks.any((1, 2)).sum())
        else:
            segments, positive, adapted, result = self.adapt_to(episode)
            masks = (segments == positive[:, None, None]) & (positive[:, None, None] >= 0)
            positives = int((positive >= 0).sum())
        model = clouds.object_model(episode.ref_depth, episode.ref_K, episode.ref_R, episode.ref_t, masks,
                                    hp["voxel"], min(hp["min_views"], max(1, positives)))
        diameter = clouds.diameter_of(model) if len(model) >= 4 else 0.1  # 0.1 m: nothing to measure
        ref_crops = selector.reference_crops(episode.ref_rgb, episode.ref_K, episode.ref_t, diameter)
        bank = selector.reference_bank(np.stack([
            selector.view_crop(im, dp, k, t, diameter) for im, dp, k, t in
            zip(episode.ref_rgb, episode.ref_depth, episode.ref_K, episode.ref_t, strict=True)]))
        self.last_adaptation = {"iterations": result.iterations if result else 0,
                                "loss": result.loss if result else 0.0, "diameter": diameter,
                                "model_points": len(model), "positives": positives}
        q = len(episode.query_rgb)
        per_object = (time.perf_counter() - start) / max(q, 1)  # amortised over the object's queries
        seconds = {s: np.zeros(q) for s in STAGES}
        R_out, t_out = np.zeros((q, 3, 3)), np.zeros((q, 3))
        q_segments, confidence = [], np.zeros(q)
        for i in range(q):
            seconds["adaptation"][i] = per_object
            tick = time.perf_counter()
            K, depth = episode.query_K[i], episode.query_depth[i]
            if true_masks:
                local, confidence[i] = clouds.back_project(depth, K, episode.query_masks[i]), 1.0
            else:
                seg, chosen, confidence[i] = self.query_choice(episode, i, adapted, result.target)
                q_segments.append(seg)
                local = clouds.back_project(depth, K, seg == chosen) if chosen >= 0 else np.zeros((0, 3))
            seconds["segmentation"][i] = time.perf_counter() - tick
            R_out[i], t_out[i] = self._pose(episode, i, model, local, diameter, ref_crops, bank, seconds)
        segments_out = np.stack(q_segments) if q_segments else None  # none with the true masks
        return FewShotPrediction(R_out, t_out, seconds, segments_out, confidence)

    def _pose(self, episode: FewShotEpisode, i: int, model: np.ndarray, local: np.ndarray, diameter: float,
              ref_crops: np.ndarray, bank: tuple[np.ndarray, np.ndarray], seconds: dict[str, np.ndarray]
              ) -> tuple[np.ndarray, np.ndarray]:
        """Query i's pose from its segment's cloud ``local``: the region proposal (seconds under
        "registration"), then the selector and ICP ("refinement")."""
        ablation = self.hparams["ablation"]
        K, image, depth = episode.query_K[i], episode.query_rgb[i], episode.query_depth[i]
        tick = time.perf_counter()
        whole = None
        if ablation == "no-rpm":
            t_init = selector.translation_from_box(K, *selector.detect(image, ref_crops), diameter)
        else:
            whole = (registration.global_registration(model, local, diameter, self.seed)
                     if len(model) and len(local) else None)
            if whole is not None:
                t_init = whole[:3, 3]
            elif len(local):  # too few points to register: the segment's centroid
                t_init = local.mean(0)
            else:
                t_init = selector.translation_from_box(K, *selector.detect(image, ref_crops), diameter)
        seconds["registration"][i] = time.perf_counter() - tick
        tick = time.perf_counter()
        if ablation == "icp-only":
            candidates = [whole if whole is not None else _pose_matrix(np.eye(3), t_init)]
        else:
            query_crop = selector.view_crop(image, depth, K, t_init, diameter)
            count = 1 if ablation == "no-rfm" else self.hparams["hypotheses"]
            rotations = selector.select(query_crop, bank, episode.ref_R, count)
            candidates = [_pose_matrix(R, t_init) for R in rotations]
        pose = candidates[0]
        if ablation != "no-rfm" and len(model):
            # ICP from each of the selector's best hypotheses; the best fit stands (in place of Gen6D's
            # learnt refiner)
            target = local if len(local) >= 10 else _ball(clouds.back_project(depth, K), t_init, diameter)
            fits = [registration.icp(model, target, c, diameter) for c in candidates]
            pose = max(fits, key=lambda fit: fit[1])[0]
        seconds["refinement"][i] = time.perf_counter() - tick
        return pose[:3, :3], pose[:3, 3]

    def state_dict(self) -> dict[str, Any]:
        return {"net": self.net.state_dict(), "opt": self.opt.state_dict(), "steps": self.trained_steps}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.net.load_state_dict(state["net"])
        self.opt.load_state_dict(state["opt"])
        self.trained_steps = int(state.get("steps", 0))  # a checkpoint saved before it counted: 0

    def segmentor_state(self) -> dict[str, torch.Tensor]:
        """The base segmentor's weights (what `benchmarks.fewshot` caches by its fingerprint)."""
        return self.net.state_dict()


def _nearest(maps: torch.Tensor, size: tuple[int, int]) -> torch.Tensor:
    """(N, H, W) maps resized to ``size`` by nearest neighbour."""
    return torch.nn.functional.interpolate(maps[:, None].float(), size=size, mode="nearest")[:, 0]


def _pose_matrix(R: np.ndarray, t: np.ndarray) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, :3], pose[:3, 3] = R, t
    return pose


def _ball(points: np.ndarray, centre: np.ndarray, diameter: float) -> np.ndarray:
    return points[np.linalg.norm(points - centre, axis=1) < 0.75 * diameter]


class Gen6DLike(Method):
    """Gen6D's detector and selector (`selector`) on RGB, given a diameter: the ground truth
    (``diameter`` 0, as Gen6D must be given it) or a fixed one in metres (the thesis' Table 5.4: 0.1
    and 0.5). Nothing here is learnt (Gen6D's networks are replaced by normalised cross-correlation,
    and its learnt refiner by nothing), so its training step does nothing."""

    name = "gen6d-like"
    version = "0.1.0"
    defaults: ClassVar[dict[str, Any]] = {**PROTOCOL, "diameter": 0.0}
    rules: ClassVar[dict[str, Rule]] = {**PROTOCOL_RULES, "diameter": NON_NEGATIVE}

    @classmethod
    def describe(cls, hparams: dict[str, Any]) -> tuple[list[str], set[str]]:
        d = hparams.get("diameter", 0.0)
        return ([f"d={d:g} m"] if d else ["GT diameter"]), {"diameter"}

    def train_step(self, batch: SegmentationBatch) -> dict[str, float]:  # type: ignore[override]  # noqa: ARG002
        return {}

    def predict(self, episode: FewShotEpisode) -> FewShotPrediction:  # type: ignore[override]
        diameter = self.hparams["diameter"] or episode.diameter
        ref_crops = selector.reference_crops(episode.ref_rgb, episode.ref_K, episode.ref_t, diameter)
        bank = selector.reference_bank(ref_crops)
        q = len(episode.query_rgb)
        seconds = {s: np.zeros(q) for s in STAGES}
        R_out, t_out = np.zeros((q, 3, 3)), np.zeros((q, 3))
        for i in range(q):
            K, image = episode.query_K[i], episode.query_rgb[i]
            tick = time.perf_counter()
            u, v, s = selector.detect(image, ref_crops)
            t_out[i] = selector.translation_from_box(K, u, v, s, diameter)
            seconds["registration"][i] = time.perf_counter() - tick
            tick = time.perf_counter()
            R_out[i] = selector.select(selector.crop(image, u, v, s), bank, episode.ref_R)[0]
            seconds["refinement"][i] = time.perf_counter() - tick
        return FewShotPrediction(R_out, t_out, seconds)

    def state_dict(self) -> dict[str, Any]:
        return {}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        pass
