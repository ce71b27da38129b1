"""Grasp trials on a Bottle in mujoco: a table, the bottle's MJCF body and a free-floating
parallel-jaw gripper (a palm on x, y, z slides and a yaw hinge driven by position actuators, two
slide fingers driven by force-limited velocity actuators).

A trial has the phases of `generators.physics.pybullet_gripper` and the same success rule. The
bottle's geoms have priority over the fingers', so a contact uses the bottle's own friction.
The depth image is cast by `mujoco.mj_multiRay` (no OpenGL context needed).
"""

from __future__ import annotations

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

DT = 0.002
FINGER_FORCE = 15.0  # newtons per finger
CLOSING_SPEED = 0.2  # m/s, before the fingers meet the object
PALM = (0.04, 0.10, 0.02)
START_HEIGHT = 0.12
PHASES = {"approach": 0.2, "close": 0.25, "lift": 0.4, "hold": 0.25}
_PARK = (2.0, 2.0, 1.0)


def scene_xml(bottle: Bottle, pose: tuple[float, float, float], finger_force: float) -> str:
    t, w, length = FINGER_SIZE
    z = -(PALM[2] / 2 + length / 2)
    finger = (f'type="box" size="{t / 2} {w / 2} {length / 2}" mass="0.05" friction="1 0.01 0.0001" '
              'condim="4"')
    return f"""<mujoco model="grasp_{bottle.category}">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{DT}" integrator="implicitfast" cone="elliptic"/>
  <worldbody>
    <geom name="table" type="box" size="0.5 0.5 0.025" pos="0 0 -0.025" friction="0.5 0.005 0.0001"/>
{bottle.body_xml((pose[0], pose[1], 0.0), pose[2])}
    <body name="gripper" gravcomp="1">
      <joint name="gx" type="slide" axis="1 0 0"/>
      <joint name="gy" type="slide" axis="0 1 0"/>
      <joint name="gz" type="slide" axis="0 0 1"/>
      <joint name="gyaw" type="hinge" axis="0 0 1"/>
      <geom name="palm" type="box" size="{PALM[0] / 2} {PALM[1] / 2} {PALM[2] / 2}" mass="0.5"/>
      <body name="left" pos="{-t / 2} 0 {z}" gravcomp="1">
        <joint name="left" type="slide" axis="-1 0 0" range="0 {MAX_OPENING / 2}" damping="0.5"/>
        <geom name="left" {finger}/>
      </body>
      <body name="right" pos="{t / 2} 0 {z}" gravcomp="1">
        <joint name="right" type="slide" axis="1 0 0" range="0 {MAX_OPENING / 2}" damping="0.5"/>
        <geom name="right" {finger}/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position name="gx" joint="gx" kp="3000" kv="100"/>
    <position name="gy" joint="gy" kp="3000" kv="100"/>
    <position name="gz" joint="gz" kp="3000" kv="100"/>
    <position name="gyaw" joint="gyaw" kp="20" kv="1"/>
    <velocity name="left" joint="left" kv="500" forcerange="{-finger_force} {finger_force}"/>
    <velocity name="right" joint="right" kv="500" forcerange="{-finger_force} {finger_force}"/>
  </actuator>
</mujoco>
"""


class BottleSim:
    """One bottle at ``(x, y, yaw)`` on the table; `execute` runs one grasp trial."""

    def __init__(self, bottle: Bottle, pose: tuple[float, float, float] = (0.0, 0.0, 0.0),
                 camera: OverheadCamera | None = None, finger_force: float = FINGER_FORCE) -> None:
        import mujoco

        self.mj = mujoco
        self.bottle = bottle
        self.camera = camera or OverheadCamera()
        self.model = mujoco.MjModel.from_xml_string(scene_xml(bottle, pose, finger_force))
        self.data = mujoco.MjData(self.model)
        body = self.model.body
        self.body, self.gripper = body("bottle").id, body("gripper").id
        self.fingers = (body("left").id, body("right").id)
        self.table = self.model.geom("table").id
        self._reset(np.array(_PARK), 0.0)

    def _reset(self, palm: np.ndarray, yaw: float) -> None:
        m, d = self.model, self.data
        self.mj.mj_resetData(m, d)
        d.qpos[7:11] = (*palm, yaw)  # the bottle's free joint holds qpos[0:7]
        d.qpos[11:13] = MAX_OPENING / 2
        d.ctrl[:4] = (*palm, yaw)
        d.ctrl[4:] = 0.0
        self.mj.mj_forward(m, d)

    def depth(self) -> np.ndarray:
        """The overhead depth image (camera z, metres), one ray per pixel centre."""
        starts, ends = self.camera.rays()
        vec = (ends - starts).reshape(-1)
        n = len(starts)
        geom = np.zeros(n, np.int32)
        dist = np.zeros(n, np.float64)
        self.mj.mj_multiRay(self.model, self.data, starts[0], vec, None, True, self.gripper, geom, dist, None,
                            n, 10.0)
        dist[geom < 0] = 10.0
        return dist.reshape(self.camera.size, self.camera.size).astype(np.float32)

    def _pose(self, body: int) -> np.ndarray:
        T = np.eye(4)
        T[:3, :3] = self.data.xmat[body].reshape(3, 3)
        T[:3, 3] = self.data.xpos[body]
        return T

    def _touching(self, a: int, b: int) -> bool:
        d, gb = self.data, self.model.geom_bodyid
        pairs = {(gb[c.geom1], gb[c.geom2]) for c in d.contact[:d.ncon]}
        return (a, b) in pairs or (b, a) in pairs

    def _on_table(self) -> bool:
        d, gb = self.data, self.model.geom_bodyid
        return any({c.geom1, c.geom2} & {self.table} and self.body in (gb[c.geom1], gb[c.geom2])
                   for c in d.contact[:d.ncon])

    def _run(self, seconds: float, z_from: float | None = None, z_to: float | None = None) -> None:
        steps = max(1, round(seconds / DT))
        for k in range(1, steps + 1):
            if z_to is not None:
                self.data.ctrl[2] = z_from + (z_to - z_from) * k / steps
            self.mj.mj_step(self.model, self.data)

    def execute(self, grasp: Grasp) -> GraspResult:
        tip = grasp.position(self.camera)
        offset = PALM[2] / 2 + FINGER_SIZE[2]
        palm = np.array([tip[0], tip[1], START_HEIGHT + offset])
        self._reset(palm, grasp.yaw)
        com0 = float(self.data.xipos[self.body][2])
        self._run(PHASES["approach"], palm[2], tip[2] + offset)
        self.data.ctrl[4:] = -CLOSING_SPEED
        self._run(PHASES["close"])
        closed = np.linalg.inv(self._pose(self.gripper)) @ self._pose(self.body)
        grasp_point = (np.linalg.inv(self._pose(self.body)) @ np.append(tip, 1.0))[:3]
        self._run(PHASES["lift"], tip[2] + offset, tip[2] + offset + LIFT)
        self._run(PHASES["hold"])
        end = np.linalg.inv(self._pose(self.gripper)) @ self._pose(self.body)
        slip, rotation = relative_motion(closed, end, grasp_point)
        lift = float(self.data.xipos[self.body][2]) - com0
        touching = all(self._touching(f, self.body) for f in self.fingers)
        success = touching and not self._on_table() and lift > LIFT / 2
        return GraspResult(bool(success), lift, slip, rotation)

    def close(self) -> None:
        pass
