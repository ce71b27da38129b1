"""The dataset recipes, one module each, registered by name (imported on first use).

A recipe outside this package is used as ``mvgen make package.module:Class``. Beside the recipes:
what several of them share (`turntable`: the image-regression studio; `masks`: the discovery
columns and base; `mcms_preview`: MCMS preview drawing).
"""

from __future__ import annotations

from generators.recipe import Recipe
from generators.registry import Registry

RECIPES: Registry[type[Recipe]] = Registry("recipe")
RECIPES.register("distractor", "generators.datasets.distractor:Distractor")
RECIPES.register("shapenet1d", "generators.datasets.shapenet1d:ShapeNet1D")
RECIPES.register("shapenet2d", "generators.datasets.shapenet2d:ShapeNet2D")
RECIPES.register("pascal1d", "generators.datasets.pascal1d:Pascal1D")
RECIPES.register("mcms", "generators.datasets.mcms:MCMS")
RECIPES.register("clevr", "generators.datasets.clevr:Clevr")
RECIPES.register("dsprites", "generators.datasets.dsprites:DSprites")
RECIPES.register("chairs", "generators.datasets.chairs:Chairs")
RECIPES.register("letters", "generators.datasets.letters:Letters")
RECIPES.register("bottles", "generators.datasets.bottles:Bottles")
