"""Objects with heterogeneous physics and the grasp trials run on them (thesis, ConDex chapter).

``letters`` builds URDF letters (cubes form bars, bars form a shape) for pybullet; ``bottles``
builds MJCF bottles (rings, shoulder, neck, cap) for mujoco; ``grasping`` holds what both share:
the overhead depth camera, DexNet-2.0-style antipodal candidates, GQ-CNN crops and trial results;
``pybullet_gripper`` and ``mujoco_gripper`` execute a grasp with a free-floating parallel-jaw
gripper. Every object is a pure function of (category, instance, seed).
"""
