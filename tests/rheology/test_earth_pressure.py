"""Earth-pressure closures against tabulated values."""

import numpy as np
import pytest

from landlab_granularflow import Hydraulic
from landlab_granularflow import SavageHutter
from landlab_granularflow.rheology import LawInputs
from landlab_granularflow.rheology import savage_hutter_coefficients
from landlab_granularflow.solver.region import every_node

# phi, delta, K_x act, K_x pas, then K_y act and pas of K_x act, and of K_x pas
TABLE = [
    (30, 0, 0.3333, 3.0000, 0.3333, 1.0000, 1.0000, 3.0000),
    (30, 20, 0.6317, 2.7017, 0.4079, 1.2237, 0.9254, 2.7763),
    (35, 25, 0.7052, 3.2559, 0.3636, 1.3417, 0.9074, 3.3485),
    (40, 30, 0.8185, 3.9979, 0.3248, 1.4937, 0.8927, 4.1052),
    (25, 25, 1.4349, 1.4349, 0.7029, 1.7320, 0.7029, 1.7320),
]
KEYS = [
    "kx_active",
    "kx_passive",
    "ky_active_of_kx_active",
    "ky_passive_of_kx_active",
    "ky_active_of_kx_passive",
    "ky_passive_of_kx_passive",
]


@pytest.mark.parametrize("row", TABLE)
def test_savage_hutter_table(row):
    phi, delta, *expected = row
    k = savage_hutter_coefficients(phi, delta)
    for key, value in zip(KEYS, expected, strict=True):
        assert float(k[key]) == pytest.approx(value, abs=1e-4), key


@pytest.mark.parametrize("phi", [20.0, 30.0, 45.0])
def test_rankine_limit(phi):
    s = np.sin(np.radians(phi))
    k = savage_hutter_coefficients(phi, 0.0)
    assert float(k["kx_active"]) == pytest.approx((1 - s) / (1 + s), rel=1e-12)
    assert float(k["kx_passive"]) == pytest.approx((1 + s) / (1 - s), rel=1e-12)


def gradients(dudx=0.0, dvdy=0.0):
    g = np.zeros((4, 1))
    g[0], g[3] = dudx, dvdy
    return g


def evaluate(closure, g):
    kx, ky = np.empty(1), np.empty(1)
    closure.coefficients(LawInputs(every_node(1), gradients=g), kx, ky)
    return float(kx[0]), float(ky[0])


def test_divergence_switch_uses_one_k():
    sh = SavageHutter(internal_friction_angle=35.0, basal_friction_angle=25.0)
    assert evaluate(sh, gradients(1.0, -0.2)) == pytest.approx((0.70524, 0.70524), abs=1e-4)
    assert evaluate(sh, gradients(-1.0, 0.2)) == pytest.approx((3.2559, 3.2559), abs=1e-4)
    # at rest: K_rest, by default the mean of the active and passive K_x
    assert evaluate(sh, gradients()) == pytest.approx((1.98058, 1.98058), abs=1e-4)
    rest_one = SavageHutter(internal_friction_angle=35.0, basal_friction_angle=25.0,
                            rest_coefficient=1.0)
    assert evaluate(rest_one, gradients()) == (1.0, 1.0)


def test_componentwise_switch_four_branches():
    sh = SavageHutter(internal_friction_angle=35.0, basal_friction_angle=25.0,
                      switch="componentwise")
    assert evaluate(sh, gradients(1.0, 1.0)) == pytest.approx((0.7052, 0.3636), abs=1e-4)
    assert evaluate(sh, gradients(1.0, -1.0)) == pytest.approx((0.7052, 1.3417), abs=1e-4)
    assert evaluate(sh, gradients(-1.0, 1.0)) == pytest.approx((3.2559, 0.9074), abs=1e-4)
    assert evaluate(sh, gradients(-1.0, -1.0)) == pytest.approx((3.2559, 3.3485), abs=1e-4)


def test_regularised_switch_is_continuous():
    sh = SavageHutter(internal_friction_angle=35.0, basal_friction_angle=25.0,
                      strain_rate_scale=0.1)
    rates = np.linspace(-1.0, 1.0, 201)
    values = np.array([evaluate(sh, gradients(r))[0] for r in rates])
    assert np.all(np.diff(values) <= 0.0)  # K falls monotonically from passive to active
    # steepest at rest: (K_pas - K_rest) / scale * step = 1.275 / 0.1 * 0.01
    assert np.max(np.abs(np.diff(values))) < 0.128
    assert values[100] == pytest.approx(1.98058, abs=1e-4)
    # tanh(1) of the way from K_rest to K_act at one strain-rate scale
    assert evaluate(sh, gradients(0.1))[0] == pytest.approx(
        1.98058 - np.tanh(1.0) * (1.98058 - 0.70524), abs=1e-4
    )


def test_delta_above_phi_is_an_error():
    with pytest.raises(ValueError, match="must not exceed internal_friction_angle"):
        SavageHutter(internal_friction_angle=30.0, basal_friction_angle=31.0)


def test_friction_map_gives_a_map_of_k():
    sh = SavageHutter(internal_friction_angle=35.0, basal_friction_angle=[0.0, 25.0])
    g = np.zeros((4, 2))
    g[0] = 1.0
    kx, ky = np.empty(2), np.empty(2)
    sh.coefficients(LawInputs(every_node(2), gradients=g), kx, ky)
    s = np.sin(np.radians(35.0))
    np.testing.assert_allclose(kx, [(1 - s) / (1 + s), 0.70524], atol=1e-5)


def test_hydraulic():
    assert evaluate(Hydraulic(), gradients(5.0)) == (1.0, 1.0)
