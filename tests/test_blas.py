"""Every process that computes maglev physics or a DN runs BLAS on one thread (see ``maglev_common.blas``)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

BLAS_THREADS = """
import threadpoolctl
import {module}
print(sorted({{pool["num_threads"] for pool in threadpoolctl.threadpool_info() if pool["user_api"] == "blas"}}))
"""


@pytest.mark.parametrize("module", ["maglev_sim.guideway", "maglev_monitor.dn"])
def test_importing_the_computing_code_holds_blas_to_one_thread(module: str) -> None:
    """A fresh interpreter whose BLAS may use two threads has one (NumPy's and SciPy's) once it imports the
    guideway or the DN code: a staggered guideway then steps to the same bits in its node and in-process,
    and a DN reads the same in the monitor, its workers, the offline analysis and a Dask worker."""
    pace = float(os.environ.get("MAGLEV_TEST_PACE", "1"))
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "2", "OMP_NUM_THREADS": "2",
           "PYTHONPATH": os.pathsep.join(sys.path)}
    done = subprocess.run([sys.executable, "-c", BLAS_THREADS.format(module=module)], capture_output=True,
                          text=True, env=env, timeout=120 * pace)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[1]", done.stdout
