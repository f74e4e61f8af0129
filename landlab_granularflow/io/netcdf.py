"""Record a ``ShallowGranularFlow`` run as an xarray Dataset and a CF-1.8 NetCDF file.

The names of the run's NetCDF output, gathered from the modules that do
each job:

* :mod:`~landlab_granularflow.io.schema`: the layout of a dataset (variable
  names, attributes, coordinates, parameters and their units, CRS) and
  :func:`run_parameters`, which reads the parameters back;
* :mod:`~landlab_granularflow.io.files`: :func:`write_run` (compressed,
  atomic), :func:`read_run`, :func:`dataset_to_grid` and
  :func:`frame_index`;
* :mod:`~landlab_granularflow.io.recorder`: the :class:`Recorder`, which
  samples the frames of a run, streams them to a file that survives a kill
  ("Interrupt-safe output" there) and resumes it.

The component is stepped by :func:`landlab_granularflow.driver.advance`.
"""

from .files import dataset_to_grid
from .files import frame_index
from .files import read_run
from .files import write_run
from .recorder import DEFAULT_FIELDS
from .recorder import Recorder
from .schema import ATTRIBUTE_UNITS
from .schema import FIELD_PREFIX
from .schema import HAZARD_VARIABLES
from .schema import PARAMETER_PREFIX
from .schema import field_attributes
from .schema import run_parameters
from .schema import variable_name

__all__ = [
    "ATTRIBUTE_UNITS",
    "DEFAULT_FIELDS",
    "FIELD_PREFIX",
    "HAZARD_VARIABLES",
    "PARAMETER_PREFIX",
    "Recorder",
    "dataset_to_grid",
    "field_attributes",
    "frame_index",
    "read_run",
    "run_parameters",
    "variable_name",
    "write_run",
]
