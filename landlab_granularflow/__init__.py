"""Depth-averaged granular avalanches, landslides and debris flows for Landlab."""

# First: installs the cache key of the kernels before any is compiled or loaded.
from . import _kernel_cache  # noqa: F401
from .component import ShallowGranularFlow
from .io import Recorder
from .io import dataset_to_grid
from .io import georeference_of
from .io import read_dem
from .io import read_run
from .options import NumericalOptions
from .release import release_from_landslide_probability
from .release import release_from_mask
from .release import release_from_polygon
from .release import release_from_raster
from .rheology import BasalFriction
from .rheology import Coulomb
from .rheology import EarthPressure
from .rheology import Entrainment
from .rheology import Hungr
from .rheology import Hydraulic
from .rheology import McDougallHungr
from .rheology import MuI
from .rheology import MuIFriction
from .rheology import PouliquenForterre
from .rheology import SavageHutter
from .rheology import ShearStressEntrainment
from .rheology import Voellmy
from .solver import NumericalInstabilityError
from .solver_link import FieldEditError
from .version import __version__  # noqa: F401  (the package's version)

__all__ = [
    "BasalFriction",
    "Coulomb",
    "EarthPressure",
    "Entrainment",
    "FieldEditError",
    "Hungr",
    "Hydraulic",
    "McDougallHungr",
    "MuI",
    "MuIFriction",
    "NumericalInstabilityError",
    "NumericalOptions",
    "PouliquenForterre",
    "Recorder",
    "SavageHutter",
    "ShallowGranularFlow",
    "ShearStressEntrainment",
    "Voellmy",
    "dataset_to_grid",
    "georeference_of",
    "read_dem",
    "read_run",
    "release_from_landslide_probability",
    "release_from_mask",
    "release_from_polygon",
    "release_from_raster",
]
