"""Binary little-endian PLY meshes: the mesh files a dataset holds and the BOP export's models.

`ply_bytes` writes vertices (x, y, z; optional normals nx, ny, nz and sRGB colours red, green,
blue) and triangles (``list uchar int vertex_indices``), the properties bop_toolkit's
``load_ply``, trimesh and MeshLab read; the same arrays give the same bytes. `read_ply` reads
what `ply_bytes` writes back exactly.
"""

from __future__ import annotations

import numpy as np

_TYPES = {"float": "<f4", "double": "<f8", "uchar": "u1", "int": "<i4"}


def ply_bytes(vertices: np.ndarray, faces: np.ndarray, *, normals: np.ndarray | None = None,
              colors: np.ndarray | None = None, precision: str = "double", comment: str = "") -> bytes:
    """The PLY file of a triangle mesh; ``precision`` is ``double`` or ``float`` (positions and
    normals), ``colors`` (N, 3) uint8."""
    fields = [(n, precision) for n in ("x", "y", "z")]
    if normals is not None:
        fields += [(n, precision) for n in ("nx", "ny", "nz")]
    if colors is not None:
        fields += [(n, "uchar") for n in ("red", "green", "blue")]
    header = "\n".join([
        "ply", "format binary_little_endian 1.0", *([f"comment {comment}"] if comment else []),
        f"element vertex {len(vertices)}", *(f"property {t} {n}" for n, t in fields),
        f"element face {len(faces)}", "property list uchar int vertex_indices", "end_header", "",
    ])
    vertex = np.zeros(len(vertices), [(n, _TYPES[t]) for n, t in fields])
    columns = [c for c in (vertices, normals, colors) if c is not None]
    values = np.concatenate([np.asarray(c, np.float64) for c in columns], axis=1)
    for (name, _), column in zip(fields, values.T, strict=True):
        vertex[name] = column
    face = np.zeros(len(faces), [("count", "u1"), ("index", "<i4", 3)])
    face["count"], face["index"] = 3, faces
    return header.encode() + vertex.tobytes() + face.tobytes()


def read_ply(data: bytes) -> dict[str, np.ndarray]:
    """``vertices`` (N, 3) float64, ``faces`` (F, 3) int64 and, where the file has them,
    ``normals`` (N, 3) and ``colors`` (N, 3) uint8 of a binary little-endian triangle PLY."""
    end = data.index(b"end_header\n") + len(b"end_header\n")
    lines = data[:end].decode("ascii").splitlines()
    if lines[:2] != ["ply", "format binary_little_endian 1.0"]:
        raise ValueError("not a binary little-endian PLY file")
    counts: dict[str, int] = {}
    fields: list[tuple[str, str]] = []
    element = ""
    for line in lines:
        words = line.split()
        if words[0] == "element":
            element, counts[words[1]] = words[1], int(words[2])
        elif words[0] == "property" and element == "vertex":
            fields.append((words[2], _TYPES[words[1]]))
        elif words[0] == "property" and words[1:4] != ["list", "uchar", "int"]:
            raise ValueError(f"unsupported face property {line!r}")
    vertex = np.frombuffer(data, np.dtype(fields), counts["vertex"], end)
    face = np.frombuffer(data, [("count", "u1"), ("index", "<i4", 3)], counts["face"],
                         end + vertex.nbytes)
    if (face["count"] != 3).any():
        raise ValueError("only triangle faces are supported")
    names = vertex.dtype.names

    def stack(keys: tuple[str, ...], dtype) -> np.ndarray:
        return np.stack([vertex[k] for k in keys], axis=1).astype(dtype)

    out = {"vertices": stack(("x", "y", "z"), np.float64), "faces": face["index"].astype(np.int64)}
    if "nx" in names:
        out["normals"] = stack(("nx", "ny", "nz"), np.float64)
    if "red" in names:
        out["colors"] = stack(("red", "green", "blue"), np.uint8)
    return out
