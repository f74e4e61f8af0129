"""The ``granularflow`` accessor of xarray Datasets: the analysis of a run as its methods.

Importing :mod:`landlab_granularflow.analysis` registers it, so that a run
read with :func:`~landlab_granularflow.io.read_run` answers
``ds.granularflow.runout(path)`` as :func:`~.profile.runout` answers
``runout(ds, path)``.

Examples
--------
>>> import numpy as np
>>> import xarray as xr
>>> import landlab_granularflow.analysis
>>> from landlab_granularflow.io.runfile import RUN_MAPS
>>> ds = xr.Dataset({name: (("y", "x"), np.zeros((2, 3))) for name in ("elevation", *RUN_MAPS)},
...                 coords={"x": [0.0, 1.0, 2.0], "y": [0.0, 1.0]},
...                 attrs={"grid_dx": 1.0, "grid_dy": 1.0, "grid_x_of_lower_left": 0.0,
...                        "grid_y_of_lower_left": 0.0})
>>> ds.granularflow.path_coordinates([(0.0, 0.0), (2.0, 0.0)])["s"].values[0].tolist()
[0.0, 1.0, 2.0]
"""

import xarray as xr

from ..io.export import export_maps
from . import footprint
from . import profile
from . import report


@xr.register_dataset_accessor("granularflow")
class GranularFlowAccessor:
    """Path profiles, runout, footprints, differences, rasters and reports of a run."""

    def __init__(self, ds):
        self._ds = ds

    def path_coordinates(self, path):
        """:func:`~.profile.path_coordinates` of this run."""
        return profile.path_coordinates(self._ds, path)

    def path_profile(self, path, **kwargs):
        """:func:`~.profile.path_profile` of this run."""
        return profile.path_profile(self._ds, path, **kwargs)

    def runout(self, path, **kwargs):
        """:func:`~.profile.runout` of this run."""
        return profile.runout(self._ds, path, **kwargs)

    def compare_footprints(self, assessed, **kwargs):
        """:func:`~.footprint.compare_footprints` with this run as the reference ``a``."""
        return footprint.compare_footprints(self._ds, assessed, **kwargs)

    def difference(self, other):
        """:func:`~.footprint.difference`: ``other`` minus this run."""
        return footprint.difference(self._ds, other)

    def export(self, folder, **kwargs):
        """:func:`~landlab_granularflow.io.export.export_maps` of this run."""
        return export_maps(self._ds, folder, **kwargs)

    def report(self, output, path=None, **kwargs):
        """:func:`~.report.write_report` of this run."""
        return report.write_report(self._ds, output, path, **kwargs)
