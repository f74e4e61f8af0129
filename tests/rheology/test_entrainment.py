"""Entrainment laws: registry, declared parameters, maps, worked numbers, selection by name."""

import inspect

import numpy as np
import pytest

from landlab_granularflow.rheology import Entrainment
from landlab_granularflow.rheology import McDougallHungr
from landlab_granularflow.rheology import ShearStressEntrainment
from landlab_granularflow.rheology import declarations
from landlab_granularflow.rheology.entrainment import build_entrainment
from tests.rheology.test_parameters import documented_parameters
from tests.rheology.test_parameters import same

LAWS = sorted(Entrainment.registry.items())


def test_the_registry_holds_the_laws_by_name():
    assert Entrainment.registry == {"hungr": McDougallHungr, "shear_stress": ShearStressEntrainment}


@pytest.mark.parametrize("name, cls", LAWS)
def test_declarations_give_docstring_signature_and_the_same_law_again(name, cls):
    assert documented_parameters(cls) == list(cls.parameter_names())
    signature = inspect.signature(cls).parameters
    assert list(signature) == list(cls.parameter_names())
    law = cls()
    again = cls(**law.parameters())
    assert all(same(v, again.parameters()[k]) for k, v in law.parameters().items())
    with pytest.raises(ValueError, match=r"^colour: not a parameter of " + cls.__name__):
        cls(colour="red")
    # No name of another law's parameter with other units.
    others = declarations()
    for parameter in cls.declared_parameters:
        assert parameter.name not in others or others[parameter.name].units == parameter.units


def test_hungr_worked_numbers():
    # E_s H |u|: 0.01 1/m x 2 m x 3 m/s; the map gives each node its own rate.
    law = McDougallHungr(growth_rate=0.01)
    thickness, speed, cosine = np.array([2.0, 1.0]), np.array([3.0, 0.5]), np.array([0.8, 1.0])
    rate = law.erosion_rate(thickness, speed, cosine, None, 2000.0, np.array([0, 1]))
    np.testing.assert_allclose(rate, [0.06, 0.005], rtol=1e-15)
    mapped = McDougallHungr(growth_rate=[0.0, 0.01, 0.03])
    rate = mapped.erosion_rate(thickness, speed, cosine, None, 2000.0, np.array([2, 0]))
    np.testing.assert_allclose(rate, [0.18, 0.0], rtol=1e-15)


def test_shear_stress_worked_numbers():
    # (tau_b - tau_c) |u| / (e_b rho_bed c): (5000 - 1000) Pa x 4 m/s / (2000 J/kg x 1600 kg/m3
    # x 0.8) = 6.25e-3 m/s vertically; none where tau_b <= tau_c.
    law = ShearStressEntrainment(critical_shear_stress=1000.0, erosion_energy=2000.0)
    stress = np.array([5000.0, 1000.0, 300.0])
    rate = law.erosion_rate(None, np.full(3, 4.0), np.array([0.8, 1.0, 1.0]), stress, 1600.0,
                            np.arange(3))  # fmt: skip
    np.testing.assert_allclose(rate, [6.25e-3, 0.0, 0.0], rtol=1e-15)
    assert law.needs_shear_stress and not McDougallHungr.needs_shear_stress
    mapped = ShearStressEntrainment(critical_shear_stress=[1000.0, 0.0], erosion_energy=2000.0)
    rate = mapped.erosion_rate(None, np.full(2, 4.0), np.ones(2), np.full(2, 1000.0), 1600.0,
                               np.arange(2))  # fmt: skip
    np.testing.assert_allclose(rate, [0.0, 1000.0 * 4.0 / (2000.0 * 1600.0)], rtol=1e-15)


def test_a_map_gives_the_scalar_result_at_each_node():
    thickness, speed = np.array([1.5, 0.2, 3.0]), np.array([2.0, 7.0, 0.1])
    nodes = np.array([4, 0, 2])
    scalar = McDougallHungr(growth_rate=0.02).erosion_rate(
        thickness, speed, np.ones(3), None, 2000.0, nodes
    )
    mapped = McDougallHungr(growth_rate=np.full(5, 0.02)).erosion_rate(
        thickness, speed, np.ones(3), None, 2000.0, nodes
    )
    np.testing.assert_array_equal(mapped, scalar)


def test_selection_by_name_takes_the_declared_keywords():
    law, rest = build_entrainment(
        "shear_stress",
        {"erosion_energy": 300.0, "bed_density": None, "basal_friction_angle": 20.0},
    )
    assert isinstance(law, ShearStressEntrainment)
    assert law.parameters() == {
        "critical_shear_stress": 1000.0, "erosion_energy": 300.0, "bed_density": None,
    }  # fmt: skip
    assert rest == {"basal_friction_angle": 20.0}
    ready = McDougallHungr(growth_rate=0.03)
    assert build_entrainment(ready, {"voellmy_xi": 400.0}) == (ready, {"voellmy_xi": 400.0})
    assert build_entrainment(None, {}) == (None, {})
    with pytest.raises(ValueError, match="erosion_energy: not a parameter of entrainment 'hungr'"):
        build_entrainment("hungr", {"erosion_energy": 300.0})
    # A misspelt name is no entrainment parameter: the other laws refuse it.
    assert build_entrainment("hungr", {"growth_rat": 0.01})[1] == {"growth_rat": 0.01}
