"""PLY meshes: what `ply_bytes` writes, read back by `read_ply` and by trimesh."""

from __future__ import annotations

import io

import numpy as np
import pytest

from generators.ply import ply_bytes, read_ply


def _mesh():
    rng = np.random.default_rng(0)
    vertices = rng.normal(size=(7, 3))
    faces = rng.integers(0, 7, (5, 3))
    colors = rng.integers(0, 256, (7, 3)).astype(np.uint8)
    return vertices, faces, colors


def test_round_trip_is_exact_and_deterministic():
    vertices, faces, colors = _mesh()
    data = ply_bytes(vertices, faces, colors=colors, comment="test")
    assert data == ply_bytes(vertices, faces, colors=colors, comment="test")
    back = read_ply(data)
    assert back["vertices"].tobytes() == vertices.tobytes() and "normals" not in back
    np.testing.assert_array_equal(back["faces"], faces)
    np.testing.assert_array_equal(back["colors"], colors)
    normals = vertices / np.linalg.norm(vertices, axis=1, keepdims=True)
    single = read_ply(ply_bytes(vertices, faces, normals=normals, precision="float"))
    np.testing.assert_array_equal(single["vertices"], vertices.astype(np.float32))
    np.testing.assert_array_equal(single["normals"], normals.astype(np.float32))


def test_trimesh_reads_it():
    trimesh = pytest.importorskip("trimesh")
    vertices, faces, colors = _mesh()
    mesh = trimesh.load(io.BytesIO(ply_bytes(vertices, faces, colors=colors)), file_type="ply", process=False)
    np.testing.assert_allclose(mesh.vertices, vertices)
    np.testing.assert_array_equal(mesh.faces, faces)
    np.testing.assert_array_equal(mesh.visual.vertex_colors[:, :3], colors)


def test_other_files_are_refused():
    with pytest.raises(ValueError, match="binary little-endian"):
        read_ply(b"ply\nformat ascii 1.0\nend_header\n")
