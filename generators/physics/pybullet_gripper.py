"""Grasp trials in pybullet: a table, the object from its URDF and a free-floating parallel-jaw
gripper (a palm held by a fixed constraint, two prismatic fingers). `LetterSim` holds a Letter (the
Letters dataset's engine); `BulletBottleSim` holds a Bottle, the mujoco dataset's object rebuilt
here for cross-simulator transfer.

A trial: restore the settled scene, put the open gripper 12 cm above the table over the grasp,
descend to the grasp depth, close the fingers with a constant force, lift 10 cm, hold. Success: both
fingers still touch the object, the object no longer touches the table and it rose at least half the
lift. pybullet combines frictions by multiplying them; the fingers have friction 1, so a contact
uses the object's own coefficient.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from generators.physics.bottles import Bottle
from generators.physics.grasping import (
    FINGER_SIZE,
    LIFT,
    MAX_OPENING,
    Grasp,
    GraspResult,
    OverheadCamera,
    relative_motion,
)
from generators.physics.letters import Letter
from generators.rotations import rot_z

DT = 1.0 / 120.0  # with 20 solver iterations: outcomes as at 240 Hz and 50 iterations, 5x faster
SOLVER_ITERATIONS = 20
FINGER_FORCE = 15.0  # newtons per finger
FINGER_FRICTION = 1.0
TABLE_FRICTION = 0.5
PALM = (0.04, 0.10, 0.02)  # palm box (x along the closing axis), metres
START_HEIGHT = 0.12  # fingertips above the table before the approach
PHASES = {"approach": 0.2, "close": 0.25, "lift": 0.4, "hold": 0.25}  # seconds
NEAR, FAR = 0.05, 1.0  # depth range of the camera, metres


class BulletSim:
    """One object, loaded from ``urdf`` with its base link at ``base`` (world) and yaw ``yaw``; its
    centre of mass is ``com_in_base`` in the base link's frame. `execute` runs one grasp trial."""

    def __init__(self, urdf: str, base: np.ndarray, yaw: float, com_in_base: np.ndarray,
                 camera: OverheadCamera | None = None, finger_force: float = FINGER_FORCE,
                 table_friction: float = TABLE_FRICTION, inertia_from_file: bool = False) -> None:
        from generators.physics.bullet import direct_client

        self.camera = camera or OverheadCamera()
        self.finger_force = finger_force
        self.p = p = direct_client()
        p.setGravity(0, 0, -9.81)
        p.setTimeStep(DT)
        p.setPhysicsEngineParameter(numSolverIterations=SOLVER_ITERATIONS)
        table = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.5, 0.5, 0.025])
        self.table = p.createMultiBody(0, table, basePosition=[0, 0, -0.025])
        p.changeDynamics(self.table, -1, lateralFriction=table_friction)
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "object.urdf"
            path.write_text(urdf)
            # without the flag pybullet recomputes each link's inertia from its collision shape (for
            # a cube the same as the URDF's; for a cylinder not mujoco's solid-cylinder tensor)
            flags = {"flags": p.URDF_USE_INERTIA_FROM_FILE} if inertia_from_file else {}
            self.body = p.loadURDF(str(path), np.asarray(base, float).tolist(),
                                   p.getQuaternionFromEuler([0, 0, yaw]), **flags)
        self.com_in_base = np.asarray(com_in_base, float)
        # The settled scene without the gripper; each trial adds a fresh gripper and removes it,
        # so that no gripper contact of one trial reaches the next. Still, pybullet's caches make a
        # trial's outcome depend slightly on the trials before it in the same simulator (measured: the
        # first trial differs, later repeats agree); a fresh one replays a sequence exactly.
        self.state = p.saveState()
        self.gripper = self.constraint = -1

    def _gripper(self, position: list[float], orn) -> tuple[int, int]:
        p = self.p
        t, w, length = FINGER_SIZE
        palm = p.createCollisionShape(p.GEOM_BOX, halfExtents=[d / 2 for d in PALM])
        finger = p.createCollisionShape(p.GEOM_BOX, halfExtents=[t / 2, w / 2, length / 2])
        z = -(PALM[2] / 2 + length / 2)
        body = p.createMultiBody(
            0.5, palm, basePosition=position, baseOrientation=orn,
            linkMasses=[0.05, 0.05], linkCollisionShapeIndices=[finger, finger],
            linkVisualShapeIndices=[-1, -1],
            linkPositions=[[-t / 2, 0, z], [t / 2, 0, z]], linkOrientations=[[0, 0, 0, 1]] * 2,
            linkInertialFramePositions=[[0, 0, 0]] * 2, linkInertialFrameOrientations=[[0, 0, 0, 1]] * 2,
            linkParentIndices=[0, 0], linkJointTypes=[p.JOINT_PRISMATIC] * 2,
            linkJointAxis=[[-1, 0, 0], [1, 0, 0]])
        for link in (0, 1):
            p.changeDynamics(body, link, lateralFriction=FINGER_FRICTION, jointLowerLimit=0.0,
                             jointUpperLimit=MAX_OPENING / 2)
        cid = p.createConstraint(body, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0], position,
                                 [0, 0, 0, 1], orn)
        return body, cid

    def depth(self) -> np.ndarray:
        """The overhead depth image (camera z, metres) from pybullet's CPU renderer (a ray per
        pixel through rayTestBatch gives the same image but is 15x slower)."""
        import pybullet

        cam = self.camera
        size, f = cam.size, cam.K[0, 0]
        fov = 2 * np.degrees(np.arctan(size / 2 / f))
        view = self.p.computeViewMatrix([0, 0, cam.height], [0, 0, 0], [0, 1, 0])
        proj = self.p.computeProjectionMatrixFOV(fov, 1.0, NEAR, FAR)
        image = self.p.getCameraImage(size, size, view, proj, renderer=pybullet.ER_TINY_RENDERER,
                                      flags=pybullet.ER_NO_SEGMENTATION_MASK)
        buffer = np.reshape(image[3], (size, size))
        return (FAR * NEAR / (FAR - (FAR - NEAR) * buffer)).astype(np.float32)

    def _object_pose(self) -> np.ndarray:
        pos, orn = self.p.getBasePositionAndOrientation(self.body)
        T = np.eye(4)
        T[:3, :3] = np.reshape(self.p.getMatrixFromQuaternion(orn), (3, 3))
        T[:3, 3] = pos
        return T

    def _gripper_pose(self) -> np.ndarray:
        pos, orn = self.p.getBasePositionAndOrientation(self.gripper)
        T = np.eye(4)
        T[:3, :3] = np.reshape(self.p.getMatrixFromQuaternion(orn), (3, 3))
        T[:3, 3] = pos
        return T

    def _com_height(self) -> float:
        T = self._object_pose()
        return float((T[:3, :3] @ self.com_in_base + T[:3, 3])[2])

    def execute(self, grasp: Grasp) -> GraspResult:
        p = self.p
        p.restoreState(self.state)
        tip = grasp.position(self.camera)
        offset = PALM[2] / 2 + FINGER_SIZE[2]  # palm centre above the fingertips
        orn = p.getQuaternionFromEuler([0, 0, grasp.yaw])
        start = np.array([tip[0], tip[1], START_HEIGHT + offset])
        self.gripper, self.constraint = self._gripper(start.tolist(), orn)
        self._z = start[2]
        for link in (0, 1):
            p.resetJointState(self.gripper, link, MAX_OPENING / 2)
            p.setJointMotorControl2(self.gripper, link, p.POSITION_CONTROL, MAX_OPENING / 2, force=50.0)
        com0 = self._com_height()
        self._move(start, tip[2] + offset, orn, PHASES["approach"])
        for link in (0, 1):
            p.setJointMotorControl2(self.gripper, link, p.VELOCITY_CONTROL, targetVelocity=-0.2,
                                    force=self.finger_force)
        self._move(start, tip[2] + offset, orn, PHASES["close"])
        closed = np.linalg.inv(self._gripper_pose()) @ self._object_pose()
        grasp_point = np.linalg.inv(self._object_pose()) @ np.append(tip, 1.0)
        self._move(start, tip[2] + offset + LIFT, orn, PHASES["lift"], ramp_from=tip[2] + offset)
        self._move(start, tip[2] + offset + LIFT, orn, PHASES["hold"])
        end = np.linalg.inv(self._gripper_pose()) @ self._object_pose()
        slip, rotation = relative_motion(closed, end, grasp_point[:3])
        lift = self._com_height() - com0
        touching = all(p.getContactPoints(self.gripper, self.body, linkIndexA=k) for k in (0, 1))
        on_table = bool(p.getContactPoints(self.body, self.table))
        p.removeConstraint(self.constraint)
        p.removeBody(self.gripper)
        return GraspResult(bool(touching and not on_table and lift > LIFT / 2), lift, slip, rotation)

    def _move(self, start: np.ndarray, z: float, orn, seconds: float, ramp_from: float | None = None) -> None:
        """Drive the palm to height ``z`` (linearly from ``ramp_from`` or its current target)."""
        steps = max(1, round(seconds / DT))
        z0 = self._z if ramp_from is None else ramp_from
        for k in range(1, steps + 1):
            zk = z0 + (z - z0) * k / steps
            self.p.changeConstraint(self.constraint, [start[0], start[1], zk], orn, maxForce=200.0)
            self.p.stepSimulation()
        self._z = z

    def close(self) -> None:
        self.p.disconnect()


class LetterSim(BulletSim):
    """One letter at ``(x, y, yaw)`` on the table (the Letters dataset's simulator)."""

    def __init__(self, letter: Letter, pose: tuple[float, float, float] = (0.0, 0.0, 0.0),
                 camera: OverheadCamera | None = None, finger_force: float = FINGER_FORCE) -> None:
        self.letter = letter
        x, y, yaw = pose
        base = np.array([x, y, 0.0]) + rot_z(yaw) @ letter.centres[0]
        super().__init__(letter.urdf(), base, yaw, letter.com - letter.centres[0], camera, finger_force)


class BulletBottleSim(BulletSim):
    """A Bottle at ``(x, y, yaw)`` on the table in pybullet, as `mujoco_gripper.BottleSim` builds it in
    mujoco: the same cylinders, masses (density times volume) and inertias, and the same frictions.
    mujoco gives a bottle contact the bottle's friction (its geoms have priority). pybullet multiplies
    sliding coefficients, and combines spinning and rolling ones as ``s_a * mu_b + s_b * mu_a``
    (Bullet's `btManifoldResult`): so the table and the fingers have sliding friction 1 and no
    spinning or rolling friction, and the bottle's links carry mujoco's three coefficients (sliding
    ``mu``, torsional ``mu * TORSION``, rolling 1e-4), which each contact then uses unchanged.
    (Spinning friction 1 on the fingers would give a torsional coefficient of about ``mu``, 100x
    mujoco's, and lift nearly every grasp: measured.)"""

    def __init__(self, bottle: Bottle, pose: tuple[float, float, float] = (0.0, 0.0, 0.0),
                 camera: OverheadCamera | None = None, finger_force: float = FINGER_FORCE) -> None:
        self.bottle = bottle
        x, y, yaw = pose
        root = np.array([bottle.x[0], 0.0, bottle.axis_height])
        base = np.array([x, y, 0.0]) + rot_z(yaw) @ root
        super().__init__(bottle.urdf(), base, yaw, bottle.com - root, camera, finger_force,
                         table_friction=1.0, inertia_from_file=True)
