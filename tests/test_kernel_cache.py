"""An edit of a helper that a cached kernel inlines from another module recompiles it.

``predict`` (``solver/_kernels.py``) inlines ``segment_bounds`` from
``solver/region.py``. In a copy of the package, with a cache directory of
its own, a first process compiles and caches ``predict``; a second, with the
package unchanged, loads it from the cache; a third runs after
``segment_bounds`` was edited to return empty ranges, and must compile the
edited helper into ``predict`` rather than load the stale machine code.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import landlab_granularflow

SCRIPT = """
import numpy as np
from landlab_granularflow.solver import _kernels as kernels
from landlab_granularflow.solver.region import every_node

n = 8
predicted = np.zeros((kernels.N_PREDICTED_ROWS, n))
predicted[kernels.PREDICTED_THICKNESS] = -0.5  # the rate of change of the thickness
terrain = np.zeros((kernels.N_TERRAIN_ROWS, n))
terrain[kernels.COSINE] = 1.0
kernels.predict(every_node(n), 1.0, np.ones(n), np.zeros(n), np.zeros(n),
                np.zeros(n, dtype=np.int8), terrain, predicted)
print(predicted[kernels.PREDICTED_THICKNESS].sum(), sum(kernels.predict.stats.cache_hits.values()))
"""


def run(root, cache):
    env = {**os.environ, "PYTHONPATH": str(root), "NUMBA_CACHE_DIR": str(cache)}
    result = subprocess.run(
        [sys.executable, "-c", SCRIPT], env=env, cwd=root, capture_output=True, text=True
    )
    assert result.returncode == 0, result.stderr
    thickness, hits = result.stdout.split()
    return float(thickness), int(hits)


def test_an_edit_of_an_inlined_helper_recompiles_the_kernel(tmp_path):
    package = Path(landlab_granularflow.__file__).parent
    copy = tmp_path / "src" / "landlab_granularflow"
    shutil.copytree(package, copy, ignore=shutil.ignore_patterns("__pycache__"))
    cache = tmp_path / "cache"

    assert run(copy.parent, cache) == (4.0, 0)  # compiled: 8 nodes of 0.5 m
    assert run(copy.parent, cache) == (4.0, 1)  # loaded from the cache

    region = copy / "solver" / "region.py"
    source = region.read_text()
    unchanged = "return np.uintp(segments[k, 0]), np.uintp(segments[k, 1])"
    assert unchanged in source
    region.write_text(
        source.replace(unchanged, "return np.uintp(segments[k, 0]), np.uintp(segments[k, 0])")
    )
    # the kernel now visits no node, and leaves the rates where they were
    assert run(copy.parent, cache) == (-4.0, 0)
