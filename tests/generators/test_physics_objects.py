"""Letters (URDF) and Bottles (MJCF) are real assets: the engines load them and report the masses
and frictions that were designed."""

from __future__ import annotations

import numpy as np
import pytest

from generators.physics import bottles, letters

LETTERS = [(c, i, h) for c in letters.CATEGORIES for i, h in ((0, False), (1, False), (1, True))]
BOTTLES = [(c, i, h) for c in bottles.CATEGORIES for i, h in ((0, False), (1, False), (1, True))]


def test_every_urdf_loads_in_pybullet_with_the_designed_masses_and_frictions(tmp_path):
    import pybullet
    from pybullet_utils.bullet_client import BulletClient

    p = BulletClient(pybullet.DIRECT)
    try:
        for category, instance, homogeneous in LETTERS:
            letter = letters.make_letter(category, instance, 0, homogeneous)
            path = tmp_path / f"{category}-{instance}-{homogeneous}.urdf"
            path.write_text(letter.urdf())
            body = p.loadURDF(str(path))
            links = range(-1, p.getNumJoints(body))
            info = [p.getDynamicsInfo(body, k) for k in links]
            np.testing.assert_allclose([i[0] for i in info], letter.mass, rtol=1e-7)
            np.testing.assert_allclose([i[1] for i in info], letter.friction, atol=1e-6)
            positions = [p.getBasePositionAndOrientation(body)[0]]
            positions += [p.getLinkState(body, k)[0] for k in links if k >= 0]
            np.testing.assert_allclose(np.array(positions) - positions[0],
                                       letter.centres - letter.centres[0], atol=1e-6)
    finally:
        p.disconnect()


def test_every_urdf_validates_in_yourdfpy(tmp_path):
    import yourdfpy

    for category, instance, homogeneous in LETTERS[::3]:
        letter = letters.make_letter(category, instance, 0, homogeneous)
        path = tmp_path / f"{category}.urdf"
        path.write_text(letter.urdf())
        robot = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False)
        assert robot.validate()
        assert sum(link.inertial.mass for link in robot.robot.links) == pytest.approx(letter.total_mass)


def test_every_mjcf_compiles_in_mujoco_with_the_designed_masses_and_frictions():
    import mujoco

    for category, instance, homogeneous in BOTTLES:
        bottle = bottles.make_bottle(category, instance, 0, homogeneous)
        model = mujoco.MjModel.from_xml_string(bottle.mjcf())
        body = model.body("bottle").id
        assert model.body_mass[body] == pytest.approx(bottle.total_mass, rel=1e-9)
        geoms = np.flatnonzero(model.geom_bodyid == body)
        np.testing.assert_allclose(model.geom_friction[geoms, 0], bottle.friction, atol=1e-6)
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        np.testing.assert_allclose(data.xipos[body], bottle.com, atol=1e-6)


def test_objects_are_pure_functions_of_their_arguments_and_the_homogeneous_twin_keeps_the_shape():
    a, b = letters.make_letter("E", 3, 7), letters.make_letter("E", 3, 7)
    assert a.urdf() == b.urdf()
    assert a.urdf() != letters.make_letter("E", 4, 7).urdf()
    twin = letters.make_letter("E", 3, 7, homogeneous=True)
    np.testing.assert_array_equal(twin.centres, a.centres)
    assert np.ptp(twin.friction) == 0 and np.ptp(twin.mass) == 0 and np.ptp(a.mass) > 0
    assert bottles.make_bottle("bottle_3", 2, 1).mjcf() == bottles.make_bottle("bottle_3", 2, 1).mjcf()
    bt = bottles.make_bottle("bottle_3", 2, 1, homogeneous=True)
    np.testing.assert_array_equal(bt.radius, bottles.make_bottle("bottle_3", 2, 1).radius)


@pytest.mark.parametrize("category", bottles.CATEGORIES)
def test_bottles_have_one_contiguous_denser_grippier_region_and_scaled_parts(category):
    base = np.array([(p[1], p[2]) for p in bottles.SHAPES[category]])
    for instance in range(10):
        b = bottles.make_bottle(category, instance)
        run = np.flatnonzero(b.dense)
        assert len(run) and np.all(np.diff(run) == 1)
        assert b.density[b.dense].min() > b.density[~b.dense].max(initial=0)
        assert b.friction[b.dense].min() > b.friction[~b.dense].max(initial=0)
        scale = np.column_stack([b.length, b.radius]) / base
        assert np.allclose(scale[:, 0], scale[:, 1]) and 0.8 <= scale.min() and scale.max() <= 1.2


def test_ten_distinct_letter_shapes():
    shapes = set()
    for category in letters.CATEGORIES:
        cells = {cell for bar in letters.bars(category, 5, 7) for cell in bar}
        assert sum(len(bar) for bar in letters.bars(category, 5, 7)) == len(cells)  # bars are disjoint
        shapes.add(frozenset(cells))
    assert len(shapes) == 10
