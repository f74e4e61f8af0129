"""Material that friction stops comes to rest exactly, and a deposit stays put."""

import numpy as np

from landlab_granularflow import ShallowGranularFlow
from tests.helpers import channel
from tests.helpers import set_core


def test_sliding_mass_stops_exactly_on_flat_ground():
    """A mass launched at 2 m/s on flat ground with tan(delta) = 0.36 stops
    within u0 / (mu g) = 0.57 s (plus the spreading of its pile) and then
    neither moves nor slumps (before the fix of the SSP-RK2 combination the
    momentum only halved every step and the deposit kept spreading)."""
    grid = channel(-10.0, 10.0, 0.05, open_ends=False)
    set_core(grid, lambda x, y: 0.05 * (1.0 - (x / 1.0) ** 2))
    flow = ShallowGranularFlow(
        grid, rheology="hydraulic", basal_friction_angle=20.0, reference_slope=0.0
    )
    grid.at_node["granular_flow__x_velocity"][grid.at_node["granular_flow__depth"] > 0] = 2.0
    flow.run_one_step(1.5)
    assert np.all(grid.at_node["granular_flow__x_velocity"] == 0.0)
    deposit = grid.at_node["granular_flow__depth"].copy()
    flow.run_one_step(5.0)
    # The deposit is bitwise at rest; only traces thinner than the film
    # thickness (dry cells that no static cell borders) still diffuse at its edges.
    depth = grid.at_node["granular_flow__depth"]
    bulk = deposit > flow.film_thickness
    np.testing.assert_array_equal(depth[bulk], deposit[bulk])
    assert np.abs(depth - deposit).max() < flow.film_thickness
    assert np.all(grid.at_node["granular_flow__x_velocity"] == 0.0)
