"""Releases on terrain shaped like real 5 m DEMs end without blowing up.

Real DEMs break slope between neighbouring cells: rock steps, cliff bands,
the sharp floor of a gully, roughness of several metres. :func:`elevation`
generates such terrain from a seed (a 30 degree slope with one feature each):

* ``fractal``: sine waves of random direction and phase, amplitudes
  ``roughness / k`` at wavelengths ``400 / k`` m (k = 1 .. 5);
* ``terraces``: benches falling 2 % between rock steps ``step`` m high, so
  that neighbouring cells meet at 63 - 76 degrees;
* ``cliff``: a vertical band ``step`` m high across the slope;
* ``gully``: a sharp V floor between flanks of ``flank`` degrees.

On each, a disc 1 - 5 m thick runs for 120 s (or until at rest) with
Coulomb or Voellmy friction, the curvature term in friction on or off.
None of the runs may end in :class:`NumericalInstabilityError`, hold a
speed above the free fall of the terrain's relief ``sqrt(2 g dz)`` (the
horizontal speed of every wet node of the state, films included, and the
3-D speed of the ``max_speed`` map), or a negative depth; the volume in
the grid plus the volume that left it equals the release to round-off.
Without friction, the kinetic energy never exceeds the potential energy
released.
"""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import settings
from hypothesis import strategies as st
from landlab import RasterModelGrid

from landlab_granularflow import ShallowGranularFlow

SHAPE = (50, 110)
SPACING = 5.0
GRAVITY = 9.81
DURATION = 120.0
#: Relative error allowed on the volume: round-off.
VOLUME_RTOL = 1e-12
TERRAINS = ("fractal", "terraces", "cliff", "gully")


def elevation(kind, x, y, seed, roughness=4.0, step=15.0, flank=35.0):
    """Elevation (m) of the terrain ``kind`` at the nodes ``(x, y)`` (m).

    Examples
    --------
    >>> x, y = np.meshgrid(np.arange(4) * 5.0, [0.0])
    >>> elevation("cliff", x.ravel(), y.ravel(), 0, step=40.0, flank=0.0).round(1).tolist()
    [8.7, 5.8, -37.1, -40.0]
    """
    rng = np.random.default_rng(seed)
    z = math.tan(math.radians(30.0)) * (x.max() - x)
    if kind == "fractal":
        for k in range(1, 6):
            kx, ky = rng.normal(size=2) * k * 2.0 * math.pi / 400.0
            z = z + roughness / k * np.sin(kx * x + ky * y + rng.uniform(0.0, 2.0 * math.pi))
    elif kind == "terraces":
        z = step * np.floor(z / step) + 0.02 * (z % step)
    elif kind == "cliff":
        # across the slope at a random distance from the release
        z = z - step * (x > rng.uniform(0.4, 0.6) * x.max())
    elif kind == "gully":
        z = z + math.tan(math.radians(flank)) * np.abs(y - y.mean())
    return z


def released_on(kind, seed, thickness, **shape):
    """A grid of ``kind`` terrain with a disc ``thickness`` m thick, 25 m in radius, near its top.

    Returns the grid, its elevation and its depth field.
    """
    grid = RasterModelGrid(SHAPE, xy_spacing=SPACING)
    x, y = grid.x_of_node, grid.y_of_node
    z = grid.add_field("topographic__elevation", elevation(kind, x, y, seed, **shape), at="node")
    depth = grid.add_zeros("granular_flow__depth", at="node")
    release = np.hypot(x - 60.0, y - y.mean()) < 25.0
    depth[release & (grid.status_at_node == grid.BC_NODE_IS_CORE)] = thickness
    return grid, z, depth


def run(kind, seed, thickness, friction, curvature, **shape):
    """Run a release on ``kind`` terrain; return its checks' figures."""
    grid, z, depth = released_on(kind, seed, thickness, **shape)
    laws = {
        "coulomb": {"basal_friction": "coulomb", "basal_friction_angle": 20.0},
        "voellmy": {"basal_friction": "voellmy", "voellmy_xi": 4000.0,
                    "basal_friction_angle": math.degrees(math.atan(0.155))},
    }  # fmt: skip
    flow = ShallowGranularFlow(
        grid, rheology="hydraulic", centripetal_friction=curvature, **laws[friction]
    )
    released = flow.total_volume
    free_fall = math.sqrt(2.0 * GRAVITY * (np.ptp(z) + thickness))
    u = grid.at_node["granular_flow__x_velocity"]
    v = grid.at_node["granular_flow__y_velocity"]
    fastest = 0.0
    shallowest = 0.0
    while flow.elapsed_time < DURATION and not flow.at_rest:
        flow.run_one_step(10.0)
        wet = depth > 0.0
        fastest = max(fastest, float(np.hypot(u, v)[wet].max(initial=0.0)))
        shallowest = min(shallowest, float(depth.min()))
    return {
        "state speed": fastest / free_fall,
        "map speed": float(grid.at_node["granular_flow__max_speed"].max()) / free_fall,
        "depth": shallowest,
        "volume": (flow.total_volume + flow.volume_outflow) / released - 1.0,
        "outflow": flow.volume_outflow / released,
    }


def check(figures):
    assert figures["state speed"] <= 1.0
    assert figures["map speed"] <= 1.0
    assert figures["depth"] >= 0.0
    assert abs(figures["volume"]) < VOLUME_RTOL


@pytest.mark.parametrize("kind", TERRAINS)
@pytest.mark.parametrize("friction", ["coulomb", "voellmy"])
@pytest.mark.parametrize("curvature", [True, False], ids=["curvature", "no_curvature"])
def test_release_on_rough_terrain_ends_bounded(kind, friction, curvature):
    figures = run(kind, 1, 3.0, friction, curvature)
    check(figures)
    # the flows run out of the grid's open lower edge, except a release on
    # the terraces, whose benches (2 %) stop it
    if kind != "terraces":
        assert figures["outflow"] > 0.01


@settings(max_examples=24, deadline=None, derandomize=True)
@given(
    kind=st.sampled_from(TERRAINS),
    seed=st.integers(0, 2**16),
    thickness=st.floats(1.0, 5.0),
    friction=st.sampled_from(["coulomb", "voellmy"]),
    curvature=st.booleans(),
    roughness=st.floats(1.0, 6.0),
    step=st.floats(10.0, 40.0),
    flank=st.floats(30.0, 50.0),
)
def test_random_rough_terrain_ends_bounded(
    kind, seed, thickness, friction, curvature, roughness, step, flank
):
    check(run(kind, seed, thickness, friction, curvature,
              roughness=roughness, step=step, flank=flank))  # fmt: skip


@pytest.mark.parametrize("kind, least", [("fractal", 0.95), ("gully", 0.95), ("terraces", 0.5)])
def test_frictionless_release_makes_no_energy(kind, least):
    """Kinetic energy against the potential energy released, every 2.5 s until
    the flow reaches the open edge: at most 1 (a scheme that made energy at
    the breaks of slope, as the metric term did at rock steps, exceeds it),
    and at least ``least`` (the rough slopes keep 99 % of it; at the foot of
    each rock step the flow loses the speed normal to the bench below).

    The 3-D speed is taken with the central slope, which overstates it at a
    break of slope; the cliff band is left out, where that measure is
    meaningless (a 40 m face between two nodes)."""
    grid, z, _ = released_on(kind, 1, 3.0)
    flow = ShallowGranularFlow(grid, rheology="hydraulic", basal_friction_angle=0.0)
    u = grid.at_node["granular_flow__x_velocity"]
    v = grid.at_node["granular_flow__y_velocity"]
    slope_y, slope_x = (s.ravel() for s in np.gradient(z.reshape(SHAPE), SPACING))

    def potential():
        thickness = flow.vertical_thickness
        return GRAVITY * np.sum(thickness * (z + 0.5 * thickness))

    def kinetic():
        w = u * slope_x + v * slope_y
        return 0.5 * np.sum(flow.vertical_thickness * (u * u + v * v + w * w))

    start = potential()
    ratios = []
    while flow.volume_outflow == 0.0 and flow.elapsed_time < 30.0:
        flow.run_one_step(2.5)
        if flow.volume_outflow == 0.0:
            ratios.append(kinetic() / (start - potential()))
    assert len(ratios) >= 4
    assert max(ratios) <= 1.0
    assert min(ratios[1:]) >= least
