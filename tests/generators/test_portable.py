"""The CPU settings behind machine-independent fingerprints (generators/portable.py)."""

import os
import subprocess
import sys

import pytest

from generators import portable

needs_common_kernels = pytest.mark.skipif(not portable.supported(), reason="not x86-64 with AVX2 and FMA")


def _python(code: str, **env: str) -> str:
    ours = ("OPENBLAS_CORETYPE", "NPY_DISABLE_CPU_FEATURES")
    clean = {k: v for k, v in os.environ.items() if k not in ours}
    out = subprocess.run([sys.executable, "-W", "error", "-c", code], env={**clean, **env},
                         capture_output=True, text=True, check=True)
    return out.stdout.strip()


@needs_common_kernels
def test_this_test_process_runs_the_common_kernels():
    # The tiny pins are checked in this process: they must be made under the settings.
    import numpy as np
    import threadpoolctl

    assert portable.in_effect() and portable.warning() is None
    from numpy.core._multiarray_umath import __cpu_features__

    # The dispatch targets are off; single extensions (AVX512VL, ...) stay reported where the CPU has them.
    assert not any(__cpu_features__.get(name) for name in portable.NUMPY_DISABLED.split())
    blas = [i for i in threadpoolctl.threadpool_info() if i["internal_api"] == "openblas"]
    assert blas and all(i["architecture"] == portable.OPENBLAS_KERNELS for i in blas)
    assert np.ones((3, 3)) @ np.ones(3) @ np.ones(3) == 9.0


@needs_common_kernels
def test_importing_generators_first_sets_them_for_numpy_and_child_processes():
    code = ("import generators, os, numpy, threadpoolctl; "
            "print(os.environ['OPENBLAS_CORETYPE'], [i['architecture']"
            " for i in threadpoolctl.threadpool_info() if i['internal_api'] == 'openblas'])")
    assert _python(code) == f"{portable.OPENBLAS_KERNELS} ['{portable.OPENBLAS_KERNELS}']"


@needs_common_kernels
def test_numpy_imported_first_is_reported_and_a_users_setting_is_kept():
    late = _python("import numpy, generators.portable as p; print(p.in_effect(), p.warning())")
    assert late.startswith("False NumPy was imported before generators")
    mine = {"OPENBLAS_CORETYPE": "Prescott"}
    assert _python("import generators, os; print(os.environ['OPENBLAS_CORETYPE'])", **mine) == "Prescott"
    assert _python("import generators.portable as p; print(p.in_effect())", **mine) == "False"
