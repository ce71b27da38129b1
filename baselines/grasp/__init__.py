"""The grasping methods of the thesis' chapter 7 over `baselines.api.GraspBatch`: a GQ-CNN
(`gqcnn`), DexNet (`dexnet`: the GQ-CNN alone, context ignored), IGML (`igml`: MAML over the
GQ-CNN), ConDex (`condex`: a CNP over GQ-CNN features) and random grasping (`random_grasp`).
Every method predicts a grasp quality Q in [0, 1] per target grasp, shape (B, T, 1).
"""
