"""The procedural object library: every category builds valid, distinct, deterministic objects."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import trimesh
from scipy.spatial.distance import pdist

from assets.procedural import CATEGORIES, AssetError, make_object
from assets.procedural import primitives as P
from assets.procedural.asset import Asset, Symmetry
from assets.procedural.library import category_spec
from assets.procedural.materials import Material

N = 20
AXIS = {"x": 0, "y": 1, "z": 2}


@pytest.fixture(scope="module", params=CATEGORIES)
def instances(request) -> list[Asset]:
    return [make_object(request.param, i, seed=0) for i in range(N)]


def test_registry_lists_the_example_categories():
    assert {"mug", "chair", "car"} <= set(CATEGORIES)
    assert list(CATEGORIES) == sorted(CATEGORIES)


def test_instances_are_valid(instances):
    for a in instances:
        spec = category_spec(a.category)
        assert isinstance(a.symmetry, Symmetry)
        assert len({p.name for p in a.parts}) == len(a.parts)
        assert all(isinstance(p.material, Material) for p in a.parts)
        v = a.mesh.vertices
        assert np.isfinite(v).all() and len(a.mesh.faces) > 0
        assert a.mesh.area > 0.0
        assert all(p.mesh.area > 0.0 for p in a.parts)
        assert a.face_part.shape == (len(a.mesh.faces),)
        # Canonical frame: bbox centred on the origin, size within the declared range.
        np.testing.assert_allclose(a.bounds.mean(0), 0.0, atol=1e-9 * a.diameter)
        extent = a.extents.max() if spec.size_axis == "max" else a.extents[AXIS[spec.size_axis]]
        lo, hi = spec.size_range
        assert lo - 1e-9 <= extent <= hi + 1e-9
        assert a.scale == 1.0


def test_keypoints_lie_on_the_surface(instances):
    for a in instances:
        k = a.keypoints
        assert k.shape == (9, 3) and np.isfinite(k).all()
        np.testing.assert_allclose(k[8], a.bounds.mean(0), atol=1e-12)
        assert _distance_to_triangles(k[:8], a.mesh).max() < 1e-6 * a.diameter
        assert pdist(k[:8]).min() > 0.05 * a.diameter  # spread out, not clustered


def _distance_to_triangles(points: np.ndarray, mesh: trimesh.Trimesh) -> np.ndarray:
    """Per point, the smallest distance to a triangle plane among the triangles whose interior
    the point projects into (exact for points on the surface; no rtree needed)."""
    a, b, c = (mesh.vertices[mesh.faces[:, i]] for i in range(3))
    n = np.cross(b - a, c - a)
    area2 = np.linalg.norm(n, axis=1)
    keep = area2 > 1e-15
    a, b, c, n, area2 = a[keep], b[keep], c[keep], n[keep], area2[keep]
    n = n / area2[:, None]
    out = []
    for p in points:
        height = np.einsum("ij,ij->i", p - a, n)
        q = p - height[:, None] * n
        w = [
            np.einsum("ij,ij->i", np.cross(v1 - q, v2 - q), n) / area2 for v1, v2 in ((b, c), (c, a), (a, b))
        ]
        inside = (np.stack(w) >= -1e-9).all(0)
        out.append(np.abs(height[inside]).min() if inside.any() else np.inf)
    return np.asarray(out)


def test_diameter_matches_brute_force(instances):
    for a in instances:
        assert a.diameter == pytest.approx(pdist(a.mesh.vertices).max(), rel=1e-12)


def test_instances_differ(instances):
    signatures = {(len(a.mesh.vertices), *np.round(a.extents / a.diameter, 6)) for a in instances}
    assert len(signatures) == len(instances)
    # Proportions, not only the overall size, vary within a category.
    ratios = np.array([np.sort(a.extents)[:2] / a.extents.max() for a in instances])
    assert ratios.std(0).max() > 0.02


def test_same_arguments_give_the_same_bytes(instances):
    for a in instances[:5]:
        b = make_object(a.category, a.instance, a.seed)
        assert [p.name for p in a.parts] == [p.name for p in b.parts]
        for pa, pb in zip(a.parts, b.parts, strict=True):
            assert pa.mesh.vertices.tobytes() == pb.mesh.vertices.tobytes()
            assert pa.mesh.faces.tobytes() == pb.mesh.faces.tobytes()
            assert pa.material == pb.material
        assert a.keypoints.tobytes() == b.keypoints.tobytes()
    other = make_object(instances[0].category, 0, seed=1)
    assert other.mesh.vertices.shape != instances[0].mesh.vertices.shape or not np.array_equal(
        other.mesh.vertices, instances[0].mesh.vertices
    )


def test_normalized_has_unit_diagonal(instances):
    for a in instances[:5]:
        n = a.normalized()
        factor = 1.0 / np.linalg.norm(a.extents)
        assert np.linalg.norm(n.extents) == pytest.approx(1.0, rel=1e-12)
        assert n.scale == pytest.approx(factor)
        assert n.diameter == pytest.approx(a.diameter * factor, rel=1e-12)
        np.testing.assert_allclose(n.keypoints, a.keypoints * factor, rtol=1e-12, atol=1e-15)
        same = make_object(a.category, a.instance, a.seed, normalize=True)
        assert same.mesh.vertices.tobytes() == n.mesh.vertices.tobytes()


def test_collision_hulls_are_convex_solids(instances):
    for a in instances[:5]:
        assert len(a.collision_hulls) == len(a.parts)
        for hull in a.collision_hulls:
            assert hull.is_watertight and hull.is_convex and hull.volume > 0.0


@pytest.mark.parametrize("category", ["teapot", "Mug", ""])
def test_unknown_category_raises(category):
    with pytest.raises(AssetError, match="unknown category") as info:
        make_object(category, 0)
    assert isinstance(info.value, ValueError) and "\n" not in str(info.value)


@pytest.mark.parametrize("instance", [-1, 1.5, True])
def test_bad_instance_raises(instance):
    with pytest.raises(AssetError, match="instance"):
        make_object("mug", instance)


def test_import_is_cheap():
    heavy = ["trimesh", "scipy", "pyrender", "torch", "bpy"]
    code = f"import sys, assets.procedural; print([m for m in {heavy!r} if m in sys.modules])"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


@pytest.mark.parametrize(
    ("mesh", "volume", "rel"),
    [
        (P.box((1.0, 2.0, 3.0)), 6.0, 1e-12),
        (P.cylinder(1.0, 2.0, 128), 2.0 * np.pi, 2e-3),
        (P.cylinder(1.0, 2.0, 128, inner_radius=0.5), 1.5 * np.pi, 2e-3),
        (P.frustum(1.0, 0.0, 3.0, 128), np.pi, 2e-3),
        (P.sphere(1.0, 96), 4.0 / 3.0 * np.pi, 3e-3),
        (P.torus(2.0, 0.5, major_segments=128, minor_segments=48), 2 * np.pi**2 * 2 * 0.25, 5e-3),
        (
            P.extrude(
                [[0, 0], [2, 0], [2, 1], [0, 1]],
                3.0,
                holes=[[[0.5, 0.25], [1, 0.25], [1, 0.75], [0.5, 0.75]]],
            ),
            5.25,
            1e-12,
        ),
        (P.rod((0, 0, 0), (1, 1, 1), 0.1, 128), np.pi * 0.01 * np.sqrt(3), 2e-3),
        (P.rounded_box((1.0, 1.0, 1.0), 0.5, 16), 4.0 / 3.0 * np.pi * 0.125, 5e-3),
    ],
)
def test_primitives_are_closed_outward_solids(mesh, volume, rel):
    welded = mesh.copy()
    welded.merge_vertices()
    assert welded.is_watertight and welded.is_winding_consistent
    assert mesh.volume == pytest.approx(volume, rel=rel)


def test_partial_torus_and_sweep_are_closed():
    for mesh in (P.torus(1.0, 0.2, arc=np.pi), P.sweep([[0, 0, 0], [0, 1, 1], [0, 2, 1]], 0.1)):
        welded = mesh.copy()
        welded.merge_vertices()
        assert welded.is_watertight and welded.is_winding_consistent and mesh.volume > 0


def test_contact_sheet_renders():
    pytest.importorskip("pyrender")
    from assets.procedural.preview import contact_sheet

    try:
        sheet = contact_sheet("mug", n=3, size=32)
    except Exception as exc:  # no EGL on this machine
        pytest.skip(f"no offscreen OpenGL: {exc}")
    assert sheet.shape == (64, 64, 3) and sheet.dtype == np.uint8
    assert (sheet < 250).any()  # something was drawn on the white background


def _register_fake(monkeypatch, name: str, **attrs) -> None:
    """Register a throwaway category module, as if ``categories/<name>.py`` existed."""
    import types

    from assets.procedural import library

    module = types.ModuleType(f"assets.procedural.categories.{name}")
    module.__dict__.update(attrs)
    monkeypatch.setitem(sys.modules, module.__name__, module)
    monkeypatch.setattr(library, "CATEGORIES", (*library.CATEGORIES, name))
    monkeypatch.delitem(library._SPECS, name, raising=False)


def test_symmetry_rule_and_size_axis_max(monkeypatch):
    from assets.procedural.asset import Part

    def build(rng):
        side = rng.uniform(0.5, 2.0)
        return [Part("block", P.translate(P.box((side, side, 0.3)), (5.0, 0.0, 0.0)), Material((1, 0, 0)))]

    _register_fake(
        monkeypatch,
        "block",
        SIZE_RANGE=(1.0, 2.0),
        SIZE_AXIS="max",
        SYMMETRY=lambda parts: Symmetry.discrete("z", 4),
        build=build,
    )
    a = make_object("block", 3)
    assert a.symmetry == Symmetry.discrete("z", 4)
    assert len(a.symmetry.rotations()) == 4
    assert 1.0 <= a.extents.max() <= 2.0
    np.testing.assert_allclose(a.bounds.mean(0), 0.0, atol=1e-12)


def test_builder_contract_is_checked(monkeypatch):
    from assets.procedural.asset import Part

    twice = Part("leg", P.box((1, 1, 1)), Material((0, 0, 0)))
    _register_fake(
        monkeypatch,
        "broken",
        SIZE_RANGE=(1.0, 2.0),
        SIZE_AXIS="z",
        SYMMETRY=Symmetry.none(),
        build=lambda rng: [twice, twice],
    )
    with pytest.raises(AssetError, match="duplicate part names"):
        make_object("broken", 0)
