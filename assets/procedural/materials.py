"""Part materials and the palettes builders draw them from.

A `Material` is backend-neutral: a base colour, an optional second colour for a procedural
texture, the texture kind and its scale, roughness and metallic (the glTF metallic-roughness
model, which pyrender and Cycles both read). Renderers decide how to draw textures; the asset
library only describes them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

Texture = Literal["solid", "two-tone", "stripes", "checker", "noise"]
TEXTURES: tuple[str, ...] = ("solid", "two-tone", "stripes", "checker", "noise")

RGB = tuple[float, float, float]


@dataclass(frozen=True)
class Material:
    """Surface appearance of one part.

    color: base colour, linear RGB in [0, 1].
    color2: second colour of a textured material (None for "solid").
    texture: "solid", "two-tone" (split at the part's mid-height), "stripes", "checker" or
        "noise" (blend of the two colours).
    texture_scale: period of the pattern in metres in the asset's frame (scaled with the asset).
    roughness, metallic: glTF metallic-roughness factors in [0, 1].
    """

    color: RGB
    color2: RGB | None = None
    texture: Texture = "solid"
    texture_scale: float = 0.05
    roughness: float = 0.5
    metallic: float = 0.0

    def __post_init__(self) -> None:
        for name in ("color", "color2"):
            value = getattr(self, name)
            if value is None:
                continue
            if len(value) != 3 or not all(0.0 <= float(c) <= 1.0 for c in value):
                raise ValueError(f"Material.{name} must be 3 floats in [0, 1], got {value!r}")
            object.__setattr__(self, name, tuple(float(c) for c in value))
        if self.texture not in TEXTURES:
            raise ValueError(f"Material.texture must be one of {TEXTURES}, got {self.texture!r}")
        if (self.texture == "solid") != (self.color2 is None):
            raise ValueError("Material.color2 is required by a texture and forbidden for 'solid'")
        if not self.texture_scale > 0.0:
            raise ValueError(f"Material.texture_scale must be > 0, got {self.texture_scale!r}")
        for name in ("roughness", "metallic"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"Material.{name} must be in [0, 1], got {getattr(self, name)!r}")

    def scaled(self, factor: float) -> Material:
        """The same material on an asset scaled by ``factor`` (the pattern scales with it)."""
        return Material(
            self.color,
            self.color2,
            self.texture,
            self.texture_scale * factor,
            self.roughness,
            self.metallic,
        )


@dataclass(frozen=True)
class Palette:
    """Where a kind of surface draws its colours and finish from.

    colors: base colours, one is picked and jittered in brightness.
    textures: (kind, probability) pairs; probabilities sum to 1.
    scale: (min, max) texture period in metres.
    """

    colors: tuple[RGB, ...]
    roughness: tuple[float, float]
    metallic: tuple[float, float]
    textures: tuple[tuple[str, float], ...] = (("solid", 1.0),)
    scale: tuple[float, float] = (0.01, 0.05)


def _hex(code: str) -> RGB:
    return tuple(int(code[i : i + 2], 16) / 255.0 for i in (0, 2, 4))  # type: ignore[return-value]


def _colors(*codes: str) -> tuple[RGB, ...]:
    return tuple(_hex(c) for c in codes)


PALETTES: dict[str, Palette] = {
    "ceramic": Palette(
        _colors(
            "f4f1ea",
            "ffffff",
            "1d1d1f",
            "c0392b",
            "2e86c1",
            "f1c40f",
            "27ae60",
            "8e44ad",
            "e67e22",
            "5d6d7e",
            "a3d5d3",
            "f5b7b1",
        ),
        roughness=(0.1, 0.35),
        metallic=(0.0, 0.0),
        textures=(("solid", 0.6), ("two-tone", 0.15), ("stripes", 0.15), ("noise", 0.1)),
        scale=(0.01, 0.03),
    ),
    "wood": Palette(
        _colors("8b5a2b", "a0522d", "c19a6b", "deb887", "5c4033", "3e2723", "d2b48c"),
        roughness=(0.5, 0.85),
        metallic=(0.0, 0.0),
        textures=(("noise", 0.5), ("stripes", 0.3), ("solid", 0.2)),
        scale=(0.005, 0.03),
    ),
    "metal": Palette(
        _colors("c0c0c0", "a8a9ad", "71797e", "d4af37", "b87333", "2f2f2f"),
        roughness=(0.15, 0.5),
        metallic=(0.8, 1.0),
    ),
    "plastic": Palette(
        _colors(
            "1a1a1a", "f2f2f2", "d62728", "1f77b4", "2ca02c", "ff7f0e", "9467bd", "7f7f7f", "17becf", "bcbd22"
        ),
        roughness=(0.3, 0.7),
        metallic=(0.0, 0.05),
        textures=(("solid", 0.85), ("noise", 0.15)),
    ),
    "fabric": Palette(
        _colors(
            "6b4226", "2f4f4f", "800020", "36454f", "c2b280", "556b2f", "4682b4", "b0a8b9", "e0d5c1", "8b0000"
        ),
        roughness=(0.8, 1.0),
        metallic=(0.0, 0.0),
        textures=(("solid", 0.5), ("checker", 0.2), ("stripes", 0.15), ("noise", 0.15)),
        scale=(0.02, 0.08),
    ),
    "car_paint": Palette(
        _colors(
            "b00000",
            "0b3d91",
            "f5f5f5",
            "101010",
            "8a8d8f",
            "c9c9c9",
            "1b5e20",
            "f9a825",
            "4a148c",
            "e65100",
            "00838f",
            "5d4037",
        ),
        roughness=(0.05, 0.3),
        metallic=(0.3, 0.9),
        textures=(("solid", 0.85), ("two-tone", 0.15)),
        scale=(0.2, 1.0),
    ),
    "rubber": Palette(_colors("1b1b1b", "262626", "303030"), roughness=(0.8, 0.95), metallic=(0.0, 0.0)),
    "glass": Palette(
        _colors("1c2833", "212f3d", "5d6d7e", "85929e"), roughness=(0.0, 0.1), metallic=(0.0, 0.3)
    ),
}


def draw_material(rng: np.random.Generator, palette: str, texture: str | None = None) -> Material:
    """Draw a material from a named palette in `PALETTES`.

    ``texture`` forces a texture kind; by default it is drawn with the palette's probabilities.
    The second colour of a texture is another palette colour (or a darker shade of the first).
    """
    p = PALETTES[palette]
    base = _jitter(rng, p.colors[rng.integers(len(p.colors))])
    if texture is None:
        kinds, probs = zip(*p.textures, strict=True)
        texture = kinds[rng.choice(len(kinds), p=np.asarray(probs) / np.sum(probs))]
    second = None
    if texture != "solid":
        other = p.colors[rng.integers(len(p.colors))]
        second = _jitter(rng, other) if other != base else tuple(0.6 * c for c in base)
    return Material(
        color=base,
        color2=second,
        texture=texture,  # type: ignore[arg-type]
        texture_scale=float(rng.uniform(*p.scale)),
        roughness=float(rng.uniform(*p.roughness)),
        metallic=float(rng.uniform(*p.metallic)),
    )


def _jitter(rng: np.random.Generator, color: RGB) -> RGB:
    factor = rng.uniform(0.85, 1.1)
    return tuple(float(np.clip(c * factor, 0.0, 1.0)) for c in color)  # type: ignore[return-value]
