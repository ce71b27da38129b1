"""A Bottle rebuilt in pybullet (cross-simulator transfer): the same masses, inertias, frictions and
pose as in mujoco, and the two engines agree where the physics leaves no doubt."""

from __future__ import annotations

import numpy as np
import pytest

from generators.errors import UsageError
from generators.physics import bottles, engines
from generators.physics.grasping import Grasp
from generators.physics.mujoco_gripper import BottleSim
from generators.physics.pybullet_gripper import BulletBottleSim

POSE = (0.01, -0.005, 0.7)


def _grasp(sim, bottle: bottles.Bottle, x: float, pose=POSE) -> Grasp:
    """Across the bottle's axis at ``x`` along it (object frame), fingertips a third of the way up."""
    c = np.cos(pose[2]), np.sin(pose[2])
    point = np.array([pose[0] + c[0] * x, pose[1] + c[1] * x, 0.3 * 2 * bottle.axis_height])
    return Grasp.from_world(sim.camera, point, pose[2] + np.pi / 2, 0.06)


@pytest.mark.parametrize("category, instance, homogeneous", [("bottle_1", 0, False), ("bottle_5", 2, True)])
def test_pybullet_builds_the_mujoco_bottle_with_its_masses_frictions_and_pose(category, instance,
                                                                              homogeneous):
    bottle = bottles.make_bottle(category, instance, 0, homogeneous)
    bullet, mujoco = BulletBottleSim(bottle, POSE), BottleSim(bottle, POSE)
    try:
        p, body = bullet.p, bullet.body
        info = [p.getDynamicsInfo(body, k) for k in range(-1, p.getNumJoints(body))]
        np.testing.assert_allclose([i[0] for i in info], bottle.masses, rtol=1e-9)
        np.testing.assert_allclose([i[1] for i in info], bottle.friction, rtol=1e-9)  # sliding
        spinning = [i[7] for i in info]
        np.testing.assert_allclose(spinning, bottle.friction * bottles.TORSION, rtol=1e-9)
        # the solid-cylinder inertia about the bottle's axis, as mujoco computes it from the density
        axial = [i[2][0] for i in info]
        np.testing.assert_allclose(axial, bottle.masses * bottle.radius**2 / 2, rtol=1e-9)
        assert mujoco.model.body_mass[mujoco.body] == pytest.approx(sum(i[0] for i in info), rel=1e-9)
        # the centre of mass at the same place in the world
        T = bullet._object_pose()
        com = T[:3, :3] @ bullet.com_in_base + T[:3, 3]
        np.testing.assert_allclose(com, mujoco.data.xipos[mujoco.body], atol=1e-6)  # pybullet: float32 poses
        # the same overhead depth image, to within a pixel's rasterisation at the silhouette
        a, b = bullet.depth(), mujoco.depth()
        on = (a < 0.599) & (b < 0.599)
        assert np.median(np.abs(a - b)[on]) < 1e-3 and np.mean((a < 0.599) != (b < 0.599)) < 0.01
    finally:
        bullet.close()
        mujoco.close()


def test_both_engines_lift_at_the_centre_of_mass_and_fail_off_the_object_and_at_the_far_end():
    bottle = bottles.make_bottle("bottle_1", 0, homogeneous=True)
    for sim in (BottleSim(bottle, POSE), BulletBottleSim(bottle, POSE)):
        easy = sim.execute(_grasp(sim, bottle, bottle.com[0]))
        assert easy.success and easy.lift_height > 0.08, type(sim).__name__
        # the base end, 9 cm from the centre of mass: the bottle pivots in the fingers
        assert not sim.execute(_grasp(sim, bottle, bottle.x[0])).success, type(sim).__name__
        off = Grasp.from_world(sim.camera, np.array([0.0, 0.09, 0.02]), 0.0, 0.03)
        assert not sim.execute(off).success, type(sim).__name__
        sim.close()


def test_pybullet_bottle_trials_replay_exactly_in_a_fresh_simulator():
    bottle = bottles.make_bottle("bottle_6", 1)
    runs = []
    for _ in range(2):
        sim = BulletBottleSim(bottle, POSE)
        runs.append([sim.execute(_grasp(sim, bottle, x)) for x in (-0.05, 0.0, 0.03)])
        sim.close()
    assert runs[0] == runs[1]


def test_the_engine_table_builds_bottles_in_both_and_letters_in_pybullet_only():
    from generators.physics.letters import make_letter

    assert engines.engines_for("bottles") == ("mujoco", "pybullet")
    bottle = bottles.make_bottle("bottle_2", 0)
    assert type(engines.simulator(bottle, "pybullet", POSE, 15.0)).__name__ == "BulletBottleSim"
    assert type(engines.simulator(bottle, "mujoco", POSE, 15.0)).__name__ == "BottleSim"
    with pytest.raises(UsageError, match="cannot be built in mujoco"):
        engines.check_engine("letters", "mujoco")
    with pytest.raises(UsageError, match="cannot be built in mujoco"):
        engines.simulator(make_letter("L", 0), "mujoco", POSE, 15.0)
    with pytest.raises(UsageError, match="unknown simulator"):
        engines.check_engine("bottles", "gazebo")


def test_the_bottle_urdf_validates_in_yourdfpy(tmp_path):
    import yourdfpy

    bottle = bottles.make_bottle("bottle_8", 3)
    path = tmp_path / "bottle.urdf"
    path.write_text(bottle.urdf())
    robot = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False)
    assert robot.validate()
    masses = [link.inertial.mass for link in robot.robot.links]
    assert sum(masses) == pytest.approx(bottle.total_mass, rel=1e-12)
