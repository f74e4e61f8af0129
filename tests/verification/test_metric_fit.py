r"""The cell fit of the DEM metric term converges away on smooth beds.

In DEM mode the metric term :math:`-\kappa c^2 H \mathbf{s}` is multiplied in
each cell by a factor that removes it where the bed breaks within the cell
(see ``_metric_fit`` in ``landlab_granularflow/solver/_kernels.py``): the
turn :math:`x = \lambda l` of the velocity across the cell gives
:math:`d = e^{-x^2}`, and where the term speeds the flow up (:math:`x > 0`,
a concave cell) the factor is :math:`F = d / (1 + x d)`, elsewhere
:math:`F = d`. On a smooth bed :math:`x = O(\Delta x)`, so :math:`1 - d =
O(\Delta x^2)` and :math:`1 - F = O(\Delta x)`: the fit must vanish as the
grid is refined, and where it changes the term by more than 1 % the area
must shrink.

The beds
--------
- **hill**: a Gaussian hill :math:`z = A e^{-r^2 / (2 \sigma^2)} - x \tan
  25^\circ`, A = 20 m, sigma = 30 m, centred in a 400 m x 400 m grid (the
  hill's steepest flank, 0.40, is gentler than the plane, 0.47, so the bed
  falls everywhere);
- **valley**: :math:`z = a \cos(2 \pi y / W) - x \tan 25^\circ`, a = 20 m,
  W = 200 m, on a 400 m x 200 m grid (a valley along x between two crests,
  side slopes up to 32 degrees, radius of curvature 51 m at the floor).

Each at dx = 10, 5 and 2.5 m, its terrain built by ``dem_terrain`` as the
component builds it (checked once against the component's own). The
velocity at every core node is 20 m/s down the analytic steepest descent,
:math:`\mathbf{u} = -20\, \nabla z / |\nabla z|` (flow that follows the fall
line around the hill). The turn and both factors are homogeneous of degree
0 in :math:`\mathbf{u}`, so only the direction matters. ``x``, ``d`` and
``F`` come from the kernels ``_curvature``, ``_metric_turn``, ``_bend_fit``
and ``_metric_fit`` themselves, called node by node; ``_metric_fit`` is
given the inflow of steady flow (the outflow rate ``h (|u|/dx + |v|/dy)``),
so that its inflow cap is 1.

Measured (core nodes; ``frac`` is the share of nodes where the factor changes
the term by more than 1 %, ``kappa`` the largest error of the discrete
curvature :math:`\mathbf{u} \cdot \mathrm{Hess}(z)\, \mathbf{u}` over its
largest analytic value; orders are :math:`\log_2` of successive ratios)

======  ======  =========  ===========  ======  ===========  ======  ========
bed     dx (m)  max |x|    max |1 - d|  frac d  max |1 - F|  frac F  kappa
======  ======  =========  ===========  ======  ===========  ======  ========
hill    10      0.0841     7.05e-3      0       4.56e-2      4.93 %  2.88e-2
hill    5       0.0457     2.09e-3      0       2.34e-2      2.18 %  7.58e-3
hill    2.5     0.0230     5.28e-4      0       1.18e-2      0.27 %  1.92e-3
valley  10      0.0206     4.25e-4      0       2.06e-2      31.6 %  8.20e-3
valley  5       0.0107     1.14e-4      0       1.07e-2      10.3 %  2.05e-3
valley  2.5     0.0054     2.87e-5      0       5.36e-3      0       5.14e-4
======  ======  =========  ===========  ======  ===========  ======  ========

Orders: max |x| 0.88, 0.99 (hill) and 0.95, 0.99 (valley); max |1 - d| 1.76,
1.98 and 1.90, 1.99; max |1 - F| 0.96, 0.99 and 0.95, 0.99; kappa 1.93, 1.98
and 2.00, 2.00 (the hill at 10 m, 3 cells per sigma, is not yet asymptotic).
The share of nodes beyond 1 % is a threshold count and has no clean order:
1.18, 3.0 (hill) and 1.62, then none (valley). ``d`` alone never changes the
term by 1 % on these beds; what remains at 1 % and more is the first-order
concave scaling ``1 / (1 + x d)``.
"""

import numpy as np
import pytest
from landlab import RasterModelGrid

from landlab_granularflow import ShallowGranularFlow
from landlab_granularflow.solver import _kernels as kernels
from landlab_granularflow.terrain import dem_terrain
from landlab_granularflow.terrain import node_kinds
from tests.helpers import G

SLOPE = np.tan(np.radians(25.0))
SPEED = 20.0
RESOLUTIONS = (10.0, 5.0, 2.5)
#: A change of the metric term by more than this counts as the fit acting.
THRESHOLD = 0.01


def hill(x, y, amplitude=20.0, sigma=30.0, centre=200.0):
    """Bed, gradient and Hessian (xx, xy, yy) of the Gaussian hill on the plane."""
    dx, dy = x - centre, y - centre
    bump = amplitude * np.exp(-(dx**2 + dy**2) / (2.0 * sigma**2))
    s2 = sigma**2
    return (
        bump - SLOPE * x,
        (-bump * dx / s2 - SLOPE, -bump * dy / s2),
        (bump * (dx**2 / s2 - 1.0) / s2, bump * dx * dy / s2**2, bump * (dy**2 / s2 - 1.0) / s2),
    )


def valley(x, y, amplitude=20.0, width=200.0):
    """Bed, gradient and Hessian (xx, xy, yy) of the sinusoidal valley on the plane."""
    k = 2.0 * np.pi / width
    zero = np.zeros_like(x)
    return (
        amplitude * np.cos(k * y) - SLOPE * x,
        (zero - SLOPE, -amplitude * k * np.sin(k * y)),
        (zero, zero, -amplitude * k**2 * np.cos(k * y)),
    )


BEDS = {"hill": (hill, 400.0), "valley": (valley, 200.0)}


def bed_grid(name, dx):
    """The grid of a bed at spacing ``dx``, elevations set, and the analytic geometry."""
    bed, width = BEDS[name]
    grid = RasterModelGrid((round(width / dx) + 1, round(400.0 / dx) + 1), xy_spacing=dx)
    z, gradient, hessian = bed(grid.x_of_node, grid.y_of_node)
    grid.add_field("topographic__elevation", z, at="node")
    return grid, gradient, hessian


def terrain_table(grid):
    """The form-B terrain table of a grid, as the component's solver link builds it."""
    z = grid.at_node["topographic__elevation"].reshape(grid.shape)
    return dem_terrain(z, node_kinds(grid), grid.dx, grid.dy, G).table


def fit_at_core_nodes(grid, gradient, hessian):
    """Turn ``x``, ``d``, full factor ``F`` and discrete and analytic ``kappa`` per core node."""
    table = terrain_table(grid)
    norm = np.hypot(*gradient)
    u, v = -SPEED * gradient[0] / norm, -SPEED * gradient[1] / norm
    exact = u * u * hessian[0] + 2.0 * u * v * hessian[1] + v * v * hessian[2]
    dx, dy = grid.dx, grid.dy
    rows = []
    for i in grid.core_nodes:
        ui, vi = u[i], v[i]
        kappa = kernels._curvature(i, ui, vi, table)
        x = kernels._metric_turn(
            kappa, table[kernels.METRIC_X, i], table[kernels.METRIC_Y, i], ui, vi, dx, dy
        )
        d = kernels._bend_fit(x)
        # Unit thickness and the inflow of steady flow (what the outflow
        # replaces): the inflow cap of a concave cell is then exactly 1.
        steady_inflow = kernels._crossing(ui, vi, dx, dy)
        factor = kernels._metric_fit(x, d, ui, vi, dx, dy, 1.0, steady_inflow)
        rows.append((x, d, factor, kappa, exact[i]))
    return np.array(rows).T


def measured(name, dx):
    """max |x|, max |1 - d|, share |1 - d| > 1 %, the same for F, and the kappa error."""
    x, d, factor, kappa, exact = fit_at_core_nodes(*bed_grid(name, dx))
    return {
        "turn": np.abs(x).max(),
        "d": np.abs(1.0 - d).max(),
        "frac_d": np.mean(np.abs(1.0 - d) > THRESHOLD),
        "F": np.abs(1.0 - factor).max(),
        "frac_F": np.mean(np.abs(1.0 - factor) > THRESHOLD),
        "kappa": np.abs(kappa - exact).max() / np.abs(exact).max(),
    }


@pytest.fixture(scope="module", params=sorted(BEDS))
def series(request):
    """The measurements of one bed at every resolution, coarsest first."""
    return request.param, [measured(request.param, dx) for dx in RESOLUTIONS]


def orders(series, key):
    values = np.array([m[key] for m in series])
    return np.log2(values[:-1] / values[1:])


def test_terrain_is_the_components():
    """The table the tests use is the one the component hands its solver."""
    grid, _, _ = bed_grid("hill", 10.0)
    grid.add_zeros("granular_flow__depth", at="node")
    flow = ShallowGranularFlow(grid, rheology="hydraulic", basal_friction_angle=20.0)
    solver = flow._link.prepare()
    np.testing.assert_array_equal(solver.terrain.table, terrain_table(grid))


def test_concave_cells_speed_up_and_get_the_inverse_factor():
    """x > 0 at concave nodes on the hill's foot, where F = d / (1 + x d) < d."""
    x, d, factor, kappa, _ = fit_at_core_nodes(*bed_grid("hill", 10.0))
    concave = x > 0.0
    # Flow down the fall line: x > 0 exactly where the bed is concave along it.
    assert np.array_equal(concave, kappa > 0.0)
    # Both kinds of cell occur (83 % concave: the hill's foot and its far field).
    assert 0.7 < concave.mean() < 0.95
    np.testing.assert_array_equal(factor[concave], d[concave] / (1.0 + x[concave] * d[concave]))
    np.testing.assert_array_equal(factor[~concave], d[~concave])


def test_fit_is_small_on_smooth_beds(series):
    name, values = series
    coarse = values[0]
    # d alone stays within 1 % everywhere, at every resolution.
    assert all(m["frac_d"] == 0.0 for m in values)
    assert coarse["d"] < {"hill": 8.5e-3, "valley": 5.5e-4}[name]
    assert coarse["F"] < {"hill": 5.5e-2, "valley": 2.5e-2}[name]


def test_fit_converges_at_orders_two_and_one(series):
    _, values = series
    # 1 - d ~ x^2, second order (1.76 on the coarse hill, not yet asymptotic).
    assert np.all(orders(values, "d") > 1.65)
    assert np.all(orders(values, "d") < 2.15)
    # 1 - F ~ x on concave nodes, first order.
    assert np.all(np.abs(orders(values, "F") - 1.0) < 0.1)
    # The largest turn moves as the hill is resolved (0.88 on the coarse hill).
    assert np.all(np.abs(orders(values, "turn") - 1.0) < 0.17)


def test_share_beyond_one_percent_shrinks(series):
    name, values = series
    shares = [m["frac_F"] for m in values]
    # At least halved at each refinement (measured: a factor 2.3 to 8 or more).
    assert shares[0] > 0.03
    assert shares[1] < 0.6 * shares[0]
    assert shares[2] < 0.6 * shares[1]
    assert shares[2] < {"hill": 0.005, "valley": 1e-9}[name]


def test_discrete_curvature_is_second_order(series):
    name, values = series
    assert values[0]["kappa"] < {"hill": 0.035, "valley": 0.01}[name]
    assert np.all(np.abs(orders(values, "kappa") - 2.0) < 0.15)
