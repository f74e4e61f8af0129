r"""A mass sliding down a smooth curved path, against the mass-point equation.

The case
--------
A quasi-1-D channel (five core rows between closed walls, the profile constant
across y) runs along a parabolic chute into a flat runout, like AvaFrame's
parabolic test path:

.. math::

    z(x) = a (x - L)^2 \quad (x < L), \qquad z(x) = 0 \quad (x \ge L),

with :math:`L = 400` m and :math:`a = \tan(35^\circ) / (2 L)`: 35 degrees at
the top (x = 0, 140 m above the runout), curving smoothly (radius of curvature
571 m at the foot) to flat. Slope, curvature and arc length are analytic. The
mass is released near the top and followed in DEM mode (``reference_slope=None``)
with the ``"hydraulic"`` closure (K = 1, the smallest pressure effects), the
basal friction angle 15 degrees, after every ``run_one_step(0.5 s)``:

- its centre of mass, the volume-weighted mean x (volume = vertical thickness
  ``flow.vertical_thickness`` times the cell area), turned into the arc length s
  with the analytic profile;
- its mean speed along the bed, the volume-weighted mean of
  :math:`\sqrt{u^2 + v^2 + w^2}` with :math:`w = u\,dz/dx` (the fields hold the
  horizontal components of the bed-tangent velocity).

The reference is the mass-point equation along the path,

.. math::

    \frac{du}{dt} = g \sin\theta - \mu (g \cos\theta + \kappa u^2)
        - \frac{g u^2}{\xi h}, \qquad \frac{ds}{dt} = u,

with :math:`\theta` the local slope angle, :math:`\kappa = z'' \cos^3\theta` the
bed curvature along the path (positive on this concave bed, where the
centripetal acceleration presses the mass onto the bed: Savage & Hutter 1989's
curvature term, the ``centripetal_friction`` option), the last term Voellmy's
turbulent drag. It is integrated with :func:`scipy.integrate.solve_ivp`
(rtol = atol = 1e-10) from the simulated initial centre up to the event u = 0,
where friction holds the mass (the event is reached on the flat runout, or on
the chute below 15 degrees).

Cases and releases
------------------
- **Coulomb with and without the centripetal term**: a parabolic cap, 2 m deep
  (bed-normal), 80 m long, centred at x = 60 m. Coulomb friction does not depend
  on the depth, so every part of a thin layer obeys the same law and only the
  layer's length (small against the radius of curvature) parts it from a point.
- **Voellmy** (xi = 2000 m/s^2): the drag depends on h, and a cap's thin margins
  are braked harder than its middle; the release is therefore a uniform layer
  1 m deep over 100 m, with 10 m ramps at its ends (centred at x = 80 m), and
  the ODE takes h = 1 m.
- **Frictionless** (``basal_friction_angle=0``, allowed): the same cap released
  at x = -300 m (35 degrees) in a symmetric valley :math:`z = a_v x^2`,
  :math:`a_v = \tan(35^\circ) / 600` m, between closed ends at +-400 m. The
  mass point climbs back exactly to its release height; the test measures
  the loss of the highest elevation :math:`z(x_c)` the centre of mass reaches
  on the far side, relative to :math:`z(x_c)` at the release.

Resolutions dx = 10, 5 and 2.5 m.

Measured errors
---------------
``stop``: :math:`|s_{stop} - s_{stop}^{ODE}| / (s_{stop}^{ODE} - s_0)`, the
error of the stopping position relative to the travel, with
:math:`s_{stop}` the centre's arc length when the component is at rest (or
15 s after the ODE stopped, for the Voellmy layer: its thin tail, braked by
the drag to a few m/s, drains down the chute for minutes, so the centre still
creeps on at 0.11 m/s, 0.03 % of the travel per second). ``speed``: the RMS
relative error of the mean speed at the output times (every 0.5 s) at which
the ODE's speed is at least half its maximum (the mass moving fast). The
order is :math:`\log_2` of the ratio of the errors of successive
resolutions.

=====================  ==========  ==========  ==========  ============
case                   dx = 10 m   5 m         2.5 m       orders
=====================  ==========  ==========  ==========  ============
Coulomb, centripetal
  stop                 1.15 %      0.31 %      0.02 %      1.9, 4.0
  speed                1.54 %      0.45 %      0.27 %      1.8, 0.7
Coulomb, no centrip.
  stop                 1.32 %      0.38 %      0.06 %      1.8, 2.7
  speed                1.47 %      0.50 %      0.33 %      1.6, 0.6
Voellmy
  stop                 1.39 %      0.17 %      0.48 %      (see below)
  speed                2.89 %      1.70 %      1.46 %      0.8, 0.2
Frictionless valley
  height loss          3.05 %      2.25 %      1.79 %      0.4, 0.3
=====================  ==========  ==========  ==========  ============

The 2 % (stop) and 3 % (speed) targets at dx = 2.5 m are met by all three
cases. The Coulomb errors fall at about second order until they reach the
size of the layer (a few tenths of a percent of the speed; the 0.02 % of the
finest stop is partly a cancellation). The Voellmy errors saturate at about
0.5 % / 1.5 % (0.35 % / 1.29 % at dx = 1.25 m): that is the mass point's own
error (the layer's ramps thin out and are braked harder than its middle, so h
is not one number); the discrete solution itself converges, its stopping
positions differ by 4.0 m and 0.8 m between successive grids (order 2.3).

The frictionless loss shrinks slowly (1.51 % and 1.35 % at dx = 1.25 and
0.625 m, measured once, not here), as if towards a limit near 1 %: the
continuum layer is no mass point either. Its rear catches up with its front
where the front climbs the far side, and the layer's margins and the
compression that forms there dissipate energy (kinetic, potential and
hydrostatic together, by the turning point: 1.0 % at dx = 2.5 m, 0.6 % at
0.625 m); the rest of the loss is the layer's spread, which puts its mean
elevation above z(x_c).

The centripetal term shortens the Coulomb travel by 21.0 m (ODE) against
20.8 m (simulated), 5.6 % of the travel and ninety times the larger error of
the two runs against their own ODEs at dx = 2.5 m.

References
----------
Savage, S. B., Hutter, K. (1989). The motion of a finite mass of granular
material down a rough incline. Journal of Fluid Mechanics 199, 177-215.
"""

import functools

import numpy as np
import pytest
from landlab import RasterModelGrid
from scipy.integrate import solve_ivp

from landlab_granularflow import ShallowGranularFlow
from tests.helpers import G

RESOLUTIONS = (10.0, 5.0, 2.5)
TAN_TOP = np.tan(np.radians(35.0))
FRICTION_ANGLE = 15.0
XI = 2000.0
OUTPUT_STEP = 0.5


def _arc(p):
    """Arc length of z = p^2 / (4 a) from its vertex to slope p, times 2 a."""
    return 0.5 * (p * np.sqrt(1.0 + p * p) + np.arcsinh(p))


class Chute:
    """z = a (x - L)^2 for x < L, flat beyond: 35 degrees at x = 0."""

    length = 400.0
    a = TAN_TOP / (2.0 * 400.0)
    x_range = (0.0, 650.0)

    @classmethod
    def elevation(cls, x):
        return np.where(x < cls.length, cls.a * (x - cls.length) ** 2, 0.0)

    @classmethod
    def slope(cls, x):
        return 2.0 * cls.a * np.minimum(x - cls.length, 0.0)

    @classmethod
    def second_derivative(cls, x):
        return np.where(x < cls.length, 2.0 * cls.a, 0.0)

    @classmethod
    def arc_length(cls, x):
        """Along the bed from x = 0."""
        bend = _arc(cls.slope(x)) - _arc(cls.slope(0.0))
        return bend / (2.0 * cls.a) + np.maximum(x - cls.length, 0.0)


class Valley:
    """z = a x^2 on both sides: 35 degrees at x = -300 m."""

    a = TAN_TOP / 600.0
    x_range = (-400.0, 400.0)

    @classmethod
    def elevation(cls, x):
        return cls.a * x * x

    @classmethod
    def slope(cls, x):
        return 2.0 * cls.a * x

    @classmethod
    def second_derivative(cls, x):
        return np.full_like(np.asarray(x, dtype=float), 2.0 * cls.a)

    @classmethod
    def arc_length(cls, x):
        """Along the bed from the valley floor (negative up-valley)."""
        return _arc(cls.slope(x)) / (2.0 * cls.a)


def cap(x, centre):
    """A parabolic cap 2 m deep and 80 m long."""
    return np.maximum(2.0 * (1.0 - ((x - centre) / 40.0) ** 2), 0.0)


def uniform_layer(x):
    """A uniform layer 1 m deep from x = 30 to 130 m, with 10 m ramps at its ends."""
    return np.clip(np.minimum(x - 20.0, 140.0 - x) / 10.0, 0.0, 1.0)


#: release, profile, component keywords and the ODE's (centripetal, drag depth) per case
CASES = {
    "coulomb": (lambda x: cap(x, 60.0), Chute, {}, (True, None)),
    "coulomb_plain": (
        lambda x: cap(x, 60.0),
        Chute,
        {"centripetal_friction": False},
        (False, None),
    ),
    "voellmy": (uniform_layer, Chute, {"basal_friction": "voellmy", "voellmy_xi": XI}, (True, 1.0)),
}


def mass_point(profile, x0, mu, centripetal=True, drag_depth=None, t_end=200.0):
    """Solve the mass-point equation along ``profile`` from rest at x0.

    The state is (s, u, x): ds/dt = u, dx/dt = u cos(theta). The integration
    ends at the event u = 0 when friction can hold the mass (tan(theta) <= mu),
    and runs on through a turning point otherwise (the frictionless valley).
    """

    def rhs(t, y):
        _, u, x = y
        slope = profile.slope(x)
        cos = 1.0 / np.sqrt(1.0 + slope * slope)
        kappa = profile.second_derivative(x) * cos**3 if centripetal else 0.0
        # friction opposes the motion (u > 0: the mass is released downhill); off at
        # u <= 0, so that the step which crosses the stop is not stiff
        du = -G * slope * cos - (u > 0.0) * mu * (G * cos + kappa * u * u)
        if drag_depth is not None:
            du -= G * u * abs(u) / (XI * drag_depth)
        return [u, du, u * cos]

    def stops(t, y):
        holds = abs(profile.slope(y[2])) <= mu
        return y[1] if holds else 1.0

    stops.terminal = True
    stops.direction = -1
    return solve_ivp(
        rhs, (0.0, t_end), [profile.arc_length(x0), 1e-12, x0], events=stops, dense_output=True,
        rtol=1e-10, atol=1e-10, max_step=0.5,
    )  # fmt: skip


def build(profile, release, dx, **keywords):
    """The channel along ``profile``, five core rows between walls, closed ends."""
    x_min, x_max = profile.x_range
    n_cols = int(round((x_max - x_min) / dx)) + 1
    grid = RasterModelGrid((7, n_cols), xy_spacing=dx, xy_of_lower_left=(x_min, 0.0))
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    grid.add_field("topographic__elevation", profile.elevation(grid.x_of_node), at="node")
    depth = grid.add_zeros("granular_flow__depth", at="node")
    depth[grid.core_nodes] = release(grid.x_of_node[grid.core_nodes])
    # the DEM's own slopes (reference_slope=None), as in test_dem_metric
    flow = ShallowGranularFlow(
        grid, rheology="hydraulic", basal_friction_angle=keywords.pop("angle", FRICTION_ANGLE),
        **keywords,
    )  # fmt: skip
    return grid, flow


def centre_and_speed(grid, flow, profile):
    """Volume-weighted mean x and mean speed along the bed."""
    weight = np.asarray(flow.vertical_thickness)
    weight = weight / weight.sum()
    x = grid.x_of_node
    u = grid.at_node["granular_flow__x_velocity"]
    v = grid.at_node["granular_flow__y_velocity"]
    w = u * profile.slope(x)
    return np.sum(weight * x), np.sum(weight * np.sqrt(u * u + v * v + w * w))


@functools.cache
def track(case, dx):
    """Times, centre x, centre arc length and mean speed; and the run's ODE solution."""
    release, profile, keywords, (centripetal, drag_depth) = CASES[case]
    grid, flow = build(profile, release, dx, **keywords)
    history = [(0.0, *centre_and_speed(grid, flow, profile))]
    reference = mass_point(
        profile, history[0][1], np.tan(np.radians(FRICTION_ANGLE)), centripetal, drag_depth
    )
    assert reference.status == 1  # the event ended it
    while not flow.at_rest and flow.elapsed_time < reference.t[-1] + 15.0:
        flow.run_one_step(OUTPUT_STEP)
        history.append((flow.elapsed_time, *centre_and_speed(grid, flow, profile)))
    t, x, speed = np.array(history).T
    return t, x, profile.arc_length(x), speed, reference


def errors(case, dx):
    """(stop, speed) errors of a run against its ODE, as defined in the module docstring."""
    t, _, s, speed, reference = track(case, dx)
    s0, s_stop = reference.y[0, 0], reference.y[0, -1]
    stop = abs(s[-1] - s_stop) / (s_stop - s0)
    expected = np.where(t < reference.t[-1], reference.sol(np.minimum(t, reference.t[-1]))[1], 0.0)
    fast = expected >= 0.5 * expected.max()
    relative = (speed[fast] - expected[fast]) / expected[fast]
    return stop, np.sqrt(np.mean(relative**2))


def orders(values):
    """log2 of the ratios of successive errors."""
    values = np.asarray(values)
    return np.log2(values[:-1] / values[1:])


def test_mass_point_on_the_energy_line():
    """Without the curvature term the ODE's mass point stops where the energy line
    says, z(x0) - z(x1) = mu (x1 - x0), and with it it stops short of there."""
    mu = np.tan(np.radians(FRICTION_ANGLE))
    plain = mass_point(Chute, 60.0, mu, centripetal=False)
    x1 = plain.y[2, -1]
    assert x1 > Chute.length  # on the flat runout
    assert Chute.elevation(60.0) - Chute.elevation(x1) == pytest.approx(mu * (x1 - 60.0), rel=1e-7)
    assert plain.y[0, -1] == pytest.approx(Chute.arc_length(x1), rel=1e-7)
    curved = mass_point(Chute, 60.0, mu, centripetal=True)
    assert 0.9 * (x1 - 60.0) < curved.y[2, -1] - 60.0 < 0.97 * (x1 - 60.0)
    # frictionless in the valley: back at the release height
    valley = mass_point(Valley, -300.0, 0.0, t_end=30.0)
    assert valley.sol(np.linspace(20.0, 30.0, 10001))[2].max() == pytest.approx(300.0, rel=1e-6)


@pytest.mark.parametrize(
    "case, stop_tolerance, speed_tolerance",
    [("coulomb", 0.002, 0.0035), ("coulomb_plain", 0.002, 0.004), ("voellmy", 0.007, 0.018)],
)
def test_finest_grid_follows_the_mass_point(case, stop_tolerance, speed_tolerance):
    """At dx = 2.5 m: stop within 2 %, speed within 3 % (measured: see the module)."""
    stop, speed = errors(case, RESOLUTIONS[-1])
    assert stop < stop_tolerance <= 0.02
    assert speed < speed_tolerance <= 0.03
    _, _, _, _, reference = track(case, RESOLUTIONS[-1])
    assert reference.t[-1] > 20.0  # a long run: the errors are not those of a short one


@pytest.mark.parametrize("case", ["coulomb", "coulomb_plain"])
def test_coulomb_errors_converge(case):
    """Stop errors fall at order >= 1.5 and speed errors at order >= 0.5 (measured
    at least 1.8 for the stops and 0.6 for the speeds)."""
    stop, speed = np.array([errors(case, dx) for dx in RESOLUTIONS]).T
    assert np.all(orders(stop) >= 1.5)
    assert np.all(orders(speed) >= 0.5)


def test_voellmy_converges_to_its_mass_point_floor():
    """The speed error against the ODE falls (orders 0.8, 0.2) and the stopping
    positions converge among themselves at order >= 2 (measured 2.3)."""
    speed = [errors("voellmy", dx)[1] for dx in RESOLUTIONS]
    assert np.all(orders(speed) >= 0.15)
    stops = np.array([track("voellmy", dx)[2][-1] for dx in RESOLUTIONS])
    assert np.log2(abs(stops[1] - stops[0]) / abs(stops[2] - stops[1])) >= 2.0
    # the stop is read 15 s after the ODE's: the thin tail still drains down the
    # chute (5 % of the volume at 40 s), and the centre creeps on at 0.11 m/s
    t, _, s, _, _ = track("voellmy", RESOLUTIONS[-1])
    assert (s[-1] - s[t >= t[-1] - 5.0][0]) / 5.0 < 0.15


def test_centripetal_term_shortens_the_travel():
    """The curvature term adds mu kappa u^2 to the friction on the concave bed: the
    mass stops 21 m (5.6 % of its travel) short, in the ODE and on the grid alike."""
    dx = RESOLUTIONS[-1]
    s_with, s_without = (track(case, dx)[2][-1] for case in ("coulomb", "coulomb_plain"))
    ode_with, ode_without = (track(case, dx)[4].y[0, -1] for case in ("coulomb", "coulomb_plain"))
    assert ode_without - ode_with > 0.05 * (ode_with - track("coulomb", dx)[2][0])
    difference = s_without - s_with
    # larger than either run's error against its own ODE, by far
    assert difference > 50 * max(abs(s_with - ode_with), abs(s_without - ode_without))
    assert difference == pytest.approx(ode_without - ode_with, rel=0.03)
    # and the bed presses harder, so the mass is slower
    assert track("coulomb", dx)[3].max() < track("coulomb_plain", dx)[3].max()


@functools.cache
def valley_height_loss(dx):
    """Relative loss of the highest z(x_c) on the far side of the valley, frictionless."""
    grid, flow = build(Valley, lambda x: cap(x, -300.0), dx, angle=0.0)
    x_start, _ = centre_and_speed(grid, flow, Valley)
    highest = -np.inf
    # the mass point turns at t = 23.3 s; 0.25 s samples the top within 3 cm
    while flow.elapsed_time < 30.0:
        flow.run_one_step(0.25)
        x, _ = centre_and_speed(grid, flow, Valley)
        if x > 0.0:
            highest = max(highest, Valley.elevation(x))
    return 1.0 - highest / Valley.elevation(x_start)


def test_frictionless_mass_climbs_back():
    """Loss 3.05, 2.25, 1.79 % (orders 0.4, 0.3): never a gain, shrinking with dx."""
    loss = np.array([valley_height_loss(dx) for dx in RESOLUTIONS])
    assert np.all(loss > 0.0)
    assert loss[-1] < 0.02
    assert np.all(orders(loss) >= 0.25)
