"""Deposits come to rest on terrain with flanks steeper than the friction angle.

Real valleys have flanks steeper than the basal friction angle. The edges of
a deposit on such a flank are held by the pile below them; a scheme that
lets the centred flux of a face between a pile at rest and a thin moving
edge carry material up the flank keeps the edge circulating for ever. The
cases below are the ones that showed it: a V valley with 31 degree flanks
and a 35 degree slope that bends into a flat, and random closed basins.
Each must end at rest, with the volume conserved to round-off, without
stopping what must move (a layer twice the residual thickness on a slope
steeper than the friction angle).
"""

import math

import numpy as np
import pytest
from landlab import RasterModelGrid

from landlab_granularflow import ShallowGranularFlow
from landlab_granularflow.demo import slope_to_flat
from tests.helpers import centre_of_mass
from tests.helpers import channel
from tests.helpers import closure

G = 9.81


def v_valley(rheology):
    """A closed V valley: a floor falling 8 degrees along x between 31 degree flanks.

    81 x 161 nodes of 5 m, ``z = tan 8 (800 - x) + tan 31 |y|``; a disc of
    3 m and radius 40 m released on a flank at (200, 80); Coulomb friction
    of 22 degrees (Savage-Hutter with an internal friction angle of 32).
    """
    grid = RasterModelGrid((81, 161), xy_spacing=5.0, xy_of_lower_left=(0.0, -200.0))
    x, y = grid.x_of_node, grid.y_of_node
    z = math.tan(math.radians(8.0)) * (800.0 - x) + math.tan(math.radians(31.0)) * np.abs(y)
    grid.add_field("topographic__elevation", z, at="node")
    depth = grid.add_zeros("granular_flow__depth", at="node")
    disc = (np.hypot(x - 200.0, y - 80.0) < 40.0) & (grid.status_at_node == 0)
    depth[disc] = 3.0
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    flow = ShallowGranularFlow(
        grid, **closure(rheology, 32.0), basal_friction_angle=22.0
    )
    return grid, flow


def speed(grid):
    return np.hypot(grid.at_node["granular_flow__x_velocity"],
                    grid.at_node["granular_flow__y_velocity"])  # fmt: skip


@pytest.mark.parametrize("rheology", ["hydraulic", "savage_hutter"])
def test_v_valley_deposit_comes_to_rest(rheology):
    """Before the rest states were exact, 8,751 (hydraulic) and 11,233 m^3
    (Savage-Hutter) of the 17,009 m^3 still moved at 4-5 m/s after 120 s."""
    grid, flow = v_valley(rheology)
    released = flow.total_volume
    assert released == pytest.approx(17009.0, rel=1e-3)
    flow.run_one_step(120.0)
    holding = grid.at_node["granular_flow__depth"] > 0.0
    assert speed(grid)[holding].max() < 1e-3
    assert flow.at_rest
    assert flow.total_volume == pytest.approx(released, rel=1e-9)
    # Most of the mass lies in the thalweg, not on the flanks.
    thalweg = np.abs(grid.y_of_node) <= 20.0
    vertical = flow.vertical_thickness
    assert np.sum(vertical[thalweg]) > 0.9 * np.sum(vertical)


def slope_into_flat():
    """``benchmarks/runout.py``'s case with the hydraulic closure.

    600 x 160 nodes of 5 m: a 35 degree slope 1000 m long, a bend of 300 m
    radius, then flat ground; a 155 m square of 2 m released 150 m from the
    top; Coulomb friction of 20 degrees.
    """
    grid = RasterModelGrid((160, 600), xy_spacing=5.0)
    x, y = grid.x_of_node, grid.y_of_node
    flat_start = 1000.0 + 300.0 * math.sin(math.radians(35.0))
    grid.add_field("topographic__elevation", slope_to_flat(x, 35.0, 300.0, flat_start),
                   at="node")  # fmt: skip
    depth = grid.add_zeros("granular_flow__depth", at="node")
    release = (np.abs(x - 150.0) < 77.5) & (np.abs(y - 397.5) < 77.5)
    depth[release & (grid.status_at_node == 0)] = 2.0
    return grid, ShallowGranularFlow(grid, rheology="hydraulic", basal_friction_angle=20.0)


def test_slope_into_flat_comes_to_rest_with_the_same_runout():
    """At rest by 70 s; before, a film of 0.6 mm on 10,300 nodes of the slope
    crept at 0.04-0.16 m/s for minutes. The runout (release top to the
    farthest node deeper than 1 cm) was 1627.5 m with that scheme at 120 s;
    it may change by 2 % at most."""
    grid, flow = slope_into_flat()
    released = flow.total_volume
    flow.run_one_step(70.0)
    assert flow.at_rest
    assert flow.came_to_rest <= 70.0
    assert flow.total_volume == pytest.approx(released, rel=1e-12)
    deposit = grid.at_node["granular_flow__depth"] > 0.01
    runout = grid.x_of_node[deposit].max() - (150.0 - 77.5)
    assert runout == pytest.approx(1627.5, rel=0.02)


@pytest.mark.parametrize("reference", [True, False])
def test_layer_of_twice_the_residual_thickness_slides(reference):
    """A layer of 2 x the film thickness on a 30 degree slope with friction of 25
    degrees slides as a block: its speed grows as ``a t``.

    The acceleration is ``g (sin 30 - cos 30 tan 25) = 0.94335 m/s^2`` along
    the reference plane, and its horizontal projection times ``cos 30``,
    0.81700 m/s^2, in DEM mode (see test_friction)."""
    film = 1e-3
    grid = channel(0.0, 20.0, 0.05, open_ends=False)
    if not reference:
        grid.at_node["topographic__elevation"][:] = -math.tan(math.radians(30.0)) * grid.x_of_node
    depth = grid.at_node["granular_flow__depth"]
    layer = (grid.x_of_node > 4.0) & (grid.x_of_node < 16.0) & (grid.status_at_node == 0)
    cosine = 1.0 if reference else math.cos(math.radians(30.0))
    depth[layer] = 2.0 * film * cosine  # twice the film, measured vertically
    flow = ShallowGranularFlow(
        grid, rheology="hydraulic", basal_friction_angle=25.0, options={"film_thickness": film},
        reference_slope=30.0 if reference else None,
    )  # fmt: skip
    x0 = centre_of_mass(grid)[0]
    flow.run_one_step(0.5)
    acceleration = 0.94335 if reference else 0.81700
    moving = depth > 1.5 * film * cosine
    assert np.count_nonzero(moving) > 0.9 * np.count_nonzero(layer)
    # The interior of the layer; its edges spread and thin out.
    u = grid.at_node["granular_flow__x_velocity"][moving]
    assert np.median(u) == pytest.approx(acceleration * 0.5, rel=1e-4)
    # The rear edge leaves a residual film behind as it thins: the centre
    # of mass lags the block's by less than one per cent.
    assert centre_of_mass(grid)[0] - x0 == pytest.approx(0.5 * acceleration * 0.5**2, rel=1e-2)
    assert not flow.at_rest


def test_residual_layer_is_taken_along_by_a_flow():
    """A residual layer on a 30 degree slope, steeper than the friction angle
    of 20 degrees, stays where it is (thinner than the film, it is held)
    until a flow arrives over it; then it moves on with the flow."""
    grid = channel(0.0, 40.0, 0.1, open_ends=False)
    grid.at_node["topographic__elevation"][:] = -math.tan(math.radians(30.0)) * grid.x_of_node
    depth = grid.at_node["granular_flow__depth"]
    core = grid.status_at_node == 0
    x = grid.x_of_node
    depth[core & (x > 1.0) & (x < 3.0)] = 0.5
    residual = core & (x > 10.0) & (x < 12.0)
    depth[residual] = 5e-4
    flow = ShallowGranularFlow(
        grid, rheology="hydraulic", basal_friction_angle=20.0, options={"film_thickness": 1e-3}
    )
    released = flow.total_volume
    flow.run_one_step(0.5)
    # Untouched so far: the flow has not reached it.
    assert np.all(depth[residual] == 5e-4)
    assert np.all(speed(grid)[residual] == 0.0)
    swept = np.zeros(grid.number_of_nodes, dtype=bool)
    for _ in range(40):
        flow.run_one_step(0.1)
        swept |= (speed(grid) > 0.0) & (depth > 1e-2)
    assert np.all(swept[residual])
    assert flow.total_volume == pytest.approx(released, rel=1e-12)


#: Bound on the time a deposit in a random basin takes to come to rest, s.
#: The twelve drawn basins come to rest within 0.2 - 65.6 s (those with
#: flanks under 31 degrees are gentler than the friction angle where the
#: release lies, and never move); a small release at the foot of a bump
#: (seed 175, 32 degree flanks, radius 10 m, 1 m thick, hydraulic) takes
#: 43.6 s, its edge creeping down the flank as it settles (measured).
REST_BOUND = 300.0


def basin_comes_to_rest(seed, flank, radius, thickness, rheology):
    """Release on the flank of a closed basin; assert that it comes to rest.

    The basin is 41 x 41 nodes of 5 m: a hyperboloid whose floor is gentler
    than the friction angle of 22 degrees and whose flanks rise at ``flank``
    degrees, with four random bumps of up to 2 m (drawn with ``seed``, as
    are the stretch of the basin and where on the flank the release lies).
    The deposit must come to rest within :data:`REST_BOUND`, with the mass
    conserved to round-off and h >= 0.
    """
    rng = np.random.default_rng(seed)
    grid = RasterModelGrid((41, 41), xy_spacing=5.0, xy_of_lower_left=(-100.0, -100.0))
    x, y = grid.x_of_node, grid.y_of_node
    stretch = rng.uniform(0.7, 1.0)
    r = np.hypot(x, y * stretch)
    # A hyperboloid: slope tan(flank) far out, below 10 degrees within 15 m.
    z = math.tan(math.radians(flank)) * np.sqrt(r**2 + 60.0**2)
    for _ in range(4):
        x0, y0 = rng.uniform(-80.0, 80.0, size=2)
        z += rng.uniform(-2.0, 2.0) * np.exp(-((x - x0) ** 2 + (y - y0) ** 2) / 25.0**2)
    grid.add_field("topographic__elevation", z, at="node")
    depth = grid.add_zeros("granular_flow__depth", at="node")
    angle = rng.uniform(0.0, 2.0 * math.pi)
    x0, y0 = 55.0 * math.cos(angle), 55.0 * math.sin(angle) / stretch
    release = np.maximum(1.0 - ((x - x0) ** 2 + (y - y0) ** 2) / radius**2, 0.0)
    depth[:] = thickness * release * (grid.status_at_node == 0)
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    flow = ShallowGranularFlow(
        grid, **closure(rheology, 32.0), basal_friction_angle=22.0
    )
    released = flow.total_volume
    while flow.elapsed_time < REST_BOUND and not flow.at_rest:
        flow.run_one_step(20.0)
        assert np.all(depth >= 0.0)
    assert flow.at_rest, f"still moving at {flow.elapsed_time:g} s"
    assert flow.total_volume == pytest.approx(released, rel=1e-12)


# Drawn from numpy with fixed seeds rather than by hypothesis: hypothesis
# also draws from the constants of the modules a run has imported, so its
# examples changed with the set of tests run and with every new module.
@pytest.mark.parametrize("draw", range(12))
def test_deposits_in_random_closed_basins_come_to_rest(draw):
    rng = np.random.default_rng([2026, draw])
    basin_comes_to_rest(
        seed=int(rng.integers(0, 2**32 - 1)),
        flank=rng.uniform(30.0, 40.0),
        radius=rng.uniform(10.0, 25.0),
        thickness=rng.uniform(0.5, 4.0),
        rheology=("hydraulic", "savage_hutter")[draw % 2],
    )


def test_a_small_release_at_the_foot_of_a_bump_comes_to_rest():
    """A slow basin (see :data:`REST_BOUND`)."""
    basin_comes_to_rest(seed=175, flank=32.0, radius=10.0, thickness=1.0, rheology="hydraulic")


def test_a_marginal_pile_on_the_flank_comes_to_rest():
    """A Savage-Hutter pile whose edge cells are close to yielding (at rest in at
    most 20 s). A rest test that weighs each face of a cell with that face's own
    pressure lets two or three cells of it creep at 0.01-0.15 m/s for
    1,500 s and more (measured); the mean of the two faces' holds it."""
    basin_comes_to_rest(
        seed=102189173, flank=31.508163904365897, radius=21.36838601897172,
        thickness=1.940371015677283, rheology="savage_hutter",
    )  # fmt: skip
