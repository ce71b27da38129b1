"""MCMS: config rules, every stored sample inside its occlusion/truncation bounds (recomputed from
the stored masks and the dataset's meshes), poses against masks and depth, the meshes the dataset
holds, the three variants."""

from __future__ import annotations

import numpy as np
import pytest

from generators.card import fingerprint
from generators.datasets import mcms
from generators.datasets.mcms import MCMS, MCMSConfig
from generators.errors import UsageError


def _make(tmp_path_factory, name: str, **overrides):
    from generators.dataset import open_dataset
    from generators.framework import make_dataset

    config = MCMSConfig.preset("tiny", **overrides)
    out = tmp_path_factory.mktemp(name) / "ds"
    make_dataset(MCMS(), config, str(out), preset="tiny", workers=1)
    return config, open_dataset(out)


@pytest.fixture(scope="module")
def occluded(tmp_path_factory):
    return _make(tmp_path_factory, "mcms-occ", occlusion=0.2)


def test_occlusion_flag_implies_the_variant_and_the_thesis_window():
    config = MCMSConfig.preset("small", occlusion=0.2)
    assert (config.variant, config.occlusion_bounds) == ("occlusion", (0.05, 0.2))
    assert MCMSConfig.preset("small", variant="occlusion").occlusion_bounds == (0.05, 0.2)
    assert MCMSConfig.preset("small").variant == "pbr"
    assert MCMSConfig.preset("small").occlusion_bounds == (0.0, 0.0)
    toy = MCMSConfig.preset("small", variant="toy")
    assert toy.train_categories == mcms.TOY_TRAIN and len(toy.train_categories) == 20
    assert len(MCMSConfig.preset("small").train_categories) == 19
    paper = MCMSConfig.preset("paper")
    assert (paper.width, paper.height, paper.renderer, paper.images_per_object) == (640, 480, "cycles", 50)
    rows = {}
    for spec in MCMS().plan(paper):
        rows[spec.split] = rows.get(spec.split, 0) + spec.num_rows
    assert rows == {
        "train": 19 * 30 * 50,
        "val_ic": 19 * 5 * 50,
        "test_ic": 19 * 30 * 50,
        "test_cc": 5 * 30 * 50,
    }


@pytest.mark.parametrize(
    "override",
    [
        {"occlusion": 1.0},
        {"occlusion": -0.1},
        {"variant": "toy", "occlusion": 0.2},
        {"variant": "pbr", "occlusion": 0.1},
        {"occlusion": 0.2, "min_occlusion": 0.3},
        {"max_truncation": 1.0},
        {"variant": "glossy"},
        {"camera_distance": (3.0, 1.0)},
        {"camera_elevation_deg": (10.0, 95.0)},
        {"train_categories": ("car",), "test_categories": ("car",)},
        {"images_per_object": 0},
        {"renderer": "povray"},
        {"object_scale": "huge"},
    ],
)
def test_bad_configs_are_usage_errors(override):
    with pytest.raises(UsageError):
        MCMSConfig.preset("tiny", **override)


def _project(mesh, R, t, K):
    cam = np.asarray(mesh.vertices) @ R.T + t
    uv = cam @ K.T
    return uv[:, :2] / uv[:, 2:3], cam[:, 2]


def test_every_sample_meets_its_occlusion_and_truncation_bounds(occluded):
    config, ds = occluded
    assert set(ds.splits) == {"train", "val_ic", "test_ic", "test_cc"}
    for split in ds.splits:
        for row in ds.iter_rows(split):
            modal = row["mask"] == 1
            amodal = mcms.decode_amodal(row["amodal"], row["num_objects"])
            assert not (modal & ~amodal[0]).any()  # the seen part lies inside the whole
            occlusion = 1.0 - modal.sum() / amodal[0].sum()
            assert 0.05 - 1e-9 <= occlusion <= 0.2 + 1e-9
            assert occlusion == pytest.approx(row["occlusion"][0])
            # Not truncated: the dataset's mesh, at the stored pose, projects inside the image.
            uv, z = _project(ds.mesh(row["meshes"][0]), row["R"][0], row["t"][0], row["K"])
            h, w = modal.shape
            assert (z > 0).all() and row["truncation"][0] == 0.0
            assert (uv >= -0.5).all() and (uv[:, 0] <= w - 0.5).all() and (uv[:, 1] <= h - 0.5).all()
            assert row["px_count_visib"][0] == modal.sum() and row["px_count_amodal"][0] == amodal[0].sum()


def test_the_camera_keeps_clear_of_every_object(occluded):
    """No object of any image crosses the camera plane or lies behind it: every vertex of all five
    objects (the dataset's meshes at the stored poses) lies at least CAMERA_CLEARANCE in front of the
    camera, so no pixel is nearer (bop_toolkit's renderers clip at the near plane); the card says so."""
    _, ds = occluded
    nearest = []
    for split in ds.splits:
        for row in ds.iter_rows(split):
            for k in range(row["num_objects"]):
                _, z = _project(ds.mesh(row["meshes"][k]), row["R"][k], row["t"][k], row["K"])
                nearest.append(z.min())
            assert row["depth"].min() >= mcms.CAMERA_CLEARANCE - 1e-4
    assert min(nearest) >= mcms.CAMERA_CLEARANCE - 1e-9
    assert ds.card.labels["camera_clearance_m"] == {"value": mcms.CAMERA_CLEARANCE}
    assert ds.card.labels["K"]["pixel_centre"] == "integer"


def test_poses_sit_on_the_masks_and_the_depth(occluded):
    config, ds = occluded
    for row in ds.iter_rows("train"):
        amodal = mcms.decode_amodal(row["amodal"], row["num_objects"])
        h, w = amodal.shape[1:]
        for k in range(row["num_objects"]):
            mesh = ds.mesh(row["meshes"][k])
            uv, z = _project(mesh, row["R"][k], row["t"][k], row["K"])
            inside = (uv[:, 0] >= 0) & (uv[:, 1] >= 0) & (uv[:, 0] <= w - 1) & (uv[:, 1] <= h - 1) & (z > 0)
            px = np.round(uv[inside]).astype(int)
            grown = (
                amodal[k]
                | np.roll(amodal[k], 1, 0)
                | np.roll(amodal[k], -1, 0)
                | np.roll(amodal[k], 1, 1)
                | np.roll(amodal[k], -1, 1)
            )
            if len(px):  # a neighbour may be out of view
                # (thin parts, e.g. chair legs, are under a pixel wide at 128x96)
                assert grown[px[:, 1], px[:, 0]].mean() > 0.95  # the vertices land on the silhouette
            kp = row["keypoints_3d"][k] @ row["R"][k].T + row["t"][k]
            proj = kp @ row["K"].T
            assert np.allclose(proj[:, :2] / proj[:, 2:], row["keypoints_2d"][k])
            seen = row["mask"] == k + 1
            if seen.any():
                d = row["depth"][seen]
                assert d.min() >= z.min() - 2e-3 and d.max() <= z.max() + 2e-3
        assert (row["depth"] > 0).all()  # floor and walls everywhere behind the objects
        for k in range(row["num_objects"]):
            R = row["R"][k]
            assert np.allclose(R @ R.T, np.eye(3), atol=1e-9) and np.linalg.det(R) > 0
        assert set(row["categories"][1 : row["num_objects"]]).isdisjoint({row["category"]})


def test_the_dataset_holds_the_mesh_of_every_object(occluded):
    from assets.procedural.measures import diameter
    from assets.procedural.textures import srgb8
    from generators.verify import verify_dataset

    config, ds = occluded
    card = ds.card
    objects = {o for split in MCMS().splits(config).values() for o in split}
    assert sorted(f.file for f in card.files) == sorted(mcms.mesh_file(c, i) for c, i in objects)
    assert card.fingerprint != fingerprint(card.shards)  # the files are part of the data
    assert verify_dataset(ds.storage.location) == []
    seen = set()
    for split in ds.splits:
        columns = ["num_objects", "categories", "objects", "meshes", "diameters", "extents", "keypoints_3d"]
        for row in ds.iter_rows(split, columns):
            for k in range(row["num_objects"]):
                key = (row["categories"][k], int(row["objects"][k]))
                assert row["meshes"][k] == mcms.mesh_file(*key)
                if key in seen:
                    continue
                seen.add(key)
                mesh, asset = ds.mesh(row["meshes"][k]), mcms.scene_asset(config, *key)
                # exactly the object of the images (object frame, metres, at the stored scale)
                np.testing.assert_array_equal(mesh.vertices, asset.mesh.vertices)
                np.testing.assert_array_equal(mesh.faces, asset.mesh.faces)
                assert diameter(mesh.vertices) == pytest.approx(row["diameters"][k])
                np.testing.assert_allclose(np.ptp(mesh.vertices, 0), row["extents"][k])
                np.testing.assert_allclose(asset.keypoints, row["keypoints_3d"][k])
                colours = {tuple(srgb8(p.material.color)) for p in asset.parts}
                assert {tuple(c) for c in mesh.visual.vertex_colors[:, :3]} == colours
    assert seen == objects  # every object shows up in some image


def test_card_counts_the_retries(occluded):
    _, ds = occluded
    splits = ds.card.splits()
    table = ds.read_table("train", ["camera_retries", "scene_retries"])
    assert splits["train"]["totals"]["camera_retries"] == sum(table.column("camera_retries").to_pylist())
    assert "totals" in ds.card.to_json()


@pytest.mark.parametrize("variant", ["toy", "pbr"])
def test_toy_and_pbr_variants(tmp_path_factory, variant):
    config, ds = _make(
        tmp_path_factory,
        f"mcms-{variant}",
        variant=variant,
        train_objects=1,
        test_cc_objects=1,
        val_objects=0,
        test_objects=0,
        test_images_per_object=6,  # the test objects' own count (the few-shot sets' references)
    )
    assert {s: ds.num_rows(s) for s in ds.splits} == {"train": 3 * 4, "test_cc": 6}
    assert MCMS().dirname(config, "tiny") == f"mcms-{variant}-tiny-test6"
    assert MCMS().num_rows(config) == 18
    per_object: dict[str, int] = {}
    for row in ds.iter_rows("test_cc", ["object"]):
        per_object[row["object"]] = per_object.get(row["object"], 0) + 1
    assert list(per_object.values()) == [6]
    for row in ds.iter_rows("train"):
        assert row["num_objects"] == (1 if variant == "toy" else 5)
        assert row["occlusion"][0] == 0.0 and row["truncation"][0] == 0.0
        assert row["image"].shape == (config.height, config.width, 3)
        if variant == "toy":
            assert row["meshes"][1] == "" and np.isnan(row["R"][1]).all()
            assert (row["depth"][row["mask"] == 0] == 0).all()  # nothing but the object has depth
