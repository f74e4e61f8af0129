"""Reading DEMs and rasters onto Landlab grids, and their georeferencing.

:func:`read_dem` turns an ESRI ASCII, GeoTIFF or NetCDF DEM into a
:class:`~landlab.RasterModelGrid` (NoData cells open boundary nodes, or walls with
``nodata="wall"``); :func:`read_raster`
reads any single-band raster (a thickness map, say) in Landlab's node order;
:func:`georeference_of` tells where a grid lies (CRS, origin, spacing), the
CRS being kept in ``grid.at_grid["georeference__crs"]`` (:data:`CRS_FIELD`).
:class:`Recorder` writes a run to NetCDF, :func:`read_run` and
:func:`dataset_to_grid` read it back; :func:`open_run` takes a run as a file
or a Dataset and checks that it is one, and :func:`export_maps` writes its
maps as GeoTIFF or ESRI ASCII rasters. :func:`read_vector_file` reads the
polygons and lines of GeoJSON files and shapefiles. :func:`write_checkpoint`
and :func:`read_checkpoint` keep a component's exact state for a restart.
"""

from .checkpoint import read_checkpoint
from .checkpoint import write_checkpoint
from .dem import Raster
from .dem import grid_from_raster
from .dem import read_dem
from .dem import read_raster
from .export import export_maps
from .files import dataset_to_grid
from .files import read_run
from .files import write_run
from .georeference import CRS_FIELD
from .georeference import Georeference
from .georeference import georeference_of
from .georeference import set_crs
from .recorder import Recorder
from .runfile import open_run
from .schema import run_parameters
from .vector import read_vector_file

__all__ = [
    "CRS_FIELD",
    "Georeference",
    "Raster",
    "Recorder",
    "dataset_to_grid",
    "export_maps",
    "georeference_of",
    "grid_from_raster",
    "open_run",
    "read_checkpoint",
    "read_dem",
    "read_raster",
    "read_run",
    "read_vector_file",
    "run_parameters",
    "set_crs",
    "write_checkpoint",
    "write_run",
]
