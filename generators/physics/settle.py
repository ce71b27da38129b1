"""Dropping objects onto a floor with pybullet and letting them settle: physically plausible rest
poses without interpenetration, for the MCMS scenes.

Each object is one rigid body made of its parts' convex hulls (`Asset.collision_hulls`), with its
mass spread by hull volume (so its centre of mass is the hulls' volume centroid) and a uniform
density. Objects start above the floor at the requested (x, y), with a random orientation, one
above the other in z so that they never start in contact; the world runs until every body rests
(or a time limit), and the rest poses are read back as asset-frame-to-world transforms.
``penetration`` reports the deepest contact, so a caller can reject a scene that did not separate.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from generators.rotations import as_xyzw, from_xyzw, random_rotation, rot_z
from generators.scene import rigid

if TYPE_CHECKING:
    from assets.procedural.asset import Asset

DT = 1.0 / 240.0
MAX_SECONDS = 4.0
REST_SPEED = 0.01  # m/s and rad/s below which a body counts as resting
REST_STEPS = 30  # ... for this many consecutive steps
FRICTION = 0.6
DENSITY = 300.0  # kg/m^3: light objects settle as fast as heavy ones; only the ratio matters here


class Settled:
    """The outcome of `settle`: poses (asset frame to world), seconds simulated and penetration."""

    def __init__(self, poses: list[np.ndarray], seconds: float, penetration: float, resting: bool) -> None:
        self.poses, self.seconds, self.penetration, self.resting = poses, seconds, penetration, resting


def settle(
    assets: Sequence[Asset], xy: np.ndarray, rng: np.random.Generator, upright: Sequence[bool] | None = None
) -> Settled:
    """Drop ``assets`` at the (N, 2) positions ``xy`` onto a floor at z = 0 and simulate until they
    rest. ``upright[i]`` keeps object i's canonical up (a random yaw only) instead of a random
    orientation."""
    from generators.physics.bullet import direct_client

    p = direct_client()
    try:
        p.setGravity(0, 0, -9.81)
        p.setTimeStep(DT)
        floor = p.createCollisionShape(p.GEOM_PLANE)
        plane = p.createMultiBody(0, floor)
        p.changeDynamics(plane, -1, lateralFriction=FRICTION)
        bodies, offsets = [], []
        z = 0.0
        for i, asset in enumerate(assets):
            R = random_rotation(rng)
            if upright is not None and upright[i]:
                R = rot_z(rng.uniform(0, 2 * np.pi))
            hulls = asset.collision_hulls
            volumes = np.array([max(h.volume, 1e-9) for h in hulls])
            com = (np.array([h.center_mass for h in hulls]) * volumes[:, None]).sum(0) / volumes.sum()
            # The body frame is the centre of mass, axes those of the asset's frame; the first
            # hull is the base and the others are fixed links (pybullet's shape arrays take no
            # vertices).
            shapes = [
                p.createCollisionShape(p.GEOM_MESH, vertices=(h.vertices - com).tolist()) for h in hulls
            ]
            extent = float(np.ptp(np.asarray(asset.mesh.vertices) @ R.T, axis=0)[2])
            radius = float(np.linalg.norm(asset.extents)) / 2
            z += radius + 0.01
            position = [float(xy[i][0]), float(xy[i][1]), z + max(0.0, radius - extent / 2)]
            z += radius
            masses = (DENSITY * volumes).tolist()
            n = len(shapes) - 1
            body = p.createMultiBody(
                masses[0],
                shapes[0],
                basePosition=position,
                baseOrientation=as_xyzw(R),
                linkMasses=masses[1:],
                linkCollisionShapeIndices=shapes[1:],
                linkVisualShapeIndices=[-1] * n,
                linkPositions=[[0, 0, 0]] * n,
                linkOrientations=[[0, 0, 0, 1]] * n,
                linkInertialFramePositions=[[0, 0, 0]] * n,
                linkInertialFrameOrientations=[[0, 0, 0, 1]] * n,
                linkParentIndices=[0] * n,
                linkJointTypes=[p.JOINT_FIXED] * n,
                linkJointAxis=[[0, 0, 1]] * n,
            )
            for link in range(-1, n):
                p.changeDynamics(
                    body,
                    link,
                    lateralFriction=FRICTION,
                    rollingFriction=0.001,
                    spinningFriction=0.001,
                    linearDamping=0.1,
                    angularDamping=0.1,
                )
            bodies.append(body)
            offsets.append(com)
        calm, steps = 0, 0
        limit = int(MAX_SECONDS / DT)
        while steps < limit and calm < REST_STEPS:
            p.stepSimulation()
            steps += 1
            moving = False
            for body in bodies:
                v, w = p.getBaseVelocity(body)
                if np.linalg.norm(v) > REST_SPEED or np.linalg.norm(w) > REST_SPEED:
                    moving = True
                    break
            calm = 0 if moving else calm + 1
        poses = []
        for body, com in zip(bodies, offsets, strict=True):
            position, quat = p.getBasePositionAndOrientation(body)
            R = from_xyzw(quat)
            poses.append(rigid(R, np.asarray(position) - R @ com))  # asset origin, not the COM
        p.performCollisionDetection()
        depth = 0.0
        for body in bodies:
            for contact in p.getContactPoints(bodyA=body):
                depth = max(depth, -float(contact[8]))
        return Settled(poses, steps * DT, depth, calm >= REST_STEPS)
    finally:
        p.disconnect()
