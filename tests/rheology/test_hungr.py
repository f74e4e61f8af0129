"""Hungr's strain-dependent K moves between K_a and K_p over fixed strains."""

import numpy as np
import pytest

from landlab_granularflow.rheology import Hungr
from landlab_granularflow.rheology import LawInputs
from landlab_granularflow.rheology import savage_hutter_coefficients
from landlab_granularflow.solver.region import every_node


def strain(law, k, compression, steps, total_strain):
    """Apply ``total_strain`` of compression (< 0: extension) along x in ``steps`` steps."""
    gradients = np.zeros((4, 1))
    gradients[0] = -np.sign(compression)  # du/dx < 0 compresses
    kx, ky = np.full(1, k), np.full(1, k)
    for _ in range(steps):
        law.evolve(LawInputs(every_node(1), gradients=gradients), abs(total_strain) / steps, kx, ky)
    return float(kx[0]), float(ky[0])


@pytest.fixture
def law():
    return Hungr(internal_friction_angle=35.0, basal_friction_angle=25.0)


def test_limits_are_the_savage_hutter_coefficients(law):
    k = savage_hutter_coefficients(35.0, 25.0)
    assert law.active_coefficient == pytest.approx(float(k["kx_active"]), rel=1e-14)
    assert law.passive_coefficient == pytest.approx(float(k["kx_passive"]), rel=1e-14)
    assert law.active_coefficient == pytest.approx(0.70524, abs=1e-5)


def test_five_percent_compression_goes_from_active_to_passive(law):
    k_a, k_p = law.active_coefficient, law.passive_coefficient
    kx, ky = strain(law, k_a, +1, 10, 0.05)
    assert kx == pytest.approx(k_p, rel=1e-12)
    assert ky == k_a  # no strain along y
    kx, _ = strain(law, k_a, +1, 10, 0.049)
    assert kx == pytest.approx(k_a + 0.98 * (k_p - k_a), rel=1e-12)


def test_two_and_a_half_percent_extension_goes_from_passive_to_active(law):
    k_a, k_p = law.active_coefficient, law.passive_coefficient
    kx, _ = strain(law, k_p, -1, 5, 0.025)
    assert kx == pytest.approx(k_a, rel=1e-12)
    kx, _ = strain(law, k_p, -1, 5, 0.0125)
    assert kx == pytest.approx(0.5 * (k_a + k_p), rel=1e-12)


def test_k_is_always_clipped(law):
    assert strain(law, 1.0, +1, 3, 0.5)[0] == law.passive_coefficient
    assert strain(law, 1.0, -1, 3, 0.5)[0] == law.active_coefficient


def test_friction_map_gives_maps_of_the_limits():
    law = Hungr(internal_friction_angle=35.0, basal_friction_angle=[0.0, 25.0])
    s = np.sin(np.radians(35.0))
    np.testing.assert_allclose(law.active_coefficient, [(1 - s) / (1 + s), 0.70524], atol=1e-5)


def test_bad_parameters():
    with pytest.raises(ValueError, match="must not exceed internal_friction_angle"):
        Hungr(internal_friction_angle=20.0, basal_friction_angle=25.0)
    with pytest.raises(ValueError, match="loading_strain"):
        Hungr(loading_strain=0.0)
