"""A toy `PoseBatch`: each task is a box of random size and colour, seen by a pinhole camera in
random poses. Object seed points lie on the box's surface, background points on a plane behind
it; keypoints are the 8 corners and the centre, so every label is exact. A box point's colour
mixes the box's colour with its octant's (x, y, z > 0 as red, green, blue), a texture that tells
the box's symmetric poses apart."""

from __future__ import annotations

import torch

from baselines.api import PoseBatch

CORNERS = torch.tensor([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)])


def random_rotations(n: int, g: torch.Generator) -> torch.Tensor:
    """(n, 3, 3) rotations, uniform (QR of a Gaussian matrix with the sign fixed)."""
    q, r = torch.linalg.qr(torch.randn(n, 3, 3, generator=g, dtype=torch.float64))
    q = q * torch.sign(torch.diagonal(r, dim1=-2, dim2=-1))[:, None, :]
    q[torch.linalg.det(q) < 0, :, 0] *= -1
    return q.float()


def box_keypoints(extents: torch.Tensor) -> torch.Tensor:
    """(B, 3) box sizes -> (B, 9, 3): corners, then the centre."""
    return torch.cat([CORNERS * extents[:, None], torch.zeros(len(extents), 1, 3)], 1)


def _surface(extents: torch.Tensor, m: int, g: torch.Generator) -> torch.Tensor:
    """(N, 3) box sizes -> (N, m, 3) points uniform on the faces' parameters (object frame)."""
    n = len(extents)
    p = torch.rand(n, m, 3, generator=g) - 0.5
    axis = torch.randint(0, 3, (n, m), generator=g)
    side = torch.randint(0, 2, (n, m), generator=g).float() - 0.5
    p.scatter_(2, axis[..., None], side[..., None])
    return p * extents[:, None]


def box_batch(g: torch.Generator, tasks: int = 2, k: int = 3, t: int = 4, m: int = 64, size: int = 32,
              on_object: float = 0.5, rotate: bool = True) -> PoseBatch:
    """``rotate=False`` keeps every box axis-aligned: the offsets then follow from the points alone,
    an easy task to check that training works at all in a few steps."""
    n = k + t
    extents = 0.08 + 0.12 * torch.rand(tasks, 3, generator=g)
    colour = torch.rand(tasks, 3, generator=g)
    keypoints = box_keypoints(extents)
    rotation = random_rotations(tasks * n, g).view(tasks, n, 3, 3) if rotate else torch.eye(3).expand(
        tasks, n, 3, 3)
    translation = torch.cat([0.1 * torch.rand(tasks, n, 2, generator=g) - 0.05,
                             0.5 + 0.2 * torch.rand(tasks, n, 1, generator=g)], -1)
    focal, centre = 1.2 * size, size / 2
    # on the object: surface points in the camera frame, projected to pixels
    m_obj = int(round(on_object * m))
    local = _surface(extents.repeat_interleave(n, 0), m_obj, g).view(tasks, n, m_obj, 3)
    obj = local @ rotation.transpose(-1, -2) + translation[:, :, None]
    u_obj = (focal * obj[..., 0] / obj[..., 2] + centre).long().clamp(0, size - 1)
    v_obj = (focal * obj[..., 1] / obj[..., 2] + centre).long().clamp(0, size - 1)
    # background: random pixels on a plane at about 0.9 m
    u_bg = torch.randint(0, size, (tasks, n, m - m_obj), generator=g)
    v_bg = torch.randint(0, size, (tasks, n, m - m_obj), generator=g)
    z_bg = 0.9 + 0.02 * torch.rand(tasks, n, m - m_obj, generator=g)
    bg = torch.stack([(u_bg + 0.5 - centre) * z_bg / focal, (v_bg + 0.5 - centre) * z_bg / focal, z_bg], -1)
    points = torch.cat([obj, bg], 2)
    pixels = torch.cat([v_obj * size + u_obj, v_bg * size + u_bg], 2)
    seg = torch.cat([torch.ones(tasks, n, m_obj), torch.zeros(tasks, n, m - m_obj)], 2)
    order = torch.rand(tasks, n, m, generator=g).argsort(-1)  # mix object and background points
    points = points.gather(2, order[..., None].expand(-1, -1, -1, 3))
    pixels, seg = pixels.gather(2, order), seg.gather(2, order)
    keypoints_cam = keypoints[:, None] @ rotation.transpose(-1, -2) + translation[:, :, None]  # (B, N, 9, 3)
    offsets = keypoints_cam[:, :, None] - points[..., None, :]
    # images: dim noise, the object's pixels painted in its colour
    rgb = 0.4 * torch.rand(tasks, n, 3, size * size, generator=g)
    octant = torch.cat([(local > 0).float(), torch.zeros(tasks, n, m - m_obj, 3)], 2).gather(
        2, order[..., None].expand(-1, -1, -1, 3)).transpose(2, 3)  # (B, N, 3, M)
    paint = (0.5 * colour[:, None, :, None] + 0.5 * octant) * seg[:, :, None] + rgb.gather(
        3, pixels[:, :, None].expand(-1, -1, 3, -1)) * (1 - seg[:, :, None])
    rgb = rgb.scatter(3, pixels[:, :, None].expand(-1, -1, 3, -1), paint).view(tasks, n, 3, size, size)
    c, tt = slice(0, k), slice(k, n)
    return PoseBatch(rgb[:, c], points[:, c], pixels[:, c], seg[:, c], offsets[:, c],
                     rgb[:, tt], points[:, tt], pixels[:, tt], seg[:, tt], offsets[:, tt],
                     keypoints, rotation[:, tt], translation[:, tt])
