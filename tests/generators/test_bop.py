"""``mvgen export bop``: the export, read back with small readers of our own (json, OpenCV, trimesh),
matches the shards: poses in mm, K, masks, depth within its step, models, targets."""

from __future__ import annotations

import functools
import json
import re

import cv2
import numpy as np
import pytest

from generators.bop import bop_symmetries, depth_png
from generators.cli import main
from generators.dataset import open_dataset
from generators.datasets import mcms


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    from generators.framework import make_dataset

    # The tiny preset cut to one object per split and two images each: every split, a few seconds.
    # Pillows 0 and 1 have 4- and 2-fold symmetries.
    config = mcms.MCMSConfig.preset("tiny", occlusion=0.2, train_objects=1, val_objects=0, test_objects=1,
                                    test_cc_objects=1, images_per_object=2,
                                    train_categories=("car", "mug", "pillow"))
    root = tmp_path_factory.mktemp("bop")
    make_dataset(mcms.MCMS(), config, str(root / "ds"), preset="tiny", workers=1)
    assert main(["export", "bop", str(root / "ds"), "--out", str(root / "mcms"), "--quiet"]) == 0
    return open_dataset(root / "ds"), root / "mcms"


def _json(path):
    return json.loads(path.read_text())


def _png(path):
    pixels = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    assert pixels is not None, path
    return cv2.cvtColor(pixels, cv2.COLOR_BGR2RGB) if pixels.ndim == 3 else pixels


def _images(out):
    """(split, scene folder, im_id, source) of every exported image."""
    for split in ("train", "val_ic", "test_ic", "test_cc"):
        for folder in sorted((out / split).glob("*")) if (out / split).is_dir() else []:
            for im, source in _json(folder / "scene_source.json").items():
                yield split, folder, int(im), source


# The dataset's K puts pixel i's centre at u = i; bop_toolkit's renderers sample it at i + 0.5.
_HALF_PIXEL = np.array([[0.0, 0.0, 0.5], [0.0, 0.0, 0.5], [0.0, 0.0, 0.0]])


def _toolkit_box(mask):
    """bop_toolkit's misc.calc_2d_bbox over a mask's pixels (x, y, x_max - x_min, y_max - y_min)."""
    ys, xs = np.nonzero(mask)
    if len(xs) == 0:
        return [-1, -1, -1, -1]
    return [int(xs.min()), int(ys.min()), int(xs.max() - xs.min()), int(ys.max() - ys.min())]


def _opengl_silhouette(model, R, t_mm, K, size):
    """The model's silhouette as bop_toolkit's renderers make it: an OpenGL projection from ``K``
    (pyrender's IntrinsicsCamera builds the same matrix as the toolkit's _calc_calib_proj), so
    pixel i is sampled at u = i + 0.5."""
    import trimesh

    from generators.render.raster import _pyrender

    pyrender = _pyrender()  # on the headless platform the renderer chooses
    mesh = trimesh.Trimesh(model.vertices / 1000.0, model.faces, process=False)
    scene = pyrender.Scene()
    pose = np.eye(4)
    pose[:3, :3], pose[:3, 3] = R, np.asarray(t_mm) / 1000.0
    node = scene.add(pyrender.Mesh.from_trimesh(mesh, smooth=False), pose=pose)
    flip = np.diag([1.0, -1.0, -1.0, 1.0])  # OpenCV camera (the poses) -> OpenGL camera
    camera = pyrender.IntrinsicsCamera(K[0, 0], K[1, 1], K[0, 2], K[1, 2], znear=0.01, zfar=100.0)
    scene.add(camera, pose=flip)
    # A single-sample pass: a multisampled one's depth is read at a sample off the pixel centre.
    seg, _ = _offscreen(*size).render(scene, flags=pyrender.RenderFlags.SEG,
                                      seg_node_map={node: (255, 255, 255)})
    return seg[..., 0] > 0


@functools.cache
def _offscreen(width, height):
    """One renderer per size, kept: deleting a pyrender renderer terminates the process's EGL display,
    which the dataset renderer's own context shares."""
    from generators.render.raster import _pyrender

    return _pyrender().OffscreenRenderer(width, height)


def test_a_renderer_with_bop_toolkits_projection_draws_the_exported_masks(exported):
    """cam_K is what bop_toolkit needs: its OpenGL projection of the exported models at the exported
    poses gives the exported amodal masks, where the dataset's own K would be half a pixel off."""
    import trimesh

    _, out = exported
    folder = sorted((out / "test_ic").iterdir())[0]
    camera, gts = _json(folder / "scene_camera.json")["0"], _json(folder / "scene_gt.json")["0"]
    K = np.reshape(camera["cam_K"], (3, 3))
    size = (_json(out / "camera.json")["width"], _json(out / "camera.json")["height"])
    for k, gt in enumerate(gts):
        mask = _png(folder / "mask" / f"{0:06d}_{k:06d}.png") == 255
        if mask.sum() < 50:
            continue
        model = trimesh.load(out / "models" / f"obj_{gt['obj_id']:06d}.ply", process=False)
        R, t = np.reshape(gt["cam_R_m2c"], (3, 3)), gt["cam_t_m2c"]
        wrong = (_opengl_silhouette(model, R, t, K - _HALF_PIXEL, size) != mask).sum()
        right = (_opengl_silhouette(model, R, t, K, size) != mask).sum()
        assert right <= 2 < wrong, (k, right, wrong, mask.sum())


def test_images_poses_masks_and_depth_match_the_shards(exported):
    ds, out = exported
    objects = {int(k): v for k, v in _json(out / "models" / "objects.json").items()}
    seen = []
    for split, folder, im, source in _images(out):
        assert source["split"] == split
        row = ds.get(split, source["index"])
        seen.append((split, source["index"]))
        camera = _json(folder / "scene_camera.json")[str(im)]
        gts = _json(folder / "scene_gt.json")[str(im)]
        infos = _json(folder / "scene_gt_info.json")[str(im)]
        name = f"{im:06d}"
        assert np.array_equal(_png(folder / "rgb" / f"{name}.png"), row["image"])
        np.testing.assert_allclose(np.reshape(camera["cam_K"], (3, 3)), row["K"] + _HALF_PIXEL)
        np.testing.assert_allclose(np.reshape(camera["cam_R_w2c"], (3, 3)), row["camera_R"])
        np.testing.assert_allclose(np.array(camera["cam_t_w2c"]) / 1000.0, row["camera_t"])
        depth = _png(folder / "depth" / f"{name}.png")
        assert depth.dtype == np.uint16
        scale = camera["depth_scale"]
        assert np.abs(depth * scale - 1000.0 * row["depth"].astype(np.float64)).max() <= scale / 2 + 1e-6
        assert len(gts) == len(infos) == row["num_objects"]
        amodal = mcms.decode_amodal(row["amodal"], row["num_objects"])
        for k, (gt, info) in enumerate(zip(gts, infos, strict=True)):
            obj = objects[gt["obj_id"]]
            assert (obj["category"], obj["instance"]) == (row["categories"][k], row["objects"][k])
            np.testing.assert_allclose(np.reshape(gt["cam_R_m2c"], (3, 3)), row["R"][k])
            np.testing.assert_allclose(np.array(gt["cam_t_m2c"]) / 1000.0, row["t"][k])
            full = _png(folder / "mask" / f"{name}_{k:06d}.png")
            visib = _png(folder / "mask_visib" / f"{name}_{k:06d}.png")
            assert set(np.unique(full)) <= {0, 255} and set(np.unique(visib)) <= {0, 255}
            assert np.array_equal(visib == 255, row["mask"] == k + 1)
            assert np.array_equal(full == 255, amodal[k])
            assert info["px_count_visib"] == (visib == 255).sum() == row["px_count_visib"][k]
            assert info["px_count_valid"] == ((full == 255) & (depth > 0)).sum()
            assert info["px_count_all"] == row["px_count_all"][k]
            assert info["bbox_visib"] == list(row["bbox_visib"][k]) == _toolkit_box(visib == 255)
            assert info["bbox_obj"] == list(row["bbox_obj"][k])
            if info["px_count_visib"] == 0:  # calc_gt_info: no visible pixel, no boxes
                assert info["bbox_obj"] == info["bbox_visib"] == [-1, -1, -1, -1]
            assert info["visib_fract"] == pytest.approx(row["visib_fract"][k])
        assert gts[0]["obj_id"] == next(i for i, o in objects.items()
                                        if (o["category"], o["instance"]) == (row["category"], row["object"]))
    assert sorted(seen) == sorted((s, i) for s in ds.splits for i in range(ds.num_rows(s)))
    assert sorted(p.name for p in out.iterdir() if p.is_dir()) == ["models", *sorted(ds.splits)]
    # One BOP scene per queried object, scene ids unique over the splits.
    scene_ids = [int(f.name) for s in ds.splits for f in (out / s).iterdir()]
    queried = {(s, r["category"], r["object"]) for s in ds.splits
               for r in ds.iter_rows(s, ["category", "object"])}
    assert len(scene_ids) == len(set(scene_ids)) == len(queried)


def test_models_are_the_dataset_meshes_in_mm(exported):
    import trimesh
    from scipy.spatial import cKDTree

    from assets.procedural.measures import diameter

    ds, out = exported
    objects = _json(out / "models" / "objects.json")
    info = _json(out / "models" / "models_info.json")
    columns = ["num_objects", "categories", "objects", "diameters"]
    rows = [r for s in ds.splits for r in ds.iter_rows(s, columns)]
    diameters = {(r["categories"][k], int(r["objects"][k])): r["diameters"][k]
                 for r in rows for k in range(r["num_objects"])}
    assert sorted((o["category"], o["instance"]) for o in objects.values()) == sorted(diameters)
    assert sorted(objects, key=int) == sorted(info, key=int)
    assert [p.name for p in sorted((out / "models").glob("*.ply"))] == [f"obj_{int(i):06d}.ply" for i in
                                                                         sorted(objects, key=int)]
    for obj_id, obj in objects.items():
        mesh = ds.mesh(obj["mesh"])
        model = trimesh.load(out / "models" / f"obj_{int(obj_id):06d}.ply", process=False)
        np.testing.assert_allclose(model.vertices, 1000.0 * mesh.vertices, atol=1e-3)
        assert np.array_equal(model.faces, mesh.faces)
        np.testing.assert_array_equal(model.visual.vertex_colors, mesh.visual.vertex_colors)
        entry = info[obj_id]
        assert entry["diameter"] == pytest.approx(1000.0 * diameters[(obj["category"], obj["instance"])])
        assert entry["diameter"] == pytest.approx(1000.0 * diameter(mesh.vertices))
        np.testing.assert_allclose([entry[f"min_{a}"] for a in "xyz"], model.vertices.min(0), atol=1e-3)
        np.testing.assert_allclose([entry[f"size_{a}"] for a in "xyz"], np.ptp(model.vertices, 0), atol=1e-3)
        symmetric = "symmetries_discrete" in entry or "symmetries_continuous" in entry
        assert symmetric == (obj["symmetry"] != "none")
        for pose in entry.get("symmetries_discrete", []):  # maps the model onto itself
            pose = np.reshape(pose, (4, 4))
            moved = model.vertices @ pose[:3, :3].T + pose[:3, 3]
            assert cKDTree(model.vertices).query(moved)[0].max() < 1e-3 * entry["diameter"]
    camera = _json(out / "camera.json")
    K = ds.get("train", 0, ["K"])["K"]
    assert (camera["fx"], camera["cx"], camera["cy"], camera["width"], camera["height"]) == (
        K[0, 0], K[0, 2] + 0.5, K[1, 2] + 0.5, 128, 96)
    params = (out / "dataset_params.md").read_text()
    assert "p['im_size'] = (128, 96)" in params
    symmetric = sorted(int(i) for i, o in objects.items() if o["symmetry"] != "none")
    line = next(t for t in params.splitlines() if t.startswith("symmetric_obj_ids = "))
    text = line.split("'mcms': ")[1].removesuffix("}[dataset_name]")
    bounds = re.fullmatch(r"list\(range\((\d+), (\d+)\)\)", text)
    listed = list(range(int(bounds[1]), int(bounds[2]))) if bounds else json.loads(text)
    assert len(symmetric) >= 2 and listed == symmetric


def test_targets_list_the_queried_object_of_every_test_image(exported):
    _, out = exported
    objects = _json(out / "models" / "objects.json")
    ids = {(o["category"], o["instance"]): int(i) for i, o in objects.items()}
    expected = {}
    for split, folder, im, _ in _images(out):
        if split.startswith("test_"):
            gt = _json(folder / "scene_gt.json")[str(im)]
            expected.setdefault(split, []).append(
                {"im_id": im, "inst_count": 1, "obj_id": gt[0]["obj_id"], "scene_id": int(folder.name)})
    for split, rows in expected.items():
        assert _json(out / f"test_targets_bop19_{split[5:]}.json") == rows
    everything = _json(out / "test_targets_bop19.json")
    assert everything == expected["test_ic"] + expected["test_cc"]
    assert {t["obj_id"] for t in everything} <= set(ids.values())


def test_one_split_keeps_the_ids_of_the_whole_export(exported, tmp_path):
    ds, out = exported
    part = tmp_path / "cc"
    assert main(["export", "bop", str(ds.storage.location), "--out", str(part), "--split", "test_cc",
                 "--quiet"]) == 0
    assert sorted(p.name for p in part.iterdir() if p.is_dir()) == ["models", "test_cc"]
    names = sorted(p.name for p in (out / "test_cc").iterdir())
    assert sorted(p.name for p in (part / "test_cc").iterdir()) == names
    assert (part / "test_targets_bop19.json").read_text() == (out / "test_targets_bop19_cc.json").read_text()
    full = _json(out / "models" / "objects.json")
    assert all(full[i] == o for i, o in _json(part / "models" / "objects.json").items())


def test_symmetries_and_depth_scale():
    assert bop_symmetries("none") == {}
    assert bop_symmetries("continuous:0,0,1") == {"symmetries_continuous": [{"axis": [0.0, 0.0, 1.0],
                                                                               "offset": [0.0, 0.0, 0.0]}]}
    poses = np.array(bop_symmetries("discrete:0,0,1:4")["symmetries_discrete"]).reshape(-1, 4, 4)
    assert len(poses) == 3  # the identity left out
    np.testing.assert_allclose(poses[0][:3, :3], [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-12)
    np.testing.assert_allclose(poses[:, :3, 3], 0.0)
    near, scale = depth_png(np.array([[0.0, 1.23456]], np.float32))
    assert scale == 0.1 and near.dtype == np.uint16 and list(near[0]) == [0, 12346]
    far, scale = depth_png(np.array([[7.5]], np.float32))
    assert scale == 1.0 and far[0, 0] == 7500


def test_bad_inputs_are_one_line_exit_2_and_write_nothing(exported, toy_dataset, tmp_path, capsys):
    ds, out = exported
    target = tmp_path / "bop"
    for args, message in (
        ([str(toy_dataset)], "needs an mcms dataset"),
        ([str(tmp_path / "missing")], "not a dataset"),
        ([str(ds.storage.location), "--split", "val_ic"], "no split 'val_ic'"),
    ):
        capsys.readouterr()
        assert main(["export", "bop", *args, "--out", str(target)]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and message in err[0], err
        assert not target.exists()
    assert main(["export", "bop", str(ds.storage.location), "--out", str(out), "--quiet"]) == 2  # not empty
    assert "not an empty folder" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == []  # no temporary folder left behind
    assert sorted(p.name for p in out.parent.iterdir()) == ["ds", "mcms"]


@pytest.mark.parametrize("victim", ["shard", "mesh"])
def test_a_damaged_dataset_is_refused_in_one_line_and_nothing_is_exported(exported, tmp_path, capsys, victim):
    import shutil

    ds, _ = exported
    copy = tmp_path / "ds"
    shutil.copytree(ds.storage.root, copy)
    name = ds.card.shards[-1].file if victim == "shard" else ds.card.files[0].file
    data = bytearray((copy / name).read_bytes())
    data[len(data) // 3] ^= 0x01
    (copy / name).write_bytes(bytes(data))
    capsys.readouterr()
    assert main(["export", "bop", str(copy), "--out", str(tmp_path / "bop"), "--quiet"]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert lines == [f"mvgen: error: {copy} is damaged: {name}: sha256 differs from the card; "
                     f"see: mvgen verify {copy}"]
    assert not (tmp_path / "bop").exists() and [p.name for p in tmp_path.iterdir()] == ["ds"]
