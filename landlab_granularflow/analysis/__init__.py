"""Post-processing of recorded runs: along a path, footprints compared, reports.

A run is the :class:`xarray.Dataset` that :class:`~landlab_granularflow.io.Recorder`
writes, or the path of its NetCDF file.

* :func:`path_coordinates`, :func:`path_profile` and :func:`runout`: the run
  in the coordinates of a path down the slope (Fischer 2013), peak values
  across the path, the runout point and the runout angle
  (:mod:`~landlab_granularflow.analysis.profile`);
* :func:`compare_footprints` and :func:`difference`: two runs, or a run and
  an observed event, compared (:mod:`~landlab_granularflow.analysis.footprint`);
* :func:`report_figure` and :func:`write_report`: a one-page figure
  (:mod:`~landlab_granularflow.analysis.report`);
* :func:`~landlab_granularflow.io.export.export_maps` writes the maps as
  GeoTIFF or ESRI ASCII rasters.

Importing this package registers the Dataset accessor ``ds.granularflow``
(:mod:`~landlab_granularflow.analysis.accessor`).
"""

from ..io.export import export_maps
from .accessor import GranularFlowAccessor
from .footprint import FootprintComparison
from .footprint import compare_footprints
from .footprint import difference
from .geometry import Polyline
from .geometry import read_path
from .profile import RUNOUT_THRESHOLDS
from .profile import NoRunoutError
from .profile import Runout
from .profile import path_coordinates
from .profile import path_profile
from .profile import runout
from .report import report_figure
from .report import summary_lines
from .report import write_report

__all__ = [
    "RUNOUT_THRESHOLDS",
    "FootprintComparison",
    "GranularFlowAccessor",
    "NoRunoutError",
    "Polyline",
    "Runout",
    "compare_footprints",
    "difference",
    "export_maps",
    "path_coordinates",
    "path_profile",
    "read_path",
    "report_figure",
    "runout",
    "summary_lines",
    "write_report",
]
