"""``mvgen preview``: a contact sheet of samples with their labels drawn."""

from __future__ import annotations

import cv2
import numpy as np

from generators.dataset import Dataset
from generators.errors import UsageError
from generators.features import Image
from generators.recipe import Recipe
from generators.registry import resolve
from generators.verify import require_intact

TILE = 128
CAPTION = 14
MAX_TILES = 400


def recipe_of(dataset: Dataset) -> Recipe:
    """The dataset's recipe, or a plain `Recipe` (no captions, annotations or info) if it is not
    importable here."""
    try:
        return resolve(dataset.card.recipe_ref)()
    except UsageError:
        return Recipe()


def _tile(pixels: np.ndarray, caption: str, recipe: Recipe, row: dict) -> np.ndarray:
    if pixels.dtype == np.uint16:
        pixels = (pixels >> 8).astype(np.uint8)
    if pixels.ndim == 2:
        pixels = np.repeat(pixels[..., None], 3, axis=2)
    pixels = np.ascontiguousarray(pixels[..., :3])
    pixels = recipe.annotate(pixels, row)
    scale = TILE / max(pixels.shape[:2])
    h, w = (max(1, round(d * scale)) for d in pixels.shape[:2])
    resized = cv2.resize(pixels, (w, h), interpolation=cv2.INTER_NEAREST if scale >= 1 else cv2.INTER_AREA)
    tile = np.full((TILE + CAPTION, TILE, 3), 255, np.uint8)
    tile[:h, :w] = resized
    cv2.putText(tile, caption[:22], (2, TILE + CAPTION - 3), cv2.FONT_HERSHEY_PLAIN, 0.8, (0, 0, 0), 1,
                cv2.LINE_AA)
    return tile


def contact_sheet(
    dataset: Dataset, n: int = 16, column: str | None = None, split: str | None = None
) -> np.ndarray:
    """A grid of ``n`` samples spread evenly over the chosen split (or all splits), which are
    checked against the card first (`require_intact`)."""
    images = [name for name, f in dataset.features.items() if isinstance(f, Image)]
    if column is None:
        if not images:
            raise UsageError("this dataset has no image column to preview")
        column = images[0]
    elif column not in images:
        raise UsageError(f"{column!r} is not an image column (image columns: {', '.join(images)})")
    if not 1 <= n <= MAX_TILES:
        raise UsageError(f"--n must be in [1, {MAX_TILES}], got {n}")
    splits = [split] if split else dataset.splits
    for s in splits:
        dataset.num_rows(s)  # a UsageError for a split the dataset does not have
    require_intact(dataset, splits, files=False)
    recipe = recipe_of(dataset)
    picks = []
    for s in splits:
        rows = dataset.num_rows(s)
        k = max(1, round(n * rows / sum(dataset.num_rows(x) for x in splits)))
        picks += [(s, int(i)) for i in np.linspace(0, rows - 1, min(k, rows)).round()]
    tiles = []
    for s, i in picks[:n]:
        row = dataset.get(s, i)
        tiles.append(_tile(row[column], f"{s} {recipe.caption(row)}", recipe, row))
    cols = int(np.ceil(np.sqrt(len(tiles))))
    rows = int(np.ceil(len(tiles) / cols))
    sheet = np.full((rows * (TILE + CAPTION), cols * TILE, 3), 255, np.uint8)
    for k, tile in enumerate(tiles):
        r, c = divmod(k, cols)
        sheet[r * tile.shape[0]:(r + 1) * tile.shape[0], c * TILE:(c + 1) * TILE] = tile
    return sheet
