"""Steady uniform flows and travelling fronts of the basal friction laws.

References: steady flows (Voellmy ``u = sqrt(xi h (sin - mu cos))``;
Pouliquen-Forterre flow rule ``Fr = beta h / h_stop(theta)``; mu(I) Bagnold
speed) and fronts (the front shape of depth-averaged mu(I) friction, closed form in
:mod:`tests.verification.fronts`).

The steady layers lie on a periodic incline (looped ends, walled sides) in
reference-plane mode, so they stay uniform and only the friction law
decides their speed; one test repeats them on a DEM plane.
"""

import numpy as np
import pytest

from landlab_granularflow import ShallowGranularFlow
from landlab_granularflow.rheology import MuIFriction
from landlab_granularflow.rheology import PouliquenForterre
from landlab_granularflow.rheology import Voellmy
from tests.helpers import G
from tests.helpers import centre_line
from tests.helpers import channel
from tests.helpers import last_crossing
from tests.helpers import periodic_channel
from tests.verification.fronts import front_distance
from tests.verification.fronts import front_distance_by_quadrature

#: The Voellmy case: mu = 0.2, xi = 500 m/s^2.
VOELLMY = Voellmy(basal_friction_angle=np.degrees(np.arctan(0.2)), voellmy_xi=500.0)


def uniform_layer(law, thickness, slope, dx, speed=0.0):
    """A layer of ``thickness`` moving at ``speed`` on an endless incline."""
    grid = periodic_channel(8, dx, rows=1)
    grid.at_node["granular_flow__depth"][grid.core_nodes] = thickness
    flow = ShallowGranularFlow(
        grid, rheology="hydraulic", basal_friction=law, reference_slope=slope
    )
    grid.at_node["granular_flow__x_velocity"][grid.core_nodes] = speed
    return grid, flow


def layer_speed(grid, thickness):
    """Speed of the layer, checked to be still uniform and of unchanged depth."""
    core = grid.core_nodes
    np.testing.assert_allclose(grid.at_node["granular_flow__depth"][core], thickness, rtol=1e-12)
    u = grid.at_node["granular_flow__x_velocity"][core]
    np.testing.assert_allclose(u, u[0], rtol=1e-12, atol=1e-15)
    assert np.all(grid.at_node["granular_flow__y_velocity"][core] == 0.0)
    return u[0]


@pytest.mark.parametrize(
    "law, thickness, slope, spec_speed, duration, dx",
    [
        # the ODE alone gives u(t) = u_inf tanh(t / 5.64 s)
        (VOELLMY, 2.0, 30.0, 18.0775, 40.0, 20.0),
        (PouliquenForterre(), 3.19914e-3, 29.0, 0.16899, 4.0, 0.05),
        (MuIFriction(), 5e-3, 22.0, 0.01706, 2.0, 0.05),
        (MuIFriction(), 5e-3, 25.0, 0.08688, 3.0, 0.05),
        (MuIFriction(), 5e-3, 28.0, 0.24121, 6.0, 0.05),
    ],
    ids=["voellmy", "pouliquen_forterre", "mu_i_22", "mu_i_25", "mu_i_28"],
)  # fmt: skip
def test_layer_from_rest_reaches_the_steady_speed(law, thickness, slope, spec_speed, duration, dx):
    """Released at rest, the layer's speed converges to the law's steady speed.

    The scheme's steady state is exact (the friction step removes gravity's
    push exactly at the steady speed), so what is left after ``duration`` is
    the exponential approach, well under 1e-4.
    """
    grid, flow = uniform_layer(law, thickness, slope, dx)
    flow.run_one_step(0.25 * duration)
    early = layer_speed(grid, thickness)
    flow.run_one_step(0.75 * duration)
    speed = layer_speed(grid, thickness)
    steady = law.steady_speed(thickness, slope)
    assert steady == pytest.approx(spec_speed, rel=3e-4)  # the reference value's rounding
    assert speed == pytest.approx(steady, rel=1e-4)
    assert abs(early - steady) > 10.0 * abs(speed - steady)  # it got there by converging


def test_pouliquen_layer_keeps_its_flow_rule_froude_number():
    """Pouliquen-Forterre at 29 degrees: Fr = beta h / h_stop = 1.0200 once steady."""
    grid, flow = uniform_layer(PouliquenForterre(), 3.19914e-3, 29.0, 0.05, speed=0.1)
    flow.run_one_step(4.0)
    froude = layer_speed(grid, 3.19914e-3) / np.sqrt(G * np.cos(np.radians(29.0)) * 3.19914e-3)
    assert froude == pytest.approx(1.0200, abs=1e-4)


@pytest.mark.parametrize("ratio", [0.8, 1.5])
def test_pouliquen_layer_thinner_than_h_stop_stops(ratio):
    """On 26 degrees (h_stop = 1.214 mm) a layer launched at 5 cm/s stops
    exactly if thinner than h_stop, and otherwise settles on the flow rule
    (1.5 h_stop: Fr = 1.5 beta, u = 0.204 sqrt(g cos(26) h) = 2.5845 cm/s)."""
    law = PouliquenForterre()
    h_stop = law.stopping_thickness(26.0)
    assert h_stop == pytest.approx(1.214e-3, abs=5e-7)
    thickness = ratio * h_stop
    grid, flow = uniform_layer(law, thickness, 26.0, 0.01, speed=0.05)
    flow.run_one_step(1.5)
    speed = layer_speed(grid, thickness)
    if ratio < 1.0:
        assert speed == 0.0
        flow.run_one_step(1.0)
        assert layer_speed(grid, thickness) == 0.0
    else:
        expected = 1.5 * 0.136 * np.sqrt(G * np.cos(np.radians(26.0)) * thickness)
        assert expected == pytest.approx(0.025845, abs=5e-7)
        assert speed == pytest.approx(expected, rel=1e-4)


@pytest.mark.parametrize(
    "law, thickness, slope, duration, length, dx",
    [
        (VOELLMY, 2.0, 30.0, 40.0, 2000.0, 10.0),
        (PouliquenForterre(), 3.19914e-3, 29.0, 4.0, 6.0, 0.02),
        (MuIFriction(), 5e-3, 25.0, 3.0, 4.0, 0.02),
    ],
    ids=["voellmy", "pouliquen_forterre", "mu_i"],
)  # fmt: skip
def test_steady_speed_on_a_dem_plane(law, thickness, slope, duration, length, dx):
    """In DEM mode (form B on a horizontal raster): the same steady flows.

    The depth field is the bed-normal thickness h and the laws see the 3-D
    speed ``|u_h| / cos(theta)``. A closed channel the layer fills, looked at
    in the middle, which the disturbances from the ends have not reached.
    """
    grid = channel(0.0, length, dx, rows=1, open_ends=False)
    grid.at_node["topographic__elevation"][:] = -np.tan(np.radians(slope)) * grid.x_of_node
    core = grid.core_nodes
    grid.at_node["granular_flow__depth"][core] = thickness
    flow = ShallowGranularFlow(grid, rheology="hydraulic", basal_friction=law)
    flow.run_one_step(duration)
    middle = core[np.abs(grid.x_of_node[core] - 0.5 * length) < 2.0 * dx]
    np.testing.assert_allclose(grid.at_node["granular_flow__depth"][middle], thickness, rtol=1e-6)
    speed = grid.at_node["granular_flow__x_velocity"][middle] / np.cos(np.radians(slope))
    np.testing.assert_allclose(speed, law.steady_speed(thickness, slope), rtol=1e-4)


# --- travelling fronts ---------------------------------------------------------------------


@pytest.mark.parametrize(
    "thickness_ratio, position", [(0.2, -0.09655), (0.5, -0.34562), (0.8, -1.00263),
                                  (0.95, -2.21062)],
)  # fmt: skip
def test_front_shape_check_values(thickness_ratio, position):
    """d = 0.3: the closed form X(H) - X(0) and its quadrature."""
    assert front_distance(thickness_ratio, 0.3) == pytest.approx(position, abs=5e-6)
    assert front_distance_by_quadrature(thickness_ratio, 0.3) == pytest.approx(
        front_distance(thickness_ratio, 0.3), abs=1e-10
    )


#: Depths (fractions of h_inf) at which the simulated front is compared.
LEVELS = np.array([0.1, 0.2, 0.3, 0.4, 0.6, 0.7, 0.8, 0.9])


def simulated_front(cells_per_length, d=0.3, thickness=0.01, layer_lengths=15.0, times=(3, 4)):
    """A mu(I) layer released with a step front at its steady speed.

    Returns the front speed over ``times`` (in units of the front's transit
    time ``tau = l / u_0`` over its length scale ``l = h_inf / (tan(theta)
    - mu_s)``) divided by ``u_0``, and ``X(H) - X(0.5)`` at :data:`LEVELS`
    at the last time, in units of ``l``.
    """
    law = MuIFriction()
    mu_s, mu_2 = np.tan(np.radians([20.9, 32.76]))
    slope = np.degrees(np.arctan(mu_s + d * (mu_2 - mu_s)))
    u0 = law.steady_speed(thickness, slope)
    length = thickness / (d * (mu_2 - mu_s))
    tau = length / u0
    rear = layer_lengths * length
    grid = channel(0.0, rear + length * (3.0 + 1.2 * times[-1]), length / cells_per_length,
                   rows=1, open_ends=False)  # fmt: skip
    core = grid.core_nodes
    layer = core[grid.x_of_node[core] <= rear]
    grid.at_node["granular_flow__depth"][layer] = thickness
    flow = ShallowGranularFlow(
        grid, rheology="hydraulic", basal_friction=law, reference_slope=slope
    )
    grid.at_node["granular_flow__x_velocity"][layer] = u0
    fronts = []
    for t in times:
        flow.run_one_step(t * tau - flow.elapsed_time)
        x, h = centre_line(grid)
        # the uniform flow behind the front is still undisturbed
        assert h.max() == pytest.approx(thickness, rel=1e-3)
        fronts.append(last_crossing(x, h, 0.5 * thickness))
    shape = [last_crossing(x, h, level * thickness) - fronts[-1] for level in LEVELS]
    return (fronts[-1] - fronts[0]) / ((times[-1] - times[0]) * length), np.array(shape) / length


def test_mu_i_front_travels_with_the_analytic_shape():
    """The step front relaxes to the travelling shape X(H) of d = 0.3.

    At 64 cells per length scale l (l = 12.7 cm for h_inf = 1 cm) the front
    moves at u_0 to 0.2 % and its shape is within 0.02 l of X(H) from H =
    0.1 to 0.9 (measured 0.0135 l; X(0.9) - X(0.1) = 1.54 l). The error is
    numerical: it halves, roughly, with the cell size (0.029 l at 32
    cells). A friction with I proportional to u / h instead of u / h^{3/2}
    would be 0.12 l to 0.66 l off.
    """
    expected = front_distance(LEVELS, 0.3) - front_distance(0.5, 0.3)
    speed, shape = simulated_front(64)
    assert speed == pytest.approx(1.0, abs=2e-3)
    fine = np.abs(shape - expected).max()
    assert fine < 0.02
    _, coarse_shape = simulated_front(32)
    assert np.abs(coarse_shape - expected).max() > 1.5 * fine
