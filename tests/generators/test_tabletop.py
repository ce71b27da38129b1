"""The tabletop scene module on its own (MCMS exercises the whole loop): object sizes, bounds, and
images of one scene that meet them."""

from __future__ import annotations

import numpy as np
import pytest

from generators.compositing import coverage
from generators.scenes.tabletop import Framing, alone_shots, scene_shots, tabletop_asset


def test_tabletop_sizes_are_drawn_per_object_and_cached():
    a = tabletop_asset("mug", 0, 0, None, (0.1, 0.4))
    assert 0.1 <= a.diameter <= 0.4 and tabletop_asset("mug", 0, 0, None, (0.1, 0.4)) is a
    assert tabletop_asset("mug", 1, 0, None, (0.1, 0.4)).diameter != pytest.approx(a.diameter)
    real = tabletop_asset("mug", 0, 0, None, None)
    assert real.scale == 1.0 and a.diameter / real.diameter == pytest.approx(a.scale)


def test_scene_shots_meet_the_bounds_and_advance_the_azimuth():
    framing = Framing(96, 72, 45.0, (1.5, 3.0), (15.0, 60.0), occlusion=(0.0, 0.0))
    others = [tabletop_asset(c, 0, 0, None, (0.1, 0.4)) for c in ("car", "chair", "laptop", "bench")]
    query = tabletop_asset("mug", 0, 0, None, (0.1, 0.4))
    assets, shots, rebuilt = scene_shots(np.random.default_rng(0), lambda rng: [query, *others], framing,
                                         want=2, sectors=2, room_seed=0)
    assert assets[0] is query and len(shots) == 2 and rebuilt >= 0
    azimuths = []
    for shot in shots:
        assert framing.accepts(shot.visibility) and shot.visibility.occlusion[0] == 0.0
        assert [o.instance_id for o in shot.scene.objects[:5]] == [1, 2, 3, 4, 5]
        assert all(o.instance_id == 0 for o in shot.scene.objects[5:])  # floor and walls
        eye = -shot.scene.camera.world_to_camera[:3, :3].T @ shot.scene.camera.world_to_camera[:3, 3]
        offset = eye - shots[0].scene.objects[0].pose[:3, 3]
        azimuths.append(np.arctan2(offset[1], offset[0]))
    assert abs(np.angle(np.exp(1j * (azimuths[1] - azimuths[0])))) > 0.1  # another sector


def test_alone_shots_are_in_view_over_black():
    framing = Framing(64, 48, 45.0, (1.5, 3.0), (15.0, 60.0))
    car = tabletop_asset("car", 0, 0, None, (0.1, 0.4))
    for shot in alone_shots(np.random.default_rng(0), car, framing, 2):
        assert framing.in_view(shot.visibility) and shot.scene.background == (0.0, 0.0, 0.0)
        assert (shot.frame.rgb[coverage(shot.frame) == 0] == 0).all()  # a layer for `composite`
