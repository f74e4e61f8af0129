"""Declared parameters: the one list of a law's parameters and what is derived from it."""

import inspect
import re

import numpy as np
import pytest
from landlab import RasterModelGrid

from landlab_granularflow import ShallowGranularFlow
from landlab_granularflow.rheology import LAWS
from landlab_granularflow.rheology import EarthPressure
from landlab_granularflow.rheology import build_laws
from landlab_granularflow.rheology import declarations

REGISTERED = [
    pytest.param(what, name, cls, id=f"{what}={name}")
    for what, base in LAWS.items()
    for name, cls in base.registry.items()
]


def documented_parameters(cls):
    """Names in the ``Parameters`` section of a class docstring (numpydoc)."""
    doc = inspect.cleandoc(cls.__doc__ or "")
    section = re.search(r"^Parameters\n-+\n(.*?)(?=^\w[\w ]*\n-+\n|\Z)", doc, re.M | re.S)
    return [] if section is None else re.findall(r"^(\w+) :", section.group(1), re.M)


def same(a, b):
    return np.array_equal(a, b) if isinstance(a, np.ndarray) else a == b and type(a) is type(b)


def flat_grid():
    grid = RasterModelGrid((4, 5))
    grid.add_zeros("topographic__elevation", at="node")
    grid.add_zeros("granular_flow__depth", at="node")
    return grid


@pytest.mark.parametrize("what, name, cls", REGISTERED)
def test_the_docstring_documents_the_declared_parameters(what, name, cls):
    assert documented_parameters(cls) == list(cls.parameter_names())


@pytest.mark.parametrize("what, name, cls", REGISTERED)
def test_the_signature_is_the_declaration(what, name, cls):
    signature = inspect.signature(cls).parameters
    assert list(signature) == list(cls.parameter_names())
    for parameter in cls.declared_parameters:
        assert signature[parameter.name].kind is inspect.Parameter.KEYWORD_ONLY
        assert signature[parameter.name].default == parameter.default


def test_a_constructor_of_its_own_keeps_its_signature():
    class ConstantK(EarthPressure):
        def __init__(self, k):
            self.k = k

    assert list(inspect.signature(ConstantK).parameters) == ["k"]
    assert ConstantK(1.0).parameters() == {}


@pytest.mark.parametrize("what, name, cls", REGISTERED)
def test_parameters_give_the_same_law_again(what, name, cls):
    law = cls()
    again = cls(**law.parameters())
    assert law.parameters().keys() == again.parameters().keys()
    assert all(same(v, again.parameters()[k]) for k, v in law.parameters().items())


@pytest.mark.parametrize("what, name, cls", REGISTERED)
def test_an_unknown_keyword_is_named(what, name, cls):
    with pytest.raises(ValueError, match=r"^colour: not a parameter of " + cls.__name__):
        cls(colour="red")


def test_a_map_comes_back_as_a_map():
    from landlab_granularflow.rheology import SavageHutter

    law = SavageHutter(basal_friction_angle=[10.0, 20.0])
    angles = law.parameters()["basal_friction_angle"]
    assert angles.tolist() == [10.0, 20.0]
    angles[0] = 30.0  # a copy: the law is unchanged
    assert law.parameters()["basal_friction_angle"].tolist() == [10.0, 20.0]


def test_laws_that_declare_one_name_mean_one_quantity():
    declared = {}
    for base in LAWS.values():
        for cls in base.registry.values():
            for parameter in cls.declared_parameters:
                declared.setdefault(parameter.name, set()).add(parameter.units)
    assert {name: units for name, units in declared.items() if len(units) > 1} == {}
    assert declared.keys() == declarations().keys()


def test_a_keyword_reaches_every_selected_law_that_declares_it():
    closure, law = build_laws("mu_i", "mu_i", {"grain_diameter": 2e-3})
    assert closure.parameters()["grain_diameter"] == law.parameters()["grain_diameter"] == 2e-3


@pytest.mark.parametrize(
    "keywords, message",
    [
        ({"rheology": "hydraulic", "basal_friction": "pouliquen_forterre",
          "basal_friction_angle": 30}, "basal_friction_angle: not a parameter of rheology"),
        ({"basal_fricton_angle": 30}, "basal_fricton_angle: unknown keyword"),
        ({"rheology": "bingham", "zeta1": 20.0}, "unknown rheology 'bingham'"),
    ],
)  # fmt: skip
def test_a_keyword_no_selected_law_takes_is_named(keywords, message):
    with pytest.raises(ValueError, match=f"^{message}"):
        ShallowGranularFlow(flat_grid(), **keywords)


@pytest.mark.parametrize("rheology", sorted(EarthPressure.registry))
@pytest.mark.parametrize("basal_friction", sorted(LAWS["basal_friction"].registry))
def test_no_parameter_name_repeats_a_word(rheology, basal_friction):
    flow = ShallowGranularFlow(flat_grid(), rheology=rheology, basal_friction=basal_friction)
    for name in flow.parameters:
        words = name.split("_")
        assert len(words) == len(set(words)), name
    assert flow.parameter_units.keys() <= flow.parameters.keys()
