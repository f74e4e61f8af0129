"""Releases on terrain shaped like real 5 m DEMs: does the run end, and are its peaks bounded?

Usage::

    python benchmarks/rough_terrain.py [--seed 1] [--thickness 3] [--threads 2]

Terrains of 80 x 160 nodes of 5 m, each a 30 degree slope with one feature
of real DEMs: ``fractal`` (sine waves of 0.8 - 4 m and 60 - 400 m), ``terraces``
(rock steps of 10 - 20 m between flat benches, neighbouring cells at 70 -
80 degrees), ``cliff`` (a vertical band 40 m high) and ``gully`` (a sharp V
floor between 35 degree flanks). A disc of radius 30 m is released 100 m from
the top; hydraulic K, Voellmy friction mu = 0.155, xi = 4000 m/s^2, with and
without the curvature term in friction, for up to 120 s or until at rest.
Each run prints how it ended (at rest, at the end of the time, or the
``NumericalInstabilityError``), the largest value of the ``max_speed`` map
against the free-fall speed of the terrain's relief, ``sqrt(2 g dz)``, and
the volume that left the grid.
"""

import argparse
import math
import time

import numba
import numpy as np
from landlab import RasterModelGrid

from landlab_granularflow import NumericalInstabilityError
from landlab_granularflow import ShallowGranularFlow

SHAPE = (80, 160)
SPACING = 5.0
TERRAINS = ("fractal", "terraces", "cliff", "gully")


def elevation(kind, x, y, rng):
    """Elevation (m) of the terrain ``kind`` at the nodes ``(x, y)``."""
    z = math.tan(math.radians(30.0)) * (x.max() - x)
    if kind == "fractal":
        for k in range(1, 6):
            kx, ky = rng.normal(size=2) * k * 2.0 * math.pi / 400.0
            z += 4.0 / k * np.sin(kx * x + ky * y + rng.uniform(0.0, 2.0 * math.pi))
    elif kind == "terraces":
        step = rng.uniform(10.0, 20.0)
        z = step * np.floor(z / step) + 0.02 * (z % step)
    elif kind == "cliff":
        z -= 40.0 * (x > 305.0)
    elif kind == "gully":
        z += math.tan(math.radians(35.0)) * np.abs(y - y.mean())
    return z


def build_case(kind, seed, thickness, curvature):
    grid = RasterModelGrid(SHAPE, xy_spacing=SPACING)
    x, y = grid.x_of_node, grid.y_of_node
    z = elevation(kind, x, y, np.random.default_rng(seed))
    grid.add_field("topographic__elevation", z, at="node")
    depth = grid.add_zeros("granular_flow__depth", at="node")
    depth[(np.hypot(x - 100.0, y - y.mean()) < 30.0) & (grid.status_at_node == 0)] = thickness
    flow = ShallowGranularFlow(
        grid, rheology="hydraulic", basal_friction="voellmy",
        basal_friction_angle=math.degrees(math.atan(0.155)), voellmy_xi=4000.0,
        centripetal_friction=curvature,
    )  # fmt: skip
    return grid, flow


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--thickness", type=float, default=3.0, help="release, m")
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()
    numba.set_num_threads(args.threads)
    build_case("fractal", args.seed, args.thickness, True)[1].run_one_step(1.0)  # compile
    for kind in TERRAINS:
        for curvature in (True, False):
            grid, flow = build_case(kind, args.seed, args.thickness, curvature)
            relief = float(np.ptp(grid.at_node["topographic__elevation"])) + args.thickness
            start = time.perf_counter()
            try:
                while flow.elapsed_time < 120.0 and not flow.at_rest:
                    flow.run_one_step(10.0)
                ended = "at rest" if flow.at_rest else "ran 120 s"
            except NumericalInstabilityError as error:
                ended = f"failed: {error}"
            peak = float(grid.at_node["granular_flow__max_speed"].max())
            print(f"{kind}, curvature {'on' if curvature else 'off'}: {ended}; max_speed map "
                  f"{peak:.1f} m/s, free fall {math.sqrt(2.0 * 9.81 * relief):.1f} m/s; "
                  f"outflow {flow.volume_outflow:.0f} m3; {time.perf_counter() - start:.1f} s "
                  "wall")  # fmt: skip


if __name__ == "__main__":
    main()
