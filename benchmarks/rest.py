"""Deposits that come to rest: a release in a V valley with flanks steeper than delta.

Usage::

    python benchmarks/rest.py [--threads 2] [--max-time 300]

Terrain: a closed box of 81 x 161 nodes of 5 m, a floor falling 8 degrees
along x between flanks that rise at 31 degrees on both sides,
``z = tan 8 (800 - x) + tan 31 |y|``. Release: a disc of 3 m and radius
40 m on a flank at (200, 80). Coulomb friction of 22 degrees, DEM mode,
hydraulic and Savage-Hutter (internal friction angle 32 degrees) earth
pressure. Each run goes on, in 10 s calls, until the component says it is
at rest (``ShallowGranularFlow.at_rest``) or ``--max-time`` has passed.
Prints the simulated time at which the material came to rest, the wall
time (compilation excluded: the same case is run for 1 s first), the
volume still moving faster than 1 mm/s and the volume balance.
"""

import argparse
import math
import time

import numba
import numpy as np
from landlab import RasterModelGrid

from landlab_granularflow import ShallowGranularFlow


def build_case(rheology):
    grid = RasterModelGrid((81, 161), xy_spacing=5.0, xy_of_lower_left=(0.0, -200.0))
    x, y = grid.x_of_node, grid.y_of_node
    z = math.tan(math.radians(8.0)) * (800.0 - x) + math.tan(math.radians(31.0)) * np.abs(y)
    grid.add_field("topographic__elevation", z, at="node")
    depth = grid.add_zeros("granular_flow__depth", at="node")
    depth[(np.hypot(x - 200.0, y - 80.0) < 40.0) & (grid.status_at_node == 0)] = 3.0
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    flow = ShallowGranularFlow(
        grid, rheology=rheology, basal_friction_angle=22.0,
        **({} if rheology == "hydraulic" else {"internal_friction_angle": 32.0}),
    )  # fmt: skip
    return grid, flow


def moving_volume(grid, flow):
    """Volume of the material faster than 1 mm/s, m^3."""
    speed = np.hypot(grid.at_node["granular_flow__x_velocity"],
                     grid.at_node["granular_flow__y_velocity"])  # fmt: skip
    return float(np.sum(flow.vertical_thickness[speed > 1e-3]) * grid.dx * grid.dy)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--max-time", type=float, default=300.0, help="simulated, s")
    args = parser.parse_args()
    numba.set_num_threads(args.threads)
    print(f"threads: {args.threads}")
    for rheology in ("hydraulic", "savage_hutter"):
        _, warm_up = build_case(rheology)
        warm_up.run_one_step(1.0)  # compilation (or cache load) outside the timing

        grid, flow = build_case(rheology)
        released = flow.total_volume
        start = time.perf_counter()
        while not flow.at_rest and flow.elapsed_time < args.max_time:
            flow.run_one_step(10.0)
        wall = time.perf_counter() - start
        rest = "not at rest" if flow.came_to_rest is None else f"{flow.came_to_rest:.1f} s"
        print(f"{rheology}: came to rest at {rest}, run to {flow.elapsed_time:.0f} s in "
              f"{flow.substeps} steps, {wall:.2f} s wall; moving faster than 1 mm/s "
              f"{moving_volume(grid, flow):.1f} of {released:.0f} m3; volume error "
              f"{(flow.total_volume - released) / released:.1e}")  # fmt: skip


if __name__ == "__main__":
    main()
