"""The finite-volume solver; it knows nothing of Landlab.

``kernels`` is public for the constants it defines (node kinds, the rows of
the terrain table that :mod:`landlab_granularflow.terrain` fills); its
functions are the solver's own.
"""

from . import _kernels as kernels
from ._kernels import ACTIVE
from ._kernels import LOOPED
from ._kernels import OPEN
from ._kernels import WALL
from .instability import NumericalInstabilityError
from .law_inputs import LawInputs
from .peaks import HazardPeaks
from .scheme import FiniteVolumeSolver

__all__ = [
    "ACTIVE",
    "LOOPED",
    "OPEN",
    "WALL",
    "FiniteVolumeSolver",
    "HazardPeaks",
    "LawInputs",
    "NumericalInstabilityError",
    "kernels",
]
