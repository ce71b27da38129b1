"""A folder of user meshes as an asset source, with the interface of the procedural library.

    from assets.folder import MeshFolder
    shapenet = MeshFolder("/data/ShapeNetCore.v2")        # <synset>/<model_id>/models/model_normalized.obj
    mine = MeshFolder("/data/meshes", scale=0.001)         # <category>/*.{obj,glb,ply}, millimetres
    asset = shapenet.make_object("mug", 3)                 # the same `Asset` as make_object returns

Two layouts, told apart by the folder names (``layout="auto"``):

- ShapeNetCore v2: eight-digit synset folders; the model ids of a synset, sorted, are its
  instances 0, 1, ...; `SHAPENET_SYNSETS` maps the synsets of the library's 35 categories to
  their names, other synsets are left out.
- Generic: one folder per category (any name), its ``*.obj``, ``*.glb`` and ``*.ply`` files,
  sorted by file name, are instances 0, 1, ...

Frame. An asset is rotated into the library's canonical frame (z up, x forward) and its bounding
box centred on the origin. ShapeNetCore v2 models are y up with their front towards -z (per
shapenet.org), so by default they are rotated by the proper rotation (x, y, z) -> (-z, -x, y):
up +y goes to +z, front -z to +x, and ShapeNet's left-right axis x to -y. Generic meshes are taken
as already z up and x forward; pass ``frame=(up, forward)`` (e.g. ``("y", "z")`` for glTF's
convention) for anything else. Units are the file's, times ``scale`` (ShapeNet's normalised
models have a unit-ish diagonal, not metres); ``normalize=True`` scales to a unit diagonal.

Parts and materials come from what trimesh reads: one part per scene node (an OBJ's material
groups, a glTF's meshes), sorted by name; a file with one geometry is one part, ``"body"``.
A part's colour is its glTF base colour factor times the mean of its base colour texture, or its
MTL diffuse map's mean colour, else its diffuse colour Kd (factors and Kd taken as linear RGB,
texture means decoded from sRGB; textures themselves are not kept); roughness and metallic
are the glTF factors where given, else 0.5 and 0.0. Vertex or face colours give their most
common colour; a part with no colour at all gets `DEFAULT_MATERIAL` (grey).
The symmetry of a user mesh is unknown: `Symmetry.none()`.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from functools import cached_property
from pathlib import Path
from typing import Literal

import numpy as np
import trimesh

from assets.procedural.asset import Asset, Part, Symmetry
from assets.procedural.errors import AssetError
from assets.procedural.materials import Material

# ShapeNetCore v2 synsets (WordNet 3.0 offsets) of the library's 35 categories.
SHAPENET_SYNSETS: dict[str, str] = {
    "02691156": "airplane",
    "02773838": "bag",
    "02801938": "basket",
    "02808440": "bathtub",
    "02818832": "bed",
    "02828884": "bench",
    "02834778": "bicycle",
    "02843684": "birdhouse",
    "02871439": "bookshelf",
    "02876657": "bottle",
    "02924116": "bus",
    "02933112": "cabinet",
    "02942699": "camera",
    "02954340": "cap",
    "02958343": "car",
    "03001627": "chair",
    "03211117": "display",
    "03261776": "earphone",
    "03513137": "helmet",
    "03636649": "lamp",
    "03642806": "laptop",
    "03691459": "loudspeaker",
    "03790512": "motorcycle",
    "03797390": "mug",
    "03928116": "piano",
    "03938244": "pillow",
    "04004475": "printer",
    "04074963": "remote",
    "04090263": "rifle",
    "04256520": "sofa",
    "04379243": "table",
    "04401088": "telephone",
    "04468005": "train",
    "04530566": "vessel",
    "04554684": "washer",
}

SHAPENET_MODEL = Path("models", "model_normalized.obj")
MESH_SUFFIXES: tuple[str, ...] = (".obj", ".glb", ".ply")
DEFAULT_MATERIAL = Material(color=(0.6, 0.6, 0.6), roughness=0.5, metallic=0.0)

_SYNSET = re.compile(r"\d{8}")
_UNIT = {"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1)}


class MeshFolderError(AssetError):
    """A missing or empty mesh folder, an unknown category, an instance out of range or an
    unreadable mesh file."""


class MeshFolder:
    """The meshes under ``root`` as categories of instances (see the module docstring).

    layout: "auto" (ShapeNet if ``root`` has synset folders, else generic), "shapenet" or
        "generic".
    scale: factor from file units to the asset's units (0.001 for millimetre files).
    frame: (up, forward) axes of the files, e.g. ``("y", "-z")``; default: ShapeNet's
        ``("y", "-z")`` for the ShapeNet layout, ``("z", "x")`` (no rotation) for generic.
    """

    def __init__(
        self,
        root: str | Path,
        layout: Literal["auto", "shapenet", "generic"] = "auto",
        scale: float = 1.0,
        frame: tuple[str, str] | None = None,
    ) -> None:
        self.root = Path(root)
        if not self.root.is_dir():
            raise MeshFolderError(f"mesh folder {str(self.root)!r} does not exist or is not a folder")
        if layout == "auto":
            layout = "shapenet" if any(_SYNSET.fullmatch(d.name) for d in _subdirs(self.root)) else "generic"
        if layout not in ("shapenet", "generic"):
            raise MeshFolderError(
                f"unknown mesh folder layout {layout!r} (choose from: auto, shapenet, generic)"
            )
        if not (np.isfinite(scale) and scale > 0.0):
            raise MeshFolderError(f"scale must be a positive number, got {scale!r}")
        self.layout: str = layout
        self.scale = float(scale)
        self.frame = frame or (("y", "-z") if layout == "shapenet" else ("z", "x"))
        self.rotation = frame_rotation(*self.frame)
        self._files: dict[str, list[Path]] = {}

    def __repr__(self) -> str:
        return (
            f"MeshFolder({str(self.root)!r}, layout={self.layout!r}, scale={self.scale}, frame={self.frame})"
        )

    @cached_property
    def _folders(self) -> dict[str, Path]:
        """Category name -> its folder, for the folders that hold at least one mesh."""
        if self.layout == "shapenet":
            found = {SHAPENET_SYNSETS[d.name]: d for d in _subdirs(self.root) if d.name in SHAPENET_SYNSETS}
        else:
            found = {d.name: d for d in _subdirs(self.root)}
        return {name: d for name, d in sorted(found.items()) if self._list(d)}

    @property
    def categories(self) -> tuple[str, ...]:
        """The categories with at least one mesh, sorted."""
        return tuple(self._folders)

    def count(self, category: str) -> int:
        """Number of instances of ``category``."""
        return len(self.files(category))

    def files(self, category: str) -> list[Path]:
        """The mesh files of ``category``, in instance order."""
        if category not in self._folders:
            choices = ", ".join(self.categories) or "none"
            raise MeshFolderError(f"no category {category!r} in {str(self.root)!r} (found: {choices})")
        return self._list(self._folders[category])

    def path(self, category: str, instance: int) -> Path:
        """The mesh file of one instance (for provenance: cite it next to the asset)."""
        files = self.files(category)
        if isinstance(instance, bool) or not isinstance(instance, int | np.integer) or instance < 0:
            raise MeshFolderError(f"instance must be a non-negative integer, got {instance!r}")
        if instance >= len(files):
            raise MeshFolderError(
                f"instance {instance} out of range: {category!r} has {len(files)} meshes"
                f" in {str(self.root)!r}"
            )
        return files[int(instance)]

    def make_object(self, category: str, instance: int, seed: int = 0, normalize: bool = False) -> Asset:
        """Instance ``instance`` of ``category`` as an `Asset` in the canonical frame.

        ``seed`` only seeds the keypoint sampling, as in the procedural library: the mesh is the
        file's. Same file, same arguments: same bytes.
        """
        if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
            raise MeshFolderError(f"seed must be a non-negative integer, got {seed!r}")
        path = self.path(category, instance)
        parts = _read_parts(path)
        matrix = np.eye(4)
        matrix[:3, :3] = self.scale * self.rotation
        vertices = np.concatenate([p.mesh.vertices for p in parts]) @ matrix[:3, :3].T
        matrix[:3, 3] = -(vertices.min(0) + vertices.max(0)) / 2.0
        parts = [Part(p.name, _transformed(p.mesh, matrix), p.material) for p in parts]
        asset = Asset(category, int(instance), int(seed), tuple(parts), Symmetry.none())
        return asset.normalized() if normalize else asset

    def _list(self, folder: Path) -> list[Path]:
        key = str(folder)
        if key not in self._files:
            if self.layout == "shapenet":
                files = [d / SHAPENET_MODEL for d in _subdirs(folder) if (d / SHAPENET_MODEL).is_file()]
            else:
                files = sorted(
                    (f for f in folder.iterdir() if f.is_file() and f.suffix.lower() in MESH_SUFFIXES),
                    key=lambda f: f.name,
                )
            self._files[key] = files
        return self._files[key]


def frame_rotation(up: str, forward: str) -> np.ndarray:
    """(3, 3) proper rotation taking a file's ``up`` axis to +z and ``forward`` axis to +x.

    Axes are "x", "y", "z" with an optional sign: ``frame_rotation("y", "-z")`` is ShapeNet's.
    """
    u, f = _signed_axis(up), _signed_axis(forward)
    if abs(float(u @ f)) > 0.5:
        raise MeshFolderError(f"frame axes must be perpendicular, got up={up!r}, forward={forward!r}")
    # Rows are the file's axes expressed as canonical x (forward), y (left = up x forward), z (up).
    return np.stack([f, np.cross(u, f), u])


def _signed_axis(name: str) -> np.ndarray:
    sign, axis = (-1.0, name[1:]) if name.startswith("-") else (1.0, name.lstrip("+"))
    if axis not in _UNIT:
        raise MeshFolderError(f"unknown axis {name!r} (use x, y, z, optionally signed: -z)")
    return sign * np.asarray(_UNIT[axis], dtype=np.float64)


def _subdirs(folder: Path) -> list[Path]:
    return sorted((d for d in folder.iterdir() if d.is_dir()), key=lambda d: d.name)


def _read_parts(path: Path) -> list[Part]:
    try:
        scene = trimesh.load_scene(str(path), process=False)
    except Exception as exc:  # trimesh raises many kinds for a broken file; any is a bad input
        raise MeshFolderError(f"cannot read mesh {str(path)!r}: {type(exc).__name__}: {exc}") from exc
    pieces = []
    for node in sorted(scene.graph.nodes_geometry):
        transform, name = scene.graph[node]
        geometry = scene.geometry[name]
        if isinstance(geometry, trimesh.Trimesh) and len(geometry.faces):
            mesh = _clean(geometry, transform)
            if len(mesh.faces):
                pieces.append((str(node), mesh, _material(geometry)))
    if not pieces:
        raise MeshFolderError(f"mesh {str(path)!r} has no finite triangles")
    if len(pieces) == 1:
        return [Part("body", pieces[0][1], pieces[0][2])]
    return [Part(name, mesh, material) for name, mesh, material in pieces]


def _clean(geometry: trimesh.Trimesh, transform: np.ndarray) -> trimesh.Trimesh:
    """The triangles with finite corners, their vertices only, placed by the scene transform."""
    faces = np.asarray(geometry.faces, dtype=np.int64)
    vertices = np.asarray(geometry.vertices, dtype=np.float64)
    faces = faces[np.isfinite(vertices[faces]).all(axis=(1, 2))]
    used, inverse = np.unique(faces, return_inverse=True)
    vertices = vertices[used] @ transform[:3, :3].T + transform[:3, 3]
    return trimesh.Trimesh(vertices, inverse.reshape(-1, 3), process=False)


def _transformed(mesh: trimesh.Trimesh, matrix: np.ndarray) -> trimesh.Trimesh:
    vertices = mesh.vertices @ matrix[:3, :3].T + matrix[:3, 3]
    return trimesh.Trimesh(vertices, mesh.faces, process=False)


def _material(geometry: trimesh.Trimesh) -> Material:
    visual = geometry.visual
    if isinstance(visual, trimesh.visual.ColorVisuals):
        if visual.kind is None:
            return DEFAULT_MATERIAL
        return Material(color=_rgb(np.asarray(visual.main_color[:3]) / 255.0))
    material = getattr(visual, "material", None)
    if material is None:
        return DEFAULT_MATERIAL
    if isinstance(material, trimesh.visual.material.PBRMaterial):
        factor, image = material.baseColorFactor, material.baseColorTexture
        roughness, metallic = material.roughnessFactor, material.metallicFactor
    else:
        # MTL: a diffuse map replaces Kd (as Blender's OBJ importer reads it).
        image, roughness, metallic = getattr(material, "image", None), None, None
        factor = None if image is not None else getattr(material, "diffuse", None)
    if factor is None:
        color = np.ones(3)
    else:  # trimesh keeps colour factors as uint8 RGBA
        factor = np.asarray(factor)
        color = factor[:3] / 255.0 if factor.dtype.kind in "ui" else factor[:3].astype(np.float64)
    if image is not None:
        color = color * _mean_linear(image)
    return Material(
        color=_rgb(color),
        roughness=0.5 if roughness is None else float(np.clip(roughness, 0.0, 1.0)),
        metallic=0.0 if metallic is None else float(np.clip(metallic, 0.0, 1.0)),
    )


def _mean_linear(image) -> np.ndarray:
    """Mean linear RGB of an sRGB texture image (a PIL image)."""
    pixels = np.asarray(image.convert("RGB"), dtype=np.float64) / 255.0
    linear = np.where(pixels <= 0.04045, pixels / 12.92, ((pixels + 0.055) / 1.055) ** 2.4)
    return linear.reshape(-1, 3).mean(0)


def _rgb(values: Sequence[float] | np.ndarray) -> tuple[float, float, float]:
    r, g, b = (float(np.clip(v, 0.0, 1.0)) for v in values)
    return (r, g, b)
