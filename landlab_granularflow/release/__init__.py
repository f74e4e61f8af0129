r"""Release areas: where the material starts and how thick it is.

Every function here writes the at-node field ``granular_flow__depth`` (created
if missing) that :class:`~landlab_granularflow.ShallowGranularFlow` reads,
sets **core nodes only**, and returns the released volume, m^3.

**Thickness convention.** ``granular_flow__depth`` is the thickness measured
normal to the bed, :math:`h`. Field data often give the vertical thickness
:math:`H` instead (a difference of two DEMs, for instance). The keyword
``thickness_is`` says which one a function receives:

* ``"bed_normal"``: stored as given, :math:`h`;
* ``"vertical"``: converted, :math:`h = H \cos\theta`.

:math:`\cos\theta` is the cosine of the bed slope that the component itself
uses (:func:`slope_cosine`): from the DEM through
:func:`landlab_granularflow.terrain.dem_terrain`, closed nodes left out of
the differences, or, with ``reference_slope=theta``, the inclination of the
reference plane. The released volume is
:math:`\sum h / \cos\theta \; \Delta x \Delta y` over the core nodes (the
vertical thickness times the horizontal cell area), which is what
:attr:`ShallowGranularFlow.total_volume` reports for the same grid; in
reference-plane mode the component's volume is :math:`\sum h\,\Delta x \Delta y`
with distances along the plane, and so is the one returned here.

A polygon release takes one thickness for the whole area, or each polygon's
own from one of its attributes (``thickness_attribute``, as published
release shapefiles carry it); a polygon whose file names a CRS other than
the DEM's is refused.

Three keywords are shared by all functions and described once, in
:func:`place_release`: ``thickness_is``, ``add`` (add to the depth already on
the grid instead of replacing it) and ``reference_slope``.

Examples
--------
A 2 m vertical slab on a plane inclined at 45 degrees is
:math:`2 \cos 45^\circ` thick normal to the bed:

>>> import numpy as np
>>> from landlab import RasterModelGrid
>>> grid = RasterModelGrid((5, 6), xy_spacing=2.0)
>>> _ = grid.add_field("topographic__elevation", -grid.x_of_node, at="node")
>>> volume = release_from_mask(grid, grid.x_of_node < 5.0, 2.0, thickness_is="vertical")
>>> round(volume, 9)  # 6 core nodes, 2 m x 4 m2
48.0
>>> round(float(grid.at_node["granular_flow__depth"][7]), 6)
1.414214
"""

from .landslide import PROBABILITY_FIELD
from .landslide import SOIL_THICKNESS_FIELD
from .landslide import release_from_landslide_probability
from .maps import release_from_mask
from .maps import release_from_raster
from .placement import DEPTH_FIELD
from .placement import THICKNESS_CONVENTIONS
from .placement import place_release
from .placement import slope_cosine
from .polygons import nodes_in_polygon
from .polygons import release_from_polygon

__all__ = [
    "DEPTH_FIELD",
    "PROBABILITY_FIELD",
    "SOIL_THICKNESS_FIELD",
    "THICKNESS_CONVENTIONS",
    "nodes_in_polygon",
    "place_release",
    "release_from_landslide_probability",
    "release_from_mask",
    "release_from_polygon",
    "release_from_raster",
    "slope_cosine",
]
