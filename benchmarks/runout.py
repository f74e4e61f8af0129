"""End-to-end runout: a release on a 35 degree slope that bends into a flat.

Usage::

    python benchmarks/runout.py [--threads 2]

Terrain: 600 x 160 nodes of 5 m (3000 m x 800 m); a 35 degree slope whose
horizontal length is 1000 m, a circular bend of 300 m radius, then flat
ground. Release: 155 m x 155 m, 2 m thick (bed-normal), centred 150 m from
the top. Savage-Hutter earth pressure (or ``--rheology hydraulic``), Coulomb
friction tan(20 degrees).
The run goes on, in 5 s calls, until the component says it is at rest
(``ShallowGranularFlow.at_rest``). Prints the wall time (compilation excluded: the same case
is run for 1 s first), the runout and the peak speed.
"""

import argparse
import time

import numba
import numpy as np
from landlab import RasterModelGrid

from landlab_granularflow import ShallowGranularFlow
from landlab_granularflow.demo import slope_to_flat

SPACING = 5.0
SHAPE = (160, 600)
SLOPE = 35.0
BEND_RADIUS = 300.0
FLAT_START = 1000.0 + BEND_RADIUS * np.sin(np.radians(SLOPE))


def build_case(rheology="savage_hutter"):
    grid = RasterModelGrid(SHAPE, xy_spacing=SPACING)
    x, y = grid.x_of_node, grid.y_of_node
    grid.add_field("topographic__elevation", slope_to_flat(x, SLOPE, BEND_RADIUS, FLAT_START),
                   at="node")
    depth = grid.add_zeros("granular_flow__depth", at="node")
    y_mid = 0.5 * (SHAPE[0] - 1) * SPACING
    release = (np.abs(x - 150.0) < 77.5) & (np.abs(y - y_mid) < 77.5)
    depth[release & (grid.status_at_node == 0)] = 2.0
    # Only a closure with an internal friction angle takes one.
    internal = {} if rheology == "hydraulic" else {"internal_friction_angle": 30.0}
    flow = ShallowGranularFlow(grid, rheology=rheology, basal_friction_angle=20.0, **internal)
    return grid, flow


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--max-time", type=float, default=600.0, help="simulated, s")
    parser.add_argument("--rheology", default="savage_hutter")
    args = parser.parse_args()
    numba.set_num_threads(args.threads)

    _, warm_up = build_case(args.rheology)
    warm_up.run_one_step(1.0)  # compilation (or cache load) outside the timing

    grid, flow = build_case(args.rheology)
    released = flow.total_volume
    start = time.perf_counter()
    flow.run_one_step(5.0)
    while not flow.at_rest and flow.elapsed_time < args.max_time:
        flow.run_one_step(5.0)
    wall = time.perf_counter() - start

    reached = grid.at_node["granular_flow__max_depth"] > 0.01
    deposit = grid.at_node["granular_flow__depth"] > 0.01
    top = 150.0 - 77.5  # up-slope edge of the release, m
    print(f"threads: {args.threads}")
    rest = "not at rest" if flow.came_to_rest is None else f"{flow.came_to_rest:.1f} s"
    print(f"came to rest at {rest}; run to {flow.elapsed_time:.0f} s in {flow.substeps} steps")
    print(f"wall time: {wall:.2f} s")
    print(f"runout (release top to deposit toe): {grid.x_of_node[deposit].max() - top:.0f} m")
    print(f"farthest reach: {grid.x_of_node[reached].max() - top:.0f} m")
    print(f"max speed: {grid.at_node['granular_flow__max_speed'].max():.1f} m/s")
    print(f"volume: released {released:.0f} m3, now {flow.total_volume:.0f} m3, "
          f"out {flow.volume_outflow:.0f} m3")


if __name__ == "__main__":
    main()
