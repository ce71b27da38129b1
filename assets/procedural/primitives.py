"""Mesh primitives and placement helpers for category builders.

Conventions, for every function here:

- Units are metres; angles are radians.
- Right-handed frame, z up. A primitive with an axis (cylinder, cone, lathe, extrusion) has it
  along +z and is centred on the origin unless the docstring says otherwise; rotate and translate
  it into place with the helpers at the bottom (`rotate`, `translate`, `align`, `rod`).
- Many pieces of one kind are one call and one mesh, with no Python loop per piece: `boxes`,
  `rods`, `tile` (copies of a mesh). `box` and `rod` are their one-piece cases.
- Every function returns a new `trimesh.Trimesh` built with ``process=False`` (no vertex merging,
  so building stays fast and sharp edges keep their own vertices for crisp shading). Closed
  solids have outward-facing triangles. Inputs are never modified.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import numpy as np
import trimesh
from scipy.spatial import ConvexHull

ArrayLike = Sequence[float] | np.ndarray

_EPS = 1e-12


def _mesh(vertices: np.ndarray, faces: np.ndarray) -> trimesh.Trimesh:
    return trimesh.Trimesh(
        np.ascontiguousarray(vertices, dtype=np.float64),
        np.ascontiguousarray(faces, dtype=np.int64),
        process=False,
    )


def _signed_volume(vertices: np.ndarray, faces: np.ndarray) -> float:
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def _outward(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Flip all faces if the (closed) surface is wound inwards."""
    return faces[:, ::-1] if _signed_volume(vertices, faces) < 0 else faces


# --------------------------------------------------------------------------------------------
# Solids
# --------------------------------------------------------------------------------------------


def _unit_box() -> tuple[np.ndarray, np.ndarray]:
    vertices, faces = [], []
    for axis in range(3):
        u, v = (axis + 1) % 3, (axis + 2) % 3
        for sign in (1.0, -1.0):
            corners = np.zeros((4, 3))
            corners[:, axis] = sign * 0.5
            corners[:, u] = np.array([-1, 1, 1, -1]) * 0.5
            corners[:, v] = np.array([-1, -1, 1, 1]) * 0.5 * sign
            base = 4 * len(vertices)
            vertices.append(corners)
            faces += [[base, base + 1, base + 2], [base, base + 2, base + 3]]
    return np.concatenate(vertices), np.asarray(faces, dtype=np.int64)


_BOX_VERTICES, _BOX_FACES = _unit_box()  # the unit cube, centred; each face has its own 4 vertices


def box(extents: ArrayLike) -> trimesh.Trimesh:
    """Axis-aligned box with the given (x, y, z) extents, centred on the origin.

    Each face has its own four vertices, so edges stay sharp under smooth shading.
    """
    return boxes((0.0, 0.0, 0.0), extents)


def boxes(centres: ArrayLike, extents: ArrayLike) -> trimesh.Trimesh:
    """Many axis-aligned boxes as one mesh: box k is a `box` of ``extents[k]`` centred on
    ``centres[k]``. ``centres`` is (K, 3) (or one point); ``extents`` is (K, 3) or one (x, y, z)
    shared by all. Built without a Python loop, so dozens of slats or books stay cheap.
    """
    c = np.atleast_2d(np.asarray(centres, dtype=np.float64))
    e = np.broadcast_to(np.asarray(extents, dtype=np.float64), c.shape)
    vertices = c[:, None] + e[:, None] * _BOX_VERTICES[None]
    faces = _BOX_FACES[None] + len(_BOX_VERTICES) * np.arange(len(c))[:, None, None]
    return _mesh(vertices.reshape(-1, 3), faces.reshape(-1, 3))


def convex_hull(points: ArrayLike) -> trimesh.Trimesh:
    """Convex hull of a 3D point cloud (for wedges, rounded boxes, collision shapes)."""
    points = np.asarray(points, dtype=np.float64)
    hull = ConvexHull(points)
    used, faces = np.unique(hull.simplices, return_inverse=True)
    faces = faces.reshape(-1, 3)
    vertices = points[used]
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    wrong = np.einsum("ij,ij->i", np.cross(b - a, c - a), hull.equations[:, :3]) < 0
    faces[wrong] = faces[wrong][:, ::-1]
    return _mesh(vertices, faces)


def rounded_box(extents: ArrayLike, radius: float, segments: int = 4) -> trimesh.Trimesh:
    """Box with all edges and corners rounded by ``radius`` (clipped to half the smallest extent).

    ``segments`` is the number of facets along a quarter of the rounding.
    """
    h = np.asarray(extents, dtype=np.float64) / 2.0
    radius = float(min(radius, h.min() * 0.999))
    cx, cy, cz = h - radius
    s = segments + 1
    # A UV sphere of radius ``radius`` whose octants are pushed out to the core box's corners;
    # duplicated rows and columns at the octant seams span the flat faces.
    t = np.linspace(0.0, np.pi / 2.0, s)
    theta = np.concatenate([t, t + np.pi / 2.0])
    phi = np.concatenate([t + q * np.pi / 2.0 for q in range(4)])
    sz = np.repeat([1.0, -1.0], s)
    sx = np.repeat([1.0, -1.0, -1.0, 1.0], s)
    sy = np.repeat([1.0, 1.0, -1.0, -1.0], s)
    th, ph = np.meshgrid(theta, phi, indexing="ij")
    vertices = np.stack(
        [
            sx[None, :] * cx + radius * np.sin(th) * np.cos(ph),
            sy[None, :] * cy + radius * np.sin(th) * np.sin(ph),
            sz[:, None] * cz + radius * np.cos(th),
        ],
        -1,
    ).reshape(-1, 3)
    rows, cols = 2 * s, 4 * s
    idx = np.arange(rows * cols).reshape(rows, cols)
    a, b = idx[:-1], idx[1:]
    a1, b1 = np.roll(a, -1, 1), np.roll(b, -1, 1)
    faces = np.concatenate(
        [np.stack([a, b, b1], -1).reshape(-1, 3), np.stack([a, b1, a1], -1).reshape(-1, 3)]
    )
    centroids = vertices[faces].mean(1)
    normals = np.cross(
        vertices[faces[:, 1]] - vertices[faces[:, 0]], vertices[faces[:, 2]] - vertices[faces[:, 0]]
    )
    if np.einsum("ij,ij->", normals, centroids) < 0:
        faces = faces[:, ::-1]
    faces = faces[np.linalg.norm(normals, axis=1) > 1e-12 * radius * radius]  # pole slivers
    top, bottom = idx[0, ::s], idx[-1, ::s]  # one vertex per quadrant, counter-clockwise
    caps = np.array(
        [
            [top[0], top[1], top[2]],
            [top[0], top[2], top[3]],
            [bottom[0], bottom[2], bottom[1]],
            [bottom[0], bottom[3], bottom[2]],
        ]
    )
    return _mesh(vertices, np.concatenate([faces, caps]))


def lathe(
    profile: ArrayLike, segments: int = 32, closed: bool = False, crease: float = 0.6
) -> trimesh.Trimesh:
    """Revolve a 2D profile of (radius, z) points once around the z axis.

    A profile that starts and ends on the axis (radius 0) gives a closed solid, e.g.
    ``[(0, 0), (r, 0), (r, h), (0, h)]`` is a cylinder; ``closed=True`` joins the last point to
    the first (a ring such as a tube wall). Orientation of a closed profile does not matter: the
    result is wound outwards. Corners of the profile that turn by more than ``crease`` radians
    get duplicated vertices, so they stay sharp under smooth shading.
    """
    prof = np.asarray(profile, dtype=np.float64)
    if prof.ndim != 2 or prof.shape[1] != 2 or len(prof) < 2 or (prof[:, 0] < -_EPS).any():
        raise ValueError("lathe profile must be (N >= 2, 2) points (radius >= 0, z)")
    if closed:
        prof = np.vstack([prof, prof[:1]])
    # Duplicate sharp interior corners (and the seam of a closed profile).
    d = np.diff(prof, axis=0)
    d /= np.maximum(np.linalg.norm(d, axis=1, keepdims=True), _EPS)
    turn = np.arccos(np.clip(np.einsum("ij,ij->i", d[:-1], d[1:]), -1.0, 1.0))
    sharp = set((np.flatnonzero(turn > crease) + 1).tolist())
    points, joined = [], []  # joined[i]: point i forms a strip with point i + 1
    for i, p in enumerate(prof):
        if i in sharp:  # the first copy ends the incoming strip, the second starts the next
            points.append(p)
            joined.append(False)
        points.append(p)
        joined.append(True)
    points = np.asarray(points)
    strips = [i for i in range(len(points) - 1) if joined[i]]
    angles = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    cos, sin = np.cos(angles), np.sin(angles)
    vertices, rows = [], []  # rows[i]: vertex indices of point i (length 1 for a pole)
    count = 0
    for r, z in points:
        if r <= _EPS:
            vertices.append([[0.0, 0.0, z]])
            rows.append(np.full(segments, count))
            count += 1
        else:
            vertices.append(np.stack([r * cos, r * sin, np.full(segments, z)], 1))
            rows.append(np.arange(count, count + segments))
            count += segments
    k = np.arange(segments)
    faces = []
    for i in strips:
        a, b = rows[i], rows[i + 1]
        a_pole, b_pole = a[0] == a[-1], b[0] == b[-1]
        if a_pole and b_pole:
            continue
        if not a_pole:
            faces.append(np.stack([a[k], a[(k + 1) % segments], b[(k + 1) % segments]], 1))
        if not b_pole:
            faces.append(np.stack([a[k], b[(k + 1) % segments], b[k]], 1))
    vertices = np.concatenate(vertices)
    faces = np.concatenate(faces)
    return _mesh(vertices, _outward(vertices, faces))


def frustum(radius_bottom: float, radius_top: float, height: float, segments: int = 32) -> trimesh.Trimesh:
    """Truncated cone along z, centred on the origin; ``radius_top=0`` gives a cone."""
    z = height / 2.0
    profile = [(0.0, -z), (radius_bottom, -z), (radius_top, z), (0.0, z)]
    return lathe(profile, segments)


def cylinder(radius: float, height: float, segments: int = 32, inner_radius: float = 0.0) -> trimesh.Trimesh:
    """Cylinder along z, centred on the origin; ``inner_radius > 0`` makes it a tube.

    A solid cylinder is a scaled copy of one lathed unit cylinder per segment count (the same
    vertices `frustum` gives, without revolving the profile again).
    """
    if inner_radius <= 0.0:
        vertices, faces = _unit_cylinder(segments)
        return _mesh(vertices * (radius, radius, height), faces.copy())
    z = height / 2.0
    ring = [(inner_radius, -z), (radius, -z), (radius, z), (inner_radius, z)]
    return lathe(ring, segments, closed=True)


@functools.cache
def _unit_cylinder(segments: int) -> tuple[np.ndarray, np.ndarray]:
    """Radius 1, height 1, centred; read-only arrays shared by `cylinder` and `rods`."""
    unit = frustum(1.0, 1.0, 1.0, segments)
    vertices, faces = np.array(unit.vertices), np.array(unit.faces)
    vertices.setflags(write=False)
    faces.setflags(write=False)
    return vertices, faces


def sphere(radius: float, segments: int = 24) -> trimesh.Trimesh:
    """UV sphere centred on the origin with ``segments`` facets around the equator."""
    t = np.linspace(-np.pi / 2.0, np.pi / 2.0, max(segments // 2, 2) + 1)
    profile = np.stack([radius * np.cos(t), radius * np.sin(t)], 1)
    profile[[0, -1], 0] = 0.0
    return lathe(profile, segments, crease=np.pi)


def ellipsoid(radii: ArrayLike, segments: int = 24) -> trimesh.Trimesh:
    """Ellipsoid with semi-axes (rx, ry, rz), centred on the origin."""
    return scale(sphere(1.0, segments), radii)


def sweep(
    path: ArrayLike,
    profile: float | ArrayLike,
    segments: int = 16,
    closed: bool = False,
    scales: ArrayLike | None = None,
) -> trimesh.Trimesh:
    """Sweep a cross-section along a 3D polyline (tubes, handles, frames, tyres).

    ``profile`` is a radius (a circle with ``segments`` points) or an (M, 2) polygon in the
    plane normal to the path, centred on the path. ``scales`` (one per path point) tapers it.
    ``closed=True`` joins the end of the path to its start (a ring); otherwise both ends get flat
    caps. Frames are parallel-transported, so the tube does not twist; at sharp corners the tube
    narrows, so round the corners of the path (e.g. with `arc_points`).
    """
    path = np.asarray(path, dtype=np.float64)
    n = len(path)
    if path.ndim != 2 or path.shape[1] != 3 or n < 2:
        raise ValueError("sweep path must be (N >= 2, 3) points")
    if np.isscalar(profile):
        a = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
        section = float(profile) * np.stack([np.cos(a), np.sin(a)], 1)
    else:
        section = np.asarray(profile, dtype=np.float64)
    m = len(section)
    s = np.ones(n) if scales is None else np.asarray(scales, dtype=np.float64)
    if closed:
        tangents = np.roll(path, -1, 0) - np.roll(path, 1, 0)
    else:
        tangents = np.gradient(path, axis=0)
    tangents /= np.maximum(np.linalg.norm(tangents, axis=1, keepdims=True), _EPS)
    # Initial normal: the path's plane normal when it is planar, else any perpendicular.
    spread = path - path.mean(0)
    plane_normal = np.linalg.svd(spread, full_matrices=False)[2][-1] if n >= 3 else None
    seed = plane_normal
    if seed is None or abs(seed @ tangents[0]) > 0.9:
        seed = np.eye(3)[np.argmin(np.abs(tangents[0]))]
    normals = np.empty_like(path)
    nrm = seed - (seed @ tangents[0]) * tangents[0]
    for i in range(n):
        nrm = nrm - (nrm @ tangents[i]) * tangents[i]
        nrm /= max(np.linalg.norm(nrm), _EPS)
        normals[i] = nrm
    if closed:  # spread any twist left at the seam evenly along the loop
        end = normals[-1] - (normals[-1] @ tangents[0]) * tangents[0]
        end /= max(np.linalg.norm(end), _EPS)
        twist = np.arctan2(np.cross(end, normals[0]) @ tangents[0], end @ normals[0])
        angle = (twist * np.arange(n) / n)[:, None]
        normals = normals * np.cos(angle) + np.cross(tangents, normals) * np.sin(angle)
    binormals = np.cross(tangents, normals)
    rings = (
        path[:, None, :]
        + (s[:, None, None] * section[None, :, 0:1]) * normals[:, None, :]
        + (s[:, None, None] * section[None, :, 1:2]) * binormals[:, None, :]
    )
    vertices = rings.reshape(-1, 3)
    k = np.arange(m)
    idx = np.arange(n * m).reshape(n, m)
    pairs = [(i, (i + 1) % n) for i in range(n if closed else n - 1)]
    faces = [np.stack([idx[i, k], idx[j, (k + 1) % m], idx[i, (k + 1) % m]], 1) for i, j in pairs]
    faces += [np.stack([idx[i, k], idx[j, k], idx[j, (k + 1) % m]], 1) for i, j in pairs]
    faces = np.concatenate(faces)
    if not closed:  # flat caps: their own vertices (sharp rim) and a centre vertex each
        caps_v, caps_f = [], []
        base = len(vertices)
        for end, flip in ((0, False), (n - 1, True)):
            ring = rings[end]
            caps_v += [ring, path[end][None]]
            centre = base + m
            tri = np.stack([np.full(m, centre), base + k, base + (k + 1) % m], 1)
            caps_f.append(tri[:, ::-1] if flip else tri)
            base += m + 1
        vertices = np.concatenate([vertices, *caps_v])
        faces = np.concatenate([faces, *caps_f])
    return _mesh(vertices, _outward(vertices, faces))


def torus(
    major_radius: float,
    minor_radius: float,
    arc: float = 2.0 * np.pi,
    major_segments: int = 32,
    minor_segments: int = 12,
) -> trimesh.Trimesh:
    """Torus in the xy plane around the z axis, centred on the origin.

    ``arc < 2*pi`` gives a capped partial torus starting on +x and turning counter-clockwise
    about +z (e.g. ``arc=pi`` and a rotation about x makes a mug handle). A partial torus is
    swept; a closed one is the same mesh as the closed sweep, computed in closed form (faster).
    """
    full = arc >= 2.0 * np.pi - 1e-9
    if full:
        return _closed_torus(major_radius, minor_radius, major_segments, minor_segments)
    count = max(int(np.ceil(major_segments * arc / (2 * np.pi))), 2) + 1
    a = np.linspace(0.0, arc, count)
    path = major_radius * np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], 1)
    return sweep(path, minor_radius, minor_segments)


def _closed_torus(major: float, minor: float, nu: int, nv: int) -> trimesh.Trimesh:
    # The vertices and faces `sweep` gives for a closed circular path (its frame's normal is +z),
    # written down directly: ring i at angle u_i, ring vertex j at minor angle v_j from the top.
    u = np.linspace(0.0, 2.0 * np.pi, nu, endpoint=False)[:, None]
    v = np.linspace(0.0, 2.0 * np.pi, nv, endpoint=False)[None, :]
    rho = np.broadcast_to(major + minor * np.sin(v), (nu, nv))
    z = np.broadcast_to(minor * np.cos(v), (nu, nv))
    vertices = np.stack([rho * np.cos(u), rho * np.sin(u), z], -1).reshape(-1, 3)
    a = np.arange(nu * nv).reshape(nu, nv)
    b = np.roll(a, -1, 0)  # the same vertex on the next ring
    c, d = np.roll(b, -1, 1), np.roll(a, -1, 1)
    faces = np.concatenate([np.stack([d, c, a], -1).reshape(-1, 3), np.stack([c, b, a], -1).reshape(-1, 3)])
    return _mesh(vertices, faces)


def extrude(outline: ArrayLike, height: float, holes: Sequence[ArrayLike] = ()) -> trimesh.Trimesh:
    """Extrude a simple 2D polygon (x, y) along z by ``height``, centred at z = 0.

    ``outline`` is (N, 2) in either orientation, without repeating the first point; ``holes``
    are polygons inside it. Use it for plates, wings, letters and side profiles (extrude in xy,
    then `rotate` about x by pi/2 to stand the profile in the xz plane).
    """
    import mapbox_earcut

    rings = [_ccw(np.asarray(outline, dtype=np.float64), True)]
    rings += [_ccw(np.asarray(hole, dtype=np.float64), False) for hole in holes]
    flat = np.concatenate(rings)
    ends = np.cumsum([len(r) for r in rings]).astype(np.uint32)
    tri = mapbox_earcut.triangulate_float64(flat, ends).reshape(-1, 3).astype(np.int64)
    p = len(flat)
    z = height / 2.0
    top = np.column_stack([flat, np.full(p, z)])
    bottom = np.column_stack([flat, np.full(p, -z)])
    # Check the triangulation's winding once; earcut does not promise one.
    a, b, c = (flat[tri[:, i]] for i in range(3))
    if np.cross(b - a, c - a).sum() < 0:
        tri = tri[:, ::-1]
    vertices = [top, bottom]
    faces = [tri, tri[:, ::-1] + p]
    base = 2 * p
    for ring in rings:
        nxt = np.roll(ring, -1, 0)
        q = len(ring)
        quad = np.stack(
            [
                np.column_stack([ring, np.full(q, -z)]),
                np.column_stack([nxt, np.full(q, -z)]),
                np.column_stack([nxt, np.full(q, z)]),
                np.column_stack([ring, np.full(q, z)]),
            ],
            1,
        ).reshape(-1, 3)
        i = base + 4 * np.arange(q)[:, None]
        faces.append(np.concatenate([i + [0, 1, 2], i + [0, 2, 3]]))
        vertices.append(quad)
        base += 4 * q
    vertices = np.concatenate(vertices)
    return _mesh(vertices, np.concatenate(faces))


def _ccw(ring: np.ndarray, ccw: bool) -> np.ndarray:
    x, y = ring[:, 0], ring[:, 1]
    area = 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))
    return ring if (area > 0) == ccw else ring[::-1].copy()


# --------------------------------------------------------------------------------------------
# 2D / 3D point helpers for profiles and paths
# --------------------------------------------------------------------------------------------


def arc_points(center: ArrayLike, radius: float, start: float, stop: float, count: int = 16) -> np.ndarray:
    """(count, 2) points on a circular arc in 2D from angle ``start`` to ``stop``."""
    t = np.linspace(start, stop, count)
    return np.asarray(center, dtype=np.float64) + radius * np.stack([np.cos(t), np.sin(t)], 1)


def rounded_rectangle(width: float, height: float, radius: float, count: int = 4) -> np.ndarray:
    """(N, 2) counter-clockwise outline of a rectangle centred on the origin, rounded corners."""
    radius = min(radius, width / 2.0 * 0.999, height / 2.0 * 0.999)
    cx, cy = width / 2.0 - radius, height / 2.0 - radius
    corners = [(cx, cy, 0.0), (-cx, cy, 0.5), (-cx, -cy, 1.0), (cx, -cy, 1.5)]
    return np.concatenate(
        [arc_points((x, y), radius, np.pi * s, np.pi * (s + 0.5), count + 1) for x, y, s in corners]
    )


# --------------------------------------------------------------------------------------------
# Placement: every helper returns a new mesh
# --------------------------------------------------------------------------------------------


def _rodrigues(axis: ArrayLike, angle: float) -> np.ndarray:
    k = np.asarray(axis, dtype=np.float64)
    k = k / np.linalg.norm(k)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * kx + (1.0 - np.cos(angle)) * (kx @ kx)


_AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


def rotation(angle: float, axis: str | ArrayLike) -> np.ndarray:
    """3x3 matrix rotating by ``angle`` (right-hand rule) about ``axis`` ('x', 'y', 'z' or 3D)."""
    return _rodrigues(_AXES[axis] if isinstance(axis, str) else axis, angle)


def transform(mesh: trimesh.Trimesh, matrix: np.ndarray) -> trimesh.Trimesh:
    """Apply a 3x3 linear map or a 4x4 homogeneous transform (mirrors flip the winding)."""
    m = np.asarray(matrix, dtype=np.float64)
    linear, offset = (m[:3, :3], m[:3, 3]) if m.shape == (4, 4) else (m, np.zeros(3))
    faces = mesh.faces if np.linalg.det(linear) > 0 else mesh.faces[:, ::-1]
    return _mesh(mesh.vertices @ linear.T + offset, faces)


def translate(mesh: trimesh.Trimesh, offset: ArrayLike) -> trimesh.Trimesh:
    """Move by ``offset`` (x, y, z)."""
    return _mesh(mesh.vertices + np.asarray(offset, dtype=np.float64), mesh.faces)


def rotate(
    mesh: trimesh.Trimesh, angle: float, axis: str | ArrayLike, about: ArrayLike = (0, 0, 0)
) -> trimesh.Trimesh:
    """Rotate by ``angle`` about ``axis`` through the point ``about``."""
    about = np.asarray(about, dtype=np.float64)
    r = rotation(angle, axis)
    return _mesh((mesh.vertices - about) @ r.T + about, mesh.faces)


def scale(mesh: trimesh.Trimesh, factor: float | ArrayLike) -> trimesh.Trimesh:
    """Scale about the origin by a scalar or per-axis (x, y, z) factors (all positive)."""
    f = np.broadcast_to(np.asarray(factor, dtype=np.float64), (3,))
    return transform(mesh, np.diag(f))


def mirror(mesh: trimesh.Trimesh, axis: str) -> trimesh.Trimesh:
    """Reflect through the plane normal to ``axis`` ('x', 'y' or 'z'), keeping faces outward."""
    return transform(mesh, np.diag([-1.0 if a == axis else 1.0 for a in "xyz"]))


def align(mesh: trimesh.Trimesh, direction: ArrayLike) -> trimesh.Trimesh:
    """Rotate so that the mesh's +z axis points along ``direction``."""
    d = np.asarray(direction, dtype=np.float64)
    d = d / np.linalg.norm(d)
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, d)
    if np.linalg.norm(axis) < 1e-9:
        return mesh.copy() if d[2] > 0 else rotate(mesh, np.pi, "x")
    return rotate(mesh, float(np.arccos(np.clip(d @ z, -1.0, 1.0))), axis)


def rod(start: ArrayLike, end: ArrayLike, radius: float, segments: int = 12) -> trimesh.Trimesh:
    """Cylinder of ``radius`` from point ``start`` to point ``end`` (legs, bars, tubes)."""
    return rods([start], [end], radius, segments)


_FLIP = rotation(np.pi, "x")  # turns +z onto -z, as `align` does


def rods(
    starts: ArrayLike, ends: ArrayLike, radius: float | ArrayLike, segments: int = 12
) -> trimesh.Trimesh:
    """Many `rod`s as one mesh: rod k runs from ``starts[k]`` to ``ends[k]`` with ``radius`` (one
    value or one per rod). Each is a `cylinder` turned by the smallest rotation taking +z onto
    its direction (as `align` does), so rods placed symmetrically about an axis are symmetric
    vertex for vertex, and there is no Python loop per rod.
    """
    a = np.atleast_2d(np.asarray(starts, dtype=np.float64))
    b = np.atleast_2d(np.asarray(ends, dtype=np.float64))
    unit_vertices, unit_faces = _unit_cylinder(segments)
    k = len(a)
    delta = b - a
    length = _row_norms(delta)
    d = delta / length[:, None]
    # Rodrigues' formula for the rotation about z x d by arccos(d_z), as `rotation` builds it.
    axis = np.stack([-d[:, 1], d[:, 0], np.zeros(k)], 1)
    axis_norm = _row_norms(axis)
    along_z = axis_norm < 1e-9
    kx, ky = (axis[:, :2] / np.where(along_z, 1.0, axis_norm)[:, None]).T
    cross = np.zeros((k, 3, 3))  # [axis]_x, the cross-product matrix of (kx, ky, 0)
    cross[:, 0, 2], cross[:, 1, 2], cross[:, 2, 0], cross[:, 2, 1] = ky, -kx, -ky, kx
    angle = np.arccos(np.clip(d[:, 2], -1.0, 1.0))
    r = (
        np.eye(3)
        + np.sin(angle)[:, None, None] * cross
        + (1.0 - np.cos(angle))[:, None, None] * (cross @ cross)
    )
    r[along_z] = np.where((d[along_z, 2] > 0)[:, None, None], np.eye(3), _FLIP)
    scale = np.stack([np.broadcast_to(np.asarray(radius, dtype=np.float64), (k,))] * 2 + [length], 1)
    local = unit_vertices[None] * scale[:, None]
    # "+ 0.0" is `rotate`'s "+ about": it turns -0.0 into 0.0, so a rod keeps its bytes.
    vertices = local @ r.transpose(0, 2, 1) + 0.0 + ((a + b) / 2.0)[:, None]
    faces = unit_faces[None] + len(unit_vertices) * np.arange(k)[:, None, None]
    return _mesh(vertices.reshape(-1, 3), faces.reshape(-1, 3))


def _row_norms(x: np.ndarray) -> np.ndarray:
    # A batched matmul takes the same BLAS dot as np.linalg.norm of one row (einsum and
    # norm(axis=1) round differently), so `rods` matches `align` + `cylinder` bit for bit.
    return np.sqrt((x[:, None, :] @ x[:, :, None])[:, 0, 0])


def tile(mesh: trimesh.Trimesh, offsets: ArrayLike) -> trimesh.Trimesh:
    """Copies of ``mesh`` moved by each row of the (K, 3) ``offsets``, as one mesh (keys, wheels,
    buttons), without a Python loop per copy."""
    offsets = np.asarray(offsets, dtype=np.float64)
    n = len(mesh.vertices)
    vertices = (mesh.vertices[None] + offsets[:, None]).reshape(-1, 3)
    faces = (mesh.faces[None] + n * np.arange(len(offsets))[:, None, None]).reshape(-1, 3)
    return _mesh(vertices, faces)


def merge(meshes: Sequence[trimesh.Trimesh]) -> trimesh.Trimesh:
    """Concatenate meshes into one (no vertex welding), e.g. all legs of a chair as one part."""
    counts = np.cumsum([0] + [len(m.vertices) for m in meshes[:-1]])
    vertices = np.concatenate([m.vertices for m in meshes])
    faces = np.concatenate([m.faces + c for m, c in zip(meshes, counts, strict=True)])
    return _mesh(vertices, faces)
