"""``mvgen export bop``: an MCMS dataset in the BOP layout (bop_toolkit's ``docs/bop_datasets_format.md``).

What ``DIR`` (``--out``) holds; bop_toolkit finds it as ``<datasets_path>/<name>`` with the folder's
name as the dataset name:

- ``models/obj_XXXXXX.ply`` (binary PLY: float x y z in mm, normals, sRGB vertex colours of the parts,
  triangles) for every object seen in the exported images, ``models/models_info.json`` (diameter,
  min and size per axis, ``symmetries_discrete`` / ``symmetries_continuous``, in mm) and, ours,
  ``models/objects.json``: obj_id -> category, instance, mesh (the dataset's mesh file the model is
  converted from, `Dataset.mesh`), scale and symmetry. Object ids number every object of the whole
  dataset, sorted by (category, instance), from 1, so they do not depend on ``--split``.
- ``camera.json``: the shared intrinsics and image size. ``cam_K`` here and in ``scene_camera.json``
  is the dataset's ``K`` with the principal point moved by +0.5 pixel (`bop_K`): the dataset puts
  pixel i's centre at u = i (OpenCV), bop_toolkit's OpenGL renderers sample it at i + 0.5.
- one folder per split, named as ours: ``train``, ``val_ic``, ``test_ic``, ``test_cc``; bop_toolkit
  reads them as (split, split_type) = (train, None), (val, ic), (test, ic), (test, cc). One BOP scene
  per queried object (its ``--images-per-object`` images, im_id 0, 1, ... in dataset order, from as
  many of our physical scenes as it took: cam_R_w2c / cam_t_w2c refer to the world of each image's own
  scene, as in BOP's PBR sets). Scene ids number the queried objects of the whole dataset in split
  and row order from 0, so they are unique across splits and do not depend on ``--split``.
- per scene ``rgb/``, ``depth/`` (uint16 PNG, mm = value * depth_scale), ``mask/`` (amodal, in the
  image) and ``mask_visib/`` (modal) as ``<im_id>_<gt_id>.png`` (0 / 255), gt_id = our object index
  (0: the queried object), ``scene_camera.json``, ``scene_gt.json``, ``scene_gt_info.json``
  (bbox_obj and px_count_all over the large canvas, as bop_toolkit's calc_gt_info; px_count_valid:
  amodal pixels in the image with depth) and, ours, ``scene_source.json``: im_id -> our split, row
  index in the split (`Dataset.get`), scene and view.
- ``depth_scale`` is 0.1 (0.1 mm steps, up to 6.55 m) for an image whose farthest pixel fits, else
  1.0 or 10.0, per image in ``scene_camera.json`` (the walls behind a tabletop scene can be farther).
- ``test_targets_bop19.json``: the queried object of every image of test_ic and test_cc, and
  ``test_targets_bop19_ic.json`` / ``_cc.json`` with one split each (bop_toolkit's evaluation takes
  one split at a time: ``--targets_filename``).
- ``dataset_params.md``: the entries bop_toolkit's ``dataset_params.py`` needs for the new dataset,
  with this export's values.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from generators.dataset import Dataset
from generators.errors import UsageError
from generators.registry import resolve
from generators.storage import staged_folder
from generators.verify import require_intact

DEPTH_SCALES = (0.1, 1.0, 10.0)  # mm per depth unit; the finest that holds an image's farthest pixel
BOP_SPLITS = {"train": ("train", None), "val_ic": ("val", "ic"), "test_ic": ("test", "ic"),
              "test_cc": ("test", "cc")}
TEST_SPLITS = ("test_ic", "test_cc")
COLUMNS = ("image", "depth", "mask", "amodal", "K", "camera_R", "camera_t", "category", "object", "scene",
           "view", "num_objects", "categories", "objects", "R", "t", "bbox_obj", "bbox_visib",
           "px_count_all", "px_count_visib", "visib_fract")
CATALOGUE_COLUMNS = ("category", "object", "num_objects", "categories", "objects", "meshes", "scales",
                     "diameters", "symmetries")


@dataclass(frozen=True)
class BopObject:
    category: str
    instance: int
    mesh: str
    scale: float
    diameter: float
    symmetry: str


@dataclass
class BopScene:
    """The annotations of one BOP scene, filled image by image and written at the end."""

    scene_id: int
    camera: dict[int, dict] = field(default_factory=dict)
    gt: dict[int, list[dict]] = field(default_factory=dict)
    gt_info: dict[int, list[dict]] = field(default_factory=dict)
    source: dict[int, dict] = field(default_factory=dict)


@dataclass(frozen=True)
class BopExport:
    images: int
    scenes: int
    models: int


def export_bop(dataset: Dataset, out: str | os.PathLike[str], splits: Iterable[str] | None = None,
               progress: Callable[[int], None] | None = None) -> BopExport:
    """Write ``dataset`` (an MCMS dataset) to ``out`` in the BOP layout, all at once (a temporary
    folder next to ``out`` renamed into place); ``progress(n)`` is called after every image."""
    _require_mcms(dataset)
    chosen = _chosen_splits(dataset, splits)
    if "://" in os.fspath(out):
        raise UsageError(f"--out must be a local folder, got {os.fspath(out)!r}")
    target = Path(out)
    if target.exists() and (not target.is_dir() or any(target.iterdir())):
        raise UsageError(f"{target} exists and is not an empty folder")
    require_intact(dataset)  # the catalogue reads every split, and the models every mesh
    objects, scene_keys = _catalogue(dataset)
    obj_ids = {key: i + 1 for i, key in enumerate(sorted(objects))}
    with staged_folder(target, ".tmp-bop-") as staging:
        writer = _Writer(staging, obj_ids, scene_keys, progress)
        for split in chosen:
            writer.write_split(dataset, split)
        by_id = {i: objects[key] for key, i in obj_ids.items()}
        used = {i: by_id[i] for i in writer.obj_ids_seen()}  # models of the exported images' objects
        _write_models(staging / "models", used, dataset)
        _write_json(staging / "camera.json", writer.camera_json())
        for name, targets in writer.targets().items():
            _write_json(staging / name, targets)
        params = dataset_params_md(target.name, writer, used)
        (staging / "dataset_params.md").write_text(params)
    scenes = sum(len(s) for s in writer.scenes.values())
    return BopExport(images=writer.images, scenes=scenes, models=len(used))


def _require_mcms(dataset: Dataset) -> None:
    from generators.datasets.mcms import MCMS

    card = dataset.card
    recipe = None
    if card.recipe == MCMS.name:
        try:
            recipe = resolve(card.recipe_ref)()
        except UsageError as exc:
            raise UsageError(f"cannot load the recipe of {card.name}: {exc}") from exc
    if not isinstance(recipe, MCMS):
        raise UsageError(f"{card.name} is a {card.recipe} dataset; the BOP export needs an mcms dataset")
    missing = [c for c in {*COLUMNS, *CATALOGUE_COLUMNS} if c not in dataset.features]
    if missing:
        raise UsageError(f"{card.name} has no column {sorted(missing)[0]!r} (made by an older mcms?)")
    if not card.files:
        raise UsageError(f"{card.name} holds no meshes (made by mcms {card.recipe_version}; "
                         f"make it again with mcms {MCMS.version})")


def _chosen_splits(dataset: Dataset, splits: Iterable[str] | None) -> list[str]:
    chosen = list(dict.fromkeys(splits)) if splits else dataset.splits
    for split in chosen:
        if split not in dataset.splits:
            raise UsageError(f"no split {split!r} (has: {', '.join(dataset.splits)})")
    return [s for s in dataset.splits if s in chosen]  # in the dataset's order


def _catalogue(dataset: Dataset) -> tuple[dict[tuple[str, int], BopObject], dict[tuple[str, str, int], int]]:
    """Every object of the dataset (from the label columns of all splits) and the scene id of every
    (split, queried category, instance), in split and row order."""
    objects: dict[tuple[str, int], BopObject] = {}
    scenes: dict[tuple[str, str, int], int] = {}
    for split in dataset.splits:
        table = dataset.read_table(split, list(CATALOGUE_COLUMNS)).to_pydict()
        for r in range(len(table["category"])):
            scenes.setdefault((split, table["category"][r], int(table["object"][r])), len(scenes))
            for k in range(table["num_objects"][r]):
                key = (table["categories"][r][k], int(table["objects"][r][k]))
                obj = BopObject(*key, table["meshes"][r][k], float(table["scales"][r][k]),
                                float(table["diameters"][r][k]), table["symmetries"][r][k])
                known = objects.setdefault(key, obj)
                if known.mesh != obj.mesh or not math.isclose(known.scale, obj.scale, rel_tol=1e-9):
                    raise RuntimeError(f"object {key} has two meshes: {known} and {obj}")
    return objects, scenes


def depth_png(depth_m: np.ndarray) -> tuple[np.ndarray, float]:
    """(uint16 depth image, depth_scale): mm = value * depth_scale, 0 where nothing was hit."""
    mm = np.asarray(depth_m, np.float64) * 1000.0
    far = float(mm.max(initial=0.0))
    scale = next((s for s in DEPTH_SCALES if far / s <= 65535), DEPTH_SCALES[-1])
    return np.clip(np.round(mm / scale), 0, 65535).astype(np.uint16), scale


def bop_symmetries(text: str) -> dict[str, list]:
    """models_info's symmetry entries of a ``symmetries`` string (``none``, ``discrete:ax,ay,az:order``,
    ``continuous:ax,ay,az``); the axis passes through the model's origin (its bbox centre)."""
    from assets.procedural.primitives import rotation

    kind, _, rest = text.partition(":")
    if kind == "none":
        return {}
    axis_text, _, order = rest.partition(":")
    axis = [float(v) for v in axis_text.split(",")]
    if kind == "continuous":
        return {"symmetries_continuous": [{"axis": axis, "offset": [0.0, 0.0, 0.0]}]}
    if kind != "discrete":
        raise ValueError(f"unknown symmetry {text!r}")
    poses = []
    for k in range(1, int(order)):  # the identity is left out, as in BOP's models_info
        pose = np.eye(4)
        pose[:3, :3] = rotation(2.0 * np.pi * k / int(order), axis)
        poses.append(pose.flatten().tolist())
    return {"symmetries_discrete": poses}


class _Writer:
    """Writes the images of each split and keeps the annotations of every scene until the end."""

    def __init__(self, root: Path, obj_ids: dict[tuple[str, int], int],
                 scene_keys: dict[tuple[str, str, int], int], progress: Callable[[int], None] | None) -> None:
        self.root, self.obj_ids, self.scene_keys, self.progress = root, obj_ids, scene_keys, progress
        self.scenes: dict[str, list[BopScene]] = {}
        self.images = 0
        self.K = np.eye(3)
        self.size = (0, 0)  # width, height
        self.poses: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}

    def write_split(self, dataset: Dataset, split: str) -> None:
        scenes: dict[int, BopScene] = {}
        for index, row in enumerate(dataset.iter_rows(split, list(COLUMNS))):
            scene_id = self.scene_keys[(split, row["category"], int(row["object"]))]
            folder = self.root / split / f"{scene_id:06d}"
            if scene_id not in scenes:
                scenes[scene_id] = BopScene(scene_id)
                for sub in ("rgb", "depth", "mask", "mask_visib"):
                    (folder / sub).mkdir(parents=True)
            scene = scenes[scene_id]
            im = len(scene.camera)
            scene.source[im] = {"split": split, "index": index, "scene": int(row["scene"]),
                                "view": int(row["view"])}
            self._write_image(folder, im, row, scene)
            for k in range(int(row["num_objects"])):
                self.poses.setdefault(split, []).append((row["R"][k], 1000.0 * row["t"][k]))
            if self.images == 0:
                self.K, self.size = bop_K(row["K"]), (row["image"].shape[1], row["image"].shape[0])
            self.images += 1
            if self.progress is not None:
                self.progress(1)
        for scene in scenes.values():
            folder = self.root / split / f"{scene.scene_id:06d}"
            _write_json(folder / "scene_camera.json", scene.camera)
            _write_json(folder / "scene_gt.json", scene.gt)
            _write_json(folder / "scene_gt_info.json", scene.gt_info)
            _write_json(folder / "scene_source.json", scene.source)
        self.scenes[split] = list(scenes.values())

    def _write_image(self, folder: Path, im: int, row: dict[str, Any], scene: BopScene) -> None:
        """The rgb, depth and mask files of image ``im`` and its annotations in ``scene``."""
        from generators.datasets.mcms import decode_amodal
        from generators.media import encode_png

        def png(sub: str, name: str, pixels: np.ndarray) -> None:
            (folder / sub / f"{name}.png").write_bytes(encode_png(pixels))

        depth, depth_scale = depth_png(row["depth"])
        png("rgb", f"{im:06d}", row["image"])
        png("depth", f"{im:06d}", depth)
        count = int(row["num_objects"])
        amodal = decode_amodal(row["amodal"], count)
        gt, info = [], []
        for k in range(count):
            png("mask", f"{im:06d}_{k:06d}", 255 * amodal[k].astype(np.uint8))
            png("mask_visib", f"{im:06d}_{k:06d}", 255 * (row["mask"] == k + 1).astype(np.uint8))
            obj_id = self.obj_ids[(row["categories"][k], int(row["objects"][k]))]
            gt.append({"cam_R_m2c": _floats(row["R"][k]), "cam_t_m2c": _floats(1000.0 * row["t"][k]),
                       "obj_id": obj_id})
            info.append({
                "bbox_obj": [int(v) for v in row["bbox_obj"][k]],
                "bbox_visib": [int(v) for v in row["bbox_visib"][k]],
                "px_count_all": int(row["px_count_all"][k]),
                "px_count_valid": int((amodal[k] & (depth > 0)).sum()),
                "px_count_visib": int(row["px_count_visib"][k]),
                "visib_fract": float(row["visib_fract"][k]),
            })
        scene.camera[im] = {"cam_K": _floats(bop_K(row["K"])), "depth_scale": depth_scale,
                            "cam_R_w2c": _floats(row["camera_R"]),
                            "cam_t_w2c": _floats(1000.0 * row["camera_t"])}
        scene.gt[im], scene.gt_info[im] = gt, info

    def obj_ids_seen(self) -> list[int]:
        return sorted({g["obj_id"] for scenes in self.scenes.values() for scene in scenes
                       for image in scene.gt.values() for g in image})

    def camera_json(self) -> dict[str, Any]:
        """camera.json: the intrinsics of the first image (MCMS uses one camera throughout)."""
        K, (width, height) = self.K, self.size
        return {"cx": float(K[0, 2]), "cy": float(K[1, 2]), "depth_scale": DEPTH_SCALES[0],
                "fx": float(K[0, 0]), "fy": float(K[1, 1]), "height": height, "width": width}

    def targets(self) -> dict[str, list[dict]]:
        """test_targets_bop19.json (every test split) and one file per test split: the queried
        object (gt_id 0) of every image."""
        files: dict[str, list[dict]] = {}
        for split in TEST_SPLITS:
            rows = []
            for scene in self.scenes.get(split, []):
                for im, gt in scene.gt.items():
                    obj_id = gt[0]["obj_id"]
                    rows.append({"im_id": im, "inst_count": sum(g["obj_id"] == obj_id for g in gt),
                                 "obj_id": obj_id, "scene_id": scene.scene_id})
            if rows:
                files[f"test_targets_bop19_{BOP_SPLITS[split][1]}.json"] = rows
        if files:
            files["test_targets_bop19.json"] = [t for rows in files.values() for t in rows]
        return files


def bop_K(K: np.ndarray) -> np.ndarray:
    """Our ``K`` (pixel i's centre at u = i, OpenCV's convention) as bop_toolkit's renderers need it:
    their OpenGL projection from ``cam_K`` samples pixel i at u = i + 0.5, so the principal point
    moves by +0.5 and they render the stored masks again."""
    out = np.array(K, dtype=np.float64, copy=True)
    out[0, 2] += 0.5
    out[1, 2] += 0.5
    return out


def _floats(values: np.ndarray) -> list[float]:
    return [float(v) for v in np.asarray(values).flatten()]


def _write_json(path: Path, content: dict | list) -> None:
    """One entry per line, keys in numeric order (as bop_toolkit's ``inout.save_json``)."""
    if isinstance(content, dict):
        items = sorted(content.items())
        lines = [f"  {json.dumps(str(k))}: {json.dumps(v, sort_keys=True)}" for k, v in items]
        text = "{\n" + ",\n".join(lines) + "\n}\n"
    else:
        text = "[\n" + ",\n".join(f"  {json.dumps(v, sort_keys=True)}" for v in content) + "\n]\n"
    path.write_text(text)


def _write_models(folder: Path, objects: dict[int, BopObject], dataset: Dataset) -> None:
    """models/: each object's mesh file of the dataset in mm, with normals, and its info."""
    from generators.ply import ply_bytes

    folder.mkdir()
    info, table = {}, {}
    for obj_id, obj in objects.items():
        mesh = dataset.mesh(obj.mesh)
        data = ply_bytes(1000.0 * mesh.vertices, mesh.faces, normals=mesh.vertex_normals,
                         colors=mesh.visual.vertex_colors[:, :3], precision="float",
                         comment="mvsuite BOP export, millimetres")
        (folder / f"obj_{obj_id:06d}.ply").write_bytes(data)
        vertices = np.asarray(mesh.vertices)
        low, size = 1000.0 * vertices.min(0), 1000.0 * np.ptp(vertices, 0)
        info[obj_id] = {"diameter": 1000.0 * obj.diameter,
                        **{f"min_{a}": float(v) for a, v in zip("xyz", low, strict=True)},
                        **{f"size_{a}": float(v) for a, v in zip("xyz", size, strict=True)},
                        **bop_symmetries(obj.symmetry)}
        table[obj_id] = {"category": obj.category, "instance": obj.instance, "mesh": obj.mesh,
                         "scale": obj.scale, "symmetry": obj.symmetry}
    _write_json(folder / "models_info.json", info)
    _write_json(folder / "objects.json", table)


def pose_ranges(poses: list[tuple[np.ndarray, np.ndarray]]) -> dict[str, tuple[float, float]]:
    """depth_range (mm, object distance), azimuth_range and elev_range (radians, of the camera in
    the model frame) over ground-truth poses, as bop_toolkit's ``calc_gt_distribution.py``."""
    dist, azimuth, elev = [], [], []
    for R, t in poses:
        origin = -np.asarray(R).T @ np.asarray(t)
        dist.append(float(np.linalg.norm(t)))
        azimuth.append(math.atan2(origin[1], origin[0]) % (2.0 * math.pi))
        elev.append(math.asin(max(-1.0, min(1.0, origin[2] / max(np.linalg.norm(origin), 1e-12)))))
    return {name: (min(v), max(v)) for name, v in
            (("depth_range", dist), ("azimuth_range", azimuth), ("elev_range", elev))}


def _ids(ids: list[int]) -> str:
    if ids and ids == list(range(ids[0], ids[-1] + 1)):
        return f"list(range({ids[0]}, {ids[-1] + 1}))"
    return repr(ids)


def dataset_params_md(name: str, writer: _Writer, objects: dict[int, BopObject]) -> str:
    """What to add to bop_toolkit's ``bop_toolkit_lib/dataset_params.py`` for this export."""
    obj_ids = sorted(objects)
    symmetric = [i for i in obj_ids if objects[i].symmetry != "none"]
    width, height = writer.size
    branches = []
    for split, scenes in writer.scenes.items():
        bop_split, split_type = BOP_SPLITS[split]
        ids = sorted(s.scene_id for s in scenes)
        ranges = pose_ranges(writer.poses[split])
        branches.append(
            f"    if (split, split_type) == ({bop_split!r}, {split_type!r}):  # folder {split}/\n"
            f"      p['scene_ids'] = {_ids(ids)}\n"
            + "".join(f"      p[{k!r}] = ({lo:.4f}, {hi:.4f})\n" for k, (lo, hi) in ranges.items())
        )
    return f"""# Registering this export with bop_toolkit

Written by `mvgen export bop`. bop_toolkit looks the dataset up as `<datasets_path>/{name}/`, so the
folder name, `{name}`, is the dataset name (BOP result files are named `METHOD_DATASET-SPLIT-TYPE.csv`
and split on `_` and `-`: rename the folder if its name holds either). Splits: our `train` is
(split, split_type) = (train, None), `val_ic` is (val, ic), `test_ic` is (test, ic) and `test_cc` is
(test, cc); evaluate one test split at a time with `--targets_filename test_targets_bop19_ic.json` or
`test_targets_bop19_cc.json`. Models are in `models/` (model_type None; no `models_eval/`). Depth
images are PNG with a per-image `depth_scale` in `scene_camera.json`.

In `get_model_params`:

```python
obj_ids = {{..., {name!r}: {_ids(obj_ids)}}}[dataset_name]
symmetric_obj_ids = {{..., {name!r}: {_ids(symmetric)}}}[dataset_name]
```

In `get_split_params` (ranges over this export's ground-truth poses, as
`scripts/calc_gt_distribution.py` computes them: distance in mm, angles in radians):

```python
  elif dataset_name == {name!r}:
    p['im_size'] = ({width}, {height})
{"".join(branches)}```

Images: {writer.images}, scenes: {sum(len(s) for s in writer.scenes.values())}, objects: {len(obj_ids)}.
"""


def bop_image_ids(dataset: Dataset) -> dict[tuple[str, int], tuple[int, int, int]]:
    """(split, row) -> (scene_id, im_id, obj_id of the queried object) of every image, numbered as
    `export_bop` numbers them, so that a BOP results CSV on the export names our rows
    (`benchmarks.submission.pose`)."""
    objects, scene_keys = _catalogue(dataset)
    obj_ids = {key: i + 1 for i, key in enumerate(sorted(objects))}
    ids: dict[tuple[str, int], tuple[int, int, int]] = {}
    images: dict[int, int] = {}  # scene_id -> images so far
    for split in dataset.splits:
        table = dataset.read_table(split, ["category", "object"]).to_pydict()
        for row, (category, obj) in enumerate(zip(table["category"], table["object"], strict=True)):
            scene_id = scene_keys[(split, category, int(obj))]
            im_id = images.get(scene_id, 0)
            images[scene_id] = im_id + 1
            ids[(split, row)] = (scene_id, im_id, obj_ids[(category, int(obj))])
    return ids
