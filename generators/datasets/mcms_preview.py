"""What `mvgen preview` draws on an MCMS image: the modal masks (tinted), the 3D bounding box and
the projected keypoints of every object, the queried object's thicker, all from the stored
poses, so a box or keypoint off its object shows a label error."""

from __future__ import annotations

import itertools

import cv2
import numpy as np

from generators.datasets.masks import PALETTE

_EDGES = [(a, b) for a, b in itertools.combinations(range(8), 2) if bin(a ^ b).count("1") == 1]


def box_corners(extents: np.ndarray) -> np.ndarray:
    """(8, 3) corners of a box centred on the origin; corner i has bit k set for +extent along k."""
    signs = np.array([[1.0 if (i >> k) & 1 else -1.0 for k in range(3)] for i in range(8)])
    return 0.5 * signs * np.asarray(extents, float)


def project(points_obj: np.ndarray, R: np.ndarray, t: np.ndarray, K: np.ndarray) -> np.ndarray:
    cam = points_obj @ R.T + t
    uv = cam @ K.T
    return uv[:, :2] / uv[:, 2:3]


def annotate(image: np.ndarray, row: dict) -> np.ndarray:
    if "mask" not in row or "R" not in row:
        return image
    out = image.astype(np.float32)
    mask = np.asarray(row["mask"])
    tint = PALETTE[mask].astype(np.float32)
    out = np.where(mask[..., None] > 0, 0.6 * out + 0.4 * tint, out)
    out = np.ascontiguousarray(np.clip(out, 0, 255).astype(np.uint8))
    K = np.asarray(row["K"]).reshape(3, 3)
    dot = max(1, round(max(image.shape[:2]) / 100))
    for k in reversed(range(int(row["num_objects"]))):
        R, t = np.asarray(row["R"])[k], np.asarray(row["t"])[k]
        colour = tuple(int(c) for c in PALETTE[k + 1])
        width = 2 if k == 0 else 1
        corners = project(box_corners(np.asarray(row["extents"])[k]), R, t, K)
        for a, b in _EDGES:
            cv2.line(
                out,
                tuple(int(round(v)) for v in corners[a]),
                tuple(int(round(v)) for v in corners[b]),
                colour,
                width,
                cv2.LINE_AA,
            )
        for u, v in np.asarray(row["keypoints_2d"])[k]:
            cv2.circle(
                out,
                (int(round(u)), int(round(v))),
                dot + width - 1,
                (255, 255, 255) if k == 0 else colour,
                -1,
                cv2.LINE_AA,
            )
    return out
