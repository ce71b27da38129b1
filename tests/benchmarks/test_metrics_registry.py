import subprocess
import sys

import numpy as np

from benchmarks.metrics import HIGHER_IS_BETTER, METRICS
from tests.conftest import ROOT

TABLE_NAMES = ["add", "add_s", "add_s_acc_0.1", "add_or_add_s_acc_0.3", "rot_err_deg", "trans_err", "5deg5cm",
               "angular_err_deg", "cos_sin_loss", "quat_loss", "pixel_err", "ari", "fg_ari", "psnr", "ssim",
               "grasp_error_rate", "grasp_accuracy", "mutual_info", "silhouette", "calinski_harabasz",
               "davies_bouldin"]


def test_every_metric_resolves_to_a_documented_function_with_a_direction():
    assert set(METRICS.names()) == set(HIGHER_IS_BETTER)
    assert set(TABLE_NAMES) <= set(METRICS.names())
    for name in METRICS:
        fn = METRICS.get(name)
        assert callable(fn) and fn.__doc__, name
        assert isinstance(HIGHER_IS_BETTER[name], bool)


def test_directions_of_some_metrics():
    assert HIGHER_IS_BETTER["ari"] and HIGHER_IS_BETTER["5deg5cm"] and HIGHER_IS_BETTER["psnr"]
    assert not HIGHER_IS_BETTER["add"] and not HIGHER_IS_BETTER["davies_bouldin"]
    assert not HIGHER_IS_BETTER["grasp_error_rate"]


def test_registered_metrics_compute():
    assert abs(METRICS.get("angular_err_deg")(np.radians(350), np.radians(10)) - 20) < 1e-9
    assert METRICS.get("grasp_error_rate")([0.9, 0.1], [0, 0]) == 0.5
    assert METRICS.get("5deg5cm")(np.eye(3), [0, 0, 1.0], np.eye(3), [0, 0, 1.04]) == 1.0


def test_importing_the_metrics_imports_no_heavy_library():
    code = ("import sys, benchmarks.metrics\n"
            "from benchmarks.metrics import pose, angles, positions, clustering, images, grasping\n"
            "heavy = [m for m in ('torch', 'sklearn', 'skimage', 'scipy.spatial') if m in sys.modules]\n"
            "assert not heavy, heavy\n")
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
