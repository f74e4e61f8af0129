"""The seed paper's constitutive model: earth pressure from the mu(I) law."""

from .earth_pressure import EarthPressure


class MuI(EarthPressure, name="mu_i"):
    """Earth-pressure coefficients from Jop et al.'s mu(I) law (spec section 4.4)."""

    def __init__(self):
        raise NotImplementedError("being written")
