"""Depth-averaged granular avalanches, landslides and debris flows for Landlab."""

from importlib.metadata import PackageNotFoundError
from importlib.metadata import version

from .component import ShallowGranularFlow
from .io import Recorder
from .io import dataset_to_grid
from .io import georeference_of
from .io import read_dem
from .io import read_run
from .release import release_from_landslide_probability
from .release import release_from_mask
from .release import release_from_polygon
from .release import release_from_raster
from .rheology import BasalFriction
from .rheology import Coulomb
from .rheology import EarthPressure
from .rheology import Hungr
from .rheology import Hydraulic
from .rheology import MuI
from .rheology import MuIFriction
from .rheology import PouliquenForterre
from .rheology import SavageHutter
from .rheology import Voellmy
from .solver import NumericalInstabilityError

try:
    __version__ = version("landlab-granularflow")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0+unknown"

__all__ = [
    "BasalFriction",
    "Coulomb",
    "EarthPressure",
    "Hungr",
    "Hydraulic",
    "MuI",
    "MuIFriction",
    "NumericalInstabilityError",
    "PouliquenForterre",
    "Recorder",
    "SavageHutter",
    "ShallowGranularFlow",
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
