"""Column types of a dataset: how a sample's value is stored in Arrow and read back.

A recipe declares ``features(config) -> dict[name, Feature]``; this one declaration gives the Arrow
schema, the Hugging Face features in the schema metadata, the Croissant fields and the decoder.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pyarrow as pa

from generators import media

_SCALARS = {
    "bool": (pa.bool_(), "sc:Boolean"),
    "int32": (pa.int32(), "sc:Integer"),
    "int64": (pa.int64(), "sc:Integer"),
    "float32": (pa.float32(), "sc:Float"),
    "float64": (pa.float64(), "sc:Float"),
    "string": (pa.string(), "sc:Text"),
}


@dataclass(frozen=True)
class Image:
    """A PNG image: HxW grey (channels=1), RGB (3) or RGBA (4), uint8 or uint16."""

    channels: int = 3
    dtype: str = "uint8"
    media = True

    def arrow_type(self) -> pa.DataType:
        return pa.struct([("bytes", pa.binary()), ("path", pa.string())])

    def hf(self) -> dict[str, Any]:
        return {"_type": "Image"}

    def croissant(self) -> dict[str, Any]:
        return {"dataType": "sc:ImageObject", "transform": {"jsonPath": "bytes"}}

    def encode(self, value: np.ndarray) -> dict[str, Any]:
        value = np.asarray(value)
        if value.dtype != np.dtype(self.dtype):
            raise ValueError(f"image of dtype {value.dtype}, declared {self.dtype}")
        got = 1 if value.ndim == 2 else value.shape[-1]
        if got != self.channels:
            raise ValueError(f"image with {got} channels, declared {self.channels}")
        return {"bytes": media.encode_png(value), "path": None}

    def decode(self, value: dict[str, Any]) -> np.ndarray:
        return media.decode_png(value["bytes"])


@dataclass(frozen=True)
class FloatMap:
    """A float32 map (depth in metres, normals, object coordinates) stored as EXR bytes."""

    channels: tuple[str, ...] = ("Y",)
    media = True

    def arrow_type(self) -> pa.DataType:
        return pa.binary()

    def hf(self) -> dict[str, Any]:
        return {"dtype": "binary", "_type": "Value"}

    def croissant(self) -> dict[str, Any]:
        return {"dataType": "sc:Text", "description": f"EXR, channels {','.join(self.channels)}"}

    def encode(self, value: np.ndarray) -> bytes:
        return media.encode_exr(value, self.channels)

    def decode(self, value: bytes) -> np.ndarray:
        return media.decode_exr(value, self.channels)


@dataclass(frozen=True)
class Value:
    """A scalar: bool, int32, int64, float32, float64 or string."""

    dtype: str
    media = False

    def __post_init__(self) -> None:
        if self.dtype not in _SCALARS:
            raise ValueError(f"unknown scalar dtype {self.dtype!r}")

    def arrow_type(self) -> pa.DataType:
        return _SCALARS[self.dtype][0]

    def hf(self) -> dict[str, Any]:
        return {"dtype": self.dtype, "_type": "Value"}

    def croissant(self) -> dict[str, Any]:
        return {"dataType": _SCALARS[self.dtype][1]}

    def encode(self, value: Any) -> Any:
        if self.dtype == "string":
            return str(value)
        if self.dtype == "bool":
            return bool(value)
        return int(value) if self.dtype.startswith("int") else float(value)

    def decode(self, value: Any) -> Any:
        return value


@dataclass(frozen=True)
class Array:
    """A fixed-shape array (a pose R as shape (3, 3), keypoints (9, 2), per-object names (5,), ...).

    Numeric or ``string``; stored flat as a fixed-size list (row-major) and reshaped when read.
    """

    dtype: str
    shape: tuple[int, ...]
    media = False

    def __post_init__(self) -> None:
        if self.dtype not in ("int32", "int64", "float32", "float64", "string"):
            raise ValueError(f"unknown array dtype {self.dtype!r}")

    @property
    def size(self) -> int:
        return math.prod(self.shape)

    def arrow_type(self) -> pa.DataType:
        return pa.list_(_SCALARS[self.dtype][0], self.size)

    def hf(self) -> dict[str, Any]:
        return {"feature": {"dtype": self.dtype, "_type": "Value"}, "length": self.size, "_type": "List"}

    def croissant(self) -> dict[str, Any]:
        return {"dataType": _SCALARS[self.dtype][1], "repeated": True}

    def encode(self, value: Any) -> np.ndarray | list[str]:
        if self.dtype == "string":
            flat = [str(v) for v in np.asarray(value, dtype=object).reshape(-1)]
            if len(flat) != self.size:
                raise ValueError(f"array of {len(flat)} values, declared shape {self.shape}")
            return flat
        flat = np.asarray(value, dtype=self.dtype).reshape(-1)
        if flat.size != self.size:
            raise ValueError(f"array of {flat.size} values, declared shape {self.shape}")
        return flat

    def decode(self, value: Any) -> np.ndarray:
        return np.asarray(value, dtype=object if self.dtype == "string" else self.dtype).reshape(self.shape)


Feature = Image | FloatMap | Value | Array


def leaf_paths(name: str, feature: Feature) -> list[str]:
    """The Parquet column paths of a feature (what per-column writer options are keyed by)."""
    if isinstance(feature, Image):
        return [f"{name}.bytes", f"{name}.path"]
    if isinstance(feature, Array):
        return [f"{name}.list.element"]
    return [name]
_KINDS: dict[str, type] = {"image": Image, "floatmap": FloatMap, "value": Value, "array": Array}


def to_dict(feature: Feature) -> dict[str, Any]:
    """A JSON-able description, stored in the dataset card."""
    kind = next(k for k, cls in _KINDS.items() if isinstance(feature, cls))
    fields = {k: (list(v) if isinstance(v, tuple) else v) for k, v in vars(feature).items()}
    return {"kind": kind, **fields}


def from_dict(data: dict[str, Any]) -> Feature:
    data = dict(data)
    kind = data.pop("kind", None)
    if kind not in _KINDS:
        raise ValueError(f"unknown feature kind {kind!r}")
    cls = _KINDS[kind]
    return cls(**{k: (tuple(v) if isinstance(v, list) else v) for k, v in data.items()})


def arrow_schema(features: dict[str, Feature]) -> pa.Schema:
    """The Arrow schema, with the Hugging Face features declared in its metadata."""
    import json

    hf = {"info": {"features": {name: f.hf() for name, f in features.items()}}}
    # Nullable fields, as Hugging Face compares them with its own when reading the metadata.
    fields = [pa.field(name, f.arrow_type()) for name, f in features.items()]
    return pa.schema(fields, metadata={b"huggingface": json.dumps(hf).encode()})
