"""Point-cloud registration with Open3D (the region proposal's global registration and the
refinement's ICP), in units of the object's (estimated) diameter d.

Global: both clouds voxel-downsampled at d / ``GLOBAL_VOXELS``, FPFH features (radius 5 voxels),
RANSAC on feature matches, then fast global registration (Zhou et al., 2016) on RANSAC's inlier
correspondences (the thesis: "RANSAC to first match the points ... followed by the fast global
registration"); it gives the model-to-camera transform, whose translation the region proposal keeps.
ICP: point-to-plane, the partial scene cloud onto the model (both downsampled at d / 40), at d / 5
then d / 20 correspondence distance; a result whose centre moved more than d / 2 is refused (the
initial pose stands). A global result whose centre is more than d from the scene cloud's centroid
is refused too (None).
"""

from __future__ import annotations

import numpy as np
import open3d as o3d

reg = o3d.pipelines.registration
GLOBAL_VOXELS = 16
RANSAC_ITERATIONS = 4000
ICP_VOXELS = 40  # ICP's clouds are voxel-downsampled at d / ICP_VOXELS


def _cloud(points: np.ndarray) -> o3d.geometry.PointCloud:
    return o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.asarray(points, np.float64)))


def _features(cloud: o3d.geometry.PointCloud, voxel: float):
    down = cloud.voxel_down_sample(voxel)
    down.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=2 * voxel, max_nn=30))
    fpfh = reg.compute_fpfh_feature(down, o3d.geometry.KDTreeSearchParamHybrid(radius=5 * voxel, max_nn=100))
    return down, fpfh


def global_registration(model: np.ndarray, scene: np.ndarray, diameter: float, seed: int = 0
                        ) -> np.ndarray | None:
    """4x4 model-to-scene transform by FPFH + RANSAC + FGR; None where either cloud is too small, RANSAC
    finds fewer than 3 inliers or the result is implausible (see above)."""
    voxel = diameter / GLOBAL_VOXELS
    source, source_f = _features(_cloud(model), voxel)
    target, target_f = _features(_cloud(scene), voxel)
    if len(source.points) < 6 or len(target.points) < 6:
        return None
    o3d.utility.random.seed(seed)
    distance = 1.5 * voxel
    ransac = reg.registration_ransac_based_on_feature_matching(
        source, target, source_f, target_f, False, distance,
        reg.TransformationEstimationPointToPoint(False), 3,
        [reg.CorrespondenceCheckerBasedOnEdgeLength(0.9), reg.CorrespondenceCheckerBasedOnDistance(distance)],
        reg.RANSACConvergenceCriteria(RANSAC_ITERATIONS, 0.999))
    inliers = np.asarray(ransac.correspondence_set)
    if len(inliers) < 3:
        return None
    fgr = reg.registration_fgr_based_on_correspondence(
        source, target, o3d.utility.Vector2iVector(inliers),
        reg.FastGlobalRegistrationOption(maximum_correspondence_distance=distance))
    pose = np.asarray(fgr.transformation)
    return pose if np.linalg.norm(pose[:3, 3] - np.asarray(scene).mean(0)) <= diameter else None


def icp(model: np.ndarray, scene: np.ndarray, initial: np.ndarray, diameter: float
        ) -> tuple[np.ndarray, float]:
    """(4x4 model-to-scene transform refined from ``initial`` by point-to-plane ICP, its fitness).

    The scene cloud is the partial view and the model the whole object, so the scene is registered
    to the model (every scene point has a counterpart on the model, not the other way round) and the
    result inverted; the fitness is the fraction of scene points within d / 20 of the posed model."""
    voxel = diameter / ICP_VOXELS
    source, target = _cloud(scene).voxel_down_sample(voxel), _cloud(model).voxel_down_sample(voxel)
    initial = np.asarray(initial, np.float64)
    if len(source.points) < 3 or len(target.points) < 3:
        return initial, 0.0
    target.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=diameter / 10, max_nn=30))
    inverse, fitness = np.linalg.inv(initial), 0.0
    for distance in (diameter / 5, diameter / 20):
        result = reg.registration_icp(source, target, distance, inverse,
                                      reg.TransformationEstimationPointToPlane(),
                                      reg.ICPConvergenceCriteria(max_iteration=30))
        inverse, fitness = np.asarray(result.transformation), float(result.fitness)
    pose = np.linalg.inv(inverse)
    # ICP on a partial view can slide away along a flat patch: a result that moved the centre by more
    # than half the diameter is not a refinement of ``initial``, which stands
    if np.linalg.norm(pose[:3, 3] - initial[:3, 3]) > diameter / 2:
        return initial, 0.0
    return pose, fitness
