"""Scenes that recipes share: built from plain values (numbers, ranges, assets), never from a
recipe's config, so that a recipe imports a scene module and not the other way round.

- `generators.scenes.room`: a textured floor and walls, random lights, a camera on a shell.
- `generators.scenes.tabletop`: objects dropped onto the floor of a room and photographed by
  cameras that meet visibility bounds (MCMS; SA6D).
"""
