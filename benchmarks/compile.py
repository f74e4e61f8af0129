"""Compile time of the numba kernels, from an empty cache.

Usage::

    python benchmarks/compile.py [--threads 2]

Runs, in a fresh Python process with an empty ``NUMBA_CACHE_DIR``, one short
call of the default model (Savage-Hutter, Coulomb, DEM mode) on a small
grid, then one of each other rheology and basal law in turn, and records
numba's compile events (``numba.core.event``, kind ``"numba:compile"``).
Prints, for each model, the wall time of its first call and the compile
time of each kernel compiled for it (outermost compilations only: a
kernel's time includes the helpers compiled inside it), largest first. A
later model's figure is what its first use adds once the models before it
have been compiled, so kernels they share are counted once, with the first.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile

#: Models in the order they are run: a name and the component's keywords.
MODELS = [
    ("default (savage_hutter, coulomb)", {}),
    ("hydraulic", {"rheology": "hydraulic"}),
    ("hungr", {"rheology": "hungr"}),
    ("mu_i", {"rheology": "mu_i"}),
    ("voellmy", {"basal_friction": "voellmy"}),
    ("pouliquen_forterre", {"basal_friction": "pouliquen_forterre"}),
    ("mu_i friction", {"basal_friction": "mu_i"}),
    ("float32", {"options": {"dtype": "float32"}}),
]

_CHILD = r"""
import json, sys, time
import numba
from numba.core import event
import numpy as np
from landlab import RasterModelGrid

numba.set_num_threads(int(sys.argv[1]))
from landlab_granularflow import ShallowGranularFlow


def case(keywords):
    grid = RasterModelGrid((30, 40), xy_spacing=5.0)
    x, y = grid.x_of_node, grid.y_of_node
    grid.add_field("topographic__elevation", 0.6 * (x.max() - x), at="node")
    depth = grid.add_zeros("granular_flow__depth", at="node")
    depth[(np.hypot(x - 50.0, y - 75.0) < 20.0) & (grid.status_at_node == 0)] = 2.0
    return ShallowGranularFlow(grid, **keywords)


results = []
for name, keywords in json.loads(sys.argv[2]):
    recorder = event.RecordingListener()
    start = time.perf_counter()
    with event.install_listener("numba:compile", recorder):
        case(keywords).run_one_step(1.0)
    wall = time.perf_counter() - start
    open_events, kernels = [], []
    for stamp, ev in recorder.buffer:
        if ev.is_start:
            open_events.append(stamp)
            continue
        began = open_events.pop()
        if not open_events:  # outermost
            dispatcher = ev.data["dispatcher"]
            kernels.append((dispatcher.py_func.__qualname__, stamp - began))
    results.append({"model": name, "wall": wall, "kernels": kernels})
print(json.dumps(results))
"""


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        out = subprocess.run(
            [sys.executable, "-c", _CHILD, str(args.threads), json.dumps(MODELS)],
            env=env, check=True, capture_output=True, text=True,
        ).stdout  # fmt: skip
    for result in json.loads(out.splitlines()[-1]):
        kernels = sorted(result["kernels"], key=lambda k: -k[1])
        total = sum(seconds for _, seconds in kernels)
        print(f"{result['model']}: first call {result['wall']:.1f} s wall, "
              f"compiling {total:.1f} s")  # fmt: skip
        for name, seconds in kernels:
            if seconds >= 0.5:
                print(f"    {name:36s} {seconds:6.1f} s")


if __name__ == "__main__":
    main()
