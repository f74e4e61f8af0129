"""The finite-volume solver; it knows nothing of Landlab."""

from ._kernels import ACTIVE
from ._kernels import LOOPED
from ._kernels import OPEN
from ._kernels import WALL
from .peaks import HazardPeaks
from .scheme import FiniteVolumeSolver
from .scheme import NumericalInstabilityError

__all__ = [
    "ACTIVE",
    "LOOPED",
    "OPEN",
    "WALL",
    "FiniteVolumeSolver",
    "HazardPeaks",
    "NumericalInstabilityError",
]
