"""Basal friction laws: factors, stopping, maps, check numbers.

Hand-computed steps are checked against the laws as the spec writes them
(the Froude or inertial number formula, solved here by bisection), not
against the rewritten forms the kernels use.
"""

import numpy as np
import pytest

from landlab_granularflow.rheology import BasalFriction
from landlab_granularflow.rheology import Coulomb
from landlab_granularflow.rheology import LawInputs
from landlab_granularflow.rheology import MuIFriction
from landlab_granularflow.rheology import PouliquenForterre
from landlab_granularflow.rheology import Voellmy
from landlab_granularflow.rheology import build
from landlab_granularflow.solver.region import every_node
from tests.helpers import G

DT = 0.01
#: tan(20.9 deg) = 0.381863 and tan(32.76 deg) = 0.643468: glass beads.
TAN1, TAN2 = np.tan(np.radians([20.9, 32.76]))


def inputs(speed, load, thickness, segments=None):
    """What the solver hands a basal law, for the given predicted arrays."""
    segments = every_node(speed.size) if segments is None else segments
    return LawInputs(segments, speed=speed, normal_load=load, normal_thickness=thickness)


def new_speeds(law, speed, load, thickness, dt=DT):
    """Speeds after one friction step: ``factor * |U*|`` at every node."""
    speed, load, thickness = np.broadcast_arrays(
        *(np.atleast_1d(np.asarray(a, dtype=float)) for a in (speed, load, thickness))
    )
    factor = np.full(speed.size, np.nan)
    law.friction_factor(inputs(speed.copy(), load.copy(), thickness.copy()), dt, factor)
    return factor * speed


def implicit_step(speed, load, friction, dt=DT):
    """The ``U`` in ``(0, speed]`` with ``U + dt load mu(U) = speed``, by bisection.

    ``friction(U)`` is the law's friction coefficient; the equation must have
    one root there.
    """
    low, high = 0.0, speed
    for _ in range(200):
        middle = 0.5 * (low + high)
        if middle + dt * load * friction(middle) < speed:
            low = middle
        else:
            high = middle
    return low


def degrees(mu):
    return np.degrees(np.arctan(mu))


def incline(slope):
    """Normal load and one step of gravity along an incline of ``slope`` degrees."""
    theta = np.radians(slope)
    return G * np.cos(theta), DT * G * np.sin(theta)


def test_laws_are_selectable_by_name():
    for name, cls in [("voellmy", Voellmy), ("pouliquen_forterre", PouliquenForterre),
                      ("mu_i", MuIFriction)]:  # fmt: skip
        assert BasalFriction.registry[name] is cls
        assert cls.name == name


def test_component_keywords_reach_the_laws_that_take_them():
    """By name, Voellmy takes the component's basal_friction_angle, voellmy_xi
    and gravity; PF and mu(I) have their own parameters and keep their defaults."""
    keywords = {"basal_friction_angle": 15.0, "internal_friction_angle": 30.0,
                "voellmy_xi": 800.0, "gravity": 9.8}  # fmt: skip
    voellmy = build("voellmy", BasalFriction, "basal_friction", **keywords)
    assert voellmy.parameters() == {
        "basal_friction_angle": 15.0, "voellmy_xi": 800.0, "gravity": 9.8
    }  # fmt: skip
    pf = build("pouliquen_forterre", BasalFriction, "basal_friction", **keywords)
    assert pf.parameters() == PouliquenForterre().parameters()
    assert pf.parameters()["zeta3"] is None
    mu_i = build("mu_i", BasalFriction, "basal_friction", **keywords)
    assert mu_i.parameters()["static_friction_angle"] == 20.9


# --- Voellmy -----------------------------------------------------------------


def test_voellmy_steady_speed_check_value():
    """Voellmy's steady speed: mu 0.2, xi 500, theta 30, h 2 m gives 18.0775 m/s."""
    law = Voellmy(basal_friction_angle=degrees(0.2), voellmy_xi=500.0)
    assert law.steady_speed(2.0, 30.0) == pytest.approx(18.0775, abs=5e-5)
    assert law.steady_speed(2.0, 10.0) == 0.0  # tan(10 deg) < 0.2: no flow


def test_voellmy_fast_node_loses_coulomb_and_implicit_drag():
    """20 m/s, h = 2 m, N = 9.81, dt = 0.1: U + 0.1 (1.962 + 9.81 U^2 / 1000) = 20."""
    law = Voellmy(basal_friction_angle=degrees(0.2), voellmy_xi=500.0)
    u = new_speeds(law, 20.0, 9.81, 2.0, dt=0.1)[0]
    roots = np.roots([0.1 * 9.81 / 1000.0, 1.0, 0.1 * 0.2 * 9.81 - 20.0])
    assert u == pytest.approx(roots[roots > 0][0], rel=1e-13)
    assert u == pytest.approx(19.433321, abs=1e-6)


def test_voellmy_node_below_static_friction_stops():
    law = Voellmy(basal_friction_angle=degrees(0.2), voellmy_xi=500.0)
    coulomb_loss = DT * 0.2 * 9.81
    u = new_speeds(law, [0.5 * coulomb_loss, coulomb_loss, 1.001 * coulomb_loss], 9.81, 2.0)
    assert u[0] == 0.0 and u[1] == 0.0
    assert 0.0 < u[2] < 0.001 * coulomb_loss


def test_voellmy_drag_is_stable_for_thin_fast_layers():
    """A 1 mm layer at 50 m/s: the explicit drag dt g u^2 / (xi h) = 245 m/s
    would reverse it; the implicit step only slows it."""
    law = Voellmy(basal_friction_angle=0.0, voellmy_xi=1000.0)
    u = new_speeds(law, 50.0, 9.81, 1e-3)[0]
    assert u + DT * 9.81 * u**2 / (1000.0 * 1e-3) == pytest.approx(50.0, rel=1e-12)
    assert 0.0 < u < 50.0


def test_voellmy_maps():
    law = Voellmy(basal_friction_angle=[10.0, 20.0, 20.0], voellmy_xi=[500.0, 500.0, 2000.0])
    u = new_speeds(law, np.full(3, 5.0), 9.81, 1.0)
    for i, (angle, xi) in enumerate([(10.0, 500.0), (20.0, 500.0), (20.0, 2000.0)]):
        single = Voellmy(basal_friction_angle=angle, voellmy_xi=xi)
        assert u[i] == new_speeds(single, 5.0, 9.81, 1.0)[0]
    assert u[0] > u[1] and u[2] > u[1]
    assert law.parameters()["voellmy_xi"].tolist() == [500.0, 500.0, 2000.0]


@pytest.mark.parametrize(
    "keywords, message",
    [
        ({"voellmy_xi": 0.0}, "voellmy_xi"),
        ({"voellmy_xi": [500.0, -1.0]}, "voellmy_xi"),
        ({"basal_friction_angle": 90.0}, "basal_friction_angle"),
        ({"gravity": float("nan")}, "gravity"),
    ],
)
def test_voellmy_rejects_bad_parameters(keywords, message):
    with pytest.raises(ValueError, match=message):
        Voellmy(**keywords)


# --- Pouliquen-Forterre ------------------------------------------------------


def pf_friction(h, load, *, tan1=TAN1, tan2=TAN2, beta=0.136, length=0.825e-3):
    """The dynamic branch as the spec writes it, ``mu(Fr)``, for ``Fr >= beta``."""

    def friction(u):
        froude = u / np.sqrt(load * h)
        return tan1 + (tan2 - tan1) / (1.0 + beta * h / (length * froude)) if u > 0 else tan1

    return friction


@pytest.mark.parametrize(
    "slope, h_stop", [(22, 8.913e-3), (24, 2.581e-3), (26, 1.214e-3), (28, 0.615e-3),
                      (30, 0.279e-3)],
)  # fmt: skip
def test_pouliquen_stopping_thickness_check_values(slope, h_stop):
    assert PouliquenForterre().stopping_thickness(slope) == pytest.approx(h_stop, abs=5e-7)


def test_pouliquen_flow_rule_check_value():
    """theta = 29, h = 3.19914 mm: Fr = 1.0200 and u = 0.16899 m/s (GE2014 file)."""
    law = PouliquenForterre()
    h = 3.19914e-3
    u = law.steady_speed(h, 29.0)
    assert u == pytest.approx(0.16899, abs=5e-6)
    assert u / np.sqrt(G * np.cos(np.radians(29.0)) * h) == pytest.approx(1.0200, abs=5e-5)
    assert law.stopping_thickness(20.0) == np.inf and law.stopping_thickness(33.0) == 0.0
    assert law.steady_speed(0.4e-3, 29.0) == 0.0  # below h_stop = 0.4265 mm


def test_pouliquen_fast_node_follows_the_dynamic_branch():
    """1 m/s, h = 3 mm, N = 8.58, dt = 0.01 (Fr = 5.9): the step removes
    dt N mu(Fr) with mu evaluated at the new speed."""
    load, h = incline(29.0)[0], 3e-3
    u = new_speeds(PouliquenForterre(), 1.0, load, h)[0]
    expected = implicit_step(1.0, load, pf_friction(h, load))
    assert u == pytest.approx(expected, rel=1e-12)
    assert u == pytest.approx(0.946526, abs=1e-6)


def test_pouliquen_layer_thinner_than_h_stop_stops_at_once():
    """At rest on 29 degrees (h_stop = 0.4265 mm): gravity's push is below
    mu_stop(0.3 mm) = 0.5737 > tan(29) and the node stays at rest; a 0.5 mm
    layer (mu_stop = 0.5447) moves off at g (sin - mu_stop cos) dt."""
    load, push = incline(29.0)
    u = new_speeds(PouliquenForterre(), push, load, [0.3e-3, 0.5e-3])
    assert u[0] == 0.0
    mu_stop = TAN1 + (TAN2 - TAN1) / (1.0 + 0.5 / 0.825)
    assert u[1] == pytest.approx(push - DT * load * mu_stop, rel=1e-12)


def test_pouliquen_start_angle_holds_a_layer_that_would_creep():
    """zeta3 = 23: a 5 mm layer at rest on 23 degrees stays (mu_start =
    0.4251 > tan 23 = 0.4245); without a start law (mu_stop = 0.4189) it moves."""
    load, push = incline(23.0)
    assert new_speeds(PouliquenForterre(zeta3=23.0), push, load, 5e-3)[0] == 0.0
    assert new_speeds(PouliquenForterre(), push, load, 5e-3)[0] > 0.0


@pytest.mark.parametrize("zeta3", [23.0, 25.0])
def test_pouliquen_slow_branch_is_implicit(zeta3):
    """Fr < beta with gamma = 0.5: mu = mu_start + (mu_stop - mu_start) (Fr/beta)^0.5,
    for h = 2 mm rising from mu_start = 0.4476 (zeta3 = 23) or falling from
    0.4895 (zeta3 = 25, hysteretic) to mu_stop = 0.4583."""
    h, load, gamma = 2e-3, G, 0.5
    law = PouliquenForterre(zeta3=zeta3, gamma=gamma)
    mu_stop = TAN1 + (TAN2 - TAN1) / (1.0 + h / 0.825e-3)
    mu_start = np.tan(np.radians(zeta3)) + (TAN2 - TAN1) * np.exp(-h / 0.825e-3)
    assert (mu_stop, mu_start) == pytest.approx(
        (0.4583, 0.4476 if zeta3 == 23.0 else 0.4895), abs=1e-4
    )
    slow_limit = 0.136 * np.sqrt(load * h)

    def friction(u):
        return mu_start + (mu_stop - mu_start) * (u / slow_limit) ** gamma

    speed = 0.5 * slow_limit + DT * load * mu_start
    u = new_speeds(law, speed, load, h)[0]
    assert 0.0 < u < slow_limit
    assert u == pytest.approx(implicit_step(speed, load, friction), rel=1e-12)


def test_pouliquen_maps():
    law = PouliquenForterre(zeta1=[20.9, 21.5], characteristic_length=[0.825e-3, 2e-3])
    u = new_speeds(law, np.full(2, 0.5), G, 2e-3)
    first = new_speeds(PouliquenForterre(), 0.5, G, 2e-3)[0]
    second = new_speeds(PouliquenForterre(zeta1=21.5, characteristic_length=2e-3), 0.5, G, 2e-3)
    assert u.tolist() == [first, second[0]]
    # 2 mm (0.643468 - tan 26) / (tan 26 - tan 21.5) = 3.3198 mm
    np.testing.assert_allclose(law.stopping_thickness(26.0), [1.2136e-3, 3.3198e-3], rtol=1e-4)
    with pytest.raises(ValueError, match="zeta1 has 2 values for 3 nodes"):
        new_speeds(law, np.ones(3), G, 2e-3)


@pytest.mark.parametrize(
    "keywords, message",
    [
        ({"zeta1": 33.0}, "zeta1 must be < zeta2"),
        ({"zeta1": [20.0, 35.0]}, "zeta1 must be < zeta2"),
        ({"zeta3": 20.0}, "zeta1 must be <= zeta3"),
        ({"beta": 0.0}, "beta"),
        ({"characteristic_length": -1e-3}, "characteristic_length"),
        ({"gamma": 0.0}, "gamma"),
        ({"zeta2": 95.0}, "zeta2"),
    ],
)
def test_pouliquen_rejects_bad_parameters(keywords, message):
    with pytest.raises(ValueError, match=message):
        PouliquenForterre(**keywords)


# --- mu(I) -------------------------------------------------------------------


def mu_i_friction(h, load, *, mu_s=TAN1, mu_2=TAN2, i_0=0.279, d=0.5e-3, phi=0.6):
    """mu(I) as the spec writes it, with the Bagnold shear rate 5 |u| / (2 h)."""

    def friction(u):
        inertial = 2.5 * u / h * d / np.sqrt(phi * load * h)
        return mu_s + (mu_2 - mu_s) / (i_0 / inertial + 1.0) if u > 0 else mu_s

    return friction


@pytest.mark.parametrize(
    "slope, inertial, speed", [(22, 0.02582, 0.01706), (25, 0.13299, 0.08688),
                               (28, 0.37408, 0.24121)],
)  # fmt: skip
def test_mu_i_steady_check_values(slope, inertial, speed):
    """The mu(I) steady flow of Jop's glass beads, phi_s = 0.6, h = 5 mm."""
    law = MuIFriction()
    assert law.steady_inertial_number(slope) == pytest.approx(inertial, abs=5e-6)
    assert law.steady_speed(5e-3, slope) == pytest.approx(speed, abs=5e-6)


def test_mu_i_no_steady_flow_outside_the_friction_range():
    law = MuIFriction()
    assert law.steady_speed(5e-3, 20.0) == 0.0
    assert law.steady_speed(5e-3, 33.0) == np.inf


def test_mu_i_fast_node_loses_exactly_the_implicit_friction():
    """0.5 m/s, h = 5 mm, N = 9.81, dt = 0.01: U + dt N mu(I(U)) = 0.5."""
    h = 5e-3
    u = new_speeds(MuIFriction(), 0.5, G, h)[0]
    assert u == pytest.approx(implicit_step(0.5, G, mu_i_friction(h, G)), rel=1e-12)
    assert u == pytest.approx(0.444600, abs=1e-6)


def test_mu_i_node_below_static_friction_stops():
    """At rest on 20 degrees (tan 20 = 0.364 < mu_s = 0.3819) the node stays."""
    load, push = incline(20.0)
    assert new_speeds(MuIFriction(), push, load, 5e-3)[0] == 0.0
    load, push = incline(21.5)  # above mu_s: moves off, a little
    u = new_speeds(MuIFriction(), push, load, 5e-3)[0]
    assert 0.0 < u < push - DT * load * np.tan(np.radians(20.9))


def test_mu_i_regularised_for_vanishing_thickness_and_speed():
    """mu -> mu_2 as h -> 0 and mu -> mu_s as |u| -> 0, without NaN."""
    mu_s, mu_2 = TAN1, TAN2
    law = MuIFriction()
    thin = new_speeds(law, 1.0, G, [1e-14, 0.0])
    assert thin[0] == pytest.approx(1.0 - DT * G * mu_2, rel=1e-9)
    assert thin[1] == 0.0  # no thickness, nothing to move
    slow = new_speeds(law, DT * G * mu_s * (1.0 + 1e-9), G, 5e-3)[0]
    assert 0.0 < slow <= 1e-9 * DT * G * mu_s
    assert new_speeds(law, 1.0, 0.0, 5e-3)[0] == 1.0  # no normal load, no friction


def test_mu_i_maps():
    law = MuIFriction(grain_diameter=[0.5e-3, 2e-3])
    u = new_speeds(law, np.full(2, 0.5), G, 5e-3)
    coarse = new_speeds(MuIFriction(grain_diameter=2e-3), 0.5, G, 5e-3)[0]
    assert u.tolist() == [new_speeds(MuIFriction(), 0.5, G, 5e-3)[0], coarse]
    assert u[1] < u[0]  # coarser grains, larger I, more friction
    np.testing.assert_allclose(law.steady_speed(5e-3, 25.0), [0.08688, 0.02172], atol=5e-6)


@pytest.mark.parametrize(
    "keywords, message",
    [
        ({"limiting_friction_angle": 20.0}, "static_friction_angle must be <"),
        ({"solid_fraction": 1.2}, "solid_fraction"),
        ({"solid_fraction": 0.0}, "solid_fraction"),
        ({"grain_diameter": 0.0}, "grain_diameter"),
        ({"inertial_number_scale": -0.279}, "inertial_number_scale"),
    ],
)
def test_mu_i_rejects_bad_parameters(keywords, message):
    with pytest.raises(ValueError, match=message):
        MuIFriction(**keywords)


# --- every law ---------------------------------------------------------------

LAWS = {
    "coulomb": Coulomb(basal_friction_angle=25.0),
    "voellmy": Voellmy(basal_friction_angle=degrees(0.2), voellmy_xi=500.0),
    "pouliquen_forterre": PouliquenForterre(zeta3=22.0, gamma=0.3),
    "mu_i": MuIFriction(),
}


@pytest.mark.parametrize("name", LAWS)
def test_factor_in_unit_interval_and_never_reverses(name):
    rng = np.random.default_rng(7)
    n = 4000
    speed = 10.0 ** rng.uniform(-6.0, 1.5, n)
    speed[:10] = 0.0
    load = rng.uniform(0.0, 12.0, n)
    thickness = 10.0 ** rng.uniform(-9.0, 0.5, n)
    factor = np.full(n, np.nan)
    LAWS[name].friction_factor(inputs(speed, load, thickness), 0.05, factor)
    assert np.all((factor >= 0.0) & (factor <= 1.0))
    assert np.all(factor[:10] == 0.0)


@pytest.mark.parametrize("name", LAWS)
def test_only_the_segments_are_written_and_float32_works(name):
    n = 12
    factor = np.full(n, -1.0, dtype=np.float32)
    speed = np.full(n, 0.5, dtype=np.float32)
    load = np.full(n, 9.0, dtype=np.float32)
    thickness = np.full(n, 0.01, dtype=np.float32)
    segments = np.array([[2, 5], [8, 10]])
    LAWS[name].friction_factor(inputs(speed, load, thickness, segments), 0.01, factor)
    inside = np.zeros(n, dtype=bool)
    inside[2:5] = inside[8:10] = True
    assert np.all(factor[~inside] == -1.0)
    assert np.all((factor[inside] > 0.0) & (factor[inside] < 1.0))
    reference = new_speeds(LAWS[name], 0.5, 9.0, 0.01)[0] / 0.5
    np.testing.assert_allclose(factor[inside], reference, rtol=1e-6)


@pytest.mark.parametrize(
    "law, h, slope",
    [
        (Voellmy(basal_friction_angle=degrees(0.2), voellmy_xi=500.0), 2.0, 30.0),
        (PouliquenForterre(), 3.19914e-3, 29.0),
        (MuIFriction(), 5e-3, 25.0),
    ],
)
def test_steady_flow_is_a_fixed_point_of_the_step(law, h, slope):
    """Gravity's push dt g sin(theta) on the steady speed is removed exactly,
    so the scheme's steady flow is the law's whatever the step."""
    load, push = incline(slope)
    steady = law.steady_speed(h, slope)
    assert new_speeds(law, steady + push, load, h)[0] == pytest.approx(steady, rel=1e-12)
