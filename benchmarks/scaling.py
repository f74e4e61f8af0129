"""Cost against DEM size: the same release on ever larger DEMs.

Usage::

    python benchmarks/scaling.py [--sizes 250,1000,2000,4000] [--duration 10] [--repeats 3]

Each DEM is a square of ``size x size`` nodes of 2 m on a 30 degree plane
(falling along x) with a shallow cross-slope valley; the release (40 m
radius, 2 m thick) sits 100 m from the top in the middle of the valley's
first 500 m, the same place on every DEM. The component runs for
``duration`` simulated seconds in one call after a 1 s warm-up, and the
script prints the wall time per simulated second and its ratio to the
smallest DEM. Work that grows with the flowing area, not the DEM, keeps that
ratio near 1.

Each DEM is run ``repeats`` times from the same release (the fields are
reset, so the component starts the same flow again) and the fastest run
counts: the machine is shared, and a run slowed by its neighbours says
nothing about the code. The slowest run is printed beside it.
"""

import argparse
import time

import numba
import numpy as np
from landlab import RasterModelGrid

from landlab_granularflow import ShallowGranularFlow

SPACING = 2.0


def build_case(size):
    grid = RasterModelGrid((size, size), xy_spacing=SPACING)
    x, y = grid.x_of_node, grid.y_of_node
    grid.add_field(
        "topographic__elevation",
        np.tan(np.radians(30.0)) * (size * SPACING - x) + 0.002 * (y - 250.0) ** 2,
        at="node",
    )
    depth = grid.add_zeros("granular_flow__depth", at="node")
    r2 = ((x - 100.0) ** 2 + (y - 250.0) ** 2) / 40.0**2
    depth[:] = np.where((r2 < 1.0) & (grid.status_at_node == 0), 2.0, 0.0)
    grid.add_field("release__depth", depth.copy(), at="node")
    flow = ShallowGranularFlow(grid, rheology="savage_hutter", basal_friction_angle=20.0)
    return flow


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="250,1000,2000,4000")
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=3, help="runs per DEM (the fastest counts)")
    args = parser.parse_args()
    numba.set_num_threads(args.threads)
    sizes = [int(s) for s in args.sizes.split(",")]

    build_case(sizes[0]).run_one_step(1.0)  # compile, or load the numba cache
    rows = []
    for size in sizes:
        flow = build_case(size)
        walls = [time_run(flow, args.duration) for _ in range(args.repeats)]
        steps = flow.substeps // args.repeats
        rows.append((size, min(walls) / args.duration, max(walls) / args.duration, steps))
        del flow
    base = rows[0][1]
    print(f"threads: {args.threads}, {args.duration:g} s simulated per DEM, "
          f"fastest of {args.repeats} runs")
    print(f"{'DEM':>11} {'nodes':>11} {'s per simulated s':>18} {'ratio':>7} "
          f"{'slowest':>8} {'steps':>6}")
    for size, per_second, slowest, steps in rows:
        print(f"{size:>5} x {size:<5} {size * size:>11,} {per_second:>18.3f} "
              f"{per_second / base:>7.2f} {slowest:>8.3f} {steps:>6}")


def time_run(flow, duration):
    """Wall time (s) of ``duration`` simulated seconds from the release, after 1 s."""
    grid = flow.grid
    if flow.elapsed_time > 0.0:
        grid.at_node["granular_flow__depth"][:] = grid.at_node["release__depth"]
        grid.at_node["granular_flow__x_velocity"][:] = 0.0
        grid.at_node["granular_flow__y_velocity"][:] = 0.0
    flow.run_one_step(1.0)
    start = time.perf_counter()
    flow.run_one_step(duration)
    return time.perf_counter() - start


if __name__ == "__main__":
    main()
